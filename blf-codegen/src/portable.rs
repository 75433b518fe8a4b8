//! Rewrites the plant functions' math to the runtime's portable functions:
//! `x1.sin()` and `f64::sin(x1)` become `::blf_runtime::__private::math::sin(x1)`, and
//! `std::f64::consts::PI` becomes `::core::f64::consts::PI`. The values are
//! the same (with `std` the runtime calls the same methods); without `std`
//! they go through `libm`, so a plant module builds in a `#![no_std]` crate.
//! Only bodies that passed `lower` are rewritten, so every call is known.

use proc_macro2::Span;
use syn::visit_mut::{self, VisitMut};
use syn::{Expr, ExprCall, ExprPath, Ident, ItemFn, Path, PathSegment, parse_quote};

use crate::attr::Scalar;

const MATH: &[&str] = &[
    "sqrt", "exp", "ln", "log10", "sin", "cos", "tan", "sinh", "cosh", "tanh", "atan", "recip",
    "powi", "powf",
];

struct Portable {
    scalar: Scalar,
}

impl Portable {
    fn math_path(&self, name: &Ident) -> Expr {
        let name = Ident::new(&name.to_string(), name.span());
        let math = self.scalar.math();
        parse_quote!(::blf_runtime::__private::#math::#name)
    }
}

impl VisitMut for Portable {
    fn visit_expr_mut(&mut self, e: &mut Expr) {
        // Children first, so nested calls are rewritten too.
        visit_mut::visit_expr_mut(self, e);
        let replacement = match e {
            Expr::MethodCall(m) if MATH.contains(&m.method.to_string().as_str()) => {
                let mut args = syn::punctuated::Punctuated::new();
                // `(a + b).sqrt()` → `sqrt(a + b)`: the parentheses are no longer needed.
                let receiver = match &*m.receiver {
                    Expr::Paren(p) if p.attrs.is_empty() => (*p.expr).clone(),
                    other => other.clone(),
                };
                args.push(receiver);
                args.extend(m.args.iter().cloned());
                Some(Expr::Call(ExprCall {
                    attrs: m.attrs.clone(),
                    func: Box::new(self.math_path(&m.method)),
                    paren_token: m.paren_token,
                    args,
                }))
            }
            Expr::Call(c) => match &*c.func {
                Expr::Path(p)
                    if p.qself.is_none()
                        && p.path.segments.len() == 2
                        && p.path.segments[0].ident == self.scalar.name() =>
                {
                    let name = &p.path.segments[1].ident;
                    MATH.contains(&name.to_string().as_str()).then(|| {
                        let mut c = c.clone();
                        c.func = Box::new(self.math_path(name));
                        Expr::Call(c)
                    })
                }
                _ => None,
            },
            Expr::Path(ExprPath {
                qself: None, path, ..
            }) if path.segments.len() == 4
                && path.segments[0].ident == "std"
                && path.segments[1].ident == self.scalar.name() =>
            {
                let mut path: Path = path.clone();
                path.leading_colon = Some(Default::default());
                path.segments[0] = PathSegment::from(Ident::new("core", Span::call_site()));
                Some(Expr::Path(ExprPath {
                    attrs: Vec::new(),
                    qself: None,
                    path,
                }))
            }
            _ => None,
        };
        if let Some(r) = replacement {
            *e = r;
        }
    }
}

/// Rewrites the body of one plant function in place.
pub fn rewrite(item: &mut ItemFn, scalar: Scalar) {
    Portable { scalar }.visit_block_mut(&mut item.block);
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::ToTokens;

    #[test]
    fn f32_calls_go_to_math32() {
        let mut f: ItemFn = parse_quote! {
            fn f1(x1: f32) -> f32 { f32::sin(x1) + x1.cos() + std::f32::consts::PI }
        };
        rewrite(&mut f, Scalar::F32);
        let text = f.block.to_token_stream().to_string().replace(' ', "");
        assert!(
            text.contains("::blf_runtime::__private::math32::sin(x1)"),
            "{text}"
        );
        assert!(
            text.contains("::blf_runtime::__private::math32::cos(x1)"),
            "{text}"
        );
        assert!(text.contains("::core::f32::consts::PI"), "{text}");
    }

    #[test]
    fn math_calls_become_runtime_calls() {
        let mut f: ItemFn = parse_quote! {
            fn f2(x1: f64, x2: f64) -> f64 {
                let s = x1.sin();
                f64::cos(x2).powi(2) + s * x2.powf(1.5) + std::f64::consts::PI + x1.recip()
            }
        };
        rewrite(&mut f, Scalar::F64);
        let text = f.block.to_token_stream().to_string().replace(' ', "");
        assert!(
            text.contains("::blf_runtime::__private::math::sin(x1)"),
            "{text}"
        );
        assert!(
            text.contains(
                "::blf_runtime::__private::math::powi(::blf_runtime::__private::math::cos(x2),2)"
            ),
            "{text}"
        );
        assert!(
            text.contains("::blf_runtime::__private::math::powf(x2,1.5)"),
            "{text}"
        );
        assert!(text.contains("::core::f64::consts::PI"), "{text}");
        assert!(
            text.contains("::blf_runtime::__private::math::recip(x1)"),
            "{text}"
        );
        assert!(!text.contains(".sin("), "{text}");
        let mut g: ItemFn = parse_quote! { fn g1(x1: f64) -> f64 { (1.0 + x1 * x1).sqrt() } };
        rewrite(&mut g, Scalar::F64);
        let text = g.block.to_token_stream().to_string().replace(' ', "");
        assert_eq!(text, "{::blf_runtime::__private::math::sqrt(1.0+x1*x1)}");
    }
}
