//! The back ends: each renders the laws as planned (`crate::plan`) in one
//! language. `rust` is what `#[blf_controller]` emits; `c` is `blf export
//! --lang c`; `python` is the PyO3 classes of `blf export --lang python`;
//! `fmu` the FMI 2.0 wrapper of one C law (`blf export --lang fmu`).

pub(crate) mod c;
pub(crate) mod docs;
pub(crate) mod fmu;
pub(crate) mod python;
pub(crate) mod rust;
