//! The standalone Rust of `blf export --lang rust` (tests/exported/ex1.rs,
//! exported from examples/quickstart.rs; blf-cli's tests keep it current)
//! compiles without the proc macro and computes what the macro's law
//! computes, bit for bit.

mod common;

use blf_runtime::prelude::*;

// As `blf export` wrote it (formatted by prettyplease, not rustfmt); a
// private module here, whose uncalled items the file allows as dead code.
#[rustfmt::skip]
#[path = "exported/ex1.rs"]
mod exported;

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
        match (ours.control(&x, &r), macro_law.control(&x, &r)) {
            (Ok(a), Ok(b)) => {
                ok += 1;
                let bits = |o: &Output<2>| {
                    [o.u, o.v, o.v_dot, o.z[0], o.z[1], o.alpha[0], o.alpha[1]].map(f64::to_bits)
                };
                assert_eq!(bits(&a), bits(&b), "x = {x:?}, r = {r:?}");
                assert_eq!(ours.u(&x, &r).unwrap().to_bits(), a.u.to_bits());
            }
            (Err(a), Err(b)) => {
                refused += 1;
                assert_eq!(a, b, "x = {x:?}");
            }
            (a, b) => panic!("x = {x:?}: exported {a:?}, macro {b:?}"),
        }
        let dx = exported::Plant.vector_field(&x, 1.5);
        assert_eq!(dx, common::ex1::Plant.vector_field(&x, 1.5));
    }
    assert!(
        ok > 5_000 && refused > 500,
        "{ok} admissible, {refused} refused"
    );
}
