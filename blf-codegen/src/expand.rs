//! Expand: assemble the generated items inside the user's module.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::design::Law;
use crate::emit::{Cost, Emitter, output_names};
use crate::expr::Graph;

/// Everything the generated items need.
pub struct Plan<'a> {
    pub order: usize,
    pub graph: &'a Graph,
    pub law: &'a Law,
    pub consts: &'a [Ident],
    pub f_fns: Vec<Ident>,
    pub g_fns: Vec<Ident>,
}

fn idents(prefix: &str, range: std::ops::RangeInclusive<usize>) -> Vec<Ident> {
    range.map(|i| format_ident!("{}{}", prefix, i)).collect()
}

/// The body of `control` for the unified law, and its cost.
fn control_body(plan: &Plan<'_>) -> (TokenStream, Cost) {
    let n = plan.order;
    let law = plan.law;
    let named = output_names(law);
    let mut roots: Vec<_> = named.iter().map(|(id, _)| *id).collect();
    roots.dedup();
    let mut em = Emitter::new(plan.graph, plan.consts, &roots, &named);

    let x = idents("x", 1..=n);
    let yd_derivs = idents("yd", 1..=n);
    let kappa = idents("kappa", 1..=n);
    let indices: Vec<Literal> = (1..=n).map(Literal::usize_unsuffixed).collect();
    let orders = indices.clone();

    let z1_bind = em.bindings(&[law.z[0]]);
    let z1 = em.value(law.z[0]);
    let g_bind = em.bindings(&law.g);
    let g_checks: Vec<TokenStream> = law
        .g
        .iter()
        .enumerate()
        .filter(|&(_, &g)| plan.graph.num_value(g).is_none())
        .map(|(i, &g)| {
            let value = em.value(g);
            let index = Literal::usize_unsuffixed(i + 1);
            quote! {
                if !(#value.is_finite() && #value != 0.0) {
                    return ::core::result::Result::Err(::blf_runtime::ControlError::SingularInputGain { index: #index, value: #value });
                }
            }
        })
        .collect();
    let rest = em.bindings(&roots);
    let mut finite_checks = Vec::new();
    let mut check = |id, name: String| {
        let value = em.value(id);
        finite_checks.push(quote! {
            if !#value.is_finite() {
                return ::core::result::Result::Err(::blf_runtime::ControlError::NonFiniteResult { quantity: #name });
            }
        });
    };
    for i in 0..n {
        check(
            law.alpha[i],
            if i + 1 == n {
                "u".to_string()
            } else {
                format!("alpha{}", i + 1)
            },
        );
        if i > 0 {
            check(law.z[i], format!("z{}", i + 1));
        }
    }
    check(law.v, "v".into());
    check(law.v_dot, "v_dot".into());
    let z: Vec<_> = law.z.iter().map(|&id| em.value(id)).collect();
    let alpha: Vec<_> = law.alpha.iter().map(|&id| em.value(id)).collect();
    let u = &alpha[n - 1];
    let (v, v_dot) = (em.value(law.v), em.value(law.v_dot));

    let body = quote! {
        let [#(#x),*] = *x;
        let yd0 = r.yd();
        let [#(#yd_derivs),*] = *r.derivatives();
        #(
            if !#x.is_finite() {
                return ::core::result::Result::Err(::blf_runtime::ControlError::NonFiniteState { index: #indices, value: #x });
            }
        )*
        if !yd0.is_finite() {
            return ::core::result::Result::Err(::blf_runtime::ControlError::NonFiniteReference { order: 0, value: yd0 });
        }
        #(
            if !#yd_derivs.is_finite() {
                return ::core::result::Result::Err(::blf_runtime::ControlError::NonFiniteReference { order: #orders, value: #yd_derivs });
            }
        )*
        let [#(#kappa),*] = *self.gains.as_array();
        let ka = self.bounds.ka();
        let kb = self.bounds.kb();
        let kappa_tilde = self.kappa_tilde;
        #z1_bind
        if !(-ka < #z1 && #z1 < kb) {
            return ::core::result::Result::Err(::blf_runtime::ControlError::OutsideBarrier { z1, ka, kb });
        }
        #g_bind
        #(#g_checks)*
        #rest
        #(#finite_checks)*
        ::core::result::Result::Ok(::blf_runtime::Output {
            u: #u,
            z: [#(#z),*],
            alpha: [#(#alpha),*],
            v: #v,
            v_dot: #v_dot,
        })
    };
    (body, em.cost)
}

/// The items appended to the module.
pub fn generated_items(plan: &Plan<'_>) -> (TokenStream, Cost) {
    let n = Literal::usize_unsuffixed(plan.order);
    let order = plan.order;
    let x = idents("x", 1..=order);
    let f_calls: Vec<TokenStream> = (0..order)
        .map(|i| {
            let f = &plan.f_fns[i];
            let args = &x[..=i];
            quote!(self::#f(#(#args),*))
        })
        .collect();
    let g_calls: Vec<TokenStream> = (0..order)
        .map(|i| {
            let g = &plan.g_fns[i];
            let args = &x[..=i];
            quote!(self::#g(#(#args),*))
        })
        .collect();
    // The law inlines f_i and g_i symbolically; this keeps the functions
    // "used" (no dead-code warnings when `Plant` is not) and pins their types.
    let fn_types: Vec<TokenStream> = (0..order)
        .map(|i| {
            let args = vec![quote!(f64); i + 1];
            let (f, g) = (&plan.f_fns[i], &plan.g_fns[i]);
            quote! {
                let _: fn(#(#args),*) -> f64 = self::#f;
                let _: fn(#(#args),*) -> f64 = self::#g;
            }
        })
        .collect();
    let (body, cost) = control_body(plan);
    let Cost {
        add,
        mul,
        div,
        call,
    } = cost;
    let order_doc = format!(
        "Order n = {order} of the plant: the number of states, inferred from f1..f{order} and g1..g{order}."
    );
    let cost_doc = format!(
        "Operation counts of `Unified::control` as generated: {add} add/sub/neg, {mul} mul, {div} div, {call} calls ({} in all).",
        cost.total()
    );
    let items = quote! {
        #[doc = #order_doc]
        pub const ORDER: usize = #n;

        const _: () = {
            #(#fn_types)*
        };

        #[doc = #cost_doc]
        pub const COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #add, mul: #mul, div: #div, call: #call };

        /// The plant of this module, ẋᵢ = fᵢ + gᵢ·xᵢ₊₁, ẋₙ = fₙ + gₙ·u, evaluated
        /// through the functions written above.
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct Plant;

        impl ::blf_runtime::StrictFeedback<#n> for Plant {
            fn f(&self, x: &[f64; #n]) -> [f64; #n] {
                let [#(#x),*] = *x;
                [#(#f_calls),*]
            }

            fn g(&self, x: &[f64; #n]) -> [f64; #n] {
                let [#(#x),*] = *x;
                [#(#g_calls),*]
            }
        }

        /// The unified asymmetric barrier-Lyapunov backstepping law for this
        /// plant (closed form, generated at compile time).
        ///
        /// V₁(z₁) = ka·ln(ka/(ka+z₁)) + kb·ln(kb/(kb−z₁)), r = V₁′(z₁),
        /// α₁ = (−f₁ − κ₁·κ̃₁·r + y_d′)/g₁, α₂ = (−f₂ − g₁·r − κ₂·z₂ + α̇₁)/g₂,
        /// αᵢ = (−fᵢ − gᵢ₋₁·zᵢ₋₁ − κᵢ·zᵢ + α̇ᵢ₋₁)/gᵢ, u = αₙ, with
        /// κ̃₁ = max(ka, kb)²/min(ka, kb). Along the closed loop
        /// V̇ₙ = −κ₁·κ̃₁·r² − Σᵢ₌₂ κᵢ·zᵢ².
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Unified {
            gains: ::blf_runtime::Gains<#n>,
            bounds: ::blf_runtime::Bounds,
            kappa_tilde: f64,
        }

        impl Unified {
            /// The law with gains κ₁..κₙ and barrier bounds (ka, kb); κ̃₁ is computed here, once.
            pub fn new(gains: ::blf_runtime::Gains<#n>, bounds: ::blf_runtime::Bounds) -> Self {
                Unified { gains, bounds, kappa_tilde: bounds.kappa_tilde_paper() }
            }

            /// The gains κ₁..κₙ.
            pub fn gains(&self) -> &::blf_runtime::Gains<#n> {
                &self.gains
            }

            /// The barrier bounds.
            pub fn bounds(&self) -> &::blf_runtime::Bounds {
                &self.bounds
            }

            /// κ̃₁ = max(ka, kb)²/min(ka, kb).
            pub fn kappa_tilde(&self) -> f64 {
                self.kappa_tilde
            }
        }

        impl ::blf_runtime::Controller<#n> for Unified {
            #[allow(
                clippy::excessive_precision,
                clippy::approx_constant,
                clippy::neg_multiply,
                clippy::double_parens,
                clippy::too_many_lines,
                clippy::unreadable_literal,
                clippy::suboptimal_flops,
                clippy::many_single_char_names,
                clippy::similar_names
            )]
            #[inline]
            fn control(
                &self,
                x: &[f64; #n],
                r: &::blf_runtime::Reference<#n>,
            ) -> ::core::result::Result<::blf_runtime::Output<#n>, ::blf_runtime::ControlError> {
                #body
            }
        }
    };
    (items, cost)
}

/// The user's module with the generated items appended.
pub fn module_with(module: &syn::ItemMod, items: TokenStream) -> syn::Result<TokenStream> {
    let mut module = module.clone();
    let generated: syn::File = syn::parse2(items)?;
    if let Some((_, content)) = &mut module.content {
        content.extend(generated.items);
    }
    Ok(quote!(#module))
}
