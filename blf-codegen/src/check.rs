//! Check: the module is a strict-feedback plant, f_i and g_i for
//! i = 1..=n, each taking exactly x1..x_i as `f64` and returning `f64`.

use syn::spanned::Spanned;
use syn::{FnArg, Ident, ItemFn, Pat, ReturnType, Type};

use crate::attr::Scalar;
use crate::errors::Errors;
use crate::parse::{Kind, PlantAst};

/// A checked plant function: its item and, per position k, the name that
/// binds x_k in its body (`None` for `_`).
pub struct CheckedFn<'a> {
    pub item: &'a ItemFn,
    pub params: Vec<Option<Ident>>,
    /// `Some` when it takes `&Params` last: the name bound to it (`None` for `_`).
    pub plant_params: Option<Option<Ident>>,
}

/// The module's `pub struct Params`: its fields, in declaration order,
/// are the plant's run-time parameters.
pub struct ParamsDecl {
    pub fields: Vec<Ident>,
    /// Per field, its index q (1-based) in `adapt(...)` when it is unknown.
    pub adapted: Vec<Option<usize>>,
}

impl ParamsDecl {
    /// The unknown fields, in `adapt(...)`'s order.
    pub fn unknowns(&self) -> Vec<&Ident> {
        let mut out: Vec<(usize, &Ident)> = self
            .adapted
            .iter()
            .zip(&self.fields)
            .filter_map(|(q, f)| q.map(|q| (q, f)))
            .collect();
        out.sort();
        out.into_iter().map(|(_, f)| f).collect()
    }
}

/// The plant, structurally valid.
pub struct Model<'a> {
    pub order: usize,
    pub f: Vec<CheckedFn<'a>>,
    pub g: Vec<CheckedFn<'a>>,
    pub params: Option<ParamsDecl>,
}

/// How a parameter's type refers to `Params`.
enum ParamsType {
    /// `&Params`, as a plant function takes it.
    Ref,
    /// `Params`, `&mut Params`, `Box<Params>`, …: any other mention.
    Other,
}

fn params_type(ty: &Type) -> Option<ParamsType> {
    let is_params = |ty: &Type| matches!(ty, Type::Path(p) if p.qself.is_none() && p.path.is_ident(crate::names::PARAMS));
    match ty {
        Type::Reference(r) if r.mutability.is_none() && is_params(&r.elem) => Some(ParamsType::Ref),
        Type::Paren(p) => params_type(&p.elem),
        Type::Group(g) => params_type(&g.elem),
        _ => {
            let mentions = quote::ToTokens::to_token_stream(ty).into_iter().any(
                |t| matches!(&t, proc_macro2::TokenTree::Ident(i) if i == crate::names::PARAMS),
            );
            mentions.then_some(ParamsType::Other)
        }
    }
}

/// Checks the module's `Params`: a struct of named fields of the scalar type.
fn check_params(ast: &PlantAst, scalar: Scalar, errors: &mut Errors) -> Option<ParamsDecl> {
    let t = scalar.name();
    let found = ast.params_item()?;
    let syn::Item::Struct(item) = found.item else {
        errors.push_spanned(
            found.ident,
            format!("`Params` holds the plant's run-time parameters: it must be a struct of named `{t}` fields, `pub struct Params {{ pub mass: {t} }}`"),
        );
        return None;
    };
    let before = errors.is_empty();
    if !matches!(item.vis, syn::Visibility::Public(_)) {
        errors.push_spanned(
            &item.ident,
            "write `pub struct Params`: the generated laws and plant take and return it in public functions",
        );
    }
    if !item.generics.params.is_empty() || item.generics.where_clause.is_some() {
        errors.push_spanned(&item.generics, "`Params` must not be generic");
    }
    let syn::Fields::Named(named) = &item.fields else {
        errors.push_spanned(
            item,
            format!("`Params` must have named fields, `pub struct Params {{ pub mass: {t} }}`: a body reads them as `p.mass`"),
        );
        return None;
    };
    if named.named.is_empty() {
        errors.push_spanned(
            &item.ident,
            "`Params` has no fields: declare the plant's parameters in it, or remove it",
        );
    }
    let mut fields = Vec::new();
    for field in &named.named {
        let Some(ident) = &field.ident else { continue };
        if !is_scalar(&field.ty, scalar) {
            errors.push_spanned(
                &field.ty,
                format!(
                    "field `{ident}` of `Params` must have type `{t}`: a plant parameter is a real number the law computes with{}",
                    scalar_hint(&field.ty, scalar)
                ),
            );
        }
        fields.push(ident.clone());
    }
    (before && errors.is_empty()).then_some(ParamsDecl {
        adapted: vec![None; fields.len()],
        fields,
    })
}

fn is_scalar(ty: &Type, scalar: Scalar) -> bool {
    match ty {
        Type::Path(p) => p.qself.is_none() && p.path.is_ident(scalar.name()),
        Type::Paren(p) => is_scalar(&p.elem, scalar),
        Type::Group(g) => is_scalar(&g.elem, scalar),
        _ => false,
    }
}

/// ", …" pointing at `scalar = f32` when `ty` is the other float type.
fn scalar_hint(ty: &Type, scalar: Scalar) -> &'static str {
    let other = match scalar {
        Scalar::F64 => Scalar::F32,
        Scalar::F32 => Scalar::F64,
    };
    match (is_scalar(ty, other), scalar) {
        (true, Scalar::F64) => "; for an f32 plant write `#[blf_controller(scalar = f32)]`",
        (true, Scalar::F32) => "; this plant is `scalar = f32`: every function computes in f32",
        _ => "",
    }
}

/// Checks the signature of the function named `{kind}{index}`.
fn check_signature<'a>(
    item: &'a ItemFn,
    kind: Kind,
    index: usize,
    scalar: Scalar,
    has_params: bool,
    errors: &mut Errors,
) -> Option<CheckedFn<'a>> {
    let t = scalar.name();
    let sig = &item.sig;
    let name = &sig.ident;
    let before = errors.is_empty();
    let expected = (1..=index)
        .map(|k| format!("x{k}: {t}"))
        .collect::<Vec<_>>()
        .join(", ");
    let state_names = if index == 1 {
        "x1".to_string()
    } else {
        format!("x1..x{index}")
    };
    if !sig.generics.params.is_empty() || sig.generics.where_clause.is_some() {
        errors.push_spanned(
            &sig.generics,
            format!("`{name}` must not be generic: write `fn {name}({expected}) -> {t}`"),
        );
    }
    if let Some(a) = &sig.asyncness {
        errors.push_spanned(a, format!("`{name}` must be a plain function, not `async`"));
    }
    if let Some(v) = &sig.variadic {
        errors.push_spanned(v, format!("`{name}` must not be variadic"));
    }
    // `&Params` comes last, after x1..x_i; anywhere else it is an error.
    let kinds: Vec<Option<ParamsType>> = sig
        .inputs
        .iter()
        .map(|arg| match arg {
            FnArg::Typed(pt) => params_type(&pt.ty),
            FnArg::Receiver(_) => None,
        })
        .collect();
    let takes_params = matches!(kinds.last(), Some(Some(ParamsType::Ref)));
    for (k, (arg, kind)) in sig.inputs.iter().zip(&kinds).enumerate() {
        let FnArg::Typed(pt) = arg else { continue };
        match kind {
            Some(ParamsType::Ref) if k + 1 < sig.inputs.len() => errors.push_spanned(
                pt,
                format!("`&Params` must be the last parameter of `{name}`: write `fn {name}({expected}, p: &Params) -> {t}`"),
            ),
            Some(ParamsType::Other) => errors.push_spanned(
                &pt.ty,
                format!("a plant function takes the parameters as `&Params` (shared, by reference): write `fn {name}({expected}, p: &Params) -> {t}`"),
            ),
            Some(ParamsType::Ref) if !has_params => errors.push_spanned(
                &pt.ty,
                format!("`Params` is not declared in this module: add `pub struct Params {{ pub mass: {t}, … }}` with the plant's parameters"),
            ),
            _ => {}
        }
    }
    // A misplaced `Params` is reported above, not counted as a state.
    let states = kinds.iter().filter(|k| k.is_none()).count();
    if states != index {
        // The states only: a `&Params` last is counted and written apart.
        let (with, suggested) = if takes_params {
            (" besides `&Params`", format!("{expected}, p: &Params"))
        } else {
            ("", expected.clone())
        };
        let message = format!(
            "`{name}` takes {states} state parameter{}{with} but must take exactly {index}: in strict-feedback form {}{index} depends on {state_names} only; write `fn {name}({suggested}) -> {t}`",
            if states == 1 { "" } else { "s" },
            kind.letter(),
        );
        if sig.inputs.is_empty() {
            errors.push(syn::Error::new(sig.paren_token.span.join(), message));
        } else {
            errors.push_spanned(&sig.inputs, message);
        }
    }
    let mut params = Vec::with_capacity(index);
    let mut plant_params = None;
    for (k, arg) in sig.inputs.iter().enumerate() {
        if takes_params && k + 1 == sig.inputs.len() {
            if let FnArg::Typed(pt) = arg {
                match &*pt.pat {
                    Pat::Ident(p)
                        if p.by_ref.is_none() && p.subpat.is_none() && p.mutability.is_none() =>
                    {
                        plant_params = Some(Some(p.ident.clone()))
                    }
                    Pat::Wild(_) => plant_params = Some(None),
                    other => errors.push_spanned(
                        other,
                        format!(
                            "the `&Params` parameter of `{name}` must be a plain name such as `p`"
                        ),
                    ),
                }
            }
            continue;
        }
        if kinds[k].is_some() {
            continue;
        }
        match arg {
            FnArg::Receiver(r) => {
                errors.push_spanned(
                    r,
                    format!("`{name}` is a plant function and takes no `self`"),
                );
            }
            FnArg::Typed(pt) => {
                if !is_scalar(&pt.ty, scalar) {
                    errors.push_spanned(
                        &pt.ty,
                        format!(
                            "parameter {} of `{name}` (x{}) must have type `{t}`{}",
                            k + 1,
                            k + 1,
                            // Only when the whole signature is in the other type.
                            match &sig.output {
                                ReturnType::Type(_, ty) if !scalar_hint(ty, scalar).is_empty() => {
                                    scalar_hint(&pt.ty, scalar)
                                }
                                _ => "",
                            }
                        ),
                    );
                }
                match &*pt.pat {
                    Pat::Ident(p) if p.by_ref.is_none() && p.subpat.is_none() => {
                        params.push(Some(p.ident.clone()))
                    }
                    Pat::Wild(_) => params.push(None),
                    other => {
                        errors.push_spanned(
                            other,
                            format!(
                                "parameter {} of `{name}` must be a plain name such as `x{}`",
                                k + 1,
                                k + 1
                            ),
                        );
                    }
                }
            }
        }
    }
    match &sig.output {
        ReturnType::Type(_, ty) if is_scalar(ty, scalar) => {}
        ReturnType::Type(_, ty) => errors.push_spanned(
            ty,
            format!("`{name}` must return `{t}`{}", scalar_hint(ty, scalar)),
        ),
        ReturnType::Default => errors.push(syn::Error::new(
            sig.paren_token.span.close(),
            format!("`{name}` must return `{t}`: add `-> {t}`"),
        )),
    }
    (before && errors.is_empty()).then_some(CheckedFn {
        item,
        params,
        plant_params,
    })
}

/// Names of the module that would clash with what the macro generates.
fn check_names(items: &[syn::Item], errors: &mut Errors) {
    for item in items {
        let ident = match item {
            syn::Item::Const(c) => Some((&c.ident, true)),
            syn::Item::Static(s) => Some((&s.ident, true)),
            syn::Item::Fn(f) => Some((&f.sig.ident, false)),
            syn::Item::Struct(s) => Some((&s.ident, false)),
            syn::Item::Enum(e) => Some((&e.ident, false)),
            syn::Item::Type(t) => Some((&t.ident, false)),
            syn::Item::Trait(t) => Some((&t.ident, false)),
            syn::Item::Mod(m) => Some((&m.ident, false)),
            syn::Item::Union(u) => Some((&u.ident, false)),
            _ => None,
        };
        let Some((ident, is_value)) = ident else {
            continue;
        };
        let name = ident.to_string();
        if crate::names::ITEMS.contains(&name.as_str()) {
            errors.push_spanned(
                ident,
                format!("`{name}` is generated by #[blf_controller] in this module; rename yours"),
            );
        } else if is_value && crate::names::reserved_local(&name) {
            errors.push_spanned(
                ident,
                format!("a constant named `{name}` clashes with a local of the generated law; rename it (constants are usually UPPER_CASE)"),
            );
        }
    }
}

/// Checks the attribute against the plant's order: Tee 2009 needs p ≥ n,
/// `barrier(...)` names errors up to zn.
fn check_laws(args: &crate::attr::Args, order: usize, errors: &mut Errors) {
    for &(i, span) in &args.barrier {
        if i > order {
            let range = match order {
                1 => "the plant of order 1 has only z1, whose barrier is always there".to_string(),
                2 => "it takes z2 only".to_string(),
                _ => format!("it takes z2..z{order}"),
            };
            errors.push(syn::Error::new(
                span,
                format!("`z{i}` is beyond the plant's order {order}: `barrier(...)` names errors of the plant, and {range}"),
            ));
        }
    }
    for law in &args.laws {
        if let crate::attr::LawKind::Tee2009 { p, span } = law
            && (*p as usize) < order
        {
            errors.push(syn::Error::new(
                *span,
                format!(
                    "`p = {p}` is below the plant's order {order}: Tee 2009 needs an even p ≥ n (and p ≥ n + 1 for a continuous u)"
                ),
            ));
        }
    }
}

/// Marks the fields `adapt(...)` names as unknown.
fn check_adapt(
    adapt: Option<&(proc_macro2::Span, Vec<Ident>)>,
    params: Option<&mut ParamsDecl>,
    declared: bool,
    errors: &mut Errors,
) {
    let Some((span, unknown)) = adapt else {
        return;
    };
    let Some(params) = params else {
        if !declared {
            errors.push(syn::Error::new(
                *span,
                "`adapt(...)` marks fields of the module's `Params` as constant but unknown, and the module declares no `Params`: add `pub struct Params { pub b: f64, … }` with the plant's parameters",
            ));
        }
        return;
    };
    for (q, name) in unknown.iter().enumerate() {
        match params.fields.iter().position(|f| f == name) {
            Some(k) => params.adapted[k] = Some(q + 1),
            None => {
                let known = params
                    .fields
                    .iter()
                    .map(|f| format!("`{f}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                errors.push_spanned(
                    name,
                    format!("`adapt` names `{name}`, which is not a field of `Params` (its fields are {known})"),
                );
            }
        }
    }
}

/// Infers the order and checks every plant function.
pub fn check<'a>(ast: &'a PlantAst, args: &crate::attr::Args) -> syn::Result<Model<'a>> {
    let (scalar, adapt) = (args.scalar, args.adapt.as_ref());
    let t = scalar.name();
    let mut errors = Errors::default();
    let module = &ast.module;
    let name = &module.ident;
    let Some(items) = ast.items() else {
        return Err(syn::Error::new(
            module.span(),
            format!(
                "`mod {name};` has no body: #[blf_controller] needs the plant inline, `mod {name} {{ fn f1(x1: f64) -> f64 {{ .. }} fn g1(x1: f64) -> f64 {{ .. }} }}`"
            ),
        ));
    };
    check_names(items, &mut errors);
    let mut params = check_params(ast, scalar, &mut errors);
    let has_params = ast.params_item().is_some();
    check_adapt(adapt, params.as_mut(), has_params, &mut errors);
    let fns = ast.plant_fns();
    if fns.is_empty() {
        let what = if items.is_empty() {
            "the module is empty"
        } else {
            "the module has no plant functions"
        };
        return Err(syn::Error::new(
            name.span(),
            format!(
                "{what}: define f1(x1: f64) -> f64 and g1(x1: f64) -> f64, up to fn and gn for a plant of order n (ẋi = fi + gi·x(i+1), ẋn = fn + gn·u)"
            ),
        ));
    }
    // f0, g01, …: named like plant functions but not one of them.
    for item in items {
        if let syn::Item::Fn(func) = item {
            let n = func.sig.ident.to_string();
            let digits = n.strip_prefix(['f', 'g']).unwrap_or("");
            if !digits.is_empty()
                && digits.bytes().all(|b| b.is_ascii_digit())
                && crate::parse::plant_fn_name(&func.sig.ident).is_none()
            {
                errors.push_spanned(
                    &func.sig.ident,
                    format!(
                        "`{n}` is not a plant function: the indices start at 1 and have no leading zero (f1, g1, …, fn, gn); rename it"
                    ),
                );
            }
        }
    }
    let max_of = |kind: Kind| {
        fns.iter()
            .filter(|f| f.kind == kind)
            .map(|f| f.index)
            .max()
            .unwrap_or(0)
    };
    let (max_f, max_g) = (max_of(Kind::F), max_of(Kind::G));
    // An f3 in a plant whose g stop at g2 (or the other way round): the
    // plant has the lower order and the extra functions are strays.
    let order = if max_f != max_g && max_f.min(max_g) > 0 {
        let order = max_f.min(max_g);
        let (short, long) = if max_f < max_g {
            ('f', Kind::G)
        } else {
            ('g', Kind::F)
        };
        for pf in fns.iter().filter(|f| f.index > order && f.kind == long) {
            let i = pf.index;
            let l = long.letter();
            errors.push_spanned(
                &pf.item.sig.ident,
                format!(
                    "`{l}{i}` has no `{short}{i}`: the {short} functions stop at {short}{order}, so this is a plant of order {order}; remove `{l}{i}` or add `{short}{i}`"
                ),
            );
        }
        order
    } else {
        max_f.max(max_g)
    };
    let fns: Vec<_> = fns.into_iter().filter(|f| f.index <= order).collect();
    let mut f: Vec<Option<CheckedFn<'_>>> = (0..order).map(|_| None).collect();
    let mut g: Vec<Option<CheckedFn<'_>>> = (0..order).map(|_| None).collect();
    let mut seen = vec![[false; 2]; order];
    for pf in &fns {
        let slot = &mut seen[pf.index - 1][pf.kind as usize];
        if *slot {
            errors.push_spanned(
                &pf.item.sig.ident,
                format!("`{}` is defined twice", pf.item.sig.ident),
            );
            continue;
        }
        *slot = true;
        if let Some(c) =
            check_signature(pf.item, pf.kind, pf.index, scalar, has_params, &mut errors)
        {
            match pf.kind {
                Kind::F => f[pf.index - 1] = Some(c),
                Kind::G => g[pf.index - 1] = Some(c),
            }
        }
    }
    for i in 1..=order {
        for (kind, present) in [(Kind::F, seen[i - 1][0]), (Kind::G, seen[i - 1][1])] {
            if !present {
                let l = kind.letter();
                let params = (1..=i)
                    .map(|k| format!("x{k}: {t}"))
                    .collect::<Vec<_>>()
                    .join(", ");
                errors.push(syn::Error::new(
                    name.span(),
                    format!(
                        "missing `{l}{i}`: a plant of order {order} needs {}; add `fn {l}{i}({params}) -> {t}`",
                        if order == 1 { "f1 and g1".to_string() } else { format!("f1..f{order} and g1..g{order}") }
                    ),
                ));
            }
        }
    }
    check_laws(args, order, &mut errors);
    let f: Vec<_> = f.into_iter().flatten().collect();
    let g: Vec<_> = g.into_iter().flatten().collect();
    errors.finish(Model {
        order,
        f,
        g,
        params,
    })
}
