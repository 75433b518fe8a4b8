//! The simulator against a general-purpose ODE crate on the same loop
//! (issue 26, point 1): example 1 (a) of the paper, the unified law, 20 s,
//! Dormand–Prince at rtol 1e-9 / atol 1e-12, a sample every 1 ms.
//!
//! - blf: `sim::simulate`, which records t, x, u, every z and α, V and V̇
//!   and the reference at each sample;
//! - ode_solvers 0.6 `Dopri5` with the law's `u` as the right-hand side, its
//!   dense output every 1 ms, and `law.control` called at each output point
//!   (what blf records), the outputs kept in a `Vec`.
//!
//! Both end in the same state (checked to 1e-9 before timing). Printed: the
//! law's calls of each (right-hand sides and samples), each one's median ns
//! per simulation over 31 interleaved rounds and the median of the
//! per-round ratios blf/ode_solvers.
//!
//! `cargo bench --bench simulator`

#![allow(clippy::too_many_arguments, unused_variables, dead_code)]

#[path = "eval.rs"]
#[allow(unused)]
mod eval;

use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{Settings, simulate};
use criterion::Criterion;
use eval::ex1;
use ode_solvers::{Dopri5, System, Vector2};

/// The closed loop ẋ = f(x) + g(x)·(x₂, u) with u the law's.
struct Loop<'a, S: Signal> {
    law: &'a ex1::Unified,
    yd: &'a S,
}

impl<S: Signal> System<f64, Vector2<f64>> for Loop<'_, S> {
    fn system(&self, t: f64, y: &Vector2<f64>, dy: &mut Vector2<f64>) {
        let x = [y[0], y[1]];
        let u = self
            .law
            .u(&x, &self.yd.at::<2>(t))
            .expect("inside the barrier");
        let plant = ex1::Plant;
        let (f, g) = (plant.f(&x), plant.g(&x));
        dy[0] = f[0] + g[0] * x[1];
        dy[1] = f[1] + g[1] * u;
    }
}

fn main() {
    let bounds = Bounds::new(0.46, 0.06).expect("bounds");
    let law = ex1::Unified::new(Gains::new([1.0, 1.0]).expect("gains"), bounds);
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let x0 = [-0.14, 1.5];
    let settings = Settings::new(20.0, 1e-3).expect("settings");
    let blf = || simulate(&ex1::Plant, &law, &yd, x0, &settings).expect("the run");
    let stepper = || {
        Dopri5::new(
            Loop { law: &law, yd: &yd },
            0.0,
            20.0,
            1e-3,
            Vector2::new(x0[0], x0[1]),
            1e-9,
            1e-12,
        )
    };
    let ode = || {
        let mut stepper = stepper();
        stepper.integrate().expect("the run");
        let outputs: Vec<Output<2>> = stepper
            .x_out()
            .iter()
            .zip(stepper.y_out())
            .map(|(&t, y)| {
                Controller::control(&law, &[y[0], y[1]], &yd.at::<2>(t)).expect("inside")
            })
            .collect();
        (stepper.y_out().last().copied().expect("a state"), outputs)
    };
    // How much work each does: right-hand sides and samples.
    struct Counting<'a>(
        &'a ex1::Unified,
        std::cell::Cell<usize>,
        std::cell::Cell<usize>,
    );
    impl Controller<2> for Counting<'_> {
        fn control(&self, x: &[f64; 2], r: &Reference<2>) -> Result<Output<2>, ControlError> {
            self.1.set(self.1.get() + 1);
            Controller::control(self.0, x, r)
        }
        fn control_input(&self, x: &[f64; 2], r: &Reference<2>) -> Result<f64, ControlError> {
            self.2.set(self.2.get() + 1);
            self.0.u(x, r)
        }
    }
    let counting = Counting(&law, Default::default(), Default::default());
    simulate(&ex1::Plant, &counting, &yd, x0, &settings).expect("the run");
    let stats = stepper().integrate().expect("the run");
    println!(
        "blf: {} control, {} control_input; ode_solvers: {stats}",
        counting.1.get(),
        counting.2.get()
    );
    let ours = blf();
    let end = *ours.x().last().expect("a state");
    let (theirs, outputs) = ode();
    assert_eq!(outputs.len(), ours.len());
    for k in 0..2 {
        assert!(
            (end[k] - theirs[k]).abs() <= 1e-9 * end[k].abs().max(1.0),
            "final states differ: {end:?} against {theirs:?}"
        );
    }
    println!(
        "final state: blf {end:?}, ode_solvers [{}, {}]; {} samples each",
        theirs[0],
        theirs[1],
        outputs.len()
    );
    let mut c = Criterion::default().configure_from_args();
    eval::side_by_side(
        &mut c,
        "simulator",
        1,
        &mut [
            ("ode_solvers", &mut || ode().0[0]),
            ("blf", &mut || blf().x()[0][0]),
        ],
    );
    c.final_summary();
}
