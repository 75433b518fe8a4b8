//! `blf`: the code `#[blf_controller]` generates for the plant modules of
//! your own source file, printed or exported.
//!
//! ```text
//! blf expand FILE.rs [--module NAME]                 the expanded module(s), formatted, on stdout
//! blf export --lang rust --module NAME --out DIR FILE.rs
//!                                                    DIR/NAME.rs: the module without the proc macro
//! blf export --lang c --module NAME --out DIR FILE.rs
//!                                                    DIR/NAME.h, DIR/NAME.c: the laws in C99
//! blf export --lang python --module NAME --out DIR [--runtime PATH] FILE.rs
//!                                                    DIR: a maturin project, `pip install DIR`
//! blf export --lang fmu --module NAME --out DIR [--law LAW] FILE.rs
//!                                                    DIR/NAME.fmu: FMI 2.0 co-simulation
//! ```
//!
//! Errors are printed as `FILE:LINE:COLUMN: message` (the macro's own
//! messages, at the same places), and the exit status is 1; a usage error
//! exits with 2.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod fmu;

use blf_codegen::PlantModule;
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(
    name = "blf",
    version,
    about = "Print or export the barrier-Lyapunov controllers #[blf_controller] generates"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the expanded `#[blf_controller]` modules of FILE, formatted.
    Expand {
        /// The Rust source file holding the plant module(s).
        file: PathBuf,
        /// Only this module (default: every `#[blf_controller]` module of FILE).
        #[arg(long)]
        module: Option<String>,
    },
    /// Write a plant module's generated code as a standalone source file.
    Export {
        /// The language of the exported code.
        #[arg(long, value_enum)]
        lang: Lang,
        /// The `#[blf_controller]` module to export.
        #[arg(long)]
        module: String,
        /// The directory to write to (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// With `--lang python`: the blf-runtime crate directory the project
        /// builds against (default: blf-runtime of this version from crates.io).
        #[arg(long)]
        runtime: Option<PathBuf>,
        /// With `--lang fmu`: the law the FMU runs (`unified`, `sblf`, …;
        /// default: the module's first).
        #[arg(long)]
        law: Option<String>,
        /// The Rust source file holding the plant module.
        file: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Lang {
    /// DIR/NAME.rs: the module's items with the laws expanded, for `mod NAME;`
    /// in a crate that depends on blf-runtime (no proc macro).
    Rust,
    /// DIR/NAME.h and DIR/NAME.c: C99 that needs only <math.h> and <stdint.h>; each law
    /// as NAME_LAW_u and NAME_LAW_control.
    C,
    /// DIR: a maturin project (pyproject.toml, Cargo.toml, src/, NAME.pyi) on PyO3
    /// and NumPy; `pip install DIR`, then `import NAME`: a class per law.
    Python,
    /// DIR/NAME.fmu: one law as an FMI 2.0 co-simulation FMU, with a binary for
    /// this platform (built by the C compiler `cc`, or $CC) and its sources.
    Fmu,
}

/// An error at a place in the user's file.
pub(crate) struct Diagnostic {
    line: usize,
    column: usize,
    message: String,
}

impl Diagnostic {
    pub(crate) fn at(span: proc_macro2::Span, message: impl Into<String>) -> Self {
        let start = span.start();
        Diagnostic {
            line: start.line.max(1),
            column: start.column + 1,
            message: message.into(),
        }
    }

    /// An error about the whole file.
    pub(crate) fn file(message: impl Into<String>) -> Self {
        Diagnostic {
            line: 1,
            column: 1,
            message: message.into(),
        }
    }

    pub(crate) fn from_syn(e: syn::Error) -> Vec<Self> {
        e.into_iter()
            .map(|e| Diagnostic::at(e.span(), e.to_string()))
            .collect()
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (file, result) = match &cli.command {
        Command::Expand { file, module } => (file, expand(file, module.as_deref())),
        Command::Export {
            lang,
            module,
            out,
            runtime,
            law,
            file,
        } => (
            file,
            export(*lang, file, module, out, runtime.as_deref(), law.as_deref()),
        ),
    };
    match result {
        Ok(text) => {
            use std::io::Write;
            // A closed pipe (`blf expand f.rs | head`) is not an error.
            match std::io::stdout().lock().write_all(text.as_bytes()) {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                    eprintln!("blf: cannot write to stdout: {e}");
                    ExitCode::FAILURE
                }
                _ => ExitCode::SUCCESS,
            }
        }
        Err(diagnostics) => {
            for d in diagnostics {
                eprintln!("{}:{}:{}: {}", file.display(), d.line, d.column, d.message);
            }
            ExitCode::FAILURE
        }
    }
}

/// The file's plant modules, or `module` alone.
fn plants(path: &Path, module: Option<&str>) -> Result<Vec<PlantModule>, Vec<Diagnostic>> {
    let source = std::fs::read_to_string(path)
        .map_err(|e| vec![Diagnostic::file(format!("cannot read the file: {e}"))])?;
    let file = syn::parse_file(&source).map_err(Diagnostic::from_syn)?;
    let plants = blf_codegen::plant_modules(&file);
    let Some(name) = module else {
        if plants.is_empty() {
            return Err(vec![Diagnostic::file(
                "no module with #[blf_controller] in this file",
            )]);
        }
        return Ok(plants);
    };
    let named: Vec<&PlantModule> = plants.iter().filter(|p| p.name() == name).collect();
    match named[..] {
        [one] => return Ok(vec![one.clone()]),
        [_, second, ..] => {
            return Err(vec![Diagnostic::at(
                second.span(),
                format!("a second plant module named `{name}`: rename one of them to export it"),
            )]);
        }
        [] => {}
    }
    let found: Vec<&str> = plants.iter().map(PlantModule::name).collect();
    let found = if found.is_empty() {
        "none in this file".to_string()
    } else {
        found.join(", ")
    };
    Err(vec![match find_module(&file.items, name) {
        Some(m) => Diagnostic::at(
            m.ident.span(),
            format!(
                "module `{name}` is not a plant: it has no #[blf_controller] attribute (plant modules: {found})"
            ),
        ),
        None => Diagnostic::file(format!(
            "no module `{name}` in this file (plant modules: {found})"
        )),
    }])
}

/// A module named `name` anywhere in `items`.
fn find_module<'a>(items: &'a [syn::Item], name: &str) -> Option<&'a syn::ItemMod> {
    items.iter().find_map(|item| match item {
        syn::Item::Mod(m) if m.ident == name => Some(m),
        syn::Item::Mod(m) => m
            .content
            .as_ref()
            .and_then(|(_, inner)| find_module(inner, name)),
        _ => None,
    })
}

/// Expands each module; reports the errors of all of them.
fn expand(path: &Path, module: Option<&str>) -> Result<String, Vec<Diagnostic>> {
    let mut items = Vec::new();
    let mut errors = Vec::new();
    for plant in plants(path, module)? {
        match plant.expand() {
            Ok(m) => items.push(syn::Item::Mod(m)),
            Err(e) => errors.extend(Diagnostic::from_syn(e)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    Ok(prettyplease::unparse(&syn::File {
        shebang: None,
        frontmatter: None,
        attrs: Vec::new(),
        items,
    }))
}

/// The source path for an exported file's header: a relative path as given;
/// an absolute one relative to the working directory when it is inside it,
/// else the file's name alone, so that no header carries one machine's
/// directories.
fn shown_path(path: &Path) -> PathBuf {
    if path.is_relative() {
        return path.to_path_buf();
    }
    let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    std::env::current_dir()
        .and_then(|cwd| cwd.canonicalize())
        .ok()
        .and_then(|cwd| canonical.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .or_else(|| path.file_name().map(PathBuf::from))
        .unwrap_or_else(|| path.to_path_buf())
}

/// Writes `out/NAME.rs`, `out/NAME.h` and `out/NAME.c`, or the Python
/// project; returns the lines to print (the files written).
fn export(
    lang: Lang,
    path: &Path,
    module: &str,
    out: &Path,
    runtime: Option<&Path>,
    law: Option<&str>,
) -> Result<String, Vec<Diagnostic>> {
    if runtime.is_some() && !matches!(lang, Lang::Python) {
        return Err(vec![Diagnostic::file(
            "--runtime is for --lang python: the other exports name no dependency",
        )]);
    }
    if law.is_some() && !matches!(lang, Lang::Fmu) {
        return Err(vec![Diagnostic::file(
            "--law is for --lang fmu: the other exports write every law",
        )]);
    }
    let plant = plants(path, Some(module))?.remove(0);
    let version = env!("CARGO_PKG_VERSION");
    let origin = format!(
        "from {} (module `{module}`) with blf {version}",
        shown_path(path).display()
    );
    let files: Vec<(String, String)> = match lang {
        Lang::Rust => {
            let file = plant.standalone().map_err(Diagnostic::from_syn)?;
            let text = format!(
                "// Generated by `blf export --lang rust` {origin}.\n\
                 // Do not edit: change the plant and export again. The laws call blf-runtime's\n\
                 // `__private` helpers, which only blf-runtime {version} is guaranteed to have.\n\n{}",
                prettyplease::unparse(&file)
            );
            vec![(format!("{module}.rs"), text)]
        }
        Lang::C => {
            let c = plant.export_c().map_err(Diagnostic::from_syn)?;
            let banner = format!(
                "/* Generated by `blf export --lang c` {origin}.\n   Do not edit: change the plant and export again. C99, needs only <math.h> and <stdint.h>. */\n\n"
            );
            vec![
                (format!("{module}.h"), format!("{banner}{}", c.header)),
                (format!("{module}.c"), format!("{banner}{}", c.source)),
            ]
        }
        Lang::Python => python_project(&plant, module, &origin, runtime)?,
        Lang::Fmu => {
            let fmu = fmu::build(&plant, module, &origin, law, out)?;
            return Ok(format!("{}\n", fmu.display()));
        }
    };
    let mut written = String::new();
    for (name, text) in files {
        let target = out.join(name);
        std::fs::create_dir_all(target.parent().unwrap_or(out))
            .and_then(|()| std::fs::write(&target, text))
            .map_err(|e| {
                vec![Diagnostic::file(format!(
                    "cannot write {}: {e}",
                    target.display()
                ))]
            })?;
        written += &format!("{}\n", target.display());
    }
    Ok(written)
}

/// The files of a maturin project for `plant`: the standalone module, its
/// PyO3 classes, the stubs and the two manifests.
fn python_project(
    plant: &PlantModule,
    module: &str,
    origin: &str,
    runtime: Option<&Path>,
) -> Result<Vec<(String, String)>, Vec<Diagnostic>> {
    let py = plant.export_python().map_err(Diagnostic::from_syn)?;
    let version = env!("CARGO_PKG_VERSION");
    let runtime = match runtime {
        None => format!("version = \"={version}\""),
        Some(dir) => {
            let dir = dir.canonicalize().map_err(|e| {
                vec![Diagnostic::file(format!(
                    "--runtime {}: {e}",
                    dir.display()
                ))]
            })?;
            if !dir.join("Cargo.toml").is_file() {
                return Err(vec![Diagnostic::file(format!(
                    "--runtime {}: no Cargo.toml there; give the blf-runtime crate's directory",
                    dir.display()
                ))]);
            }
            // TOML's basic strings escape like Rust's Debug of a str.
            format!("path = {:?}", dir.display().to_string())
        }
    };
    let rust_banner = format!(
        "// Generated by `blf export --lang python` {origin}.\n\
         // Do not edit: change the plant and export again.\n\n"
    );
    let toml_banner = format!(
        "# Generated by `blf export --lang python` {origin}.\n\
         # Do not edit: change the plant and export again.\n"
    );
    let cargo = format!(
        "{toml_banner}\n[package]\nname = \"{module}\"\nversion = \"{version}\"\nedition = \"2024\"\npublish = false\n\n\
         [lib]\nname = \"{module}\"\ncrate-type = [\"cdylib\"]\n\n\
         [dependencies]\n\
         # The laws need only blf-runtime's core (no simulator, plots or proc macro).\n\
         blf-runtime = {{ {runtime}, default-features = false, features = [\"std\"] }}\n\
         numpy = \"0.30\"\n\
         # abi3: one wheel for every CPython from 3.9 on.\n\
         pyo3 = {{ version = \"0.30\", features = [\"extension-module\", \"abi3-py39\"] }}\n\n\
         # A project of its own, also inside another workspace.\n[workspace]\n"
    );
    let pyproject = format!(
        "{toml_banner}\n[build-system]\nrequires = [\"maturin>=1.5,<2\"]\nbuild-backend = \"maturin\"\n\n\
         [project]\nname = \"{module}\"\nversion = \"{version}\"\n\
         description = \"The barrier-Lyapunov laws of the plant module `{module}`\"\n\
         requires-python = \">=3.9\"\ndependencies = [\"numpy>=1.16\"]\n"
    );
    let lib = format!(
        "{rust_banner}//! The Python module `{module}`: a class per law of the plant module `{module}`.\n\n\
         mod {module};\n\n\
         #[::pyo3::pymodule]\n#[pyo3(name = \"{module}\")]\n\
         fn python_module(m: &::pyo3::Bound<'_, ::pyo3::types::PyModule>) -> ::pyo3::PyResult<()> {{\n    \
         {module}::python::register(m)\n}}\n"
    );
    Ok(vec![
        ("Cargo.toml".into(), cargo),
        ("pyproject.toml".into(), pyproject),
        (format!("{module}.pyi"), py.stub),
        ("src/lib.rs".into(), lib),
        (
            format!("src/{module}.rs"),
            format!("{rust_banner}{}", prettyplease::unparse(&py.module)),
        ),
        (
            format!("src/{module}/python.rs"),
            format!("{rust_banner}{}", prettyplease::unparse(&py.classes)),
        ),
    ])
}
