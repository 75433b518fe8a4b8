//! Every name the generated code defines, in one table: the items it adds
//! to the user's module and the locals of the generated `control`. `check`
//! rejects a user item that would clash with either; `emit` and the back
//! ends build the numbered names through the functions here, so a name cannot
//! be generated without being reserved.

use proc_macro2::Ident;
use quote::format_ident;

/// Items the macro adds to the module: the constants, the plant and one
/// struct per law (`LawKind::struct_name`).
pub const ITEMS: &[&str] = &[
    "ORDER",
    "COST",
    "Plant",
    "Unified",
    "Tee2009",
    "Sblf",
    "Quadratic",
    "Tan",
    "Universal",
];

/// The struct of run-time plant parameters a module may declare.
pub const PARAMS: &str = "Params";

/// Locals with a fixed name: bounds, gains, the barrier's slope and V.
const LOCALS: &[&str] = &[
    "ka",
    "kb",
    "k",
    "kq",
    "kappa_tilde",
    "g_floor",
    "x",
    "r",
    "v",
    "v_dot",
    "r1",
    "dv1",
    "moving",
];

/// Prefixes of numbered locals (`x1`, `yd0`, `kappa2`, `alpha3`, `t17`,
/// `theta_hat1`, `gamma2`, `tau1`, `phi1`, …).
const NUMBERED: &[&str] = &[
    "x",
    "yd",
    "kappa",
    "z",
    "g",
    "alpha",
    "t",
    "inv",
    "theta_hat",
    "theta_hat_dot",
    "gamma",
    "tau",
    "phi",
    "s",
    "ka",
    "kb",
    "k",
    "kappa_tilde",
    "r",
    "dv",
    "dka",
    "dkb",
];

/// The numbered local `prefix``i` (`x1`, `alpha2`, …).
pub fn numbered(prefix: &str, i: usize) -> Ident {
    debug_assert!(NUMBERED.contains(&prefix), "`{prefix}` is not reserved");
    format_ident!("{}{}", prefix, i)
}

/// `prefix``i` for each `i` of `range`.
pub fn numbered_range(prefix: &str, range: std::ops::RangeInclusive<usize>) -> Vec<Ident> {
    range.map(|i| numbered(prefix, i)).collect()
}

/// The local of a value of step i's barrier: `name` itself for z1
/// (`ka`, `kappa_tilde`), numbered for z_i, i ≥ 2 (`ka2`, `kappa_tilde3`).
pub fn step_local(name: &str, i: usize) -> Ident {
    if i == 1 {
        local(name)
    } else {
        numbered(name, i)
    }
}

/// α̇_i's local, `alpha``i``_dot`.
pub fn alpha_dot(i: usize) -> Ident {
    format_ident!("alpha{}_dot", i)
}

/// The reciprocal of a named value, `inv_``name`.
pub fn reciprocal(name: &str) -> Ident {
    format_ident!("inv_{}", name)
}

/// A fixed-name local (one of `LOCALS`).
pub fn local(name: &str) -> Ident {
    debug_assert!(LOCALS.contains(&name), "`{name}` is not reserved");
    format_ident!("{}", name)
}

/// Whether `name` is a local of the generated `control` (a `const` or
/// `static` of that name would turn its `let` into a refutable pattern).
pub fn reserved_local(name: &str) -> bool {
    let numbered = |name: &str, p: &str| {
        name.strip_prefix(p)
            .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
    };
    LOCALS.contains(&name)
        || NUMBERED.iter().any(|p| numbered(name, p))
        || name.starts_with("inv_")
        || name
            .strip_suffix("_dot")
            .is_some_and(|a| numbered(a, "alpha"))
}

/// Known constants of `f64::consts`.
pub fn float_const(name: &str) -> Option<f64> {
    use std::f64::consts as c;
    Some(match name {
        "PI" => c::PI,
        "TAU" => c::TAU,
        "E" => c::E,
        "SQRT_2" => c::SQRT_2,
        "LN_2" => c::LN_2,
        "LN_10" => c::LN_10,
        "FRAC_PI_2" => c::FRAC_PI_2,
        "FRAC_PI_3" => c::FRAC_PI_3,
        "FRAC_PI_4" => c::FRAC_PI_4,
        "FRAC_PI_6" => c::FRAC_PI_6,
        "FRAC_1_PI" => c::FRAC_1_PI,
        "FRAC_2_PI" => c::FRAC_2_PI,
        "FRAC_1_SQRT_2" => c::FRAC_1_SQRT_2,
        "LOG2_E" => c::LOG2_E,
        "LOG10_E" => c::LOG10_E,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Generates every law for a plant with consts and returns the parsed
    /// module.
    fn expanded() -> Vec<syn::File> {
        let module = quote::quote! {
            mod m {
                const A: f64 = 2.0;
                fn f1(x1: f64) -> f64 { A * x1.sin() }
                fn g1(x1: f64) -> f64 { 2.0 + x1.cos() }
                fn f2(x1: f64, x2: f64) -> f64 { x1 * x2 / A }
                fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1 * x1 }
                fn f3(x1: f64, x2: f64, x3: f64) -> f64 { x1 * x3 - x2 }
                fn g3(_x1: f64, x2: f64, _x3: f64) -> f64 { 3.0 + x2.tanh() }
            }
        };
        [
            quote::quote!(laws(
                unified,
                tee2009(p = 4),
                sblf,
                quadratic,
                tan,
                universal
            )),
            quote::quote!(laws(unified(kappa_tilde = tight)), scalar = f64),
        ]
        .into_iter()
        .map(|attr| syn::parse2(crate::try_expand(attr, module.clone()).unwrap()).unwrap())
        .collect()
    }

    #[test]
    fn every_local_of_the_generated_code_is_reserved() {
        use syn::visit_mut::VisitMut;
        struct Locals(Vec<String>);
        impl VisitMut for Locals {
            fn visit_pat_ident_mut(&mut self, p: &mut syn::PatIdent) {
                self.0.push(p.ident.to_string());
            }
        }
        let mut locals = Locals(Vec::new());
        for mut file in expanded() {
            locals.visit_file_mut(&mut file);
        }
        // The plant's own parameters are the user's names.
        let ours: Vec<_> = locals.0.iter().filter(|n| !n.starts_with('_')).collect();
        assert!(ours.len() > 50, "{ours:?}");
        for name in ours {
            let param = matches!(
                name.as_str(),
                "x1" | "x2" | "x3" | "self" | "gains" | "bounds"
            );
            assert!(
                param || reserved_local(name),
                "`{name}` is a local of the generated code but not reserved"
            );
        }
    }

    #[test]
    fn every_generated_item_is_in_the_table() {
        let user = ["A", "f1", "g1", "f2", "g2", "f3", "g3"];
        for file in expanded() {
            let [syn::Item::Mod(m)] = &file.items[..] else {
                panic!("one module");
            };
            let mut seen = Vec::new();
            for item in &m.content.as_ref().unwrap().1 {
                let name = match item {
                    syn::Item::Const(c) => c.ident.to_string(),
                    syn::Item::Fn(f) => f.sig.ident.to_string(),
                    syn::Item::Struct(s) => s.ident.to_string(),
                    // impls and docs of the items above
                    _ => continue,
                };
                // `const _` items are compile-time assertions, not names.
                if name != "_" && !user.contains(&name.as_str()) {
                    assert!(ITEMS.contains(&name.as_str()), "`{name}` is not in ITEMS");
                    seen.push(name);
                }
            }
            assert!(seen.iter().any(|n| n == "Plant"), "{seen:?}");
        }
    }

    #[test]
    fn generated_locals_are_reserved() {
        for name in [
            "ka",
            "kq",
            "x3",
            "yd0",
            "kappa12",
            "alpha2",
            "alpha1_dot",
            "t7",
            "r1",
            "inv_t8",
            "inv_x1",
            "inv3",
        ] {
            assert!(reserved_local(name), "{name}");
        }
        for name in [
            "alpha",
            "alpha_dot",
            "alphax_dot",
            "xs",
            "gain",
            "t",
            "dot",
            "inverse",
        ] {
            assert!(!reserved_local(name), "{name}");
        }
    }

    #[test]
    fn every_law_struct_is_in_the_table() {
        use crate::attr::{KappaTilde, LawKind};
        let span = proc_macro2::Span::call_site();
        for law in [
            LawKind::Unified(KappaTilde::Paper),
            LawKind::Tee2009 { p: 2, span },
            LawKind::Sblf,
            LawKind::Quadratic,
            LawKind::Tan,
            LawKind::Universal,
        ] {
            assert!(ITEMS.contains(&law.struct_name()), "{law:?}");
        }
    }

    #[test]
    fn constructors_make_reserved_names() {
        assert!(reserved_local(&numbered("alpha", 3).to_string()));
        assert!(reserved_local(&alpha_dot(2).to_string()));
        assert!(reserved_local(&reciprocal("x1").to_string()));
        assert!(reserved_local(&local("g_floor").to_string()));
    }
}
