//! The exported example-1 law as a private module of a user's crate, which
//! calls only part of its API (no dead-code warnings under -D warnings).

#[rustfmt::skip]
#[path = "../../exported/ex1.rs"]
mod ex1;

// Moving bounds on z1 and a barrier on z2 (tests/exported/ex1_constraints.rs).
#[rustfmt::skip]
#[path = "../../exported/ex1_constraints.rs"]
mod ex1_constraints;

use blf_runtime::{Bounds, ControlError, Error, Gains, Reference};

/// u of the exported law with moving bounds, and its error without them.
pub fn constraints_u() -> Result<(f64, Option<ControlError>), Error> {
    let law = ex1_constraints::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(3.0, 2.0)?);
    let r = Reference::new(0.2, [0.3, 0.0]);
    let moving = r.with_bounds([0.5, -0.1, 0.0], [0.4, 0.0, 0.0]);
    let u = law.u(&[0.1, 0.5], &moving)?;
    Ok((u, law.u(&[0.1, 0.5], &r).err()))
}

/// u of the exported unified law at the quickstart's state and reference.
pub fn quickstart_u() -> Result<f64, Error> {
    let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
    Ok(law.u(&[-0.14, 1.5], &Reference::new(0.2, [0.3, 0.0]))?)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_exported_law_runs_without_the_macro() {
        // The value `cargo run --example quickstart` prints (README).
        assert_eq!(super::quickstart_u().ok(), Some(-119.1574856857446));
    }

    #[test]
    fn the_exported_constraints_law_runs_without_the_macro() {
        let (u, refused) = super::constraints_u().unwrap();
        assert!(u.is_finite());
        assert_eq!(refused, Some(blf_runtime::ControlError::NoMovingBounds));
    }
}
