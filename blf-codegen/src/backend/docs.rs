//! The generated laws' documentation, for every back end: each law's
//! formulas (V₁, ∂V₁/∂z₁, the damping d₁, the cross term, V̇ₙ), as
//! `cargo doc` and `cargo expand` show them and the C's comments.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use crate::attr::{KappaTilde, LawKind};
use crate::design::Law;

/// `#[doc]` attributes, one per line of `text`, as raw strings (so that
/// `cargo expand` shows κ̃ and not an escape sequence).
pub(crate) fn docs(text: &str) -> TokenStream {
    text.lines()
        .map(|line| {
            let hashes = if line.contains("\"#") { "##" } else { "#" };
            let lit: Literal = format!("r{hashes}\" {line}\"{hashes}")
                .parse()
                .unwrap_or_else(|_| Literal::string(line));
            quote!(#[doc = #lit])
        })
        .collect()
}

/// The doc of a law's struct, with its barrier steps and moving bounds.
pub(crate) fn law_doc(kind: LawKind, order: usize, law: &Law) -> String {
    let (barriers, moving) = (&law.barriers, law.moving);
    let mut doc = static_doc(kind, order);
    if moving {
        doc += "\n\n`time_varying_bounds`: z1's bounds ka(t), kb(t) come with each reference \
                (`Reference::with_bounds`, ka⁽ᵐ⁾ and kb⁽ᵐ⁾ for m = 0..n), κ̃ᵢ = (aᵢ + bᵢ)/4 on every \
                barrier step, and α₁'s damping adds T₁ = (∂V₁/∂ka·ka′ + ∂V₁/∂kb·kb′)/r(z₁) = \
                z₁·(ka′·(kb−z₁)/(ka+z₁)·R₂(−z₁/(ka+z₁)) + kb′·(ka+z₁)/(kb−z₁)·R₂(z₁/(kb−z₁)))/(ka+kb), \
                with R₂(w) = −φ(w)/w² (`barrier::ln_rem`), which cancels what the moving bounds add \
                to V̇₁: V̇ₙ is the same sum. The α̇ carry ka⁽ᵐ⁾, kb⁽ᵐ⁾ as they carry y_d⁽ᵐ⁾.";
    }
    if barriers.len() < 2 {
        return doc;
    }
    let steps: Vec<String> = barriers[1..].iter().map(|i| format!("z{i}")).collect();
    let q = match kind {
        LawKind::Sblf => "kᵢ² − zᵢ² with kᵢ = min(aᵢ, bᵢ)",
        LawKind::Universal => "((aᵢ+zᵢ)(bᵢ−zᵢ))³/((aᵢ·bᵢ)²·(aᵢ·bᵢ + zᵢ²))",
        _ => "(aᵢ+zᵢ)(bᵢ−zᵢ)/(aᵢ+bᵢ)",
    };
    format!(
        "{doc}\n\n`barrier({})`: each of these errors carries step 1's barrier with bounds of its own, \
         −aᵢ < zᵢ < bᵢ (its entry of the bounds array), checked by `control` and `u` \
         (`ControlError::OutsideStepBarrier`). On such a step Vᵢ, rᵢ = ∂Vᵢ/∂zᵢ and the damping dᵢ are step 1's \
         with (ka, kb, κ₁) replaced by (aᵢ, bᵢ, κᵢ), qᵢ = zᵢ/rᵢ = {q}, and \
         αᵢ = (−fᵢ − gᵢ₋₁·rᵢ₋₁·qᵢ − dᵢ + α̇ᵢ₋₁)/gᵢ; the step after it takes gᵢ·rᵢ as its cross term. \
         Vₙ = Σ Vᵢ and V̇ₙ = −Σ rᵢ·dᵢ exactly: on these steps Vᵢ and rᵢ·dᵢ take the place of zᵢ²/2 and \
         κᵢ·zᵢ² in the sums above.",
        steps.join(", ")
    )
}

fn static_doc(kind: LawKind, order: usize) -> String {
    let common = "Steps i ≥ 2 are shared by every law: z₂ = x₂ − α₁, α₂ = (−f₂ − g₁·∂V₁/∂z₁ − κ₂·z₂ + α̇₁)/g₂, \
                  αᵢ = (−fᵢ − gᵢ₋₁·zᵢ₋₁ − κᵢ·zᵢ + α̇ᵢ₋₁)/gᵢ, u = αₙ, Vₙ = V₁ + Σᵢ₌₂ zᵢ²/2; \
                  α̇ is the exact Lie derivative along the plant, generated at compile time.";
    match kind {
        LawKind::Unified(kt) => {
            let text = match kt {
                KappaTilde::Paper => "κ̃₁ = max(ka, kb)²/min(ka, kb) (the paper's)",
                KappaTilde::Tight => {
                    "κ̃₁ = (ka + kb)/4 (`kappa_tilde = tight`: the same guarantee V̇ₙ ≤ −k̃·Vₙ with far less effort, since V₁ ≤ (ka + kb)/4·r²)"
                }
            };
            format!(
                "The paper's unified asymmetric barrier-Lyapunov backstepping law (smooth, no switching).\n\n\
                     * V₁(z₁) = ka·ln(ka/(ka+z₁)) + kb·ln(kb/(kb−z₁)) on (−ka, kb)\n\
                     * ∂V₁/∂z₁ = r(z₁) = (ka+kb)·z₁/((ka+z₁)(kb−z₁))\n\
                     * α₁ damping d₁ = κ₁·κ̃₁·r(z₁), with {text}\n\
                     * cross term entering α₂: g₁·r(z₁)\n\
                     * V̇ₙ = −κ₁·κ̃₁·r(z₁)² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
            )
        }
        LawKind::Tee2009 { p, .. } => format!(
            "Tee, Ge & Tay (2009) switched asymmetric log barrier of order p = {p}, the paper's comparison law.\n\n\
                 With q = 1 for z₁ > 0 and 0 otherwise, k_q = q·kb + (1−q)·ka (piecewise constant, derivative 0):\n\n\
                 * V₁(z₁) = (1/p)·ln(k_q^p/(k_q^p − z₁^p))\n\
                 * ∂V₁/∂z₁ = z₁^(p−1)/(k_q^p − z₁^p)\n\
                 * α₁ damping d₁ = κ₁·(k_q^p − z₁^p)·z₁^(p−1)\n\
                 * cross term entering α₂: g₁·z₁^(p−1)/(k_q^p − z₁^p)\n\
                 * V̇ₙ = −κ₁·z₁^(2p−2) − Σᵢ₌₂ κᵢ·zᵢ²\n\n\
                 α₁ is only C^(p−2) at z₁ = 0 while u contains its (n−1)-th derivative, so with p = n (= {order} here \
                 when p = {order}) u jumps when z₁ crosses 0; choose an even p ≥ n + 1 for a continuous u. The law \
                 reports z₁ as its switching function so the simulator stops on each switch.\n\n{common}"
        ),
        LawKind::Sblf => format!(
            "Symmetric log barrier (Tee 2009 SBLF) with k = min(ka, kb).\n\n\
                 * V₁(z₁) = ½·ln(k²/(k² − z₁²)) on (−k, k)\n\
                 * ∂V₁/∂z₁ = z₁/(k² − z₁²)\n\
                 * α₁ damping d₁ = κ₁·(k² − z₁²)·z₁\n\
                 * cross term entering α₂: g₁·z₁/(k² − z₁²)\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
        ),
        LawKind::Quadratic => format!(
            "Plain backstepping with a quadratic V₁: no constraint (the textbook baseline); `control` accepts any z₁.\n\n\
                 * V₁(z₁) = z₁²/2\n\
                 * ∂V₁/∂z₁ = z₁\n\
                 * α₁ damping d₁ = κ₁·z₁\n\
                 * cross term entering α₂: g₁·z₁\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
        ),
        LawKind::Tan => format!(
            "Tangent-type barrier, asymmetric: k_q = kb for z₁ > 0, ka otherwise (symmetric when ka = kb).\n\n\
                 With θ = π·z₁²/(2k_q²):\n\n\
                 * V₁(z₁) = (k_q²/π)·tan θ on (−ka, kb)\n\
                 * ∂V₁/∂z₁ = z₁/cos²θ\n\
                 * α₁ damping d₁ = κ₁·z₁·cos²θ, so that V̇₁ = −κ₁·z₁² + cross term\n\
                 * cross term entering α₂: g₁·z₁/cos²θ\n\
                 * V̇ₙ = −κ₁·z₁² − Σᵢ₌₂ κᵢ·zᵢ²\n\n\
                 The switch of k_q changes only terms of order z₁⁵ and up; the law reports z₁ as its switching \
                 function so the simulator stops on each switch.\n\n{common}"
        ),
        LawKind::Universal => format!(
            "Jin's universal barrier: smooth and asymmetric without switching.\n\n\
                 * s(z₁) = ka·kb·z₁/((ka+z₁)(kb−z₁)), s′(z₁) = ka·kb·(ka·kb + z₁²)/((ka+z₁)²(kb−z₁)²)\n\
                 * V₁(z₁) = s²/2 on (−ka, kb)\n\
                 * ∂V₁/∂z₁ = s·s′\n\
                 * α₁ damping d₁ = κ₁·s/s′, so that V̇₁ = −κ₁·s² + cross term\n\
                 * cross term entering α₂: g₁·s·s′\n\
                 * V̇ₙ = −κ₁·s(z₁)² − Σᵢ₌₂ κᵢ·zᵢ²\n\n{common}"
        ),
    }
}
