//! Text: labels with `_`/`^` as Unicode sub/superscripts, numbers with a
//! Unicode minus, units, and the bundled font.

use std::sync::OnceLock;

use plotters::style::{FontDesc, FontStyle, IntoFont};

use super::PlotError;

/// Up to 4 significant digits, trailing zeros dropped, Unicode minus.
pub(super) fn fmt_num(v: f64) -> String {
    let s = if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if !(1e-4..1e6).contains(&v.abs()) {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    } else {
        let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    s.replace('-', "\u{2212}")
}

/// `label [unit]`, or the label alone without a unit.
pub(super) fn with_unit(label: &str, unit: &str) -> String {
    if unit.is_empty() {
        label.to_string()
    } else {
        format!("{label} [{unit}]")
    }
}

/// `_x` / `_{xy}` and `^x` / `^{xy}` as Unicode sub/superscripts where every
/// character has one, as plain characters otherwise; `\_`, `\^` and `\\`
/// as `_`, `^` and `\`.
pub(super) fn plain(label: &str) -> String {
    const SUB: (&str, &str) = ("0123456789+-aeiknxtj", "₀₁₂₃₄₅₆₇₈₉₊₋ₐₑᵢₖₙₓₜⱼ");
    const SUP: (&str, &str) = ("0123456789+-−ntip", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁻ⁿᵗⁱᵖ");
    let mut out = String::new();
    let mut chars = label.chars().peekable();
    while let Some(c) = chars.next() {
        let (from, to) = match c {
            '\\' if matches!(chars.peek(), Some('_' | '^' | '\\')) => {
                out.extend(chars.next());
                continue;
            }
            '_' => SUB,
            '^' => SUP,
            // The font has no combining marks: κ̃ is written κ~.
            '\u{303}' => {
                out.push('~');
                continue;
            }
            _ => {
                out.push(c);
                continue;
            }
        };
        let group: String = if chars.peek() == Some(&'{') {
            chars.next();
            chars.by_ref().take_while(|&c| c != '}').collect()
        } else {
            chars.next().map(String::from).unwrap_or_default()
        };
        let mapped: Option<String> = group
            .chars()
            .map(|g| {
                from.chars()
                    .position(|f| f == g)
                    .and_then(|k| to.chars().nth(k))
            })
            .collect();
        out.push_str(&mapped.unwrap_or(group));
    }
    out
}

/// The bundled font at `size` device pixels.
pub(super) fn font(size: u32) -> FontDesc<'static> {
    ("sans-serif", f64::from(size)).into_font()
}

/// Registers the bundled DejaVu Sans as plotters' "sans-serif" (once).
pub(super) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Backend(
            "the bundled DejaVu Sans font could not be loaded".into(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_become_unicode_or_plain_text() {
        assert_eq!(plain("z_1"), "z₁");
        assert_eq!(plain("y_d"), "yd");
        assert_eq!(plain("k_{b1}"), "kb1");
        assert_eq!(plain("e^{-t}"), "e⁻ᵗ");
        assert_eq!(plain("x_{12} and u"), "x₁₂ and u");
        assert_eq!(plain("κ\u{303}_1"), "κ~₁");
        // Escapes: an underscore, a caret and a backslash as themselves.
        assert_eq!(plain(r"u\_max"), "u_max");
        assert_eq!(plain(r"a\^b \\ c\d"), r"a^b \ c\d");
        assert_eq!(plain(r"x\_1_2"), "x_1₂");
        assert_eq!(fmt_num(-0.46), "−0.46");
        assert_eq!(fmt_num(119.157485), "119.2");
        assert_eq!(fmt_num(2.5e-7), "2.5e−7");
    }
}
