//! The body of a generated `control` (or `u`): every value computed as
//! straight-line code, then one branch that checks them all, with an
//! out-of-line replay that finds the first error.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::{Barrier, Plan, Shape};
use crate::design::Law;
use crate::emit::{Cost, Emitter, SetupValue, law_roots, output_names, setup_values};
use crate::names;

/// The body of `control` for one law, and its cost.
/// With `only_u`, the body of the `u` fast path: the same checks, but only
/// what u needs (no Vn, V̇n) and `Ok(u)`.
///
/// Everything is computed before anything is checked (the plant and barrier
/// terms are pure float arithmetic: out-of-range inputs give NaN or ∞, never
/// a panic), then one branch decides; the error is the same as if each
/// check had come right after its inputs.
pub(super) fn control_body(
    plan: &Plan<'_>,
    law: &Law,
    shape: &Shape,
    given: &[SetupValue],
    only_u: bool,
) -> (TokenStream, Cost) {
    let n = plan.order;
    let named = output_names(law, shape.slope);
    let roots = law_roots(law, &named, only_u);
    let fields = plan.param_fields();
    // `given` is what the constructors computed; `u` reads the part it
    // needs of `control`'s.
    let mut em = Emitter::new(
        plan.graph,
        plan.consts,
        fields,
        &roots,
        &named,
        (given, &roots),
        plan.scalar,
    );
    let setup = setup_binding(given);

    let x = names::numbered_range("x", 1..=n);
    let yd_derivs = names::numbered_range("yd", 1..=n);

    let mut checks: Vec<Check> = Vec::new();
    // The parameters the function reads come first: a NaN mass is not a bad state.
    for (k, field) in fields.iter().enumerate() {
        let read = plan
            .graph
            .find_var(crate::ir::Var::Param(k))
            .is_some_and(|id| em.is_reachable(id));
        if read {
            let name = syn::ext::IdentExt::unraw(field).to_string();
            let v = wide(&quote!(self.params.#field), plan.scalar);
            checks.push(Check::finite(
                quote!(self.params.#field),
                quote!(::blf_runtime::ControlError::NonFiniteParameter { name: #name, value: #v }),
            ));
        }
    }
    for (i, x) in x.iter().enumerate() {
        let index = Literal::usize_unsuffixed(i + 1);
        checks.push(Check::finite(quote!(#x), {
            let v = wide(&quote!(#x), plan.scalar);
            quote!(::blf_runtime::ControlError::NonFiniteState { index: #index, value: #v })
        }));
    }
    let unknowns = law.theta_hat_dot.len();
    let theta_hat = names::numbered_range("theta_hat", 1..=unknowns);
    for (order, yd) in std::iter::once(names::numbered("yd", 0))
        .chain(yd_derivs.iter().cloned())
        .enumerate()
    {
        let order = Literal::usize_unsuffixed(order);
        checks.push(Check::finite(quote!(#yd), {
            let v = wide(&quote!(#yd), plan.scalar);
            quote!(::blf_runtime::ControlError::NonFiniteReference { order: #order, value: #v })
        }));
    }

    for (q, th) in theta_hat.iter().enumerate() {
        let index = Literal::usize_unsuffixed(q + 1);
        checks.push(Check::finite(quote!(#th), {
            let v = wide(&quote!(#th), plan.scalar);
            quote!(::blf_runtime::ControlError::NonFiniteEstimate { index: #index, value: #v })
        }));
    }

    let z1_bind = em.bindings(&[law.z[0]]);
    let z1 = em.value(law.z[0]);
    let bound = |lower: TokenStream, upper: TokenStream| Check {
        finite: Vec::new(),
        cond: Some(quote!(((-#lower < #z1) & (#z1 < #upper)))),
        error: {
            let (z, a, b) = (
                wide(&z1, plan.scalar),
                wide(&lower, plan.scalar),
                wide(&upper, plan.scalar),
            );
            let fields = [
                init_field("z1", &z),
                init_field("ka", &a),
                init_field("kb", &b),
            ];
            quote!(::blf_runtime::ControlError::OutsideBarrier { #(#fields),* })
        },
    };
    match shape.barrier {
        Barrier::Asymmetric => checks.push(bound(quote!(ka), quote!(kb))),
        Barrier::Symmetric => checks.push(bound(quote!(k), quote!(k))),
        Barrier::None => checks.push(Check::finite(
            z1.clone(),
            quote!(::blf_runtime::ControlError::NonFiniteResult { quantity: "z1" }),
        )),
    }
    let switch = if shape.switched {
        quote! { let kq = if #z1 > 0.0 { kb } else { ka }; }
    } else {
        quote! {}
    };
    for (i, &g) in law.g.iter().enumerate() {
        if plan.graph.num_value(g).is_some() {
            continue;
        }
        let value = em.value(g);
        let index = Literal::usize_unsuffixed(i + 1);
        // |g| ≥ g0 without a call: two comparisons, no branch.
        checks.push(Check {
            finite: vec![value.clone()],
            cond: Some(quote!(((#value >= g_floor) | (#value <= -g_floor)))),
            error: {
                let (v, f) = (wide(&value, plan.scalar), wide(&quote!(g_floor), plan.scalar));
                quote!(::blf_runtime::ControlError::SingularInputGain { index: #index, value: #v, floor: #f })
            },
        });
    }
    let mut result_check = |id, name: String| {
        let value = em.value(id);
        checks.push(Check::finite(
            value,
            quote!(::blf_runtime::ControlError::NonFiniteResult { quantity: #name }),
        ));
    };
    if only_u {
        result_check(law.alpha[n - 1], "u".into());
    } else {
        for i in 0..n {
            let name = if i + 1 == n {
                "u".to_string()
            } else {
                format!("alpha{}", i + 1)
            };
            result_check(law.alpha[i], name);
            if i > 0 {
                result_check(law.z[i], format!("z{}", i + 1));
            }
        }
        result_check(law.v, "v".into());
        result_check(law.v_dot, "v_dot".into());
        for (q, &d) in law.theta_hat_dot.iter().enumerate() {
            result_check(d, format!("theta_hat_dot{}", q + 1));
        }
    }
    let bindings = em.bindings(&roots);
    let implied = match shape.barrier {
        Barrier::None => Vec::new(),
        _ => vec![quote!(x1), quote!(yd0)],
    };
    let checks = checked(&checks, &implied, plan.scalar);

    let result = if only_u {
        let u = em.value(law.alpha[n - 1]);
        quote!(::core::result::Result::Ok(#u))
    } else {
        let z: Vec<_> = law.z.iter().map(|&id| em.value(id)).collect();
        let alpha: Vec<_> = law.alpha.iter().map(|&id| em.value(id)).collect();
        let u = &alpha[n - 1];
        let (u, v, v_dot) = (
            init_field("u", u),
            init_field("v", &em.value(law.v)),
            init_field("v_dot", &em.value(law.v_dot)),
        );
        // An adaptive law's output also holds θ̂′.
        let (ty, dots) = if unknowns == 0 {
            (quote!(Output), quote! {})
        } else {
            let dots: Vec<_> = law.theta_hat_dot.iter().map(|&d| em.value(d)).collect();
            // Γτ, projected onto the estimate's box when one is set.
            (
                quote!(AdaptiveOutput),
                quote! { theta_hat_dot: self.adaptation.project(theta_hat, [#(#dots),*]), },
            )
        };
        quote! {
            ::core::result::Result::Ok(::blf_runtime::#ty {
                #u,
                z: [#(#z),*],
                alpha: [#(#alpha),*],
                #v,
                #v_dot,
                #dots
            })
        }
    };
    let theta_hat_bind = (unknowns > 0).then(|| quote! { let [#(#theta_hat),*] = *theta_hat; });
    let fixed = fixed_locals(plan, law, shape);

    let body = quote! {
        let [#(#x),*] = *x;
        let yd0 = r.yd();
        let [#(#yd_derivs),*] = *r.derivatives();
        #fixed
        let g_floor = self.g_floor;
        #theta_hat_bind
        #setup
        #z1_bind
        #switch
        #bindings
        #checks
        #result
    };
    (body, em.cost)
}

/// The locals of what stays fixed while the law runs (κᵢ, ka, kb, Γ, and
/// κ̃₁ or k), which `control`, `u` and the constant part all read.
fn fixed_locals(plan: &Plan<'_>, law: &Law, shape: &Shape) -> TokenStream {
    let kappa = names::numbered_range("kappa", 1..=plan.order);
    let gamma = names::numbered_range("gamma", 1..=law.theta_hat_dot.len());
    let adaptation =
        (!gamma.is_empty()).then(|| quote! { let [#(#gamma),*] = *self.adaptation.as_array(); });
    let field = shape
        .field
        .as_ref()
        .map(|(name, _, _)| quote! { let #name = self.#name; });
    quote! {
        let [#(#kappa),*] = *self.gains.as_array();
        let ka = self.bounds.ka();
        let kb = self.bounds.kb();
        #adaptation
        #field
    }
}

/// The law's constant part (see `emit::setup_values`), over everything
/// `control` computes, computed once per law for its three bodies.
pub(super) fn constant_part(plan: &Plan<'_>, law: &Law, shape: &Shape) -> Vec<SetupValue> {
    let named = output_names(law, shape.slope);
    setup_values(plan.graph, &law_roots(law, &named, false), &named)
}

/// `let [s1, …] = self.setup;`: the law's constant part, by name.
fn setup_binding(given: &[SetupValue]) -> TokenStream {
    if given.is_empty() {
        return TokenStream::new();
    }
    let names = given.iter().map(|g| quote::format_ident!("{}", g.name));
    quote! { let [#(#names),*] = self.setup; }
}

/// The law's constant part (see `emit::setup_values`): the body of the
/// generated `setup_values`, which `new` and `set_params` call, its cost,
/// and the number of values; `None` when the law has none.
pub(super) fn setup_body(
    plan: &Plan<'_>,
    law: &Law,
    shape: &Shape,
    given: &[SetupValue],
) -> Option<(TokenStream, Cost, usize)> {
    let control = law_roots(law, &output_names(law, shape.slope), false);
    if given.is_empty() {
        return None;
    }
    // The nodes, and the denominators whose reciprocals the part holds.
    let ids: Vec<_> = given.iter().map(|g| g.id).collect();
    let names: Vec<_> = given
        .iter()
        .filter(|g| !g.reciprocal)
        .map(|g| (g.id, quote::format_ident!("{}", g.name)))
        .collect();
    // Reciprocals as `control` decides them, as the C's `_control` does.
    let mut em = Emitter::new(
        plan.graph,
        plan.consts,
        plan.param_fields(),
        &ids,
        &names,
        (&[], &control),
        plan.scalar,
    );
    let bindings = em.bindings(&ids);
    let mut cost = em.cost;
    let values: Vec<_> = given
        .iter()
        .map(|g| {
            if g.reciprocal {
                let (value, divides) = em.reciprocal_of(g.id);
                cost.div += usize::from(divides);
                value
            } else {
                em.value(g.id)
            }
        })
        .collect();
    let fixed = fixed_locals(plan, law, shape);
    let body = quote! {
        #fixed
        #bindings
        [#(#values),*]
    };
    Some((body, cost, given.len()))
}

/// `name: value`, or `name` alone when the value is the local of that
/// name (exported code is linted like the user's own).
fn init_field(name: &str, value: &TokenStream) -> TokenStream {
    let ident = proc_macro2::Ident::new(name, proc_macro2::Span::call_site());
    if value.to_string() == name {
        quote!(#ident)
    } else {
        quote!(#ident: #value)
    }
}

/// One validity check of `control`: every value in `finite` is finite and
/// `cond` (if any, parenthesised) holds, or `error` is returned.
struct Check {
    finite: Vec<TokenStream>,
    cond: Option<TokenStream>,
    error: TokenStream,
}

impl Check {
    fn finite(value: TokenStream, error: TokenStream) -> Self {
        Check {
            finite: vec![value],
            cond: None,
            error,
        }
    }
}

/// The checks as one branch: the hot path tests every finiteness at once
/// (`all_finite`, no branch per value) and the conditions with a
/// non-short-circuit `&`; only when that fails are the checks replayed, out
/// of line (`cold`), in order to return the first error. The last check
/// needs no test there: if all others pass, it is the one that failed.
///
/// `skip`: values whose finiteness another condition already implies (the
/// barrier test of z1 = x1 − yd0 fails for a non-finite x1 or yd0), left out
/// of the hot test but still checked, in order, for the error.
fn checked(checks: &[Check], skip: &[TokenStream], scalar: crate::attr::Scalar) -> TokenStream {
    let st = scalar.ident();
    let mut finite: Vec<&TokenStream> = Vec::new();
    let mut seen: std::collections::HashSet<String> =
        skip.iter().map(ToString::to_string).collect();
    for v in checks.iter().flat_map(|c| c.finite.iter()) {
        // A g that is a bare state (g1 = x1) is already among the inputs.
        if seen.insert(v.to_string()) {
            finite.push(v);
        }
    }
    let conds = checks.iter().filter_map(|c| c.cond.as_ref());
    let Some((last, rest)) = checks.split_last() else {
        return TokenStream::new();
    };
    let replay = rest.iter().map(|c| {
        let tests: Vec<_> = c
            .finite
            .iter()
            .map(|v| quote!(#v.is_finite()))
            .chain(c.cond.clone())
            .collect();
        let ok = match tests.as_slice() {
            [one] => one.clone(),
            _ => quote!((#(#tests)&&*)),
        };
        let error = &c.error;
        quote! {
            if !#ok {
                return #error;
            }
        }
    });
    let last = &last.error;
    quote! {
        if !(::blf_runtime::__private::all_finite::<#st, _>([#(#finite),*]) #(& #conds)*) {
            return ::core::result::Result::Err(::blf_runtime::__private::cold(move || {
                #(#replay)*
                #last
            }));
        }
    }
}

/// `value` as an `f64` for an error: itself in f64 code, widened in f32.
fn wide(value: &TokenStream, scalar: crate::attr::Scalar) -> TokenStream {
    match scalar {
        crate::attr::Scalar::F64 => value.clone(),
        crate::attr::Scalar::F32 => quote!(f64::from(#value)),
    }
}
