//! The compiler behind `#[blf_controller]`: a strict-feedback plant module
//! in, the same module with a closed-form barrier-Lyapunov backstepping law
//! appended out. A plain library (proc_macro2 tokens in and out) so that it
//! can be tested, benchmarked and reused to emit source files.
//!
//! Stages, one module each: [`attr`] and [`parse`] (syn → items), [`check`]
//! (strict-feedback form, signatures), [`lower`] (bodies → [`expr`] IR),
//! [`diff`] (∂/∂v and the Lie derivative), [`design`] (backstepping),
//! [`emit`] and [`expand`] (straight-line Rust). Each phase collects all its
//! errors before the next one runs.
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

pub mod attr;
pub mod check;
pub mod design;
pub mod diff;
pub mod emit;
mod errors;
pub mod expand;
pub mod expr;
pub mod lower;
pub mod parse;

use proc_macro2::TokenStream;
use quote::quote;

pub use emit::Cost;

/// A compiled plant: the IR graph, the law's nodes and the generated code.
pub struct Compiled {
    pub order: usize,
    pub graph: expr::Graph,
    pub law: design::Law,
    pub cost: Cost,
    pub tokens: TokenStream,
}

/// Runs every stage; returns the designed law and the expanded module.
pub fn compile(attr: TokenStream, item: TokenStream) -> syn::Result<Compiled> {
    // Attribute and module errors are independent: report both.
    let args = attr::parse(attr);
    let ast = parse::parse(item);
    let (args, ast) = match (args, ast) {
        (Ok(a), Ok(m)) => (a, m),
        (Err(mut e), Err(e2)) => {
            e.combine(e2);
            return Err(e);
        }
        (Err(e), _) | (_, Err(e)) => return Err(e),
    };
    // `unified` is the only law so far (and the default).
    debug_assert_eq!(args.laws, [attr::Law::Unified]);
    let model = check::check(&ast)?;
    let consts = ast.consts();
    let mut graph = expr::Graph::new();
    let (f, g) = lower::lower(&model, &consts, &mut graph)?;
    let law = design::unified(&mut graph, &f, &g);
    let const_names: Vec<proc_macro2::Ident> = consts.iter().map(|c| c.ident.clone()).collect();
    let plan = expand::Plan {
        order: model.order,
        graph: &graph,
        law: &law,
        consts: &const_names,
        f_fns: model.f.iter().map(|f| f.item.sig.ident.clone()).collect(),
        g_fns: model.g.iter().map(|g| g.item.sig.ident.clone()).collect(),
    };
    let (items, cost) = expand::generated_items(&plan);
    let tokens = expand::module_with(&ast.module, items)?;
    let order = model.order;
    Ok(Compiled {
        order,
        graph,
        law,
        cost,
        tokens,
    })
}

/// The expanded module, or every error found.
pub fn try_expand(attr: TokenStream, item: TokenStream) -> syn::Result<TokenStream> {
    compile(attr, item).map(|c| c.tokens)
}

/// The attribute's expansion: the module with its law, or the errors as
/// `compile_error!`s next to the unchanged module (so that the user's own
/// code still type-checks and the errors are not buried under follow-ups).
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match try_expand(attr, item.clone()) {
        Ok(tokens) => tokens,
        Err(e) => {
            let errors = e.into_compile_error();
            quote!(#errors #item)
        }
    }
}
