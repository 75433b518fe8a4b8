//! Python export: a PyO3 class for each generated law, batched over NumPy
//! rows, and the type stubs that describe them. The classes call the Rust
//! laws of the standalone export (the wrapper is a child module of the plant
//! module, so it sees the plant's items), so every value is the Rust law's.

use std::fmt::Write;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::attr::{LawKind, Scalar};
use crate::design::Law;

/// The classes and their stubs.
pub(crate) struct Classes {
    pub classes: syn::File,
    pub stub: String,
}

/// Python's keywords: a module of that name cannot be imported.
const PY_KEYWORDS: &[&str] = &[
    "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class", "continue",
    "def", "del", "elif", "else", "except", "finally", "for", "from", "global", "if", "import",
    "in", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "return", "try", "while",
    "with", "yield",
];

/// Everything the Python files need.
pub(crate) struct PyPlan<'a> {
    pub name: &'a str,
    pub order: usize,
    pub scalar: Scalar,
    pub laws: &'a [(LawKind, Law)],
    /// The fields of the module's `Params`, if it declares one.
    pub params: Option<&'a [proc_macro2::Ident]>,
    /// The number Q of unknowns of an adaptive module (0 otherwise).
    pub unknowns: usize,
}

impl PyPlan<'_> {
    /// Every law of a module has the same barrier steps and moving bounds.
    fn first_law(&self) -> &Law {
        &self.laws[0].1
    }

    fn moving(&self) -> bool {
        self.first_law().moving
    }

    /// The number of barrier steps with fixed bounds.
    fn fixed_steps(&self) -> usize {
        self.first_law().constant_barriers().len()
    }

    fn field_names(&self) -> Vec<String> {
        self.params
            .unwrap_or(&[])
            .iter()
            .map(|f| syn::ext::IdentExt::unraw(f).to_string())
            .collect()
    }

    pub fn files(&self, module: &syn::ItemMod) -> syn::Result<Classes> {
        if PY_KEYWORDS.contains(&self.name) {
            return Err(syn::Error::new_spanned(
                &module.ident,
                format!(
                    "a module named `{}` is a Python keyword: `import {}` cannot load it; rename the module",
                    self.name, self.name
                ),
            ));
        }
        Ok(Classes {
            classes: syn::parse2(self.classes())?,
            stub: self.stub(),
        })
    }

    /// The inputs of `u` and `control` after `x` (and `theta_hat`): the
    /// name, the width of a row.
    fn inputs(&self) -> Vec<(&'static str, usize)> {
        let n = self.order;
        let mut inputs = vec![("x", n)];
        if self.unknowns > 0 {
            inputs.push(("theta_hat", self.unknowns));
        }
        inputs.push(("yd", n + 1));
        if self.moving() {
            inputs.push(("ka_t", n + 1));
            inputs.push(("kb_t", n + 1));
        }
        inputs
    }

    fn classes(&self) -> TokenStream {
        let st = self.scalar.ident();
        let n = Literal::usize_unsuffixed(self.order);
        let name = self.name;
        let laws = self.laws.iter().map(|(kind, _)| self.class(*kind));
        let class_idents = self
            .laws
            .iter()
            .map(|(kind, _)| format_ident!("Py{}", kind.struct_name()));
        let params_fn = self.params.map(|fields| {
            let names = self.field_names();
            let list = names.join(", ");
            let reads = fields.iter().zip(&names).map(|(f, name)| {
                quote! {
                    #f: match dict.get_item(#name)? {
                        ::core::option::Option::Some(v) => v.extract::<S>().map_err(|e| {
                            PyValueError::new_err(::std::format!("params[{:?}]: {}", #name, e))
                        })?,
                        ::core::option::Option::None => {
                            return ::core::result::Result::Err(PyValueError::new_err(::std::format!(
                                "params has no {:?}: give every field of Params ({})", #name, #list
                            )));
                        }
                    },
                }
            });
            quote! {
                /// `Params` from a dict holding each field, and nothing else.
                fn to_params(dict: &Bound<'_, PyDict>) -> PyResult<super::Params> {
                    for key in dict.keys() {
                        let key: ::std::string::String = key.extract()?;
                        if ![#(#names),*].contains(&key.as_str()) {
                            return ::core::result::Result::Err(PyValueError::new_err(::std::format!(
                                "params has {key:?}, which is not a field of Params ({})", #list
                            )));
                        }
                    }
                    ::core::result::Result::Ok(super::Params { #(#reads)* })
                }
            }
        });
        let q = self.unknowns;
        let adaptation_fn = (q > 0).then(|| {
            let q = Literal::usize_unsuffixed(q);
            quote! {
                fn to_adaptation(gamma: ::std::vec::Vec<S>) -> PyResult<::blf_runtime::Adaptation<#q, S>> {
                    let gamma: [S; #q] = gamma.try_into().map_err(|g: ::std::vec::Vec<S>| {
                        PyValueError::new_err(::std::format!("gamma has {} values; the law adapts {}", g.len(), #q))
                    })?;
                    ::blf_runtime::Adaptation::new(gamma).map_err(param_error)
                }
            }
        });
        let k = self.fixed_steps();
        let bounds_fn = (k > 1).then(|| {
            let k = Literal::usize_unsuffixed(k);
            quote! {
                /// The bounds of each barrier step, z1's first.
                fn step_bounds(ka: ::std::vec::Vec<S>, kb: ::std::vec::Vec<S>) -> PyResult<[::blf_runtime::Bounds<S>; #k]> {
                    if ka.len() != #k || kb.len() != #k {
                        return ::core::result::Result::Err(PyValueError::new_err(::std::format!(
                            "ka and kb take one value per barrier step ({}); got {} and {}", #k, ka.len(), kb.len()
                        )));
                    }
                    let bounds = ka
                        .iter()
                        .zip(&kb)
                        .enumerate()
                        .map(|(j, (&a, &b))| {
                            ::blf_runtime::Bounds::new(a, b).map_err(|e| {
                                PyValueError::new_err(::std::format!("barrier step {}: {}", j + 1, e))
                            })
                        })
                        .collect::<PyResult<::std::vec::Vec<_>>>()?;
                    // The lengths are checked above.
                    ::core::result::Result::Ok(::core::array::from_fn(|j| bounds[j]))
                }
            }
        });
        let doc = format!(
            " The Python classes of the laws of `{name}` (`blf export --lang python`): each wraps\n the Rust law and calls it row by row."
        );
        quote! {
            #![doc = #doc]
            #![allow(clippy::all, clippy::pedantic, unused_imports, unused_mut)]

            use ::numpy::ndarray::{ArrayView2, Axis, Ix2};
            use ::numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyArrayMethods};
            use ::pyo3::exceptions::PyValueError;
            use ::pyo3::prelude::*;
            use ::pyo3::types::{PyDict, PyFloat};

            type S = #st;
            type Array<'py> = PyArrayLikeDyn<'py, S, AllowTypeChange>;

            /// Adds the law classes and `ORDER` to the module.
            pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
                m.add("ORDER", #n)?;
                #( m.add_class::<#class_idents>()?; )*
                ::core::result::Result::Ok(())
            }

            /// An input array: one row of `width` values, or `rows` rows.
            struct Input<'a> {
                /// Every input as rows, one row for a 1-D input.
                values: ArrayView2<'a, S>,
                /// The same values when they are contiguous rows (the fast path).
                flat: ::core::option::Option<&'a [S]>,
                rows: ::core::option::Option<usize>,
            }

            impl<'a> Input<'a> {
                fn new(name: &str, array: &'a Array<'_>, width: usize) -> PyResult<Self> {
                    let values = array.as_array();
                    let (values, rows) = match *values.shape() {
                        [w] if w == width => (values.insert_axis(Axis(0)), ::core::option::Option::None),
                        [m, w] if w == width => (values, ::core::option::Option::Some(m)),
                        ref shape => {
                            return ::core::result::Result::Err(PyValueError::new_err(::std::format!(
                                "{name} must have shape ({width},) or (m, {width}); got {shape:?}"
                            )));
                        }
                    };
                    let values = values
                        .into_dimensionality::<Ix2>()
                        .map_err(|e| PyValueError::new_err(::std::format!("{name}: {e}")))?;
                    let flat = values.to_slice();
                    ::core::result::Result::Ok(Input { values, flat, rows })
                }

                /// Row `k` (the one row of a single input).
                #[inline]
                fn row<const W: usize>(&self, k: usize) -> [S; W] {
                    let k = if self.rows.is_some() { k } else { 0 };
                    match self.flat {
                        ::core::option::Option::Some(flat) => ::core::array::from_fn(|i| flat[k * W + i]),
                        ::core::option::Option::None => ::core::array::from_fn(|i| self.values[[k, i]]),
                    }
                }
            }

            /// The number of rows of a call: that of its 2-D inputs, which
            /// must agree (a 1-D input is the same row for every row).
            fn batch_rows(inputs: &[(&str, &Input<'_>)]) -> PyResult<::core::option::Option<usize>> {
                let mut found: ::core::option::Option<(&str, usize)> = ::core::option::Option::None;
                for (name, input) in inputs {
                    let ::core::option::Option::Some(m) = input.rows else { continue };
                    match found {
                        ::core::option::Option::Some((first, rows)) if rows != m => {
                            return ::core::result::Result::Err(PyValueError::new_err(::std::format!(
                                "{first} has {rows} rows but {name} has {m}"
                            )));
                        }
                        _ => found = ::core::option::Option::Some((name, m)),
                    }
                }
                ::core::result::Result::Ok(found.map(|(_, m)| m))
            }

            /// `f` at every row; the first error, naming its row in a batch.
            fn each<T>(
                rows: ::core::option::Option<usize>,
                mut f: impl FnMut(usize) -> ::core::result::Result<T, ::blf_runtime::ControlError>,
            ) -> PyResult<::std::vec::Vec<T>> {
                let ::core::option::Option::Some(m) = rows else {
                    return f(0).map(|v| ::std::vec![v]).map_err(|e| PyValueError::new_err(e.to_string()));
                };
                let mut out = ::std::vec::Vec::with_capacity(m);
                for k in 0..m {
                    out.push(f(k).map_err(|e| PyValueError::new_err(::std::format!("row {k}: {e}")))?);
                }
                ::core::result::Result::Ok(out)
            }

            fn param_error(e: ::blf_runtime::ParamError) -> PyErr {
                PyValueError::new_err(e.to_string())
            }

            fn to_gains(kappa: ::std::vec::Vec<S>) -> PyResult<::blf_runtime::Gains<#n, S>> {
                let kappa: [S; #n] = kappa.try_into().map_err(|k: ::std::vec::Vec<S>| {
                    PyValueError::new_err(::std::format!("gains has {} values; the plant has order {}", k.len(), #n))
                })?;
                ::blf_runtime::Gains::new(kappa).map_err(param_error)
            }

            #bounds_fn
            #params_fn
            #adaptation_fn

            /// One value a row (u, v, …): a float for one row, else an (m,) array.
            fn per_row<'py>(py: Python<'py>, rows: ::core::option::Option<usize>, values: ::std::vec::Vec<S>) -> Bound<'py, PyAny> {
                match rows {
                    ::core::option::Option::None => PyFloat::new(py, values[0].into()).into_any(),
                    ::core::option::Option::Some(_) => values.into_pyarray(py).into_any(),
                }
            }

            /// The outputs of `control`, one array per name.
            struct Columns<'py> {
                dict: Bound<'py, PyDict>,
                rows: ::core::option::Option<usize>,
            }

            impl<'py> Columns<'py> {
                fn new(py: Python<'py>, rows: ::core::option::Option<usize>) -> Self {
                    Columns { dict: PyDict::new(py), rows }
                }

                /// One value a row: a float, or an (m,) array.
                fn scalar(&self, name: &str, values: impl Iterator<Item = S>) -> PyResult<()> {
                    let values: ::std::vec::Vec<S> = values.collect();
                    let py = self.dict.py();
                    self.dict.set_item(name, per_row(py, self.rows, values))
                }

                /// `width` values a row: a (width,) array, or (m, width).
                fn vector(&self, name: &str, width: usize, values: impl Iterator<Item = S>) -> PyResult<()> {
                    let values: ::std::vec::Vec<S> = values.collect();
                    let py = self.dict.py();
                    let array = values.into_pyarray(py);
                    match self.rows {
                        ::core::option::Option::None => self.dict.set_item(name, array),
                        ::core::option::Option::Some(m) => self.dict.set_item(name, array.reshape([m, width])?),
                    }
                }
            }

            #(#laws)*
        }
    }

    /// The class of one law.
    fn class(&self, kind: LawKind) -> TokenStream {
        let rust = format_ident!("{}", kind.struct_name());
        let class_name = kind.struct_name();
        let module = self.name;
        let n = self.order;
        let q = self.unknowns;
        let adaptive = q > 0;
        let k = self.fixed_steps();
        let has_params = self.params.is_some();
        let kappa_tilde = matches!(kind, LawKind::Unified(_)) && !self.moving();

        // The constructor: gains, the fixed bounds, then keywords.
        let mut sig = vec![quote!(gains)];
        let mut args = vec![quote!(gains: ::std::vec::Vec<S>)];
        let mut new_args = vec![quote!(to_gains(gains)?)];
        match k {
            0 => {}
            1 => {
                sig.extend([quote!(ka), quote!(kb)]);
                args.extend([quote!(ka: S), quote!(kb: S)]);
                new_args.push(quote!(
                    ::blf_runtime::Bounds::new(ka, kb).map_err(param_error)?
                ));
            }
            _ => {
                sig.extend([quote!(ka), quote!(kb)]);
                args.extend([
                    quote!(ka: ::std::vec::Vec<S>),
                    quote!(kb: ::std::vec::Vec<S>),
                ]);
                new_args.push(quote!(step_bounds(ka, kb)?));
            }
        }
        let mut keywords = Vec::new();
        if has_params {
            keywords.push(quote!(params));
            args.push(quote!(params: &Bound<'_, PyDict>));
            new_args.push(quote!(to_params(params)?));
        }
        if adaptive {
            keywords.push(quote!(gamma));
            args.push(quote!(gamma: ::std::vec::Vec<S>));
            new_args.push(quote!(to_adaptation(gamma)?));
        }
        if kappa_tilde {
            keywords.push(quote!(kappa_tilde = None));
            let ty = if k > 1 {
                quote!(::std::vec::Vec<S>)
            } else {
                quote!(S)
            };
            args.push(quote!(kappa_tilde: ::core::option::Option<#ty>));
        }
        keywords.push(quote!(g_floor = None));
        args.push(quote!(g_floor: ::core::option::Option<S>));
        let signature = quote!((#(#sig,)* *, #(#keywords),*));
        let build = if kappa_tilde {
            let value = if k > 1 {
                let k_lit = Literal::usize_unsuffixed(k);
                quote! {
                    kt.try_into().map_err(|v: ::std::vec::Vec<S>| PyValueError::new_err(::std::format!(
                        "kappa_tilde takes one value per barrier step ({}); got {}", #k_lit, v.len()
                    )))?
                }
            } else {
                quote!(kt)
            };
            quote! {
                let law = match kappa_tilde {
                    ::core::option::Option::None => super::#rust::new(#(#new_args),*),
                    ::core::option::Option::Some(kt) => super::#rust::with_kappa_tilde(#(#new_args,)* #value).map_err(param_error)?,
                };
            }
        } else {
            quote! { let law = super::#rust::new(#(#new_args),*); }
        };

        // `u` and `control`: the inputs, then the law at each row.
        let inputs = self.inputs();
        let in_idents: Vec<_> = inputs.iter().map(|(i, _)| format_ident!("{i}")).collect();
        let in_names: Vec<&str> = inputs.iter().map(|(i, _)| *i).collect();
        let widths: Vec<Literal> = inputs
            .iter()
            .map(|(_, w)| Literal::usize_unsuffixed(*w))
            .collect();
        let m = Literal::usize_unsuffixed(n + 1);
        let derivatives = (1..=n).map(|i| {
            let i = Literal::usize_unsuffixed(i);
            quote!(yd[#i])
        });
        let moving = self.moving().then(|| {
            quote! { .with_bounds(ka_t.row::<#m>(k), kb_t.row::<#m>(k)) }
        });
        let reference = quote! {
            let yd = yd.row::<#m>(k);
            let r = ::blf_runtime::Reference::<#n, S>::new(yd[0], [#(#derivatives),*]) #moving;
        };
        let n_lit = Literal::usize_unsuffixed(n);
        let prepare = quote! {
            #( let #in_idents = Input::new(#in_names, &#in_idents, #widths)?; )*
            let rows = batch_rows(&[#( (#in_names, &#in_idents) ),*])?;
        };
        let theta_row = adaptive.then(|| {
            let q = Literal::usize_unsuffixed(q);
            quote!(&theta_hat.row::<#q>(k),)
        });
        let control_call = if adaptive {
            quote!(::blf_runtime::AdaptiveController::control(&self.law, &x.row::<#n_lit>(k), #theta_row &r))
        } else {
            quote!(::blf_runtime::Controller::control(&self.law, &x.row::<#n_lit>(k), &r))
        };
        let theta_column = adaptive.then(|| {
            let q = Literal::usize_unsuffixed(q);
            quote!(columns.vector("theta_hat_dot", #q, outputs.iter().flat_map(|o| o.theta_hat_dot))?;)
        });
        let method_sig = quote!((#(#in_idents),*));
        let in_args = in_idents.iter().map(|i| quote!(#i: Array<'py>));
        let in_args2 = in_args.clone();

        let set_params = has_params.then(|| {
            quote! {
                /// Designs the law anew for other plant parameters (a dict
                /// of every field of `Params`).
                fn set_params(&mut self, params: &Bound<'_, PyDict>) -> PyResult<()> {
                    self.law.set_params(to_params(params)?);
                    ::core::result::Result::Ok(())
                }
            }
        });
        let wrapper = format_ident!("Py{}", kind.struct_name());
        let doc = format!(
            " The `{class_name}` law of `{module}`, as the Rust law computes it.\n\n `u(...)` and `control(...)` take one row (x of shape ({n},)) or m rows (shape (m, {n}));\n a bad input raises ValueError with the Rust law's message."
        );
        quote! {
            #[doc = #doc]
            #[pyclass(name = #class_name, module = #module)]
            pub(crate) struct #wrapper {
                law: super::#rust,
            }

            #[pymethods]
            impl #wrapper {
                #[new]
                #[pyo3(signature = #signature)]
                fn new(#(#args),*) -> PyResult<Self> {
                    #build
                    let law = match g_floor {
                        ::core::option::Option::None => law,
                        ::core::option::Option::Some(g) => law.with_g_floor(g).map_err(param_error)?,
                    };
                    ::core::result::Result::Ok(#wrapper { law })
                }

                /// The control input: a float for one row, an (m,) array for m rows.
                #[pyo3(signature = #method_sig)]
                fn u<'py>(&self, py: Python<'py>, #(#in_args),*) -> PyResult<Bound<'py, PyAny>> {
                    #prepare
                    let u = each(rows, |k| {
                        #reference
                        self.law.u(&x.row::<#n_lit>(k), #theta_row &r)
                    })?;
                    ::core::result::Result::Ok(per_row(py, rows, u))
                }

                /// Every output of the law at each row, as a dict of arrays.
                #[pyo3(signature = #method_sig)]
                fn control<'py>(&self, py: Python<'py>, #(#in_args2),*) -> PyResult<Bound<'py, PyDict>> {
                    #prepare
                    let outputs = each(rows, |k| {
                        #reference
                        #control_call
                    })?;
                    let columns = Columns::new(py, rows);
                    columns.scalar("u", outputs.iter().map(|o| o.u))?;
                    columns.vector("z", #n_lit, outputs.iter().flat_map(|o| o.z))?;
                    columns.vector("alpha", #n_lit, outputs.iter().flat_map(|o| o.alpha))?;
                    columns.scalar("v", outputs.iter().map(|o| o.v))?;
                    columns.scalar("v_dot", outputs.iter().map(|o| o.v_dot))?;
                    #theta_column
                    ::core::result::Result::Ok(columns.dict)
                }

                #set_params
            }
        }
    }

    /// The `.pyi` stubs.
    fn stub(&self) -> String {
        let (name, n, q) = (self.name, self.order, self.unknowns);
        let k = self.fixed_steps();
        let dtype = match self.scalar {
            Scalar::F64 => "np.float64",
            Scalar::F32 => "np.float32",
        };
        let mut s = format!(
            "\"\"\"The laws of the plant module `{name}` (order {n}), generated by `blf export --lang python`.\"\"\"\n\n\
             from typing import Mapping, Sequence\n\nimport numpy as np\nimport numpy.typing as npt\n\n\
             ORDER: int\n\"\"\"The plant's order n: a row of x has n values, a row of yd n + 1.\"\"\"\n\n\
             Values = float | npt.NDArray[{dtype}]\n\"\"\"A float for one row, an array for m rows.\"\"\"\n"
        );
        let inputs: Vec<String> = self
            .inputs()
            .iter()
            .map(|(i, _)| format!("{i}: npt.ArrayLike"))
            .collect();
        let inputs = inputs.join(", ");
        for (kind, _) in self.laws {
            let class = kind.struct_name();
            let mut args = vec!["gains: Sequence[float]".to_string()];
            match k {
                0 => {}
                1 => args.extend(["ka: float".into(), "kb: float".into()]),
                _ => args.extend(["ka: Sequence[float]".into(), "kb: Sequence[float]".into()]),
            }
            args.push("*".into());
            if self.params.is_some() {
                args.push("params: Mapping[str, float]".into());
            }
            if q > 0 {
                args.push("gamma: Sequence[float]".into());
            }
            if matches!(kind, LawKind::Unified(_)) && !self.moving() {
                let t = if k > 1 { "Sequence[float]" } else { "float" };
                args.push(format!("kappa_tilde: {t} | None = None"));
            }
            args.push("g_floor: float | None = None".into());
            let _ = write!(
                s,
                "\nclass {class}:\n    \"\"\"The `{class}` law of `{name}`, as the Rust law computes it.\"\"\"\n\n    \
                 def __init__(self, {}) -> None: ...\n    \
                 def u(self, {inputs}) -> Values:\n        \"\"\"The control input: a float for one row, an (m,) array for m rows.\"\"\"\n    \
                 def control(self, {inputs}) -> dict[str, Values]:\n        \"\"\"u, z, alpha, v, v_dot{}: every output of the law at each row.\"\"\"\n",
                args.join(", "),
                if q > 0 { ", theta_hat_dot" } else { "" },
            );
            if self.params.is_some() {
                s += "    def set_params(self, params: Mapping[str, float]) -> None:\n        \"\"\"Designs the law anew for other plant parameters.\"\"\"\n";
            }
        }
        s
    }
}
