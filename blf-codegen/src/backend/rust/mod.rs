//! The Rust back end: the generated items inside the user's module. The
//! items are built here; the body of each planned `control` and `u`
//! (straight-line values, then one checked branch with its cold replay) in
//! `body`.

mod body;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::docs;
use crate::attr::{KappaTilde, LawKind};
use crate::design::Law;
use crate::emit::Cost;
use crate::ir::Graph;
use crate::names;
use crate::plan::{Barrier, Fixed, LawPlan};

/// Everything the generated items need.
pub struct Module<'a> {
    pub order: usize,
    /// The scalar type of the plant and the law.
    pub scalar: crate::attr::Scalar,
    pub graph: &'a Graph,
    /// The laws to generate, in the attribute's order.
    pub laws: &'a [(LawKind, Law)],
    pub consts: &'a [Ident],
    /// The fields of the module's `Params`, if it declares one.
    pub params: Option<&'a [Ident]>,
    /// f_i and g_i: each function's name and whether it takes `&Params`.
    pub f_fns: Vec<(Ident, bool)>,
    pub g_fns: Vec<(Ident, bool)>,
}

impl Module<'_> {
    /// The fields of `Params` (none without one).
    pub fn param_fields(&self) -> &[Ident] {
        self.params.unwrap_or(&[])
    }
}

/// The law struct's field of a fixed value: its name, its value in `new`
/// (from `bounds` and the index `at` of a step's bounds, `[1]`, or
/// nothing), its doc.
fn fixed_field(fixed: Fixed, at: TokenStream) -> (Ident, TokenStream, &'static str) {
    match fixed {
        Fixed::KappaTilde(kt) => {
            let value = match kt {
                KappaTilde::Paper => quote!(bounds #at .kappa_tilde_paper()),
                KappaTilde::Tight => quote!((bounds #at .ka() + bounds #at .kb()) / 4.0),
            };
            (names::local("kappa_tilde"), value, "κ̃₁ of step 1.")
        }
        Fixed::KMin => (
            names::local("k"),
            quote!(bounds #at .k_min()),
            "k = min(ka, kb).",
        ),
    }
}

/// `[i]` for each barrier step's index in the law's arrays of bounds, or
/// one empty index when z1 alone has a barrier (a plain `Bounds`).
fn step_indices(law: &Law) -> Vec<TokenStream> {
    match law.constant_barriers().len() {
        0 => Vec::new(),
        1 => vec![TokenStream::new()],
        k => (0..k)
            .map(|j| {
                let j = Literal::usize_unsuffixed(j);
                quote!([#j])
            })
            .collect(),
    }
}

fn law_items(plan: &Module<'_>, kind: LawKind, law: &Law) -> (TokenStream, Cost) {
    let n = Literal::usize_unsuffixed(plan.order);
    let st = plan.scalar.ident();
    let params = plan.param_fields().len();
    let control = LawPlan::new(plan.graph, params, kind, law, false);
    let only_u = LawPlan::new(plan.graph, params, kind, law, true);
    let shape = &control.shape;
    let given = body::constant_part(plan, &control);
    let (body, cost) = body::control_body(plan, &control, &given);
    let (u_body, u_cost) = body::control_body(plan, &only_u, &given);
    let setup = body::setup_body(plan, &control, &given);
    let setup_cost = setup.as_ref().map(|s| s.1).unwrap_or_default();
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
    let doc_attrs = docs::docs(&docs::law_doc(kind, plan.order, law));
    let setup_doc = match (setup_cost.total(), plan.params.is_some()) {
        (0, _) => String::new(),
        (total, false) => format!(
            " What only gains and bounds feed is computed when the law is built (`SETUP_COST`: {total} in all)."
        ),
        (total, true) => format!(
            " What only gains, bounds and parameters feed is computed when the law is built and by `set_params` (`SETUP_COST`: {total} in all)."
        ),
    };
    let cost_doc = format!(
        "Operation counts of one call of `{name}::control` as generated: {add} add/sub/neg, {mul} mul, {div} div, {call} calls ({} in all).{setup_doc}",
        cost.total()
    );
    let cost_doc_attrs = docs::docs(&cost_doc);
    let lit = Literal::usize_unsuffixed;
    let (add, mul, div, call) = (lit(add), lit(mul), lit(div), lit(call));
    let (uadd, umul, udiv, ucall) = (lit(uadd), lit(umul), lit(udiv), lit(ucall));
    let (sadd, smul, sdiv, scall) = (
        lit(setup_cost.add),
        lit(setup_cost.mul),
        lit(setup_cost.div),
        lit(setup_cost.call),
    );
    // Machine-written bodies: the style lints a user enables do not apply.
    let lints = quote! {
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
    };
    // The law's constant part: a field, filled by `new` and `set_params`.
    let (setup_decl, setup_init, with_setup, refresh, setup_fns) = match &setup {
        Some((setup_body, _, k)) => {
            let k = lit(*k);
            (
                quote! { setup: [#st; #k], },
                quote! { setup: [0.0; #k], },
                quote! { .with_setup() },
                quote! { self.setup = self.setup_values(); },
                quote! {
                    /// The law's constant part (`SETUP_COST`), which `control`
                    /// and `u` read instead of computing it on every call.
                    #lints
                    fn setup_values(&self) -> [#st; #k] {
                        #setup_body
                    }

                    fn with_setup(mut self) -> Self {
                        self.setup = self.setup_values();
                        self
                    }
                },
            )
        }
        None => Default::default(),
    };
    // With `barrier(...)`, the bounds and the fixed values are arrays in
    // step order, z1's first.
    let at = step_indices(law);
    let steps = law.constant_barriers().len();
    let multi = steps > 1;
    let k_lit = lit(steps);
    let bounds_ty = if multi {
        quote!([::blf_runtime::Bounds<#st>; #k_lit])
    } else {
        quote!(::blf_runtime::Bounds<#st>)
    };
    // Without fixed bounds (z1's move, no other barrier) the law holds none.
    let (bounds_decl, bounds_param, bounds_init, bounds_get) = if steps == 0 {
        Default::default()
    } else {
        (
            quote! { bounds: #bounds_ty, },
            quote! { , bounds: #bounds_ty },
            quote! { bounds, },
            quote! {
                /// The barrier bounds.
                pub fn bounds(&self) -> &#bounds_ty {
                    &self.bounds
                }
            },
        )
    };
    let (field_decl, field_init, field_get) = match shape.fixed {
        Some(fixed) => {
            let (f, _, fdoc) = fixed_field(fixed, TokenStream::new());
            let values: Vec<TokenStream> =
                at.iter().map(|a| fixed_field(fixed, a.clone()).1).collect();
            let (ty, value, fdoc) = if multi {
                let doc = match fixed {
                    Fixed::KappaTilde(_) => "κ̃ᵢ of each barrier step, in step order (κ̃₁ first).",
                    Fixed::KMin => {
                        "kᵢ = min(aᵢ, bᵢ) of each barrier step, in step order (z1's first)."
                    }
                };
                (quote!([#st; #k_lit]), quote!([#(#values),*]), doc)
            } else {
                (quote!(#st), values[0].clone(), fdoc)
            };
            let fdoc_attrs = docs::docs(fdoc);
            (
                quote! { #f: #ty, },
                quote! { #f: #value, },
                quote! {
                    #fdoc_attrs
                    pub fn #f(&self) -> #ty {
                        self.#f
                    }
                },
            )
        }
        None => (quote! {}, quote! {}, quote! {}),
    };
    // A plant with `Params`: the law holds its own copy of them.
    let params = plan.params.is_some();
    let params_ty = format_ident!("{}", names::PARAMS);
    let (params_decl, params_arg, params_init) = if params {
        (
            quote! { params: #params_ty, },
            quote! { params: #params_ty, },
            quote! { params, },
        )
    } else {
        (quote! {}, quote! {}, quote! {})
    };
    // An adaptive law holds Γ and takes θ̂ with the state.
    let unknowns = law.theta_hat_dot.len();
    let q = Literal::usize_unsuffixed(unknowns);
    let adaptive = unknowns > 0;
    let (params_decl, params_arg, params_init) = if adaptive {
        (
            quote! { #params_decl adaptation: ::blf_runtime::Adaptation<#q, #st>, },
            quote! { #params_arg adaptation: ::blf_runtime::Adaptation<#q, #st>, },
            quote! { #params_init adaptation, },
        )
    } else {
        (params_decl, params_arg, params_init)
    };
    // `new`'s last parameter has no trailing comma.
    let new_params = match (params, adaptive) {
        (true, true) => {
            quote! { , params: #params_ty, adaptation: ::blf_runtime::Adaptation<#q, #st> }
        }
        (true, false) => quote! { , params: #params_ty },
        _ => quote! {},
    };
    let theta_hat_arg = adaptive.then(|| quote! { theta_hat: &[#st; #q], });
    let adaptation_get = adaptive.then(|| {
        quote! {
            /// The adaptation gains Γ = diag(γ₁, …, γ_Q).
            pub fn adaptation(&self) -> &::blf_runtime::Adaptation<#q, #st> {
                &self.adaptation
            }
        }
    });
    let params_items = if params {
        quote! {
            /// The plant parameters the law is designed with.
            pub fn params(&self) -> &#params_ty {
                &self.params
            }

            /// Designs the law anew for other parameters (a new payload, a
            /// recalibration): the next `control` and `u` use them. A
            /// non-finite parameter is reported by them as
            /// `ControlError::NonFiniteParameter`.
            pub fn set_params(&mut self, params: #params_ty) {
                self.params = params;
                #refresh
            }
        }
    } else {
        quote! {}
    };
    let errors: Vec<String> = law
        .constant_barriers()
        .iter()
        .map(|i| format!("z{i}"))
        .collect();
    let bounds_doc = match (law.moving, steps) {
        (true, 0) => "z1's bounds given with each reference (`Reference::with_bounds`)".to_string(),
        (true, _) => format!(
            "the bounds of the barrier on {} (in this order; zᵢ stays in (−aᵢ, bᵢ)), z1's given with each reference (`Reference::with_bounds`)",
            errors.join(", ")
        ),
        (false, 1) => "barrier bounds (ka, kb)".to_string(),
        (false, _) => format!(
            "the bounds of the barrier on each of {} in this order (z1's (ka, kb) first; zᵢ stays in (−aᵢ, bᵢ))",
            errors.join(", ")
        ),
    };
    let new_doc = if adaptive {
        format!(
            "The adaptive law with gains κ₁..κₙ, {bounds_doc}, the plant parameters (the unknown ones' values are not read) and the adaptation gains Γ."
        )
    } else if params {
        format!(
            "The law with gains κ₁..κₙ, {bounds_doc} and the plant parameters it is designed with."
        )
    } else {
        format!("The law with gains κ₁..κₙ and {bounds_doc}.")
    };
    let new_doc_attrs = docs::docs(&new_doc);
    let unified_extra = match kind {
        LawKind::Unified(_) if law.moving => quote! {},
        LawKind::Unified(_) if multi => quote! {
            /// The law with κ̃ᵢ of your choice on each barrier step (in step
            /// order); V̇ₙ ≤ −k̃·Vₙ holds for any κ̃ᵢ ≥ (aᵢ + bᵢ)/4.
            pub fn with_kappa_tilde(
                gains: ::blf_runtime::Gains<#n, #st>,
                bounds: #bounds_ty,
                #params_arg
                kappa_tilde: [#st; #k_lit],
            ) -> ::core::result::Result<Self, ::blf_runtime::ParamError> {
                let kappa_tilde = [#(::blf_runtime::__private::positive("kappa_tilde", kappa_tilde #at)?),*];
                ::core::result::Result::Ok(#name { gains, bounds, #params_init kappa_tilde, g_floor: <#st as ::blf_runtime::Scalar>::G_FLOOR, #setup_init }#with_setup)
            }
        },
        LawKind::Unified(_) => quote! {
            /// The law with a κ̃₁ of your choice; V̇ₙ ≤ −k̃·Vₙ holds for any κ̃₁ ≥ (ka + kb)/4.
            pub fn with_kappa_tilde(
                gains: ::blf_runtime::Gains<#n, #st>,
                bounds: ::blf_runtime::Bounds<#st>,
                #params_arg
                kappa_tilde: #st,
            ) -> ::core::result::Result<Self, ::blf_runtime::ParamError> {
                let kappa_tilde = ::blf_runtime::__private::positive("kappa_tilde", kappa_tilde)?;
                ::core::result::Result::Ok(#name { gains, bounds, #params_init kappa_tilde, g_floor: <#st as ::blf_runtime::Scalar>::G_FLOOR, #setup_init }#with_setup)
            }
        },
        _ => quote! {},
    };
    let step_numbers = law.barriers.iter().map(|&i| lit(i));
    // Moving bounds: the certificate's a-priori bounds assume fixed ones.
    let guarantee = match kind {
        LawKind::Unified(_) if law.moving => quote! {},
        LawKind::Unified(_) if !adaptive && multi => quote! {
            fn guarantee(&self) -> ::core::option::Option<::blf_runtime::Guarantee> {
                ::core::option::Option::Some(::blf_runtime::__private::unified_guarantee_steps(&self.gains, &self.bounds, &self.kappa_tilde, &[#(#step_numbers),*]))
            }
        },
        LawKind::Unified(_) if !adaptive => quote! {
            fn guarantee(&self) -> ::core::option::Option<::blf_runtime::Guarantee> {
                ::core::option::Option::Some(::blf_runtime::__private::unified_guarantee(&self.gains, &self.bounds, self.kappa_tilde))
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
    // The intervals `control` checks the barrier steps' zᵢ against.
    let barriers = (shape.barrier != Barrier::None).then(|| {
        let entries = (1..=plan.order).map(|i| {
            let constant = law.constant_barriers().iter().position(|&s| s == i);
            match constant.map(|j| &at[j]) {
                _ if i == 1 && law.moving => {
                    quote!(r.moving_bounds().map(|m| (m.ka(), m.kb())))
                }
                Some(at) if shape.barrier == Barrier::Symmetric => {
                    quote!(::core::option::Option::Some((self.bounds #at .k_min(), self.bounds #at .k_min())))
                }
                Some(at) => {
                    quote!(::core::option::Option::Some((self.bounds #at .ka(), self.bounds #at .kb())))
                }
                None => quote!(::core::option::Option::None),
            }
        });
        let unused = (!law.moving).then(|| quote! { let _ = r; });
        quote! {
            fn barriers(&self, r: &::blf_runtime::Reference<#n, #st>) -> [::core::option::Option<(#st, #st)>; #n] {
                #unused
                [#(#entries),*]
            }
        }
    });
    let m = Literal::usize_unsuffixed(plan.order + unknowns);
    let u_doc = docs::docs(if adaptive {
        "The control input alone: the same value and the same checks as\n\
         `control(x, theta_hat, r)?.u`, without computing Vₙ, V̇ₙ, θ̂′ and the\n\
         other outputs."
    } else {
        "The control input alone: the same value and the same checks as\n\
         `control(x, r)?.u`, without computing Vₙ, V̇ₙ and the other\n\
         outputs (for a firmware loop that needs only u)."
    });
    // The per-law doc describes the static design; an adaptive law adds
    // the tuning-function terms to the same steps.
    let adaptive_doc = if adaptive {
        docs::docs(
            "Adaptive (`adapt(...)`): the fᵢ read the estimate θ̂ where the unknowns stand, each αᵢ (i ≥ 2) adds ∂αᵢ₋₁/∂θ̂·Γτᵢ + Σₖ₌₂..ᵢ₋₁ zₖ·∂αₖ₋₁/∂θ̂·Γwᵢ (tuning functions), and θ̂′ = Γτₙ; the `alphaI_dot` locals hold α̇ with θ̂ held constant plus these terms.",
        )
    } else {
        TokenStream::new()
    };
    let controller_impl_of = |lints: &TokenStream| {
        if adaptive {
            quote! {
                impl ::blf_runtime::AdaptiveController<#n, #q, #st> for #name {
                    #lints
                    #[inline]
                    fn control(
                        &self,
                        x: &[#st; #n],
                        theta_hat: &[#st; #q],
                        r: &::blf_runtime::Reference<#n, #st>,
                    ) -> ::core::result::Result<::blf_runtime::AdaptiveOutput<#n, #q, #st>, ::blf_runtime::ControlError> {
                        #body
                    }

                    #switching

                    #barriers

                    fn adaptation_step(
                        &self,
                        theta_hat: &[#st; #q],
                        theta_hat_dot: &[#st; #q],
                        dt: #st,
                    ) -> ::core::result::Result<[#st; #q], ::blf_runtime::ParamError> {
                        self.adaptation.step(*theta_hat, *theta_hat_dot, dt)
                    }
                }

                impl ::blf_runtime::AugmentedState<#m> for #name {}
            }
        } else {
            quote! {
                impl ::blf_runtime::Controller<#n, #st> for #name {
                    #lints
                    #[inline]
                    fn control(
                        &self,
                        x: &[#st; #n],
                        r: &::blf_runtime::Reference<#n, #st>,
                    ) -> ::core::result::Result<::blf_runtime::Output<#n, #st>, ::blf_runtime::ControlError> {
                        #body
                    }

                    #[inline]
                    fn control_input(
                        &self,
                        x: &[#st; #n],
                        r: &::blf_runtime::Reference<#n, #st>,
                    ) -> ::core::result::Result<#st, ::blf_runtime::ControlError> {
                        #name::u(self, x, r)
                    }

                    #switching

                    #barriers

                    #guarantee
                }
            }
        }
    };
    let controller_impl = controller_impl_of(&lints);
    let items = quote! {
        #doc_attrs
        #adaptive_doc
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #name {
            gains: ::blf_runtime::Gains<#n, #st>,
            #bounds_decl
            #params_decl
            g_floor: #st,
            #field_decl
            #setup_decl
        }

        impl #name {
            #cost_doc_attrs
            pub const COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #add, mul: #mul, div: #div, call: #call };

            /// Operation counts of one call of the `u` fast path.
            pub const U_COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #uadd, mul: #umul, div: #udiv, call: #ucall };

            /// Operation counts of the law's constant part, computed when
            /// the law is built (and by `set_params`), not per call.
            pub const SETUP_COST: ::blf_runtime::Cost = ::blf_runtime::Cost { add: #sadd, mul: #smul, div: #sdiv, call: #scall };

            #u_doc
            #lints
            #[inline]
            pub fn u(
                &self,
                x: &[#st; #n],
                #theta_hat_arg
                r: &::blf_runtime::Reference<#n, #st>,
            ) -> ::core::result::Result<#st, ::blf_runtime::ControlError> {
                #u_body
            }

            #new_doc_attrs
            pub fn new(gains: ::blf_runtime::Gains<#n, #st> #bounds_param #new_params) -> Self {
                #name { gains, #bounds_init #params_init g_floor: <#st as ::blf_runtime::Scalar>::G_FLOOR, #field_init #setup_init }#with_setup
            }

            #setup_fns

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

            #bounds_get

            #field_get

            #params_items

            #adaptation_get
        }

        #controller_impl
    };
    (items, cost)
}

/// The items appended to the module, and the cost of each law's `control`.
pub fn generated_items(plan: &Module<'_>) -> (TokenStream, Vec<Cost>) {
    let n = Literal::usize_unsuffixed(plan.order);
    let st = plan.scalar.ident();
    let order = plan.order;
    let x = names::numbered_range("x", 1..=order);
    let params_ty = format_ident!("{}", names::PARAMS);
    let call = |fns: &[(Ident, bool)], i: usize| {
        let (f, takes) = &fns[i];
        let mut args: Vec<TokenStream> = x[..=i].iter().map(|x| quote!(#x)).collect();
        if *takes {
            args.push(quote!(&self.params));
        }
        quote!(self::#f(#(#args),*))
    };
    let f_calls: Vec<TokenStream> = (0..order).map(|i| call(&plan.f_fns, i)).collect();
    let g_calls: Vec<TokenStream> = (0..order).map(|i| call(&plan.g_fns, i)).collect();
    // The law inlines f_i and g_i symbolically; this keeps the functions
    // "used" (no dead-code warnings when `Plant` is not) and pins their types.
    let fn_types: Vec<TokenStream> = (0..order)
        .map(|i| {
            let ty = |(f, takes): &(Ident, bool)| {
                let mut args = vec![quote!(#st); i + 1];
                if *takes {
                    args.push(quote!(&#params_ty));
                }
                quote! { let _: fn(#(#args),*) -> #st = self::#f; }
            };
            let (f, g) = (ty(&plan.f_fns[i]), ty(&plan.g_fns[i]));
            quote! { #f #g }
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
    let cost_doc_attrs = docs::docs(&format!(
        "Operation counts of `{main}::control` (each law also has its own `COST`)."
    ));
    let order_doc_attrs = docs::docs(&order_doc);
    let plant = if plan.params.is_some() {
        quote! {
            /// The plant of this module, ẋᵢ = fᵢ + gᵢ·xᵢ₊₁, ẋₙ = fₙ + gₙ·u, evaluated
            /// through the functions written above with its own parameters (a law
            /// designed with others simulates a model mismatch).
            #[derive(Debug, Clone, Copy, PartialEq)]
            pub struct Plant {
                params: #params_ty,
            }

            impl Plant {
                /// The plant with the parameters `params`.
                pub fn new(params: #params_ty) -> Self {
                    Plant { params }
                }

                /// The plant's parameters.
                pub fn params(&self) -> &#params_ty {
                    &self.params
                }

                /// Changes the plant's parameters.
                pub fn set_params(&mut self, params: #params_ty) {
                    self.params = params;
                }
            }
        }
    } else {
        quote! {
            /// The plant of this module, ẋᵢ = fᵢ + gᵢ·xᵢ₊₁, ẋₙ = fₙ + gₙ·u, evaluated
            /// through the functions written above.
            #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
            pub struct Plant;
        }
    };
    let items = quote! {
        #order_doc_attrs
        pub const ORDER: usize = #n;

        const _: () = {
            #(#fn_types)*
        };

        #cost_doc_attrs
        pub const COST: ::blf_runtime::Cost = #main::COST;

        #plant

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

/// The user's module with the generated items appended, as tokens (not
/// re-parsed into syn items: at order 12 that parse was most of the
/// expansion time).
pub fn module_with(module: &syn::ItemMod, items: TokenStream) -> TokenStream {
    let syn::ItemMod {
        attrs,
        vis,
        unsafety,
        mod_token,
        ident,
        content,
        ..
    } = module;
    let outer = attrs
        .iter()
        .filter(|a| matches!(a.style, syn::AttrStyle::Outer));
    let inner = attrs
        .iter()
        .filter(|a| matches!(a.style, syn::AttrStyle::Inner(_)));
    let user = content.iter().flat_map(|(_, items)| items);
    quote! {
        #(#outer)*
        #vis #unsafety #mod_token #ident {
            #(#inner)*
            #(#user)*
            #items
        }
    }
}

/// Derives on the module's `Params` what the generated structs that hold
/// it derive (`Debug`, `Clone`, `Copy`, `PartialEq`), except those the user
/// derives already.
pub fn derive_for_params(item: &mut syn::ItemStruct) {
    let mut derived: Vec<String> = Vec::new();
    for attr in item.attrs.iter().filter(|a| a.path().is_ident("derive")) {
        let _ = attr.parse_nested_meta(|meta| {
            if let Some(last) = meta.path.segments.last() {
                derived.push(last.ident.to_string());
            }
            Ok(())
        });
    }
    let wanted: [(&str, TokenStream); 4] = [
        ("Debug", quote!(::core::fmt::Debug)),
        ("Clone", quote!(::core::clone::Clone)),
        ("Copy", quote!(::core::marker::Copy)),
        ("PartialEq", quote!(::core::cmp::PartialEq)),
    ];
    let missing: Vec<&TokenStream> = wanted
        .iter()
        .filter(|(name, _)| !derived.iter().any(|d| d == name))
        .map(|(_, path)| path)
        .collect();
    if !missing.is_empty() {
        item.attrs.push(syn::parse_quote!(#[derive(#(#missing),*)]));
    }
}
