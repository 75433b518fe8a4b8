//! The compiler behind `#[blf_controller]`: a strict-feedback plant module
//! in, the same module with a closed-form barrier-Lyapunov backstepping law
//! appended out. A plain library (proc_macro2 tokens in and out) so that it
//! can be tested, benchmarked and reused to emit source files.
//!
//! The public API is [`compile`] (the laws and their costs), [`try_expand`]
//! (the module or the errors), [`expand`] (what the attribute emits) and
//! the export API, [`plant_modules`] of a source file and their
//! [`PlantModule::expand`], [`PlantModule::standalone`] and
//! [`PlantModule::export_c`] and [`PlantModule::export_python`] (what `blf
//! expand` and `blf export` print; a build script can call them too).
//! Inside, one private module a stage, each handing its result forward:
//! `attr` and `parse` (syn → classified items), `check` (strict-feedback
//! form, signatures, the attribute against the module, every rule with its
//! span), `lower` (bodies → `ir`, a hash-consed expression graph), `valid`
//! (the rules on the lowered plant: adaptive laws' linearity), `diff`
//! (∂/∂v and the Lie derivative), `design` (backstepping), `plan` (each law
//! function's roots, checks and outputs, decided once) and the `backend`s
//! that render it: `backend::rust` (what the attribute emits, through
//! `emit`'s schedule), `backend::c` and `backend::python` (PyO3 classes
//! around the Rust laws). Each phase collects all its errors
//! before the next one runs; ARCHITECTURE.md has the map.
//!
//! ```
//! let plant = quote::quote! {
//!     mod ex1 {
//!         fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
//!         fn g1(_x1: f64) -> f64 { 1.0 }
//!         fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
//!         fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
//!     }
//! };
//! let out = blf_codegen::try_expand(Default::default(), plant).unwrap();
//! assert!(out.to_string().contains("pub struct Unified"));
//!
//! let bad = quote::quote! { mod m { fn f1(x1: f64) -> f64 { x1.abs() } fn g1(x1: f64) -> f64 { 1.0 } } };
//! let err = blf_codegen::try_expand(Default::default(), bad).unwrap_err();
//! assert!(err.to_string().contains("`abs` is not smooth"));
//! ```

mod attr;
mod backend;
mod check;
mod design;
mod diff;
mod emit;
mod errors;
mod export;
mod ir;
mod lower;
mod names;
mod parse;
mod plan;
mod portable;
#[cfg(test)]
mod random_plants;
mod valid;

use proc_macro2::TokenStream;
use quote::quote;

pub use backend::c::CFiles;
pub use emit::Cost;
pub use export::{FmuFiles, PlantModule, PythonFiles, plant_modules};

/// A compiled plant: the generated module and what each law costs.
///
/// ```
/// let plant = quote::quote! {
///     mod ex2 {
///         fn f1(x1: f64) -> f64 { x1 * x1 * (1.0 - x1) }
///         fn g1(_x1: f64) -> f64 { 1.0 }
///         fn f2(_x1: f64, _x2: f64) -> f64 { 0.0 }
///         fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
///     }
/// };
/// let attr = quote::quote!(laws(unified, tee2009(p = 2)));
/// let compiled = blf_codegen::compile(attr, plant).unwrap();
/// assert_eq!(compiled.order(), 2);
/// let names: Vec<&str> = compiled.laws().map(|(name, _)| name).collect();
/// assert_eq!(names, ["Unified", "Tee2009"]);
/// // The module's `COST` is the unified law's.
/// assert_eq!(compiled.cost(), compiled.laws().next().unwrap().1);
/// assert!(compiled.tokens().to_string().contains("pub struct Tee2009"));
/// ```
pub struct Compiled {
    order: usize,
    graph: ir::Graph,
    /// The laws in the attribute's order, with the cost of each `control`.
    laws: Vec<(attr::LawKind, design::Law, Cost)>,
    /// Which of `laws` the module's `COST` is: the unified law if generated,
    /// else the first.
    main: usize,
    tokens: TokenStream,
}

impl Compiled {
    /// The plant's order n.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The expanded module: the plant as written plus the generated items.
    pub fn tokens(&self) -> &TokenStream {
        &self.tokens
    }

    /// The expanded module, by value.
    pub fn into_tokens(self) -> TokenStream {
        self.tokens
    }

    /// The cost of the main law's `control` (the module's `COST`): the
    /// unified law if generated, else the first.
    pub fn cost(&self) -> Cost {
        self.laws[self.main].2
    }

    /// Each generated law in the attribute's order: its struct's name
    /// (`"Unified"`, `"Tee2009"`, …) and the cost of its `control`.
    pub fn laws(&self) -> impl Iterator<Item = (&'static str, Cost)> + '_ {
        self.laws.iter().map(|(k, _, c)| (k.struct_name(), *c))
    }

    /// The number of distinct nodes of the expression graph all laws share.
    pub fn nodes(&self) -> usize {
        self.graph.len()
    }

    /// The nodes of the main law.
    #[cfg(test)]
    pub(crate) fn law(&self) -> &design::Law {
        &self.laws[self.main].1
    }
}

/// Runs every stage; returns the designed laws and the expanded module.
///
/// Attribute and module errors are reported together; each later stage
/// reports every error it finds before the pipeline stops.
pub fn compile(attr: TokenStream, item: TokenStream) -> syn::Result<Compiled> {
    designed(attr, item, |d| {
        let const_names: Vec<proc_macro2::Ident> =
            d.consts.iter().map(|c| c.ident.clone()).collect();
        let params: Option<Vec<proc_macro2::Ident>> =
            d.model.params.as_ref().map(|p| p.fields.clone());
        let fn_entry =
            |f: &check::CheckedFn<'_>| (f.item.sig.ident.clone(), f.plant_params.is_some());
        let rust = backend::rust::Module {
            order: d.model.order,
            scalar: d.scalar,
            graph: d.graph,
            laws: &d.laws,
            consts: &const_names,
            params: params.as_deref(),
            f_fns: d.model.f.iter().map(fn_entry).collect(),
            g_fns: d.model.g.iter().map(fn_entry).collect(),
        };
        let (items, costs) = backend::rust::generated_items(&rust);
        let mut module = d.ast.module.clone();
        if let Some((_, content)) = &mut module.content {
            for k in d.ast.plant_fn_items() {
                if let syn::Item::Fn(f) = &mut content[k] {
                    portable::rewrite(f, d.scalar);
                }
            }
            if let Some(syn::Item::Struct(s)) = d.ast.params_index().map(|k| &mut content[k])
                && params.is_some()
            {
                backend::rust::derive_for_params(s);
            }
        }
        let tokens = backend::rust::module_with(&module, items);
        let laws: Vec<(attr::LawKind, design::Law, Cost)> = d
            .laws
            .into_iter()
            .zip(costs)
            .map(|((k, l), c)| (k, l, c))
            .collect();
        // The module's `COST` and this summary: the unified law if generated, else the first.
        let main = laws
            .iter()
            .position(|(k, _, _)| matches!(k, attr::LawKind::Unified(_)))
            .unwrap_or(0);
        Ok(Compiled {
            order: d.model.order,
            graph: std::mem::take(d.graph),
            laws,
            main,
            tokens,
        })
    })
}

/// What every output is built from: the module as parsed and checked, and
/// its laws designed on one graph.
struct Design<'a> {
    scalar: attr::Scalar,
    ast: &'a parse::PlantAst,
    model: &'a check::Model<'a>,
    consts: &'a [parse::ModuleConst<'a>],
    graph: &'a mut ir::Graph,
    laws: Vec<(attr::LawKind, design::Law)>,
}

/// The front end and the design, then `then` (the Rust expansion or the C
/// export). Each phase reports every error it finds; a phase runs only on
/// what the one before accepted:
///
/// 1. `attr` and `parse`: the attribute and the module (independent, so
///    both are reported);
/// 2. `check`: the syntax rules, and the attribute against the module;
/// 3. `lower`: the bodies as IR;
/// 4. `valid`: the rules on the lowered plant;
/// 5. `design`: every law, on one graph.
fn designed<R>(
    attr: TokenStream,
    item: TokenStream,
    then: impl FnOnce(Design<'_>) -> syn::Result<R>,
) -> syn::Result<R> {
    let (args, ast) = match (attr::parse(attr), parse::parse(item)) {
        (Ok(a), Ok(m)) => (a, m),
        (Err(mut e), Err(e2)) => {
            e.combine(e2);
            return Err(e);
        }
        (Err(e), _) | (_, Err(e)) => return Err(e),
    };
    let model = check::check(&ast, &args)?;
    let consts = ast.consts();
    let mut plant = lower::lower(&model, &consts, args.scalar)?;
    valid::validate(&model, &mut plant)?;
    let lower::LoweredPlant { mut graph, f, g } = plant;
    let unknowns = model.params.as_ref().map_or(0, |p| p.unknowns().len());
    let mut lie = design::Lie::new(&mut graph, &f, &g);
    let barriers = args.barrier_steps();
    let laws: Vec<(attr::LawKind, design::Law)> = args
        .laws
        .iter()
        .map(|&kind| {
            let law = design::backstep(
                &mut graph,
                &mut lie,
                kind,
                (&f, &g),
                (&barriers, args.time_varying.is_some()),
                unknowns,
            );
            (kind, law)
        })
        .collect();
    let scalar = args.scalar;
    then(Design {
        scalar,
        ast: &ast,
        model: &model,
        consts: &consts,
        graph: &mut graph,
        laws,
    })
}

/// The C99 export of a plant module (see [`PlantModule::export_c`]).
fn export_c(attr: TokenStream, item: TokenStream, name: &str) -> syn::Result<CFiles> {
    designed(attr, item, |d| {
        let consts: Vec<(String, &proc_macro2::Ident, Option<&syn::Expr>)> = d
            .consts
            .iter()
            .map(|c| {
                let scalar = c.ty.as_deref() == Some(d.scalar.name());
                // `r#MGL` is `MGL` in C.
                let name = syn::ext::IdentExt::unraw(c.ident).to_string();
                (name, c.ident, scalar.then_some(c.expr))
            })
            .collect();
        backend::c::CPlan {
            name,
            order: d.model.order,
            scalar: d.scalar,
            graph: d.graph,
            laws: &d.laws,
            consts: &consts,
            params: d.model.params.as_ref().map(|p| p.fields.as_slice()),
            unknowns: d.model.params.as_ref().map_or(0, |p| p.unknowns().len()),
        }
        .files(&d.ast.module)
    })
}

/// The Python classes of a plant module (see [`PlantModule::export_python`]).
fn export_python(
    attr: TokenStream,
    item: TokenStream,
    name: &str,
) -> syn::Result<(syn::File, String)> {
    designed(attr, item, |d| {
        let files = backend::python::PyPlan {
            name,
            order: d.model.order,
            scalar: d.scalar,
            laws: &d.laws,
            params: d.model.params.as_ref().map(|p| p.fields.as_slice()),
            unknowns: d.model.params.as_ref().map_or(0, |p| p.unknowns().len()),
        }
        .files(&d.ast.module)?;
        Ok((files.classes, files.stub))
    })
}

/// The FMU sources of one law of a plant module (see [`PlantModule::export_fmu`]).
fn export_fmu(
    attr: TokenStream,
    item: TokenStream,
    name: &str,
    law: Option<&str>,
) -> syn::Result<(String, String)> {
    designed(attr, item, |d| {
        let found = match law {
            None => d.laws.first(),
            Some(wanted) => d
                .laws
                .iter()
                .find(|(kind, _)| kind.struct_name().eq_ignore_ascii_case(wanted)),
        };
        let Some((kind, law)) = found else {
            let names: Vec<String> = d
                .laws
                .iter()
                .map(|(k, _)| backend::c::law_name(*k))
                .collect();
            return Err(syn::Error::new_spanned(
                &d.ast.module.ident,
                format!(
                    "the module has no law `{}`: its laws are {}",
                    law.unwrap_or_default(),
                    names.join(", ")
                ),
            ));
        };
        let files = backend::fmu::FmuPlan {
            name,
            order: d.model.order,
            scalar: d.scalar,
            kind: *kind,
            law,
            params: d.model.params.as_ref().map(|p| p.fields.as_slice()),
            unknowns: d.model.params.as_ref().map_or(0, |p| p.unknowns().len()),
            version: env!("CARGO_PKG_VERSION"),
        }
        .files()?;
        Ok((files.model_description, files.wrapper))
    })
}

/// The expanded module, or every error found.
///
/// ```
/// let plant = quote::quote! {
///     mod m {
///         fn f1(x1: f64) -> f64 { -x1 }
///         fn g1(_x1: f64) -> f64 { 1.0 }
///         fn f3(x1: f64) -> f64 { x1 }
///     }
/// };
/// let err = blf_codegen::try_expand(quote::quote!(laws(sblf)), plant).unwrap_err();
/// assert!(err.to_string().contains("f3"));
/// ```
pub fn try_expand(attr: TokenStream, item: TokenStream) -> syn::Result<TokenStream> {
    compile(attr, item).map(Compiled::into_tokens)
}

/// The attribute's expansion: the module with its law, or the errors as
/// `compile_error!`s next to the unchanged module (so that the user's own
/// code still type-checks and the errors are not buried under follow-ups).
///
/// ```
/// let plant = quote::quote! {
///     mod m {
///         fn f1(x1: f64) -> f64 { x1.abs() }
///         fn g1(_x1: f64) -> f64 { 1.0 }
///     }
/// };
/// let out = blf_codegen::expand(Default::default(), plant).to_string();
/// assert!(out.starts_with(":: core :: compile_error !"));
/// assert!(out.contains("mod m"));
/// ```
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match try_expand(attr, item.clone()) {
        Ok(tokens) => tokens,
        Err(e) => {
            let errors = e.into_compile_error();
            let item = with_float_literals(item);
            quote!(#errors #item)
        }
    }
}

/// The module as written, with the integer literals of its function bodies
/// (reported by the macro with their fix, `2` → `2.0`) written as floats,
/// so that rustc does not follow each with an error listing every type
/// that can be multiplied. `powi` exponents stay integers.
fn with_float_literals(item: TokenStream) -> TokenStream {
    use syn::visit_mut::VisitMut;
    struct Floats;
    impl VisitMut for Floats {
        fn visit_expr_call_mut(&mut self, call: &mut syn::ExprCall) {
            // `f64::powi(x, 2)`: the exponent stays an integer.
            let powi = matches!(&*call.func, syn::Expr::Path(p) if p.path.segments.last().is_some_and(|s| s.ident == "powi"));
            self.visit_expr_mut(&mut call.func);
            for (k, arg) in call.args.iter_mut().enumerate() {
                if !(powi && k == 1) {
                    self.visit_expr_mut(arg);
                }
            }
        }
        fn visit_expr_method_call_mut(&mut self, call: &mut syn::ExprMethodCall) {
            self.visit_expr_mut(&mut call.receiver);
            if call.method != "powi" {
                for arg in &mut call.args {
                    self.visit_expr_mut(arg);
                }
            }
        }
        fn visit_lit_mut(&mut self, lit: &mut syn::Lit) {
            if let syn::Lit::Int(i) = lit
                && i.suffix().is_empty()
            {
                let float = format!("{}.0", i.base10_digits());
                *lit = syn::Lit::Float(syn::LitFloat::new(&float, i.span()));
            }
        }
    }
    let Ok(mut module) = syn::parse2::<syn::ItemMod>(item.clone()) else {
        return item;
    };
    let float = |ty: &syn::Type| matches!(ty, syn::Type::Path(p) if p.path.is_ident("f64") || p.path.is_ident("f32"));
    for it in module.content.iter_mut().flat_map(|(_, items)| items) {
        // Only bodies that compute a float: `-> i32 { 1 }` stays as it is.
        if let syn::Item::Fn(f) = it
            && matches!(&f.sig.output, syn::ReturnType::Type(_, ty) if float(ty))
        {
            Floats.visit_block_mut(&mut f.block);
        }
    }
    quote!(#module)
}
