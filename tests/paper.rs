//! The reproduction of the paper's example 1 (a) at reduced output: the
//! facts that must hold whatever the tuning.

#[allow(dead_code)]
#[path = "../examples/paper/cases.rs"]
mod cases;

use cases::{Design, ex1_bounds, ex1_case};

#[test]
fn example_1a_facts() {
    let b = ex1_bounds();
    let unified = ex1_case("ex1a", Design::Unified, [-0.14, 1.5], [1.0, 1.0], b, 0.01).unwrap();
    let tee = ex1_case("ex1a", Design::Tee2009, [-0.14, 1.5], [1.0, 1.0], b, 0.01).unwrap();
    for o in [&unified, &tee] {
        assert!(
            !o.violated(),
            "{}: constraint violated: {:?}",
            o.design.name(),
            o.metrics
        );
        let z_end = o.trajectory.z1().last().unwrap();
        assert!(
            z_end.abs() < 1e-3 * 0.34,
            "{}: z1(20) = {z_end}",
            o.design.name()
        );
    }
    // The theory's guarantees, for the unified law.
    assert!(
        unified.decay_increase <= 1e-9,
        "V·e^(k̃t) grew by {}",
        unified.decay_increase
    );
    assert!(unified.certificate.holds_for(&unified.trajectory));
    // Unified settles faster than Tee 2009 in case (a), at every threshold.
    for k in 0..3 {
        let (u, t) = (unified.settle[k].unwrap(), tee.settle[k]);
        assert!(
            t.is_none_or(|t| u < t),
            "threshold {k}: unified {u} vs tee {t:?}"
        );
    }
}
