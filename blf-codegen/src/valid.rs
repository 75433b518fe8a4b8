//! Validate: the rules that need the plant's expressions rather than its
//! syntax, on the lowered model (after `lower`, before `design`), every
//! violation reported at the function's name.

use crate::check::Model;
use crate::errors::Errors;
use crate::ir::Var;
use crate::lower::LoweredPlant;

/// The rule of adaptive laws (linear in the unknown parameters, known
/// input gains), on the lowered plant: each ∂f_i/∂θ_q is free of θ, and no
/// g_i reads θ.
pub fn validate(model: &Model<'_>, plant: &mut LoweredPlant) -> syn::Result<()> {
    let LoweredPlant { graph, f, g } = plant;
    let mut errors = Errors::default();
    let Some(params) = &model.params else {
        return Ok(());
    };
    let unknowns = params.unknowns();
    let is_theta = |v: Var| matches!(v, Var::ThetaHat(_));
    // The unknowns an expression reads, by name.
    let read_by = |graph: &crate::ir::Graph, id: crate::ir::Id| -> Vec<String> {
        (1..=unknowns.len())
            .filter(|&q| graph.mentions(id, |v| v == Var::ThetaHat(q)))
            .map(|q| format!("`{}`", unknowns[q - 1]))
            .collect()
    };
    for (i, &gi) in g.iter().enumerate() {
        if graph.mentions(gi, is_theta) {
            let names = read_by(graph, gi);
            errors.push_spanned(
                &model.g[i].item.sig.ident,
                format!(
                    "`g{}` depends on {}, which `adapt(...)` marks unknown: an adaptive law divides by the g_i, so they must be known; only the f_i may contain unknown parameters",
                    i + 1,
                    names.join(", ")
                ),
            );
        }
    }
    for (i, &fi) in f.iter().enumerate() {
        for (q, name) in unknowns.iter().enumerate() {
            let phi = crate::diff::partial_in(Var::ThetaHat(q + 1)).apply(graph, fi);
            if graph.mentions(phi, is_theta) {
                let read = read_by(graph, phi);
                errors.push_spanned(
                    &model.f[i].item.sig.ident,
                    format!(
                        "`f{}` is not linear in the unknown parameters: ∂f{}/∂{name} still reads {} (as in `{name} * {name}`, `{name}.sin()` or a product of two unknowns); an adaptive law needs f_i = f_i⁰ + Σ φ_i·θ with each φ_i free of θ",
                        i + 1,
                        i + 1,
                        read.join(", ")
                    ),
                );
            }
        }
    }
    errors.finish(())
}
