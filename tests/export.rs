//! The standalone Rust of `blf export --lang rust` (tests/exported/ex1.rs,
//! exported from examples/quickstart.rs, and tests/exported/ex1_constraints.rs
//! with moving bounds and `barrier(z2)`; blf-cli's tests keep them current)
//! compiles without the proc macro and computes what the macro's law
//! computes, bit for bit.

mod common;

use blf_runtime::prelude::*;

// As `blf export` wrote it (formatted by prettyplease, not rustfmt); a
// private module here, whose uncalled items the file allows as dead code.
#[rustfmt::skip]
#[path = "exported/ex1.rs"]
mod exported;

/// The exported law's `control` and `u` against the macro's `control` at
/// one point, bit for bit (errors included); whether the point is admissible.
fn same(
    (ours, u): (Result<Output<2>, ControlError>, Result<f64, ControlError>),
    theirs: Result<Output<2>, ControlError>,
    (x, r): (&[f64; 2], &Reference<2>),
) -> bool {
    match (ours, theirs) {
        (Ok(a), Ok(b)) => {
            let bits = |o: &Output<2>| {
                [o.u, o.v, o.v_dot, o.z[0], o.z[1], o.alpha[0], o.alpha[1]].map(f64::to_bits)
            };
            assert_eq!(bits(&a), bits(&b), "x = {x:?}, r = {r:?}");
            assert_eq!(u.map(f64::to_bits), Ok(a.u.to_bits()));
            true
        }
        (Err(a), Err(b)) => {
            assert_eq!(a, b, "x = {x:?}");
            false
        }
        (a, b) => panic!("x = {x:?}: exported {a:?}, macro {b:?}"),
    }
}

#[test]
fn exported_law_agrees_bit_for_bit_with_the_macro() {
    let (gains, bounds) = (
        Gains::new([1.0, 2.5]).unwrap(),
        Bounds::new(0.46, 0.06).unwrap(),
    );
    let ours = exported::Unified::new(gains, bounds);
    let macro_law = common::ex1::Unified::new(gains, bounds);
    assert_eq!(exported::COST, common::ex1::Unified::COST);
    let mut rng = common::Rng(2026);
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..10_000 {
        let yd = rng.uniform(-0.2, 0.2);
        // z1 over (−1.2·ka, 1.2·kb): inside and outside the barrier.
        let x = [yd + rng.uniform(-0.55, 0.072), rng.uniform(-3.0, 3.0)];
        let r = Reference::new(yd, [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)]);
        if same(
            (ours.control(&x, &r), ours.u(&x, &r)),
            macro_law.control(&x, &r),
            (&x, &r),
        ) {
            ok += 1;
        } else {
            refused += 1;
        }
        let dx = exported::Plant.vector_field(&x, 1.5);
        assert_eq!(dx, common::ex1::Plant.vector_field(&x, 1.5));
    }
    assert!(
        ok > 5_000 && refused > 500,
        "{ok} admissible, {refused} refused"
    );
}

// Moving bounds on z1 and a barrier on z2: the macro's law from the source,
// and its export.
#[path = "exported/ex1_constraints_source.rs"]
mod constraints_source;
#[rustfmt::skip]
#[path = "exported/ex1_constraints.rs"]
mod exported_constraints;

#[test]
fn exported_constraints_law_agrees_bit_for_bit_with_the_macro() {
    use constraints_source::ex1_constraints as source;
    let gains = Gains::new([1.0, 2.5]).unwrap();
    let z2 = Bounds::new(3.0, 2.0).unwrap();
    let ours = exported_constraints::Unified::new(gains, z2);
    let macro_law = source::Unified::new(gains, z2);
    assert_eq!(exported_constraints::Unified::COST, source::Unified::COST);
    let mut rng = common::Rng(2027);
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..10_000 {
        let yd = rng.uniform(-0.2, 0.2);
        let (ka, kb) = (rng.uniform(0.05, 0.5), rng.uniform(0.05, 0.5));
        let x = [yd + rng.uniform(-0.6, 0.6), rng.uniform(-3.0, 3.0)];
        let d = |rng: &mut common::Rng| rng.uniform(-1.0, 1.0);
        let r = Reference::new(yd, [d(&mut rng), d(&mut rng)]).with_bounds(
            [ka, d(&mut rng), d(&mut rng)],
            [kb, d(&mut rng), d(&mut rng)],
        );
        if same(
            (ours.control(&x, &r), ours.u(&x, &r)),
            macro_law.control(&x, &r),
            (&x, &r),
        ) {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    assert!(
        ok > 1_000 && refused > 1_000,
        "{ok} admissible, {refused} refused"
    );
}
