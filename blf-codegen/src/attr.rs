//! The arguments of `#[blf_controller(...)]`:
//! `laws(unified, unified(kappa_tilde = tight), tee2009(p = 4), sblf, quadratic, tan, universal)`,
//! `scalar = f64 | f32`, `adapt(field, ...)` and `barrier(z2, ...)`.

use proc_macro2::Span;
use syn::parse::{ParseStream, Parser};
use syn::{Ident, LitInt, Token};

use crate::errors::Errors;

/// κ̃1 of the unified law.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum KappaTilde {
    /// The paper's max(ka, kb)²/min(ka, kb).
    Paper,
    /// (ka + kb)/4, which keeps the same guarantee (docs/method.md).
    Tight,
}

/// A backstepping law the macro can generate.
#[derive(Clone, Copy, Debug)]
pub enum LawKind {
    /// The paper's unified asymmetric BLF, struct `Unified`.
    Unified(KappaTilde),
    /// Tee, Ge & Tay 2009 switched asymmetric log BLF of even order p, struct `Tee2009`.
    Tee2009 {
        p: u32,
        /// Span of `p`'s value, for the `p < N` check.
        span: Span,
    },
    /// Symmetric log BLF with k = min(ka, kb), struct `Sblf`.
    Sblf,
    /// Plain backstepping, V1 = z1²/2, struct `Quadratic`.
    Quadratic,
    /// Tangent-type BLF (kb for z1 > 0, ka otherwise), struct `Tan`.
    Tan,
    /// Jin's universal barrier, struct `Universal`.
    Universal,
}

/// Equality ignores spans.
impl PartialEq for LawKind {
    fn eq(&self, other: &LawKind) -> bool {
        match (self, other) {
            (LawKind::Unified(a), LawKind::Unified(b)) => a == b,
            (LawKind::Tee2009 { p: a, .. }, LawKind::Tee2009 { p: b, .. }) => a == b,
            _ => self.struct_name() == other.struct_name(),
        }
    }
}

impl LawKind {
    /// The law's name in `laws(...)`.
    pub fn attr_name(&self) -> &'static str {
        match self {
            LawKind::Unified(_) => "unified",
            LawKind::Tee2009 { .. } => "tee2009",
            LawKind::Sblf => "sblf",
            LawKind::Quadratic => "quadratic",
            LawKind::Tan => "tan",
            LawKind::Universal => "universal",
        }
    }

    /// The generated struct's name.
    pub fn struct_name(&self) -> &'static str {
        match self {
            LawKind::Unified(_) => "Unified",
            LawKind::Tee2009 { .. } => "Tee2009",
            LawKind::Sblf => "Sblf",
            LawKind::Quadratic => "Quadratic",
            LawKind::Tan => "Tan",
            LawKind::Universal => "Universal",
        }
    }
}

/// The floating-point type of the plant functions and the generated law.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
pub enum Scalar {
    #[default]
    F64,
    F32,
}

impl Scalar {
    /// `"f64"` or `"f32"`.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::F64 => "f64",
            Scalar::F32 => "f32",
        }
    }

    /// The type in the exported C: `double` or `float`.
    pub fn c_type(self) -> &'static str {
        match self {
            Scalar::F64 => "double",
            Scalar::F32 => "float",
        }
    }

    /// The type as an identifier.
    pub fn ident(self) -> Ident {
        Ident::new(self.name(), Span::call_site())
    }

    /// The runtime module of its elementary functions.
    pub fn math(self) -> Ident {
        Ident::new(
            if self == Scalar::F32 {
                "math32"
            } else {
                "math"
            },
            Span::call_site(),
        )
    }
}

/// Parsed attribute arguments.
#[derive(Debug)]
pub struct Args {
    pub laws: Vec<LawKind>,
    pub scalar: Scalar,
    /// `adapt(b, d)`: the fields of `Params` that are constant but unknown,
    /// in order (θ), with the span of the `adapt` key.
    pub adapt: Option<(Span, Vec<Ident>)>,
    /// `barrier(z2, z3)`: the steps i ≥ 2 whose error z_i carries a barrier
    /// too, in step order, each with the span of its name (z1 always does).
    pub barrier: Vec<(usize, Span)>,
    /// `time_varying_bounds`: z1's bounds come with each call (the span of
    /// the key).
    pub time_varying: Option<Span>,
}

impl Args {
    /// The steps with a barrier, 1 first, in step order.
    pub fn barrier_steps(&self) -> Vec<usize> {
        std::iter::once(1)
            .chain(self.barrier.iter().map(|&(i, _)| i))
            .collect()
    }
}

const USAGE: &str = "#[blf_controller] takes `laws(...)` (e.g. `laws(unified, tee2009(p = 4), sblf, quadratic, tan, universal)`), `scalar = f64 | f32`, `adapt(field, ...)`, `barrier(z2, ...)` and `time_varying_bounds`";
const LAWS: &str = "`unified`, `unified(kappa_tilde = tight)`, `tee2009(p = 4)`, `sblf`, `quadratic`, `tan`, `universal`";

/// `key = value` inside a law's parentheses.
fn key_value(content: ParseStream) -> syn::Result<Vec<(Ident, proc_macro2::TokenTree)>> {
    let mut out = Vec::new();
    while !content.is_empty() {
        let key: Ident = content.parse()?;
        content.parse::<Token![=]>()?;
        let value: proc_macro2::TokenTree = content.parse()?;
        out.push((key, value));
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok(out)
}

fn parse_law(
    input: ParseStream,
    errors: &mut Errors,
    paper: &mut Option<Span>,
) -> syn::Result<Option<LawKind>> {
    let name: Ident = input.parse()?;
    let args = if input.peek(syn::token::Paren) {
        let content;
        syn::parenthesized!(content in input);
        Some(key_value(&content)?)
    } else {
        None
    };
    let law = match (name.to_string().as_str(), args) {
        ("unified", None) => LawKind::Unified(KappaTilde::Paper),
        ("unified", Some(args)) => {
            let mut kt = KappaTilde::Paper;
            for (key, value) in args {
                match (key.to_string().as_str(), value.to_string().as_str()) {
                    ("kappa_tilde", "tight") => kt = KappaTilde::Tight,
                    ("kappa_tilde", "paper") => {
                        kt = KappaTilde::Paper;
                        *paper = Some(value.span());
                    }
                    ("kappa_tilde", _) => errors.push_spanned(
                        &value,
                        "`kappa_tilde` is `tight` ((ka+kb)/4) or `paper` (max²/min)",
                    ),
                    _ => errors.push_spanned(
                        &key,
                        format!(
                            "unknown argument `{key}` of `unified`; it takes `kappa_tilde = tight`"
                        ),
                    ),
                }
            }
            LawKind::Unified(kt)
        }
        ("tee2009", None) => {
            errors.push_spanned(
                &name,
                "`tee2009` needs its even order p ≥ n, e.g. `tee2009(p = 4)`",
            );
            return Ok(None);
        }
        ("tee2009", Some(args)) => {
            let mut p = None;
            for (key, value) in args {
                if key != "p" {
                    errors.push_spanned(
                        &key,
                        format!(
                            "unknown argument `{key}` of `tee2009`; it takes `p = <even integer>`"
                        ),
                    );
                    continue;
                }
                let lit = syn::parse2::<LitInt>(value.clone().into())
                    .ok()
                    .and_then(|l| l.base10_parse::<u32>().ok());
                match lit {
                    Some(v) if v > 1000 => errors.push_spanned(&value, format!("`p = {v}` is too large: use an even p ≤ 1000")),
                    Some(v) if v >= 2 && v % 2 == 0 => p = Some((v, value.span())),
                    Some(v) => errors.push_spanned(&value, format!("`p = {v}` is not an even integer ≥ 2: the Tee 2009 barrier needs z1^p ≥ 0")),
                    None => errors.push_spanned(&value, "`p` must be an even integer literal, e.g. `p = 4`"),
                }
            }
            match p {
                Some((p, span)) => LawKind::Tee2009 { p, span },
                None => {
                    if errors.is_empty() {
                        errors.push_spanned(&name, "`tee2009` needs `p = <even integer ≥ n>`");
                    }
                    return Ok(None);
                }
            }
        }
        (n @ ("sblf" | "quadratic" | "tan" | "universal"), Some(_)) => {
            errors.push_spanned(&name, format!("`{n}` takes no arguments"));
            return Ok(None);
        }
        ("sblf", None) => LawKind::Sblf,
        ("quadratic", None) => LawKind::Quadratic,
        ("tan", None) => LawKind::Tan,
        ("universal", None) => LawKind::Universal,
        (other, _) => {
            errors.push_spanned(
                &name,
                format!("unknown law `{other}`; available laws: {LAWS}"),
            );
            return Ok(None);
        }
    };
    Ok(Some(law))
}

/// The step i of `barrier(...)`'s name `zi` (i ≥ 2), or its error.
fn barrier_step(name: &Ident, errors: &mut Errors) -> Option<usize> {
    let text = name.to_string();
    let index = text
        .strip_prefix('z')
        .filter(|d| {
            !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()) && !d.starts_with("0")
                || *d == "0"
        })
        .and_then(|d| d.parse::<usize>().ok());
    match index {
        Some(i) if i >= 2 => Some(i),
        Some(1) => {
            errors.push_spanned(
                name,
                "`z1` always carries the barrier (the output's bounds, `Bounds`): `barrier(...)` lists the other errors z2..zn that carry one",
            );
            None
        }
        Some(_) => {
            errors.push_spanned(
                name,
                format!(
                    "there is no `{text}`: the errors are z1..zn, and `barrier(...)` lists z2..zn"
                ),
            );
            None
        }
        None => {
            errors.push_spanned(
                name,
                format!("`{text}` is not an error z_i: `barrier(...)` lists the errors z2..zn whose bounds the law keeps, e.g. `barrier(z2, z3)`"),
            );
            None
        }
    }
}

/// Why a law cannot carry a barrier on z_i, i ≥ 2 (`None` when it can).
fn no_step_barrier(law: LawKind) -> Option<String> {
    let name = match law {
        LawKind::Unified(_) | LawKind::Sblf | LawKind::Universal => return None,
        LawKind::Tee2009 { .. } => "tee2009",
        LawKind::Tan => "tan",
        LawKind::Quadratic => {
            return Some(
                "`barrier(...)` does not apply to `quadratic`: plain backstepping keeps no bound on any error; use `unified`, `sblf` or `universal` for the barrier steps, or drop `barrier(...)`".into(),
            );
        }
    };
    Some(format!(
        "`barrier(...)` does not apply to `{name}`: its bound switches with the sign of z_i (kb for z_i > 0, ka otherwise), so the factor q_i = z_i/(∂V_i/∂z_i) of the cross term is not smooth at z_i = 0; use `unified`, `sblf` or `universal` for the barrier steps, or drop `{name}` from `laws(...)`"
    ))
}

/// Parses the attribute; no argument means `laws(unified)`.
pub fn parse(tokens: proc_macro2::TokenStream) -> syn::Result<Args> {
    let parser = |input: ParseStream| -> syn::Result<Args> {
        let mut laws: Vec<LawKind> = Vec::new();
        let mut scalar = Scalar::F64;
        let mut adapt = None;
        let mut barrier: Vec<(usize, Span)> = Vec::new();
        let mut barrier_key: Option<Span> = None;
        let mut law_spans: Vec<Span> = Vec::new();
        let mut time_varying: Option<Span> = None;
        let mut paper: Option<Span> = None;
        let mut errors = Errors::default();
        while !input.is_empty() {
            let key: Ident = input.parse()?;
            if key == "adapt" {
                let content;
                syn::parenthesized!(content in input);
                let fields =
                    syn::punctuated::Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
                let mut unknown: Vec<Ident> = Vec::new();
                for f in &fields {
                    if unknown.contains(f) {
                        errors.push_spanned(f, format!("`{f}` is listed twice in `adapt`"));
                    }
                    unknown.push(f.clone());
                }
                if unknown.is_empty() {
                    errors.push_spanned(
                        &key,
                        "`adapt()` names no parameter: list the fields of `Params` that are constant but unknown, `adapt(b, d)`, or remove it",
                    );
                } else if adapt.is_some() {
                    errors.push_spanned(
                        &key,
                        "`adapt` is given twice: list every unknown field in one `adapt(...)`",
                    );
                } else {
                    adapt = Some((key.span(), unknown));
                }
            } else if key == "barrier" {
                let content;
                syn::parenthesized!(content in input);
                let names =
                    syn::punctuated::Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
                // A second `barrier` is reported, its names not read.
                let repeated = barrier_key.is_some();
                if repeated {
                    errors.push_spanned(
                        &key,
                        "`barrier` is given twice: list every error in one `barrier(z2, ...)`",
                    );
                } else if names.is_empty() {
                    errors.push_spanned(
                        &key,
                        "`barrier()` names no error: list the errors z2..zn that carry a barrier besides z1, `barrier(z2, z3)`, or remove it",
                    );
                }
                barrier_key.get_or_insert(key.span());
                for name in names.iter().filter(|_| !repeated) {
                    if let Some(step) = barrier_step(name, &mut errors) {
                        if barrier.iter().any(|&(i, _)| i == step) {
                            errors.push_spanned(
                                name,
                                format!("`{name}` is listed twice in `barrier`"),
                            );
                        } else {
                            barrier.push((step, name.span()));
                        }
                    }
                }
            } else if key == "time_varying_bounds" {
                if time_varying.replace(key.span()).is_some() {
                    errors.push_spanned(&key, "`time_varying_bounds` is given twice");
                }
            } else if key == "scalar" {
                input.parse::<Token![=]>()?;
                let ty: Ident = input.parse()?;
                match ty.to_string().as_str() {
                    "f64" => scalar = Scalar::F64,
                    "f32" => scalar = Scalar::F32,
                    other => errors.push_spanned(
                        &ty,
                        format!("`scalar = {other}`: the law is generated in `f64` or `f32`"),
                    ),
                }
            } else if key == "laws" {
                let content;
                syn::parenthesized!(content in input);
                while !content.is_empty() {
                    let start = content.span();
                    if let Some(law) = parse_law(&content, &mut errors, &mut paper)? {
                        if laws.iter().any(|l| l.struct_name() == law.struct_name()) {
                            errors.push(syn::Error::new(
                                start,
                                format!(
                                    "`{}` is listed twice (one struct per law)",
                                    law.struct_name()
                                ),
                            ));
                        } else {
                            laws.push(law);
                            law_spans.push(start);
                        }
                    }
                    if content.is_empty() {
                        break;
                    }
                    content.parse::<Token![,]>()?;
                }
            } else {
                // Skip whatever value follows so the error stays on the key.
                while !input.is_empty() && !input.peek(Token![,]) {
                    input.parse::<proc_macro2::TokenTree>()?;
                }
                errors.push_spanned(&key, format!("unknown argument `{key}`; {USAGE}"));
            }
            if input.is_empty() {
                break;
            }
            input.parse::<Token![,]>()?;
        }
        if laws.is_empty() && errors.is_empty() {
            laws.push(LawKind::Unified(KappaTilde::Paper));
            law_spans.push(Span::call_site());
        }
        if !barrier.is_empty() {
            for (law, &span) in laws.iter().zip(&law_spans) {
                if let Some(why) = no_step_barrier(*law) {
                    errors.push(syn::Error::new(span, why));
                }
            }
        }
        if time_varying.is_some() {
            if let Some(span) = paper {
                errors.push(syn::Error::new(
                    span,
                    "`kappa_tilde = paper` does not apply with `time_varying_bounds`: max(ka, kb)²/min(ka, kb) is not differentiable where ka = kb; the law uses (ka + kb)/4 (`tight`), which keeps the guarantee",
                ));
            }
            for (law, &span) in laws.iter_mut().zip(&law_spans) {
                match law {
                    LawKind::Unified(kt) => *kt = KappaTilde::Tight,
                    _ => errors.push(syn::Error::new(
                        span,
                        format!(
                            "`time_varying_bounds` applies to `unified` only: `{}` has no term for bounds that move; drop it from `laws(...)`",
                            law.attr_name()
                        ),
                    )),
                }
            }
        }
        barrier.sort_by_key(|&(i, _)| i);
        errors.finish(Args {
            laws,
            scalar,
            adapt,
            barrier,
            time_varying,
        })
    };
    parser.parse2(tokens)
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    fn messages(e: syn::Error) -> Vec<String> {
        e.into_iter().map(|e| e.to_string()).collect()
    }

    #[test]
    fn defaults_and_every_law() {
        assert_eq!(
            parse(quote!()).unwrap().laws,
            vec![LawKind::Unified(KappaTilde::Paper)]
        );
        let all = parse(quote!(laws(
            unified(kappa_tilde = tight),
            tee2009(p = 4),
            sblf,
            quadratic,
            tan,
            universal
        )))
        .unwrap();
        let names: Vec<_> = all.laws.iter().map(LawKind::struct_name).collect();
        assert_eq!(
            names,
            [
                "Unified",
                "Tee2009",
                "Sblf",
                "Quadratic",
                "Tan",
                "Universal"
            ]
        );
        assert_eq!(all.laws[0], LawKind::Unified(KappaTilde::Tight));
        assert!(matches!(all.laws[1], LawKind::Tee2009 { p: 4, .. }));
        assert_eq!(parse(quote!(scalar = f32)).unwrap().scalar, Scalar::F32);
        assert_eq!(
            parse(quote!(laws(sblf), scalar = f64)).unwrap().scalar,
            Scalar::F64
        );
        assert!(parse(quote!(scalar = i32)).is_err());
    }

    #[test]
    fn errors_are_collected() {
        let m = messages(
            parse(quote!(
                laws(foo, tee2009, tee2009(p = 3), tee2009(p = x), sblf(k = 1)),
                bar = 3
            ))
            .unwrap_err(),
        );
        assert_eq!(m.len(), 6, "{m:#?}");
        assert!(m[0].contains("unknown law `foo`"));
        assert!(m[1].contains("needs its even order"));
        assert!(m[2].contains("not an even integer"));
        assert!(m[3].contains("even integer literal"));
        assert!(m[4].contains("takes no arguments"));
        assert!(m[5].contains("unknown argument `bar`"));
        let m = messages(parse(quote!(laws(sblf, sblf))).unwrap_err());
        assert!(m[0].contains("listed twice"));
        let m = messages(parse(quote!(laws(unified(kappa_tilde = loose)))).unwrap_err());
        assert!(m[0].contains("`tight`"));
    }
}
