//! `blf`: the code `#[blf_controller]` generates for the plant modules of
//! your own source file, printed or exported.
//!
//! ```text
//! blf expand FILE.rs [--module NAME]                 the expanded module(s), formatted, on stdout
//! blf export --lang rust --module NAME --out DIR FILE.rs
//!                                                    DIR/NAME.rs: the module without the proc macro
//! blf export --lang c --module NAME --out DIR FILE.rs
//!                                                    DIR/NAME.h, DIR/NAME.c: the laws in C99
//! ```
//!
//! Errors are printed as `FILE:LINE:COLUMN: message` (the macro's own
//! messages, at the same places), and the exit status is 1; a usage error
//! exits with 2.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
}

/// An error at a place in the user's file.
struct Diagnostic {
    line: usize,
    column: usize,
    message: String,
}

impl Diagnostic {
    fn at(span: proc_macro2::Span, message: impl Into<String>) -> Self {
        let start = span.start();
        Diagnostic {
            line: start.line.max(1),
            column: start.column + 1,
            message: message.into(),
        }
    }

    /// An error about the whole file.
    fn file(message: impl Into<String>) -> Self {
        Diagnostic {
            line: 1,
            column: 1,
            message: message.into(),
        }
    }

    fn from_syn(e: syn::Error) -> Vec<Self> {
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
            file,
        } => (file, export(*lang, file, module, out)),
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

/// Writes `out/NAME.rs`, or `out/NAME.h` and `out/NAME.c`; returns the
/// lines to print (the files written).
fn export(lang: Lang, path: &Path, module: &str, out: &Path) -> Result<String, Vec<Diagnostic>> {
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
    };
    let mut written = String::new();
    for (name, text) in files {
        let target = out.join(name);
        std::fs::create_dir_all(out)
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
