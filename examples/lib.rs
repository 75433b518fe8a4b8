//! blf's examples live in this directory as cargo examples of the package
//! `blf-examples` (`cargo run --release --example paper` from the
//! repository's root); the library itself is empty.
