//! Plan: one law function (`control` or `u`) decided once for every back
//! end. What it computes (its roots and the names of its outputs), what it
//! checks, in which order and with which error, and what it returns are
//! language-neutral; `backend::rust` and `backend::c` only render them.
//! A check of an existing kind added here appears in both; a new kind of
//! check needs its rendering in each back end (a `ControlError` variant and
//! a C status), a new output field the output types (`Output`, the C's
//! `NAME_output`).
//!
//! The checks come in three groups, by what they read, so that a back end
//! may test each as soon as its inputs exist (the C does) or all at once
//! (the Rust does): the inputs (parameters, state, reference, moving
//! bounds, estimates),
//! then z1 against its barrier, then the computed values (the gᵢ the law
//! divides by, every output, each zᵢ of `barrier(...)` against its barrier
//! right after its finiteness). The order within and across the groups is
//! the order in which the first failing check is reported.

use proc_macro2::Ident;

use crate::attr::{KappaTilde, LawKind};
use crate::design::Law;
use crate::emit::{law_roots, output_names, reach};
use crate::ir::{Graph, Id, Var};
use crate::names;

/// How step 1 of a law differs from the others.
pub(crate) struct Shape {
    /// The value fixed when the law is built besides the gains and bounds.
    pub fixed: Option<Fixed>,
    /// Whether z1 is checked against (−ka, kb), (−k, k) or not at all.
    pub barrier: Barrier,
    /// Whether the law switches on the sign of z1 (`kq`).
    pub switched: bool,
    /// The prefix of the name of ∂Vᵢ/∂zᵢ in the generated code (`r1`, `dv2`).
    pub slope: &'static str,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Barrier {
    Asymmetric,
    Symmetric,
    None,
}

/// A value of the bounds that a law reads as a variable.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fixed {
    /// κ̃₁ (`kappa_tilde`) of the unified law, in the attribute's form.
    KappaTilde(KappaTilde),
    /// k = min(ka, kb) of the symmetric law.
    KMin,
}

/// The shape of `kind`'s step 1; with `moving` bounds κ̃ᵢ are computed
/// from them, not fixed.
pub(crate) fn shape(kind: LawKind, moving: bool) -> Shape {
    let (fixed, barrier, switched) = match kind {
        LawKind::Unified(_) if moving => (None, Barrier::Asymmetric, false),
        LawKind::Unified(kt) => (Some(Fixed::KappaTilde(kt)), Barrier::Asymmetric, false),
        LawKind::Tee2009 { .. } | LawKind::Tan => (None, Barrier::Asymmetric, true),
        LawKind::Sblf => (Some(Fixed::KMin), Barrier::Symmetric, false),
        LawKind::Quadratic => (None, Barrier::None, false),
        LawKind::Universal => (None, Barrier::Asymmetric, false),
    };
    let slope = match kind {
        LawKind::Unified(_) => "r",
        _ => "dv",
    };
    Shape {
        fixed,
        barrier,
        switched,
        slope,
    }
}

/// What a check reports when it fails: a `ControlError` variant in Rust, a
/// status code in C.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ErrorKind {
    NonFiniteParameter,
    NonFiniteState,
    NonFiniteReference,
    NonFiniteEstimate,
    InvalidBound,
    OutsideBarrier,
    OutsideStepBarrier,
    SingularInputGain,
    NonFiniteResult,
}

/// An input of a law function besides its parameters, numbered from
/// [`first`](Input::first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Input {
    /// xᵢ, i = 1..n.
    State,
    /// y_d^(m), m = 0..n.
    Reference,
    /// θ̂_q, q = 1..Q.
    Estimate,
    /// ka⁽ᵐ⁾, m = 0..n, of moving bounds (`time_varying_bounds`); ka > 0.
    LowerBound,
    /// kb⁽ᵐ⁾, m = 0..n; kb > 0.
    UpperBound,
}

impl Input {
    /// The name of the input's array, and the prefix of its numbered
    /// locals (`x2`, `yd0`, `theta_hat1`), the same in every back end.
    pub fn name(self) -> &'static str {
        match self {
            Input::State => "x",
            Input::Reference => "yd",
            Input::Estimate => "theta_hat",
            Input::LowerBound => "ka",
            Input::UpperBound => "kb",
        }
    }

    /// The number of the array's first element.
    pub fn first(self) -> usize {
        match self {
            Input::Reference | Input::LowerBound | Input::UpperBound => 0,
            Input::State | Input::Estimate => 1,
        }
    }

    /// The local of element number `k` (`ka` and `dka1`, … for bounds,
    /// the names `emit::var_name` gives them).
    pub fn local(self, k: usize) -> Ident {
        match self {
            Input::LowerBound | Input::UpperBound => {
                let name = crate::emit::var_name(self.moving_var(k)).unwrap_or_default();
                Ident::new(&name, proc_macro2::Span::call_site())
            }
            _ => names::numbered(self.name(), k),
        }
    }

    /// The variable of a moving bound's element `k`.
    fn moving_var(self, k: usize) -> Var {
        match self {
            Input::LowerBound => Var::MovingKa(k),
            _ => Var::MovingKb(k),
        }
    }
}

/// One check of a law function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Check {
    /// The field k of `Params` (which the function reads) is finite.
    Param(usize),
    /// Input element number k is finite (and a bound's value, k = 0, is > 0).
    Input(Input, usize),
    /// −aᵢ < zᵢ < bᵢ (−kᵢ < zᵢ < kᵢ for a symmetric barrier) on step
    /// i (1-based; z1's bounds are ka, kb).
    Barrier { step: usize, z: Id, symmetric: bool },
    /// A non-constant gᵢ (1-based i) is finite and |gᵢ| ≥ g₀.
    Gain { index: usize, id: Id },
    /// A computed value is finite; `quantity` names it in the error.
    Finite { id: Id, quantity: String },
}

impl Check {
    pub fn error(&self) -> ErrorKind {
        match self {
            Check::Param(_) => ErrorKind::NonFiniteParameter,
            Check::Input(Input::State, _) => ErrorKind::NonFiniteState,
            Check::Input(Input::Reference, _) => ErrorKind::NonFiniteReference,
            Check::Input(Input::Estimate, _) => ErrorKind::NonFiniteEstimate,
            Check::Input(Input::LowerBound | Input::UpperBound, _) => ErrorKind::InvalidBound,
            Check::Barrier { step: 1, .. } => ErrorKind::OutsideBarrier,
            Check::Barrier { .. } => ErrorKind::OutsideStepBarrier,
            Check::Gain { .. } => ErrorKind::SingularInputGain,
            Check::Finite { .. } => ErrorKind::NonFiniteResult,
        }
    }
}

/// One field of what a function returns: a scalar, or an array of values.
pub(crate) struct Output {
    pub name: &'static str,
    pub values: Vec<Id>,
    pub array: bool,
}

/// One law function, planned.
pub(crate) struct LawPlan<'a> {
    pub kind: LawKind,
    pub law: &'a Law,
    pub shape: Shape,
    /// The `u` fast path (u alone) rather than `control`.
    pub only_u: bool,
    /// Readable names of the outputs (first name wins for a shared node).
    pub named: Vec<(Id, Ident)>,
    /// What the function computes.
    pub roots: Vec<Id>,
    /// What the roots depend on.
    reads: Vec<bool>,
    graph: &'a Graph,
    /// Checks of the inputs: parameters, state, reference, estimates.
    pub input_checks: Vec<Check>,
    /// The check of z1: its barrier, or its finiteness without one.
    pub z1_check: Check,
    /// Checks of computed values: the gᵢ, then every output (with the
    /// barrier of each zᵢ of `barrier(...)` after its finiteness).
    pub value_checks: Vec<Check>,
    /// What the function returns, in order.
    pub outputs: Vec<Output>,
}

impl<'a> LawPlan<'a> {
    /// The plan of `control` (or, with `only_u`, of `u`) of one law on a
    /// plant whose `Params` has `params` fields.
    pub fn new(graph: &'a Graph, params: usize, kind: LawKind, law: &'a Law, only_u: bool) -> Self {
        let n = law.alpha.len();
        let shape = shape(kind, law.moving);
        let named = output_names(law, shape.slope);
        let roots = law_roots(law, &named, only_u);
        let reads = reach(graph, &roots, &[]);
        let read = |v: Var| graph.find_var(v).is_some_and(|id| reads[id.index()]);
        // The parameters first: a NaN mass is not a bad state.
        let input_checks: Vec<Check> = (0..params)
            .filter(|&k| read(Var::Param(k)))
            .map(Check::Param)
            .chain((1..=n).map(|i| Check::Input(Input::State, i)))
            .chain((0..=n).map(|m| Check::Input(Input::Reference, m)))
            .chain(
                [Input::LowerBound, Input::UpperBound]
                    .into_iter()
                    .flat_map(|b| (0..=n).map(move |m| (b, m)))
                    .filter(|&(b, m)| read(b.moving_var(m)))
                    .map(|(b, m)| Check::Input(b, m)),
            )
            .chain((1..=law.theta_hat_dot.len()).map(|q| Check::Input(Input::Estimate, q)))
            .collect();
        let barrier = |step: usize| match shape.barrier {
            Barrier::None => None,
            b => Some(Check::Barrier {
                step,
                z: law.z[step - 1],
                symmetric: b == Barrier::Symmetric,
            }),
        };
        let z1_check = barrier(1).unwrap_or(Check::Finite {
            id: law.z[0],
            quantity: "z1".into(),
        });
        let step_barrier = |i: usize| law.barriers.contains(&i).then(|| barrier(i)).flatten();
        let mut value_checks: Vec<Check> = law
            .g
            .iter()
            .enumerate()
            .filter(|&(_, &g)| graph.num_value(g).is_none())
            .map(|(i, &id)| Check::Gain { index: i + 1, id })
            .collect();
        let finite = |id: Id, quantity: String| Check::Finite { id, quantity };
        let u = law.alpha[n - 1];
        let outputs = if only_u {
            // Each zᵢ of `barrier(...)` that u is computed through.
            for i in 2..=n {
                if let Some(c) = step_barrier(i) {
                    value_checks.push(finite(law.z[i - 1], format!("z{i}")));
                    value_checks.push(c);
                }
            }
            value_checks.push(finite(u, "u".into()));
            vec![Output {
                name: "u",
                values: vec![u],
                array: false,
            }]
        } else {
            for i in 0..n {
                let name = if i + 1 == n {
                    "u".to_string()
                } else {
                    format!("alpha{}", i + 1)
                };
                // A zᵢ with a barrier is checked before the αᵢ it feeds, so
                // that leaving the barrier is reported as such.
                let zi = (i > 0).then(|| finite(law.z[i], format!("z{}", i + 1)));
                match (zi, step_barrier(i + 1)) {
                    (Some(zi), Some(b)) => {
                        value_checks.extend([zi, b]);
                        value_checks.push(finite(law.alpha[i], name));
                    }
                    (zi, _) => {
                        value_checks.push(finite(law.alpha[i], name));
                        value_checks.extend(zi);
                    }
                }
            }
            value_checks.push(finite(law.v, "v".into()));
            value_checks.push(finite(law.v_dot, "v_dot".into()));
            for (q, &d) in law.theta_hat_dot.iter().enumerate() {
                value_checks.push(finite(d, format!("theta_hat_dot{}", q + 1)));
            }
            let scalar = |name, id| Output {
                name,
                values: vec![id],
                array: false,
            };
            let array = |name, values: &[Id]| Output {
                name,
                values: values.to_vec(),
                array: true,
            };
            let mut outputs = vec![
                scalar("u", u),
                array("z", &law.z),
                array("alpha", &law.alpha),
                scalar("v", law.v),
                scalar("v_dot", law.v_dot),
            ];
            if !law.theta_hat_dot.is_empty() {
                outputs.push(array("theta_hat_dot", &law.theta_hat_dot));
            }
            outputs
        };
        LawPlan {
            kind,
            law,
            shape,
            only_u,
            named,
            roots,
            reads,
            graph,
            input_checks,
            z1_check,
            value_checks,
            outputs,
        }
    }

    /// The number Q of unknowns (0 unless adaptive).
    pub fn unknowns(&self) -> usize {
        self.law.theta_hat_dot.len()
    }

    /// Whether the function reads the variable `v`.
    pub fn reads(&self, v: Var) -> bool {
        self.graph
            .find_var(v)
            .is_some_and(|id| self.reads[id.index()])
    }

    /// Every check, in the order the first failure is reported.
    pub fn checks(&self) -> impl Iterator<Item = &Check> {
        self.input_checks
            .iter()
            .chain(std::iter::once(&self.z1_check))
            .chain(&self.value_checks)
    }
}
