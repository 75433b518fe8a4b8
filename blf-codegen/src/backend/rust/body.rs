//! The body of a generated `control` (or `u`): every value computed as
//! straight-line code, then one branch that checks them all, with an
//! out-of-line replay that finds the first error.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::Module;
use crate::emit::{Cost, Emitter, SetupValue, setup_values};
use crate::names;
use crate::plan::{self, Input, LawPlan};

/// The body of `control` (or `u`) for one planned law function, and its
/// cost.
///
/// Everything is computed before anything is checked (the plant and barrier
/// terms are pure float arithmetic: out-of-range inputs give NaN or ∞, never
/// a panic), then one branch decides; the error is the same as if each
/// check had come right after its inputs.
pub(super) fn control_body(
    module: &Module<'_>,
    lp: &LawPlan<'_>,
    given: &[SetupValue],
) -> (TokenStream, Cost) {
    let n = module.order;
    let law = lp.law;
    let fields = module.param_fields();
    // `given` is what the constructors computed; `u` reads the part it
    // needs of `control`'s.
    let mut em = Emitter::new(
        module.graph,
        module.consts,
        fields,
        &lp.roots,
        &lp.named,
        (given, &lp.roots),
        module.scalar,
    );
    let setup = setup_binding(given);

    let x = names::numbered_range("x", 1..=n);
    let yd_derivs = names::numbered_range("yd", 1..=n);
    let unknowns = lp.unknowns();
    let theta_hat = names::numbered_range("theta_hat", 1..=unknowns);

    let z1_bind = em.bindings(&[law.z[0]]);
    let switch = if lp.shape.switched {
        let z1 = em.value(law.z[0]);
        quote! { let kq = if #z1 > 0.0 { kb } else { ka }; }
    } else {
        quote! {}
    };
    let bindings = em.bindings(&lp.roots);
    let checks: Vec<Check> = lp.checks().map(|c| rust_check(module, &em, c)).collect();
    // The barrier test of z1 = x1 − yd0 fails for a non-finite x1 or yd0.
    let implied = match lp.z1_check {
        plan::Check::Barrier { .. } => vec![quote!(x1), quote!(yd0)],
        _ => Vec::new(),
    };
    let checks = checked(&checks, &implied, module.scalar);

    let result = if lp.only_u {
        let u = em.value(law.alpha[n - 1]);
        quote!(::core::result::Result::Ok(#u))
    } else {
        let fields: Vec<TokenStream> = lp
            .outputs
            .iter()
            .map(|o| {
                let values: Vec<TokenStream> = o.values.iter().map(|&id| em.value(id)).collect();
                let name = proc_macro2::Ident::new(o.name, proc_macro2::Span::call_site());
                match (o.name, o.array) {
                    // Γτ, projected onto the estimate's box when one is set.
                    ("theta_hat_dot", _) => {
                        quote! { #name: self.adaptation.project(theta_hat, [#(#values),*]) }
                    }
                    (_, true) => quote! { #name: [#(#values),*] },
                    (_, false) => init_field(o.name, &values[0]),
                }
            })
            .collect();
        // An adaptive law's output also holds θ̂′.
        let ty = if unknowns == 0 {
            quote!(Output)
        } else {
            quote!(AdaptiveOutput)
        };
        quote! {
            ::core::result::Result::Ok(::blf_runtime::#ty {
                #(#fields,)*
            })
        }
    };
    let theta_hat_bind = (unknowns > 0).then(|| quote! { let [#(#theta_hat),*] = *theta_hat; });
    // Moving bounds come with the reference.
    let moving = law.moving.then(|| {
        let dka = names::numbered_range("dka", 1..=n);
        let dkb = names::numbered_range("dkb", 1..=n);
        quote! {
            let ::core::option::Option::Some(moving) = r.moving_bounds() else {
                return ::core::result::Result::Err(::blf_runtime::ControlError::NoMovingBounds);
            };
            let ka = moving.ka();
            let kb = moving.kb();
            let [#(#dka),*] = *moving.ka_derivatives();
            let [#(#dkb),*] = *moving.kb_derivatives();
        }
    });
    let fixed = fixed_locals(module, lp);

    let body = quote! {
        let [#(#x),*] = *x;
        let yd0 = r.yd();
        let [#(#yd_derivs),*] = *r.derivatives();
        #moving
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

/// A planned check as Rust: what must be finite, the condition, the error.
fn rust_check(module: &Module<'_>, em: &Emitter<'_>, check: &plan::Check) -> Check {
    let scalar = module.scalar;
    let w = |v: &TokenStream| wide(v, scalar);
    match check {
        plan::Check::Param(k) => {
            let field = &module.param_fields()[*k];
            let name = syn::ext::IdentExt::unraw(field).to_string();
            let v = w(&quote!(self.params.#field));
            Check::finite(
                quote!(self.params.#field),
                quote!(::blf_runtime::ControlError::NonFiniteParameter { name: #name, value: #v }),
            )
        }
        plan::Check::Input(input, index) => {
            let local = input.local(*index);
            let local = quote!(#local);
            let (k, v) = (Literal::usize_unsuffixed(*index), w(&local));
            let (variant, field) = match input {
                Input::State => (quote!(NonFiniteState), quote!(index)),
                Input::Reference => (quote!(NonFiniteReference), quote!(order)),
                Input::Estimate => (quote!(NonFiniteEstimate), quote!(index)),
                Input::LowerBound | Input::UpperBound => {
                    // A bound's value must be positive, its derivatives finite.
                    let name = input.name();
                    let positive = (*index == 0).then(|| quote!((#local > 0.0)));
                    return Check {
                        finite: vec![local],
                        cond: positive,
                        error: quote!(::blf_runtime::ControlError::InvalidMovingBound { bound: #name, order: #k, value: #v }),
                    };
                }
            };
            Check::finite(
                local,
                quote!(::blf_runtime::ControlError::#variant { #field: #k, value: #v }),
            )
        }
        plan::Check::Barrier { step, z, symmetric } => {
            let z = em.value(*z);
            let (lower, upper) = if *symmetric {
                let k = names::step_local("k", *step);
                (quote!(#k), quote!(#k))
            } else {
                let (a, b) = (
                    names::step_local("ka", *step),
                    names::step_local("kb", *step),
                );
                (quote!(#a), quote!(#b))
            };
            // z1's error names it `z1`; a later step's carries its number.
            let name = if *step == 1 { "z1" } else { "z" };
            let fields = [
                init_field(name, &w(&z)),
                init_field("ka", &w(&lower)),
                init_field("kb", &w(&upper)),
            ];
            let error = if *step == 1 {
                quote!(::blf_runtime::ControlError::OutsideBarrier { #(#fields),* })
            } else {
                let step = Literal::usize_unsuffixed(*step);
                quote!(::blf_runtime::ControlError::OutsideStepBarrier { step: #step, #(#fields),* })
            };
            Check {
                finite: Vec::new(),
                cond: Some(quote!(((-#lower < #z) & (#z < #upper)))),
                error,
            }
        }
        plan::Check::Gain { index, id } => {
            let value = em.value(*id);
            let index = Literal::usize_unsuffixed(*index);
            let (v, f) = (w(&value), w(&quote!(g_floor)));
            // |g| ≥ g0 without a call: two comparisons, no branch.
            Check {
                finite: vec![value.clone()],
                cond: Some(quote!(((#value >= g_floor) | (#value <= -g_floor)))),
                error: quote!(::blf_runtime::ControlError::SingularInputGain { index: #index, value: #v, floor: #f }),
            }
        }
        plan::Check::Finite { id, quantity } => Check::finite(
            em.value(*id),
            quote!(::blf_runtime::ControlError::NonFiniteResult { quantity: #quantity }),
        ),
    }
}

/// The locals of what stays fixed while the law runs (κᵢ, ka, kb, Γ, and
/// κ̃₁ or k), which `control`, `u` and the constant part all read.
fn fixed_locals(module: &Module<'_>, lp: &LawPlan<'_>) -> TokenStream {
    let kappa = names::numbered_range("kappa", 1..=module.order);
    let gamma = names::numbered_range("gamma", 1..=lp.unknowns());
    let adaptation =
        (!gamma.is_empty()).then(|| quote! { let [#(#gamma),*] = *self.adaptation.as_array(); });
    let steps = lp.law.constant_barriers();
    // One `Bounds` (and κ̃₁ or k) for z1 alone; arrays in step order with
    // `barrier(...)`.
    let (bounds, fields): (Vec<_>, Vec<_>) = steps
        .iter()
        .enumerate()
        .map(|(j, &i)| {
            let (ka, kb) = (names::step_local("ka", i), names::step_local("kb", i));
            let at = (steps.len() > 1).then(|| {
                let j = Literal::usize_unsuffixed(j);
                quote!([#j])
            });
            let bounds = quote! {
                let #ka = self.bounds #at .ka();
                let #kb = self.bounds #at .kb();
            };
            let field = lp.shape.fixed.map(|f| {
                let name = super::fixed_field(f, quote!()).0;
                let local = names::step_local(&name.to_string(), i);
                quote! { let #local = self.#name #at; }
            });
            (bounds, field)
        })
        .unzip();
    quote! {
        let [#(#kappa),*] = *self.gains.as_array();
        #(#bounds)*
        #adaptation
        #(#fields)*
    }
}

/// The law's constant part (see `emit::setup_values`), over everything
/// `control` computes, computed once per law for its three bodies.
pub(super) fn constant_part(module: &Module<'_>, control: &LawPlan<'_>) -> Vec<SetupValue> {
    setup_values(module.graph, &control.roots, &control.named)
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
    module: &Module<'_>,
    control: &LawPlan<'_>,
    given: &[SetupValue],
) -> Option<(TokenStream, Cost, usize)> {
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
        module.graph,
        module.consts,
        module.param_fields(),
        &ids,
        &names,
        (&[], &control.roots),
        module.scalar,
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
    let fixed = fixed_locals(module, control);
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
