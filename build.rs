//! Compiles the CasADi C files of `benches/casadi/gen.py`, when present, for
//! the side-by-side bench `benches/casadi.rs` (cfg `blf_casadi`). Without
//! them (the default, and on CI) this does nothing.

use std::path::Path;

fn main() {
    println!("cargo::rustc-check-cfg=cfg(blf_casadi)");
    println!("cargo::rerun-if-changed=benches/casadi/generated");
    let dir = Path::new("benches/casadi/generated");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "c"))
        .collect();
    if files.is_empty() {
        return;
    }
    files.sort();
    for f in &files {
        println!("cargo::rerun-if-changed={}", f.display());
    }
    cc::Build::new()
        .files(&files)
        .opt_level(3)
        .flag_if_supported("-march=native")
        .warnings(false)
        .compile("casadi_laws");
    println!("cargo::rustc-cfg=blf_casadi");
}
