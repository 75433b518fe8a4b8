//! Compiles the CasADi C files of `benches/casadi/gen.py`, when present, for
//! the side-by-side bench `benches/casadi.rs` (cfg `blf_casadi`), and blf's
//! exported C of the same unified laws (fixed and adaptive) with the same flags, so that the
//! bench also compares C with C. Without the CasADi files (the default, and
//! on CI) this does nothing.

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
    exported_c();
    println!("cargo::rustc-cfg=blf_casadi");
}

/// blf's C of the bench's plants (the unified law; the adaptive ones with
/// `adapt(a, b)`), through the export API, compiled with CasADi's flags.
fn exported_c() {
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let fixed = [
        blf_test_support::ex1!(source),
        blf_test_support::ex2!(source),
        blf_test_support::family!(source family4, order = 4),
        blf_test_support::family!(source family6, order = 6),
        blf_test_support::family!(source family8, order = 8),
    ];
    let adaptive = [
        blf_test_support::adaptive_family!(source adaptive2, order = 2),
        blf_test_support::adaptive_family!(source adaptive4, order = 4),
        blf_test_support::adaptive_family!(source adaptive6, order = 6),
        blf_test_support::adaptive_family!(source adaptive8, order = 8),
        blf_test_support::adaptive_family!(source unmatched4, order = 4, unknowns in f1),
    ];
    let sources = fixed
        .into_iter()
        .map(|s| format!("#[blf_controller]\n{s}"))
        .chain(
            adaptive
                .into_iter()
                .map(|s| format!("#[blf_controller(adapt(a, b))]\n{s}")),
        );
    let mut files = Vec::new();
    for source in sources {
        let file = syn::parse_file(&source).expect("plant");
        let plant = &blf_codegen::plant_modules(&file)[0];
        let c = plant.export_c().expect("exports");
        std::fs::write(out.join(format!("{}.h", plant.name())), c.header).expect("write .h");
        let path = out.join(format!("{}.c", plant.name()));
        std::fs::write(&path, c.source).expect("write .c");
        files.push(path);
    }
    cc::Build::new()
        .files(&files)
        .include(&out)
        .opt_level(3)
        .flag_if_supported("-march=native")
        .warnings(false)
        .compile("blf_exported");
}
