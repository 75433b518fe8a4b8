//! Parse: the annotated module → the items the compiler cares about.

use proc_macro2::TokenStream;
use syn::{Ident, Item, ItemFn, ItemMod};

/// f_i or g_i.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    F,
    G,
}

impl Kind {
    pub fn letter(self) -> char {
        match self {
            Kind::F => 'f',
            Kind::G => 'g',
        }
    }
}

/// A function named `f<i>` or `g<i>` of the module.
pub struct PlantFn<'a> {
    pub kind: Kind,
    pub index: usize,
    pub item: &'a ItemFn,
}

/// A `const` of the module that bodies may use by name.
pub struct ModuleConst<'a> {
    pub ident: &'a Ident,
    /// Its type when it is a plain name (`f64`, `f32`, `usize`, …); only the
    /// law's scalar type is accepted where it is used.
    pub ty: Option<String>,
    /// Its value as written (the C export translates it).
    pub expr: &'a syn::Expr,
}

/// The item named `Params`: the plant's run-time parameters when it is a
/// struct of named fields (`check` says what else it may not be).
pub struct ParamsItem<'a> {
    pub item: &'a Item,
    pub ident: &'a Ident,
}

/// The annotated module, as parsed, with its items classified once (by
/// index into the module's items) so that later stages look nothing up.
pub struct PlantAst {
    pub module: ItemMod,
    /// `f<i>` / `g<i>` functions: (kind, i, item index).
    fns: Vec<(Kind, usize, usize)>,
    /// The first item named `Params`.
    params: Option<usize>,
    /// The `const` items.
    consts: Vec<usize>,
}

/// Parses the item under the attribute; it must be an inline module.
pub fn parse(item: TokenStream) -> syn::Result<PlantAst> {
    let module: ItemMod = syn::parse2(item).map_err(|e| {
        syn::Error::new(
            e.span(),
            "#[blf_controller] goes on a module, `mod plant { fn f1(x1: f64) -> f64 { .. } fn g1(x1: f64) -> f64 { .. } }`",
        )
    })?;
    let (mut fns, mut params, mut consts) = (Vec::new(), None, Vec::new());
    let items = module.content.as_ref().map_or(&[][..], |(_, items)| items);
    for (k, item) in items.iter().enumerate() {
        match item {
            Item::Fn(f) => {
                if let Some((kind, index)) = plant_fn_name(&f.sig.ident) {
                    fns.push((kind, index, k));
                }
            }
            Item::Const(_) => consts.push(k),
            _ => {}
        }
        if params.is_none() && type_name(item).is_some_and(|i| i == crate::names::PARAMS) {
            params = Some(k);
        }
    }
    Ok(PlantAst {
        module,
        fns,
        params,
        consts,
    })
}

/// The name of a type-like item (struct, enum, type alias, union, trait).
fn type_name(item: &Item) -> Option<&Ident> {
    match item {
        Item::Struct(s) => Some(&s.ident),
        Item::Enum(e) => Some(&e.ident),
        Item::Type(t) => Some(&t.ident),
        Item::Union(u) => Some(&u.ident),
        Item::Trait(t) => Some(&t.ident),
        _ => None,
    }
}

impl PlantAst {
    /// The module's items, or `None` for `mod name;`.
    pub fn items(&self) -> Option<&[Item]> {
        self.module
            .content
            .as_ref()
            .map(|(_, items)| items.as_slice())
    }

    /// Every `f<i>` / `g<i>` function (i ≥ 1, no leading zero).
    pub fn plant_fns(&self) -> Vec<PlantFn<'_>> {
        let items = self.items().unwrap_or(&[]);
        self.fns
            .iter()
            .filter_map(|&(kind, index, k)| match &items[k] {
                Item::Fn(item) => Some(PlantFn { kind, index, item }),
                _ => None,
            })
            .collect()
    }

    /// The indices among the module's items of its plant functions.
    pub fn plant_fn_items(&self) -> impl Iterator<Item = usize> + '_ {
        self.fns.iter().map(|&(_, _, k)| k)
    }

    /// The index among the module's items of the first named `Params`.
    pub fn params_index(&self) -> Option<usize> {
        self.params
    }

    /// The item named `Params`, if the module has one (the first).
    pub fn params_item(&self) -> Option<ParamsItem<'_>> {
        let item = &self.items()?[self.params?];
        Some(ParamsItem {
            item,
            ident: type_name(item)?,
        })
    }

    /// The module's `const` items.
    pub fn consts(&self) -> Vec<ModuleConst<'_>> {
        let items = self.items().unwrap_or(&[]);
        self.consts
            .iter()
            .filter_map(|&k| match &items[k] {
                Item::Const(c) => Some(ModuleConst {
                    ident: &c.ident,
                    ty: match &*c.ty {
                        syn::Type::Path(p) if p.qself.is_none() => {
                            p.path.get_ident().map(|i| i.to_string())
                        }
                        _ => None,
                    },
                    expr: &c.expr,
                }),
                _ => None,
            })
            .collect()
    }
}

/// `f3` → (F, 3); `g10` → (G, 10); anything else → None.
pub fn plant_fn_name(ident: &Ident) -> Option<(Kind, usize)> {
    let name = ident.to_string();
    let (kind, digits) = match name.as_bytes().first()? {
        b'f' => (Kind::F, &name[1..]),
        b'g' => (Kind::G, &name[1..]),
        _ => return None,
    };
    if digits.is_empty() || digits.starts_with('0') || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok().map(|i| (kind, i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plant_function_names() {
        let id = |s: &str| Ident::new(s, proc_macro2::Span::call_site());
        assert_eq!(plant_fn_name(&id("f1")), Some((Kind::F, 1)));
        assert_eq!(plant_fn_name(&id("g12")), Some((Kind::G, 12)));
        assert_eq!(plant_fn_name(&id("f0")), None);
        assert_eq!(plant_fn_name(&id("f01")), None);
        assert_eq!(plant_fn_name(&id("foo")), None);
        assert_eq!(plant_fn_name(&id("g")), None);
    }
}
