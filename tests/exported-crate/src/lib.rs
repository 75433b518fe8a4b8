//! The exported example-1 law as a private module of a user's crate, which
//! calls only part of its API (no dead-code warnings under -D warnings).

#[rustfmt::skip]
#[path = "../../exported/ex1.rs"]
mod ex1;

use blf_runtime::{Bounds, Error, Gains, Reference};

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
}
