//! Exports the paper's examples, the order-8 family, the arm (module
//! consts, a vanishing input gain; and with `Params`), adaptive laws
//! (example 1 with a load, the DC arm) and the zoo (every elementary
//! function),
//! and all but the family in f32, every law, to C through
//! `blf_codegen::plant_modules(..).export_c()` (src/plants.rs), writes the files
//! to OUT_DIR and compiles them with `-std=c99 -Wall -Wextra -Wpedantic
//! -Werror -O2` (gcc through cc, and clang as well when it is installed).

use std::path::{Path, PathBuf};
use std::process::Command;

include!("src/plants.rs");

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed=src/plants.rs");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let files = export_all(&out);
    let strict = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];
    let mut build = cc::Build::new();
    build
        .files(&files)
        .include(&out)
        .opt_level(2)
        // Not `warnings(false)`: cc 1.14 turns that into `-w`, which silences
        // the strict flags below.
        .warnings(true);
    for flag in strict {
        build.flag(flag);
    }
    build.compile("blf_exported");
    clang(&files, &out, &strict);
}

/// The same files through clang, when there is one.
fn clang(files: &[PathBuf], include: &Path, flags: &[&str]) {
    if Command::new("clang").arg("--version").output().is_err() {
        println!("cargo::warning=clang not found: the exported C was compiled with gcc only");
        return;
    }
    for file in files {
        let status = Command::new("clang")
            .args(flags)
            .args(["-O2", "-fsyntax-only", "-I"])
            .arg(include)
            .arg(file)
            .status()
            .expect("run clang");
        assert!(status.success(), "clang rejects {}", file.display());
    }
}
