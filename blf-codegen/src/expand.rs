//! Expand: assemble the generated items inside the user's module.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use crate::attr::{KappaTilde, LawKind};
use crate::design::Law;
use crate::emit::{Cost, Emitter, output_names};
use crate::ir::Graph;

/// Everything the generated items need.
pub struct Plan<'a> {
    pub order: usize,
    /// The scalar type of the plant and the law.
    pub scalar: crate::attr::Scalar,
    pub graph: &'a Graph,
    /// The laws to generate, in the attribute's order.
    pub laws: &'a [(LawKind, Law)],
    pub consts: &'a [Ident],
    pub f_fns: Vec<Ident>,
    pub g_fns: Vec<Ident>,
}

fn idents(prefix: &str, range: std::ops::RangeInclusive<usize>) -> Vec<Ident> {
    range.map(|i| format_ident!("{}{}", prefix, i)).collect()
}

/// The law-specific parts of a generated struct.
struct Shape {
    /// The extra field computed in `new` (κ̃1 or k), with its doc.
    field: Option<(Ident, TokenStream, &'static str)>,
    /// Whether z1 is checked against (−ka, kb), (−k, k) or not at all.
    barrier: Barrier,
    /// Whether the law switches on the sign of z1.
    switched: bool,
    /// The name of ∂V1/∂z1 in the generated code.
    slope: &'static str,
    doc: String,
}

enum Barrier {
    Asymmetric,
    Symmetric,
    None,
}

fn shape(kind: LawKind, order: usize) -> Shape {
    let common = "Steps i ≥ 2 are shared by every law: z₂ = x₂ − α₁, α₂ = (−f₂ − g₁·∂V₁/∂z₁ − κ₂·z₂ + α̇₁)/g₂, \
                  αᵢ = (−fᵢ − gᵢ₋₁·zᵢ₋₁ − κᵢ·zᵢ + α̇ᵢ₋₁)/gᵢ, u = αₙ, Vₙ = V₁ + Σᵢ₌₂ zᵢ²/2; \
                  α̇ is the exact Lie derivative along the plant, generated at compile time.";
    match kind {
        LawKind::Unified(kt) => {
            let (value, text) = match kt {
                KappaTilde::Paper => (
                    quote!(bounds.kappa_tilde_paper()),
                    "κ̃₁ = max(ka, kb)²/min(ka, kb) (the paper's)",
                ),
                KappaTilde::Tight => (
                    quote!((bounds.ka() + bounds.kb()) / 4.0),
                    "κ̃₁ = (ka + kb)/4 (`kappa_tilde = tight`: the same guarantee V̇ₙ ≤ −k̃·Vₙ with far less effort, see DESIGN.md)",
                ),
            };
            Shape {
                field: Some((format_ident!("kappa_tilde"), value, "κ̃₁ of step 1.")),
                barrier: Barrier::Asymmetric,
                switched: false,
                slope: "r1",
                doc: format!(
                    "The paper's unified asymmetric barrier-Lyapunov backstepping law (smooth, no switching).\n\n\
                     * V₁(z₁) = ka·ln(ka/(ka+z₁)) + kb·ln(kb/(kb−z₁)) on (−ka, kb)\n\
                     * ∂V₁/∂z₁ = r(z₁) = (ka+kb)·z₁/((ka+z₁)(kb−z₁))\n\
                     * α₁ damping d₁ = κ₁·κ̃₁·r(z₁), with {text}\n\
                     * cross term entering α₂: g₁·r(z₁)\n\
                     * V̇ₙ = −κ₁·κ̃₁·r(z₁)² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
                ),
            }
        }
        LawKind::Tee2009 { p, .. } => Shape {
            field: None,
            barrier: Barrier::Asymmetric,
            switched: true,
            slope: "dv1",
            doc: format!(
                "Tee, Ge & Tay (2009) switched asymmetric log barrier of order p = {p}, the paper's comparison law.\n\n\
                 With q = 1 for z₁ > 0 and 0 otherwise, k_q = q·kb + (1−q)·ka (piecewise constant, derivative 0):\n\n\
                 * V₁(z₁) = (1/p)·ln(k_q^p/(k_q^p − z₁^p))\n\
                 * ∂V₁/∂z₁ = z₁^(p−1)/(k_q^p − z₁^p)\n\
                 * α₁ damping d₁ = κ₁·(k_q^p − z₁^p)·z₁^(p−1)\n\
                 * cross term entering α₂: g₁·z₁^(p−1)/(k_q^p − z₁^p)\n\
                 * V̇ₙ = −κ₁·z₁^(2p−2) − Σᵢ₌₂ κᵢ·zᵢ²\n\n\
                 α₁ is only C^(p−2) at z₁ = 0 while u contains its (n−1)-th derivative, so with p = n (= {order} here \
                 when p = {order}) u jumps when z₁ crosses 0; choose an even p ≥ n + 1 for a continuous u. The law \
                 reports z₁ as its switching function so the simulator stops on each switch.\n\n{common}"
            ),
        },
        LawKind::Sblf => Shape {
            field: Some((
                format_ident!("k"),
                quote!(bounds.k_min()),
                "k = min(ka, kb).",
            )),
            barrier: Barrier::Symmetric,
            switched: false,
            slope: "dv1",
            doc: format!(
                "Symmetric log barrier (Tee 2009 SBLF) with k = min(ka, kb).\n\n\
                 * V₁(z₁) = ½·ln(k²/(k² − z₁²)) on (−k, k)\n\
                 * ∂V₁/∂z₁ = z₁/(k² − z₁²)\n\
                 * α₁ damping d₁ = κ₁·(k² − z₁²)·z₁\n\
                 * cross term entering α₂: g₁·z₁/(k² − z₁²)\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
            ),
        },
        LawKind::Quadratic => Shape {
            field: None,
            barrier: Barrier::None,
            switched: false,
            slope: "dv1",
            doc: format!(
                "Plain backstepping with a quadratic V₁: no constraint (the textbook baseline); `control` accepts any z₁.\n\n\
                 * V₁(z₁) = z₁²/2\n\
                 * ∂V₁/∂z₁ = z₁\n\
                 * α₁ damping d₁ = κ₁·z₁\n\
                 * cross term entering α₂: g₁·z₁\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
            ),
        },
        LawKind::Tan => Shape {
            field: None,
            barrier: Barrier::Asymmetric,
            switched: true,
            slope: "dv1",
            doc: format!(
                "Tangent-type barrier, asymmetric: k_q = kb for z₁ > 0, ka otherwise (symmetric when ka = kb).\n\n\
                 With θ = π·z₁²/(2k_q²):\n\n\
                 * V₁(z₁) = (k_q²/π)·tan θ on (−ka, kb)\n\
                 * ∂V₁/∂z₁ = z₁/cos²θ\n\
                 * α₁ damping d₁ = κ₁·z₁·cos²θ, so that V̇₁ = −κ₁·z₁² + cross term\n\
                 * cross term entering α₂: g₁·z₁/cos²θ\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n\
                 The switch of k_q changes only terms of order z₁⁵ and up; the law reports z₁ as its switching \
                 function so the simulator stops on each switch.\n\n{common}"
            ),
        },
        LawKind::Universal => Shape {
            field: None,
            barrier: Barrier::Asymmetric,
            switched: false,
            slope: "dv1",
            doc: format!(
                "Jin's universal barrier: smooth and asymmetric without switching.\n\n\
                 * s(z₁) = ka·kb·z₁/((ka+z₁)(kb−z₁)), s′(z₁) = ka·kb·(ka·kb + z₁²)/((ka+z₁)²(kb−z₁)²)\n\
                 * V₁(z₁) = s²/2 on (−ka, kb)\n\
                 * ∂V₁/∂z₁ = s·s′\n\
                 * α₁ damping d₁ = κ₁·s/s′, so that V̇₁ = −κ₁·s² + cross term\n\
                 * cross term entering α₂: g₁·s·s′\n\
                 * V̇ₙ = −κ₁·s(z₁)² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
            ),
        },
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
            return ::core::result::Result::Err(::blf_runtime::__private::cold(|| {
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

/// `#[doc]` attributes, one per line of `text`, as raw strings (so that
/// `cargo expand` shows κ̃ and not an escape sequence).
fn docs(text: &str) -> TokenStream {
    text.lines()
        .map(|line| {
            let hashes = if line.contains("\"#") { "##" } else { "#" };
            let lit: Literal = format!("r{hashes}\" {line}\"{hashes}")
                .parse()
                .unwrap_or_else(|_| Literal::string(line));
            quote!(#[doc = #lit])
        })
        .collect()
}

/// The body of `control` for one law, and its cost.
/// With `only_u`, the body of the `u` fast path: the same checks, but only
/// what u needs (no Vn, V̇n) and `Ok(u)`.
///
/// Everything is computed before anything is checked (the plant and barrier
/// terms are pure float arithmetic: out-of-range inputs give NaN or ∞, never
/// a panic), then one branch decides; the error is the same as if each
/// check had come right after its inputs.
fn control_body(plan: &Plan<'_>, law: &Law, shape: &Shape, only_u: bool) -> (TokenStream, Cost) {
    let n = plan.order;
    let named = output_names(law, shape.slope);
    let mut roots: Vec<_> = if only_u {
        std::iter::once(law.z[0])
            .chain(law.g.iter().copied())
            .chain([law.alpha[n - 1]])
            .collect()
    } else {
        named.iter().map(|(id, _)| *id).collect()
    };
    roots.dedup();
    let mut em = Emitter::new(plan.graph, plan.consts, &roots, &named, plan.scalar);

    let x = idents("x", 1..=n);
    let yd_derivs = idents("yd", 1..=n);
    let kappa = idents("kappa", 1..=n);

    let mut checks: Vec<Check> = Vec::new();
    for (i, x) in x.iter().enumerate() {
        let index = Literal::usize_unsuffixed(i + 1);
        checks.push(Check::finite(quote!(#x), {
            let v = wide(&quote!(#x), plan.scalar);
            quote!(::blf_runtime::ControlError::NonFiniteState { index: #index, value: #v })
        }));
    }
    for (order, yd) in std::iter::once(format_ident!("yd0"))
        .chain(yd_derivs.iter().cloned())
        .enumerate()
    {
        let order = Literal::usize_unsuffixed(order);
        checks.push(Check::finite(quote!(#yd), {
            let v = wide(&quote!(#yd), plan.scalar);
            quote!(::blf_runtime::ControlError::NonFiniteReference { order: #order, value: #v })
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
            quote!(::blf_runtime::ControlError::OutsideBarrier { z1: #z, ka: #a, kb: #b })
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
    let field = match &shape.field {
        Some((name, _, _)) => quote! { let #name = self.#name; },
        None => quote! {},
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
        let (v, v_dot) = (em.value(law.v), em.value(law.v_dot));
        quote! {
            ::core::result::Result::Ok(::blf_runtime::Output {
                u: #u,
                z: [#(#z),*],
                alpha: [#(#alpha),*],
                v: #v,
                v_dot: #v_dot,
            })
        }
    };

    let body = quote! {
        let [#(#x),*] = *x;
        let yd0 = r.yd();
        let [#(#yd_derivs),*] = *r.derivatives();
        let [#(#kappa),*] = *self.gains.as_array();
        let ka = self.bounds.ka();
        let kb = self.bounds.kb();
        let g_floor = self.g_floor;
        #field
        #z1_bind
        #switch
        #bindings
        #checks
        #result
    };
    (body, em.cost)
}

fn law_items(plan: &Plan<'_>, kind: LawKind, law: &Law) -> (TokenStream, Cost) {
    let n = Literal::usize_unsuffixed(plan.order);
    let st = plan.scalar.ident();
    let shape = shape(kind, plan.order);
    let (body, cost) = control_body(plan, law, &shape, false);
    let (u_body, u_cost) = control_body(plan, law, &shape, true);
    let Cost {
        add: uadd,
        mul: umul,
        div: udiv,
        call: ucall,
    } = u_cost;
    let Cost {
        add,
        mul,
        div,
        call,
    } = cost;
    let name = format_ident!("{}", kind.struct_name());
    let doc_attrs = docs(&shape.doc);
    let cost_doc = format!(
        "Operation counts of `{name}::control` as generated: {add} add/sub/neg, {mul} mul, {div} div, {call} calls ({} in all).",
        cost.total()
    );
    let cost_doc_attrs = docs(&cost_doc);
    let lit = Literal::usize_unsuffixed;
    let (add, mul, div, call) = (lit(add), lit(mul), lit(div), lit(call));
    let (uadd, umul, udiv, ucall) = (lit(uadd), lit(umul), lit(udiv), lit(ucall));
    let (field_decl, field_init, field_get) = match &shape.field {
        Some((f, value, fdoc)) => (quote! { #f: #st, }, quote! { #f: #value, }, {
            let fdoc_attrs = docs(fdoc);
            quote! {
            #fdoc_attrs
            pub fn #f(&self) -> #st {
                self.#f
            }
            }
        }),
        None => (quote! {}, quote! {}, quote! {}),
    };
    let unified_extra = match kind {
        LawKind::Unified(_) => quote! {
            /// The law with a κ̃₁ of your choice; V̇ₙ ≤ −k̃·Vₙ holds for any κ̃₁ ≥ (ka + kb)/4.
            pub fn with_kappa_tilde(
                gains: ::blf_runtime::Gains<#n, #st>,
                bounds: ::blf_runtime::Bounds<#st>,
                kappa_tilde: #st,
            ) -> ::core::result::Result<Self, ::blf_runtime::ParamError> {
                let kappa_tilde = ::blf_runtime::__private::positive("kappa_tilde", kappa_tilde)?;
                ::core::result::Result::Ok(#name { gains, bounds, kappa_tilde, g_floor: <#st as ::blf_runtime::Scalar>::G_FLOOR })
            }
        },
        _ => quote! {},
    };
    let guarantee = match kind {
        LawKind::Unified(_) => quote! {
            fn guarantee(&self) -> ::core::option::Option<::blf_runtime::Guarantee> {
                ::core::option::Option::Some(::blf_runtime::Guarantee {
                    k_tilde: ::blf_runtime::Scalar::to_f64(self.gains.k_tilde()),
                    ka: ::blf_runtime::Scalar::to_f64(self.bounds.ka()),
                    kb: ::blf_runtime::Scalar::to_f64(self.bounds.kb()),
                })
            }
        },
        _ => quote! {},
    };
    let switching = if shape.switched {
        quote! {
            fn switching_function(&self, x: &[#st; #n], r: &::blf_runtime::Reference<#n, #st>) -> ::core::option::Option<#st> {
                ::core::option::Option::Some(x[0] - r.yd())
            }
        }
    } else {
        quote! {}
    };
    let items = quote! {
        #doc_attrs
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            gains: ::blf_runtime::Gains<#n, #st>,
            bounds: ::blf_runtime::Bounds<#st>,
            g_floor: #st,
            #field_decl
        }

        impl #name {
            #cost_doc_attrs
            pub const COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #add, mul: #mul, div: #div, call: #call };

            /// Operation counts of the `u` fast path.
            pub const U_COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #uadd, mul: #umul, div: #udiv, call: #ucall };

            /// The control input alone: the same value and the same checks as
            /// `control(x, r)?.u`, without computing Vₙ, V̇ₙ and the other
            /// outputs (for a firmware loop that needs only u).
            #[allow(
                unused_variables,
                clippy::excessive_precision,
                clippy::approx_constant,
                clippy::neg_multiply,
                clippy::double_parens,
                clippy::too_many_lines,
                clippy::unreadable_literal,
                clippy::suboptimal_flops,
                clippy::many_single_char_names,
                clippy::similar_names,
                clippy::useless_conversion
            )]
            #[inline]
            pub fn u(
                &self,
                x: &[#st; #n],
                r: &::blf_runtime::Reference<#n, #st>,
            ) -> ::core::result::Result<#st, ::blf_runtime::ControlError> {
                #u_body
            }

            /// The law with gains κ₁..κₙ and barrier bounds (ka, kb).
            pub fn new(gains: ::blf_runtime::Gains<#n, #st>, bounds: ::blf_runtime::Bounds<#st>) -> Self {
                #name { gains, bounds, g_floor: <#st as ::blf_runtime::Scalar>::G_FLOOR, #field_init }
            }

            /// The same law with the floor g₀ of the paper's Assumption 2
            /// (0 < g₀ ≤ |gᵢ(x)|): `control` and `u` refuse a state where some
            /// non-constant |gᵢ| < g₀ with `ControlError::SingularInputGain`
            /// instead of dividing by a near-zero gᵢ. The default is
            /// `Scalar::G_FLOOR` (1e-6).
            pub fn with_g_floor(mut self, g_floor: #st) -> ::core::result::Result<Self, ::blf_runtime::ParamError> {
                self.g_floor = ::blf_runtime::__private::positive("g_floor", g_floor)?;
                ::core::result::Result::Ok(self)
            }

            /// The floor g₀ below which |gᵢ(x)| is refused.
            pub fn g_floor(&self) -> #st {
                self.g_floor
            }

            #unified_extra

            /// The gains κ₁..κₙ.
            pub fn gains(&self) -> &::blf_runtime::Gains<#n, #st> {
                &self.gains
            }

            /// The barrier bounds.
            pub fn bounds(&self) -> &::blf_runtime::Bounds<#st> {
                &self.bounds
            }

            #field_get
        }

        impl ::blf_runtime::Controller<#n, #st> for #name {
            #[allow(
                unused_variables,
                clippy::excessive_precision,
                clippy::approx_constant,
                clippy::neg_multiply,
                clippy::double_parens,
                clippy::too_many_lines,
                clippy::unreadable_literal,
                clippy::suboptimal_flops,
                clippy::many_single_char_names,
                clippy::similar_names,
                clippy::useless_conversion
            )]
            #[inline]
            fn control(
                &self,
                x: &[#st; #n],
                r: &::blf_runtime::Reference<#n, #st>,
            ) -> ::core::result::Result<::blf_runtime::Output<#n, #st>, ::blf_runtime::ControlError> {
                #body
            }

            #switching

            #guarantee
        }
    };
    (items, cost)
}

/// The items appended to the module, and the cost of each law's `control`.
pub fn generated_items(plan: &Plan<'_>) -> (TokenStream, Vec<Cost>) {
    let n = Literal::usize_unsuffixed(plan.order);
    let st = plan.scalar.ident();
    let order = plan.order;
    let x = idents("x", 1..=order);
    let call = |fns: &[Ident], i: usize| {
        let f = &fns[i];
        let args = &x[..=i];
        quote!(self::#f(#(#args),*))
    };
    let f_calls: Vec<TokenStream> = (0..order).map(|i| call(&plan.f_fns, i)).collect();
    let g_calls: Vec<TokenStream> = (0..order).map(|i| call(&plan.g_fns, i)).collect();
    // The law inlines f_i and g_i symbolically; this keeps the functions
    // "used" (no dead-code warnings when `Plant` is not) and pins their types.
    let fn_types: Vec<TokenStream> = (0..order)
        .map(|i| {
            let args = vec![quote!(#st); i + 1];
            let (f, g) = (&plan.f_fns[i], &plan.g_fns[i]);
            quote! {
                let _: fn(#(#args),*) -> #st = self::#f;
                let _: fn(#(#args),*) -> #st = self::#g;
            }
        })
        .collect();
    let mut laws = TokenStream::new();
    let mut costs = Vec::new();
    for (kind, law) in plan.laws {
        let (items, cost) = law_items(plan, *kind, law);
        laws.extend(items);
        costs.push(cost);
    }
    let first = plan
        .laws
        .iter()
        .position(|(k, _)| matches!(k, LawKind::Unified(_)))
        .unwrap_or(0);
    let main = format_ident!("{}", plan.laws[first].0.struct_name());
    let order_doc = format!(
        "Order n = {order} of the plant: the number of states, inferred from f1..f{order} and g1..g{order}."
    );
    let cost_doc_attrs = docs(&format!(
        "Operation counts of `{main}::control` (each law also has its own `COST`)."
    ));
    let order_doc_attrs = docs(&order_doc);
    let items = quote! {
        #order_doc_attrs
        pub const ORDER: usize = #n;

        const _: () = {
            #(#fn_types)*
        };

        #cost_doc_attrs
        pub const COST: ::blf_runtime::Cost = #main::COST;

        /// The plant of this module, ẋᵢ = fᵢ + gᵢ·xᵢ₊₁, ẋₙ = fₙ + gₙ·u, evaluated
        /// through the functions written above.
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct Plant;

        impl ::blf_runtime::StrictFeedback<#n, #st> for Plant {
            fn f(&self, x: &[#st; #n]) -> [#st; #n] {
                let [#(#x),*] = *x;
                [#(#f_calls),*]
            }

            fn g(&self, x: &[#st; #n]) -> [#st; #n] {
                let [#(#x),*] = *x;
                [#(#g_calls),*]
            }
        }

        #laws
    };
    (items, costs)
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
