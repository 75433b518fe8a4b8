//! Export: the `#[blf_controller]` modules of a Rust source file, expanded
//! to plain Rust without the proc macro, for `blf expand`, `blf export` and
//! build scripts.

use proc_macro2::{Span, TokenStream};

/// A module of a source file that carries `#[blf_controller]` (written
/// `blf_controller`, `blf_runtime::blf_controller` or any other path ending
/// in that name).
///
/// ```
/// let file = syn::parse_file(r#"
///     use blf_runtime::prelude::*;
///
///     #[blf_controller(laws(unified, sblf))]
///     pub mod ex1 {
///         pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
///         pub fn g1(_x1: f64) -> f64 { 1.0 }
///     }
///     mod other {}
/// "#).unwrap();
/// let plants = blf_codegen::plant_modules(&file);
/// assert_eq!(plants.len(), 1);
/// assert_eq!(plants[0].name(), "ex1");
///
/// // The module as the macro expands it, without the attribute.
/// let module = plants[0].expand().unwrap();
/// assert!(module.attrs.is_empty());
/// let code = quote::quote!(#module).to_string();
/// assert!(code.contains("pub struct Sblf"));
///
/// // The same items as a file of their own, for `mod ex1;`.
/// let file = plants[0].standalone().unwrap();
/// assert!(file.items.iter().any(|i| matches!(i, syn::Item::Struct(s) if s.ident == "Unified")));
/// ```
#[derive(Clone)]
pub struct PlantModule {
    name: String,
    span: Span,
    /// The attribute's arguments: `laws(...)`, `scalar = ...`.
    args: TokenStream,
    /// The module without the attribute.
    module: syn::ItemMod,
}

impl PlantModule {
    /// The module's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The span of the module's name (its position in the file when the
    /// tokens were parsed with `proc-macro2`'s `span-locations`).
    pub fn span(&self) -> Span {
        self.span
    }

    /// The expanded module: the plant as written plus the generated items,
    /// with the other attributes of the module kept; or every error the
    /// macro would report, with their spans.
    pub fn expand(&self) -> syn::Result<syn::ItemMod> {
        let item = &self.module;
        let tokens = crate::try_expand(self.args.clone(), quote::quote!(#item))?;
        syn::parse2(tokens)
    }

    /// The laws as C99: `NAME.h` and `NAME.c` for a module `NAME`, needing
    /// only `<math.h>` and `<stdint.h>` (see [`CFiles`](crate::CFiles)); or the macro's
    /// errors. The module's consts become locals of each function, folded
    /// in f64 the way the compiler folds the bodies (for an f32 plant a
    /// folded const may differ from rustc's f32 evaluation by an ulp).
    ///
    /// ```
    /// let file = syn::parse_file(r#"
    ///     #[blf_controller(laws(unified, tee2009(p = 2)))]
    ///     mod ex1 {
    ///         fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
    ///         fn g1(_x1: f64) -> f64 { 1.0 }
    ///         fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
    ///         fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
    ///     }
    /// "#).unwrap();
    /// let c = blf_codegen::plant_modules(&file)[0].export_c().unwrap();
    /// assert!(c.header.contains("int ex1_tee2009_control(const double kappa[2], double ka, double kb,"));
    /// assert!(c.source.starts_with("#include \"ex1.h\""));
    /// ```
    pub fn export_c(&self) -> syn::Result<crate::CFiles> {
        let item = &self.module;
        crate::export_c(self.args.clone(), quote::quote!(#item), &self.name)
    }

    /// The laws as a Python extension's Rust sources: the standalone module
    /// (`src/NAME.rs`) with a child module `python` (`src/NAME/python.rs`)
    /// holding a PyO3 class per law, and the type stubs (`NAME.pyi`); or the
    /// macro's errors, or a module name Python cannot import. `blf export
    /// --lang python` adds the maturin project around them.
    ///
    /// ```
    /// let file = syn::parse_file(r#"
    ///     #[blf_controller(laws(unified, sblf))]
    ///     mod ex1 {
    ///         fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
    ///         fn g1(_x1: f64) -> f64 { 1.0 }
    ///     }
    /// "#).unwrap();
    /// let py = blf_codegen::plant_modules(&file)[0].export_python().unwrap();
    /// let classes = &py.classes;
    /// let code = quote::quote!(#classes).to_string();
    /// assert!(code.contains("pyclass (name = \"Sblf\""));
    /// assert!(py.stub.contains("class Unified:"));
    /// ```
    pub fn export_python(&self) -> syn::Result<PythonFiles> {
        let item = &self.module;
        let (classes, stub) =
            crate::export_python(self.args.clone(), quote::quote!(#item), &self.name)?;
        let mut module = self.standalone()?;
        // A child module sees the plant's private items.
        module.items.push(syn::parse_quote! {
            /// The Python classes of the laws (`blf export --lang python`).
            pub(crate) mod python;
        });
        Ok(PythonFiles {
            module,
            classes,
            stub,
        })
    }

    /// One law (`law`, lowercase like `unified`; the module's first law when
    /// `None`) as the sources of an FMI 2.0 co-simulation FMU: the C export,
    /// `modelDescription.xml` and the wrapper `fmu.c`; or the macro's
    /// errors, a law the module does not generate, or a `Params` field
    /// named like a variable of the FMU. `blf export --lang fmu` compiles
    /// and zips them.
    ///
    /// ```
    /// let file = syn::parse_file(r#"
    ///     #[blf_controller(laws(unified, sblf))]
    ///     mod ex1 {
    ///         fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
    ///         fn g1(_x1: f64) -> f64 { 1.0 }
    ///     }
    /// "#).unwrap();
    /// let fmu = blf_codegen::plant_modules(&file)[0].export_fmu(Some("sblf")).unwrap();
    /// assert!(fmu.model_description.contains("modelIdentifier=\"ex1\""));
    /// assert!(fmu.wrapper.contains("ex1_sblf_control("));
    /// assert!(fmu.c.header.contains("int ex1_sblf_u("));
    /// ```
    pub fn export_fmu(&self, law: Option<&str>) -> syn::Result<FmuFiles> {
        let item = &self.module;
        let (model_description, wrapper) =
            crate::export_fmu(self.args.clone(), quote::quote!(#item), &self.name, law)?;
        Ok(FmuFiles {
            model_description,
            wrapper,
            c: self.export_c()?,
        })
    }

    /// The expanded module's items as a file of their own (for `mod NAME;`):
    /// the module's attributes become inner attributes, formatting hints
    /// (`#[rustfmt::…]`) are dropped.
    pub fn standalone(&self) -> syn::Result<syn::File> {
        let module = self.expand()?;
        let attrs = module
            .attrs
            .into_iter()
            .filter(|a| {
                a.path()
                    .segments
                    .first()
                    .is_none_or(|s| s.ident != "rustfmt")
            })
            .map(|mut a| {
                a.style = syn::AttrStyle::Inner(Default::default());
                a
            })
            .collect();
        let mut attrs: Vec<syn::Attribute> = attrs;
        // Its crate calls part of a law's API (`u` but not `control`, one
        // law of several): the rest is not dead code to fix.
        attrs.push(syn::parse_quote!(#![allow(dead_code)]));
        let items = module.content.map(|(_, items)| items).unwrap_or_default();
        Ok(syn::File {
            shebang: None,
            frontmatter: None,
            attrs,
            items,
        })
    }
}

/// The sources of an FMU (see [`PlantModule::export_fmu`]).
#[derive(Clone, Debug)]
pub struct FmuFiles {
    /// `modelDescription.xml`: FMI 2.0, co-simulation.
    pub model_description: String,
    /// `sources/fmu.c`: the FMI functions around the law's C.
    pub wrapper: String,
    /// `sources/NAME.h` and `sources/NAME.c`: the module's C export.
    pub c: crate::CFiles,
}

/// The Rust sources of a Python export (see [`PlantModule::export_python`]).
#[derive(Clone, Debug)]
pub struct PythonFiles {
    /// `src/NAME.rs`: the standalone module, declaring `mod python;`.
    pub module: syn::File,
    /// `src/NAME/python.rs`: a PyO3 class per law and the `register`
    /// function that adds them to a Python module.
    pub classes: syn::File,
    /// `NAME.pyi`: the type stubs of the module.
    pub stub: String,
}

/// Every module of `file` carrying `#[blf_controller]`, in source order,
/// including modules nested in inline modules.
pub fn plant_modules(file: &syn::File) -> Vec<PlantModule> {
    let mut out = Vec::new();
    collect(&file.items, &mut out);
    out
}

fn collect(items: &[syn::Item], out: &mut Vec<PlantModule>) {
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        let is_ours = |a: &syn::Attribute| {
            a.path()
                .segments
                .last()
                .is_some_and(|s| s.ident == "blf_controller")
        };
        match m.attrs.iter().position(is_ours) {
            Some(k) => {
                let args = match &m.attrs[k].meta {
                    syn::Meta::List(list) => list.tokens.clone(),
                    _ => TokenStream::new(),
                };
                let mut module = m.clone();
                module.attrs.remove(k);
                out.push(PlantModule {
                    // `mod r#type` is `type` in file and C names.
                    name: syn::ext::IdentExt::unraw(&m.ident).to_string(),
                    span: m.ident.span(),
                    args,
                    module,
                });
            }
            None => {
                if let Some((_, inner)) = &m.content {
                    collect(inner, out);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = r#"
        //! A crate.
        mod outer {
            /// The arm.
            #[::blf_runtime::blf_controller(laws(tan), scalar = f32)]
            #[allow(clippy::all)]
            #[rustfmt::skip]
            pub mod arm {
                pub fn f1(x1: f32) -> f32 { x1.sin() }
                pub fn g1(_x1: f32) -> f32 { 2.0 }
            }
        }
        #[blf_controller]
        mod plain {
            fn f1(x1: f64) -> f64 { x1 }
            fn g1(_x1: f64) -> f64 { 1.0 }
        }
        #[blf_controller]
        mod broken {
            fn f1(x1: f64) -> f64 { x1.abs() }
            fn g1(_x1: f64) -> f64 { 1.0 }
        }
    "#;

    #[test]
    fn finds_every_annotated_module_in_order() {
        let file = syn::parse_file(SOURCE).unwrap();
        let names: Vec<_> = plant_modules(&file)
            .iter()
            .map(|p| p.name().to_string())
            .collect();
        assert_eq!(names, ["arm", "plain", "broken"]);
    }

    #[test]
    fn expands_with_the_attribute_arguments() {
        let file = syn::parse_file(SOURCE).unwrap();
        let plants = plant_modules(&file);
        let arm = plants[0].expand().unwrap();
        let code = quote::quote!(#arm).to_string();
        assert!(code.contains("pub struct Tan"), "{code}");
        assert!(!code.contains("pub struct Unified"), "{code}");
        assert!(code.contains("f32"), "{code}");
        assert!(!code.contains("blf_controller"), "{code}");
        let plain = plants[1].expand().unwrap();
        let plain = quote::quote!(#plain).to_string();
        assert!(plain.contains("pub struct Unified"));
        let err = plants[2].expand().unwrap_err().to_string();
        assert!(err.contains("`abs` is not smooth"), "{err}");
    }

    #[test]
    fn standalone_turns_module_attributes_inner() {
        let file = syn::parse_file(SOURCE).unwrap();
        let arm = plant_modules(&file)[0].standalone().unwrap();
        let inner: Vec<String> = arm
            .attrs
            .iter()
            .map(|a| {
                assert!(matches!(a.style, syn::AttrStyle::Inner(_)));
                a.path().segments.last().unwrap().ident.to_string()
            })
            .collect();
        // The module's own, then the exported file's `allow(dead_code)`.
        assert_eq!(inner, ["doc", "allow", "allow"]);
        let last = arm.attrs.last().map(|a| quote::quote!(#a).to_string());
        assert_eq!(last.as_deref(), Some("# ! [allow (dead_code)]"));
        assert!(arm.items.len() > 4);
    }
}
