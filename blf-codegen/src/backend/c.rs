//! C99 export: the laws the macro generates, as a header and a source file
//! that need only `<math.h>` (and `<stdint.h>`, a freestanding header, for φ). The bindings are the Rust law's (the same
//! [`Schedule`]), the checks the same in the same order, so a C law returns
//! the error the Rust law returns and computes its values to rounding.

use std::fmt::Write;

use crate::attr::{KappaTilde, LawKind, Scalar};
use crate::design::Law;
use crate::emit::{Prec, Schedule, Step, var_name};
use crate::ir::{Func, Graph, Id, Node, Var};
use crate::names;
use crate::plan::{Barrier, Check, ErrorKind, Fixed, Input, LawPlan};

use super::docs::law_doc;

/// The two files of a C export.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CFiles {
    /// `NAME.h`: the status codes, the output struct, one `NAME_LAW_u` and
    /// one `NAME_LAW_control` per law.
    pub header: String,
    /// `NAME.c`: the laws, with their formulas as comments.
    pub source: String,
}

/// Everything the C files need.
pub(crate) struct CPlan<'a> {
    pub name: &'a str,
    pub order: usize,
    pub scalar: Scalar,
    pub graph: &'a Graph,
    pub laws: &'a [(LawKind, Law)],
    /// The module's consts: name in C, identifier (for errors) and value as
    /// written (`None`: not of the scalar type, so no law reads it).
    pub consts: &'a [(String, &'a proc_macro2::Ident, Option<&'a syn::Expr>)],
    /// The fields of the module's `Params`, if it declares one: `NAME_params`.
    pub params: Option<&'a [proc_macro2::Ident]>,
    /// The number Q of unknowns of an adaptive module (0 otherwise).
    pub unknowns: usize,
}

/// The values of the consts the laws read, in C, with the consts each
/// reads (indices into `CPlan::consts`).
struct ConstValues {
    values: Vec<Option<(String, Vec<usize>)>>,
}

/// C99 headers: a module of that name would shadow one (`NAME.h`).
const C_HEADERS: &[&str] = &[
    "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646", "limits",
    "locale", "math", "setjmp", "signal", "stdarg", "stdbool", "stddef", "stdint", "stdio",
    "stdlib", "string", "tgmath", "time", "wchar", "wctype",
];

/// The C99 keywords (and `asm`): no name of the export may be one.
const C_KEYWORDS: &[&str] = &[
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch", "typedef",
    "union", "unsigned", "void", "volatile", "while", "asm",
];

/// Names a const cannot have in the C besides the keywords: the functions'
/// own parameters and the <math.h> functions the laws call.
const C_RESERVED: &[&str] = &[
    "u",
    "out",
    "kappa",
    "yd",
    "x",
    "ka",
    "kb",
    "bounds",
    "ka_t",
    "kb_t",
    "params",
    "gamma",
    "theta_hat",
    "sqrt",
    "exp",
    "log",
    "log10",
    "log1p",
    "sin",
    "cos",
    "tan",
    "sinh",
    "cosh",
    "tanh",
    "atan",
    "pow",
    "isfinite",
    "sqrtf",
    "expf",
    "logf",
    "log10f",
    "log1pf",
    "sinf",
    "cosf",
    "tanf",
    "sinhf",
    "coshf",
    "tanhf",
    "atanf",
    "powf",
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
];

/// The status codes, in the order of `ControlError`'s variants, then the
/// parameter check the Rust law does at construction.
const STATUS: &[(&str, &str)] = &[
    ("OK", "success: the outputs are written"),
    (
        "NON_FINITE_STATE",
        "a state x_i is NaN or infinite (ControlError::NonFiniteState)",
    ),
    (
        "NON_FINITE_REFERENCE",
        "y_d or one of its derivatives is NaN or infinite (ControlError::NonFiniteReference)",
    ),
    (
        "OUTSIDE_BARRIER",
        "z1 = x1 - y_d is outside the barrier (ControlError::OutsideBarrier)",
    ),
    (
        "SINGULAR_INPUT_GAIN",
        "a non-constant g_i is non-finite or below the floor in magnitude (ControlError::SingularInputGain)",
    ),
    (
        "NON_FINITE_RESULT",
        "an intermediate or output is NaN or infinite (ControlError::NonFiniteResult)",
    ),
    (
        "INVALID_PARAMETER",
        "a kappa_i, ka, kb or gamma_q is not finite and > 0 (ParamError, which the Rust law reports at construction), or a field of params that the law reads is not finite (ControlError::NonFiniteParameter)",
    ),
    (
        "NON_FINITE_ESTIMATE",
        "an estimate theta_hat_q of an adaptive law is NaN or infinite (ControlError::NonFiniteEstimate)",
    ),
    (
        "OUTSIDE_STEP_BARRIER",
        "an error z_i of barrier(...) is outside its barrier (ControlError::OutsideStepBarrier)",
    ),
    (
        "INVALID_BOUND",
        "a moving bound ka or kb is not finite and > 0, or one of its derivatives is not finite (ControlError::InvalidMovingBound)",
    ),
];

/// The status code of a failed check (its `STATUS` name).
fn status(error: ErrorKind) -> &'static str {
    match error {
        ErrorKind::NonFiniteState => "NON_FINITE_STATE",
        ErrorKind::NonFiniteReference => "NON_FINITE_REFERENCE",
        ErrorKind::OutsideBarrier => "OUTSIDE_BARRIER",
        ErrorKind::OutsideStepBarrier => "OUTSIDE_STEP_BARRIER",
        ErrorKind::InvalidBound => "INVALID_BOUND",
        ErrorKind::SingularInputGain => "SINGULAR_INPUT_GAIN",
        ErrorKind::NonFiniteResult => "NON_FINITE_RESULT",
        // Parameters are checked with the gains (see `STATUS`).
        ErrorKind::NonFiniteParameter => "INVALID_PARAMETER",
        ErrorKind::NonFiniteEstimate => "NON_FINITE_ESTIMATE",
    }
}

/// `lowercase` of a law's struct name: `unified`, `tee2009`, … (the
/// middle of `NAME_LAW_u`).
pub(crate) fn law_name(kind: LawKind) -> String {
    kind.struct_name().to_ascii_lowercase()
}

/// A C comment block holding `text`.
fn comment(text: &str, indent: &str) -> String {
    let mut out = format!("{indent}/*\n");
    for line in text.replace("*/", "* /").lines() {
        if line.is_empty() {
            let _ = writeln!(out, "{indent} *");
        } else {
            let _ = writeln!(out, "{indent} * {line}");
        }
    }
    let _ = writeln!(out, "{indent} */");
    out
}

impl CPlan<'_> {
    fn t(&self) -> &'static str {
        self.scalar.c_type()
    }

    /// The module's first law: every law of a module has the same barrier
    /// steps and the same moving bounds.
    fn first_law(&self) -> &Law {
        &self.laws[0].1
    }

    /// The steps with a barrier on z_i (1 first, then `barrier(...)`'s).
    fn barriers(&self) -> &[usize] {
        &self.first_law().barriers
    }

    /// z1's bounds move (`time_varying_bounds`): arrays `ka_t`, `kb_t` of
    /// each bound and its derivatives.
    fn moving(&self) -> bool {
        self.first_law().moving
    }

    /// The barrier steps with fixed bounds (all, or all but z1's).
    fn constant_barriers(&self) -> &[usize] {
        self.first_law().constant_barriers()
    }

    /// What the header says of the bounds parameters.
    fn bounds_doc(&self) -> String {
        let n = self.order;
        let moving = if self.moving() {
            format!(
                "ka_t, kb_t: z1's moving barrier\n(-ka < z1 < kb) and its derivatives, ka_t = {{ka, ka', ..., ka^({n})}}"
            )
        } else {
            String::new()
        };
        let fixed = match (self.moving(), self.constant_barriers()) {
            (_, []) => String::new(),
            (false, [_]) => "ka, kb: the barrier\n(-ka < z1 < kb)".into(),
            (_, steps) => {
                let errors: Vec<String> = steps.iter().map(|i| format!("z{i}")).collect();
                format!(
                    "bounds: the barriers\n{{ka, kb}} of {} in this order (-bounds[j][0] < z_i < bounds[j][1])",
                    errors.join(", ")
                )
            }
        };
        match (moving.is_empty(), fixed.is_empty()) {
            (false, false) => format!("{moving}; {fixed}"),
            (true, _) => fixed,
            (_, true) => moving,
        }
    }

    fn param_count(&self) -> usize {
        self.params.map_or(0, <[_]>::len)
    }

    fn upper(&self) -> String {
        self.name.to_ascii_uppercase()
    }

    /// A float literal of the scalar type.
    fn lit(&self, v: f64) -> String {
        let s = format!("{v:?}");
        match self.scalar {
            Scalar::F64 => s,
            Scalar::F32 => s + "f",
        }
    }

    fn signature(&self, kind: LawKind, fast: bool) -> String {
        let (n, t, name) = (self.order, self.t(), self.name);
        let law = law_name(kind);
        let (suffix, out) = if fast {
            ("u", format!("{t} *u"))
        } else {
            ("control", format!("{name}_output *out"))
        };
        let params = if self.params.is_some() {
            format!(" const {name}_params *params,")
        } else {
            String::new()
        };
        let q = self.unknowns;
        let (gamma, theta_hat) = if q > 0 {
            (
                format!(" const {t} gamma[{q}],"),
                format!(" const {t} theta_hat[{q}],"),
            )
        } else {
            (String::new(), String::new())
        };
        // z1's bounds, or with `barrier(...)` each barrier step's (a_i, b_i);
        // moving ones first, with their derivatives.
        let moving = if self.moving() {
            format!("const {t} ka_t[{m}], const {t} kb_t[{m}]", m = n + 1)
        } else {
            String::new()
        };
        let fixed = match (self.moving(), self.constant_barriers().len()) {
            (_, 0) => String::new(),
            (false, 1) => format!("{t} ka, {t} kb"),
            (_, k) => format!("const {t} bounds[{k}][2]"),
        };
        let bounds = [moving, fixed]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(", ");
        format!(
            "int {name}_{law}_{suffix}(const {t} kappa[{n}], {bounds},{params}{gamma}\n    const {t} x[{n}],{theta_hat} const {t} yd[{}], {out})",
            n + 1
        )
    }

    /// The two files; or why this module cannot be written in C (a name C
    /// reserves, a const value the export cannot translate), with spans.
    pub fn files(&self, module: &syn::ItemMod) -> syn::Result<CFiles> {
        let mut errors: Vec<syn::Error> = Vec::new();
        let name = self.name;
        if C_HEADERS.contains(&name) {
            errors.push(syn::Error::new_spanned(
                &module.ident,
                format!("a module named `{name}` would be exported as `{name}.h`, which shadows the C header <{name}.h>: rename the module"),
            ));
        }
        let consts = self.const_values(&mut errors);
        for field in self.params.unwrap_or(&[]) {
            let name = syn::ext::IdentExt::unraw(field).to_string();
            // Members have their own namespace in C; keywords and macros do not.
            if C_KEYWORDS.contains(&name.as_str()) || self.is_macro_name(&name) {
                errors.push(syn::Error::new_spanned(
                    field,
                    format!("a parameter named `{name}` is a C keyword or macro in the exported C: rename the field"),
                ));
            }
        }
        let mut errors = errors.into_iter();
        if let Some(mut all) = errors.next() {
            for e in errors {
                all.combine(e);
            }
            return Err(all);
        }
        Ok(CFiles {
            header: self.header(),
            source: self.source(&consts),
        })
    }

    /// Translates the consts the laws read (and those their values read).
    fn const_values(&self, errors: &mut Vec<syn::Error>) -> ConstValues {
        let mut values: Vec<Option<(String, Vec<usize>)>> = vec![None; self.consts.len()];
        let mut stack: Vec<usize> = (0..self.graph.len())
            .filter_map(|i| match self.graph.node(Id::from_index(i)) {
                Node::Var(Var::Const(j)) => Some(j),
                _ => None,
            })
            .collect();
        let mut seen = vec![false; self.consts.len()];
        while let Some(i) = stack.pop() {
            if std::mem::replace(&mut seen[i], true) {
                continue;
            }
            let (name, ident, Some(expr)) = &self.consts[i] else {
                continue;
            };
            // The header's names (`ARM_OK`, `arm_phi`, …) and <math.h>'s
            // macros (`M_PI`, `FP_NAN`, …) would be shadowed or clash.
            let taken = C_KEYWORDS.contains(&name.as_str())
                || C_RESERVED.contains(&name.as_str())
                || name.starts_with(&format!("{}_", self.name))
                || self.is_macro_name(name);
            if taken {
                errors.push(syn::Error::new_spanned(
                    ident,
                    format!("a const named `{name}` clashes with a C keyword, parameter or <math.h> function in the exported C: rename it (constants are usually UPPER_CASE)"),
                ));
            }
            let mut deps = Vec::new();
            match self.const_expr(expr, &mut deps) {
                Ok(value) => {
                    stack.extend(deps.iter().copied());
                    values[i] = Some((value, deps));
                }
                Err(e) => errors.push(e),
            }
        }
        ConstValues { values }
    }

    /// Whether `name` is a macro of the header (`ARM_ORDER`, `ARM_OK`, …)
    /// or of <math.h> (`M_PI`, `FP_NAN`, `NAN`, …), which would replace it.
    fn is_macro_name(&self, name: &str) -> bool {
        name.starts_with(&format!("{}_", self.upper()))
            || name.starts_with("M_")
            || name.starts_with("FP_")
            || ["NAN", "INFINITY", "HUGE_VAL", "HUGE_VALF", "HUGE_VALL"].contains(&name)
    }

    /// A const's value in C as written (so that it is evaluated as rustc
    /// evaluates it: in the scalar type, in the order written): literals,
    /// other consts, `f64::consts::*`, `+ - * /`, unary `-`, parentheses.
    fn const_expr(&self, expr: &syn::Expr, deps: &mut Vec<usize>) -> syn::Result<String> {
        use syn::{BinOp, Expr, Lit, UnOp};
        let unsupported = |e: &dyn quote::ToTokens| {
            syn::Error::new_spanned(
                e,
                "the C export cannot translate this const's value: write it with float literals, other consts of the module, `f64::consts::*`, `+ - * /` and parentheses",
            )
        };
        match expr {
            Expr::Lit(l) => {
                let digits = match &l.lit {
                    Lit::Float(f) => f.base10_digits(),
                    // syn reads `2f64` as an integer literal with a suffix.
                    Lit::Int(i) if i.suffix().is_empty() || i.suffix() == self.scalar.name() => {
                        i.base10_digits()
                    }
                    _ => return Err(unsupported(expr)),
                };
                // A C literal without `.` or an exponent is an int: `1 / 3` is 0.
                let point = if digits.contains(['.', 'e', 'E']) {
                    ""
                } else {
                    ".0"
                };
                Ok(match self.scalar {
                    Scalar::F64 => format!("{digits}{point}"),
                    Scalar::F32 => format!("{digits}{point}f"),
                })
            }
            Expr::Paren(p) => self.const_expr(&p.expr, deps),
            Expr::Group(g) => self.const_expr(&g.expr, deps),
            Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => {
                Ok(format!("-({})", self.const_expr(&u.expr, deps)?))
            }
            Expr::Binary(b) => {
                let op = match b.op {
                    BinOp::Add(_) => "+",
                    BinOp::Sub(_) => "-",
                    BinOp::Mul(_) => "*",
                    BinOp::Div(_) => "/",
                    _ => return Err(unsupported(expr)),
                };
                let (l, r) = (
                    self.const_expr(&b.left, deps)?,
                    self.const_expr(&b.right, deps)?,
                );
                Ok(format!("({l} {op} {r})"))
            }
            Expr::Path(p) if p.qself.is_none() => {
                let segments: Vec<String> = p
                    .path
                    .segments
                    .iter()
                    .map(|s| s.ident.to_string())
                    .collect();
                if let [one] = &segments[..]
                    && let Some(j) = self
                        .consts
                        .iter()
                        .position(|(n, _, v)| n == one && v.is_some())
                {
                    deps.push(j);
                    return Ok(one.clone());
                }
                let consts_path = segments.len() >= 2
                    && segments[segments.len() - 2] == "consts"
                    && segments.iter().any(|s| s == self.scalar.name());
                match segments.last().and_then(|n| crate::names::float_const(n)) {
                    Some(v) if consts_path => Ok(match self.scalar {
                        Scalar::F64 => format!("{v:?}"),
                        Scalar::F32 => format!("{:?}f", v as f32),
                    }),
                    _ => Err(unsupported(expr)),
                }
            }
            _ => Err(unsupported(expr)),
        }
    }

    fn header(&self) -> String {
        let (n, t, name, upper) = (self.order, self.t(), self.name, self.upper());
        let mut h = format!(
            "#ifndef {upper}_H\n#define {upper}_H\n\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n\n"
        );
        let _ = writeln!(h, "/* The order n of the plant `{name}`. */");
        let _ = writeln!(h, "#define {upper}_ORDER {n}\n");
        h += &comment(
            "What each function returns: 0 on success, else the first check that\n\
             failed, in the order the Rust law checks (the outputs are then not written).",
            "",
        );
        let _ = writeln!(h, "enum {name}_status {{");
        // The step barriers' and the moving bounds' status only where a law
        // has them.
        for (k, (status, doc)) in STATUS.iter().enumerate() {
            if (*status == "OUTSIDE_STEP_BARRIER" && self.barriers().len() == 1)
                || (*status == "INVALID_BOUND" && !self.moving())
            {
                continue;
            }
            let _ = writeln!(h, "    /* {doc} */");
            let _ = writeln!(h, "    {upper}_{status} = {k},");
        }
        h += "};\n\n";
        h += &comment(
            "The outputs of a law's `control`: u, the errors z_i, the virtual\n\
             controls alpha_i (alpha_n = u), V_n and its time derivative along the\n\
             closed loop.",
            "",
        );
        let rates = if self.unknowns > 0 {
            format!("    {t} theta_hat_dot[{}];\n", self.unknowns)
        } else {
            String::new()
        };
        let _ = writeln!(
            h,
            "typedef struct {name}_output {{\n    {t} u;\n    {t} z[{n}];\n    {t} alpha[{n}];\n    {t} v;\n    {t} v_dot;\n{rates}}} {name}_output;\n"
        );
        if let Some(fields) = self.params {
            h += &comment(
                "The plant's run-time parameters (the module's `Params`), read by every\n\
                 law; each field a law reads must be finite.",
                "",
            );
            let _ = writeln!(h, "typedef struct {name}_params {{");
            for f in fields {
                let _ = writeln!(h, "    {t} {};", syn::ext::IdentExt::unraw(f));
            }
            let _ = writeln!(h, "}} {name}_params;\n");
        }
        h += &comment(
            &format!(
                "One pair per law. kappa: the gains kappa_1..kappa_{n}; {}; x: the state; yd: y_d and its derivatives up to order {n}.\n\
                 `_u` computes u alone, with the same checks; `_control` every output.{}",
                self.bounds_doc(),
                if self.unknowns > 0 {
                    "\nAn adaptive law also takes the adaptation gains gamma (Gamma = diag(gamma))\n\
                     and the estimate theta_hat, and returns theta_hat_dot = Gamma tau_n (no\n\
                     projection: Adaptation::with_box has no C counterpart yet); integrate it."
                } else {
                    ""
                }
            ),
            "",
        );
        for (kind, _) in self.laws {
            for fast in [true, false] {
                let _ = writeln!(h, "{};", self.signature(*kind, fast));
            }
        }
        let _ = writeln!(
            h,
            "\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {upper}_H */"
        );
        h
    }

    fn source(&self, consts: &ConstValues) -> String {
        let (t, name) = (self.t(), self.name);
        let mut laws = String::new();
        for (kind, law) in self.laws {
            laws += &comment(&law_doc(*kind, self.order, law), "");
            for only_u in [true, false] {
                let lp = LawPlan::new(self.graph, self.param_count(), *kind, law, only_u);
                laws += &self.function(&lp, consts);
                laws += "\n";
            }
        }
        // Only the helpers the laws call (clang warns about unused ones).
        let uses = |f: &str| laws.contains(&format!("{name}_{f}("));
        let phi = uses("phi") || uses("phi32") || uses("phi_pair");
        let mut s = format!("#include \"{name}.h\"\n\n#include <math.h>\n");
        if phi {
            // phi reads the exponent of a double (stdint.h is freestanding).
            s += "#include <stdint.h>\n";
        }
        s += "\n";
        let one = self.lit(1.0);
        if uses("powi") {
            s += "/* x^n by repeated squaring, as Rust's powi. */\n";
            let _ = writeln!(
                s,
                "static inline {t} {name}_powi({t} x, int n)\n{{\n    unsigned int e = n < 0 ? 0u - (unsigned int)n : (unsigned int)n;\n    {t} r = {one};\n    while (e) {{\n        if (e & 1u) {{\n            r *= x;\n        }}\n        e >>= 1;\n        if (e) {{\n            x *= x;\n        }}\n    }}\n    return n < 0 ? {one} / r : r;\n}}\n"
            );
        }
        if uses("ln_rem") {
            s += "/* R_k(w) = (ln(1 + w) - sum_{j<k} (-1)^(j+1) w^j / j) / w^k, operation for operation as\n * blf_runtime::barrier::ln_rem: its series below |w| = 1/2 (as many terms as |w| needs), else an upward recurrence from ln(1 + w)/w. */\n";
            s += concat!(
                "static double NAME_ln_rem(int k, double w)\n{\n",
                "    if (k < 1) {\n        k = 1;\n    }\n",
                "    double a = fabs(w);\n",
                "    if (a < 0.5) {\n",
                "        int terms = a < 0.0039 ? 8 : a < 0.0256 ? 12 : a < 0.065 ? 16 : a < 0.165 ? 24 : a < 0.261 ? 32 : a < 0.379 ? 44 : 61;\n",
                "        double acc = 0.0;\n",
                "        for (int m = terms - 1; m >= 0; m--) {\n",
                "            double sign = (m + k) % 2 == 1 ? 1.0 : -1.0;\n",
                "            acc = acc * w + sign / (double)(m + k);\n",
                "        }\n",
                "        return acc;\n",
                "    }\n",
                "    double r = log1p(w) / w;\n",
                "    for (int j = 1; j < k; j++) {\n",
                "        double sign = j % 2 == 1 ? 1.0 : -1.0;\n",
                "        r = (r - sign / (double)j) / w;\n",
                "    }\n",
                "    return r;\n",
                "}\n\n",
            )
            .replace("NAME", name)
            .as_str();
        }
        if phi {
            s += "/* phi(x) = x - ln(1 + x), without cancellation near 0, operation for operation as\n * blf_runtime::barrier::phi: 1 + x = 2^k m, m in [0.75, 1.5), ln m = f - f^2/2 + s (f^2/2 + z Q(z)).\n * Two lanes, which a vectorizing compiler runs as one (the pair below). */\n";
            s += concat!(
                "static inline void NAME_phi_lanes(const double x[2], const double y[2], double out[2])\n{\n",
                "    double scale[2];\n    double kf[2];\n    int i;\n",
                "    for (i = 0; i < 2; i++) {\n",
                "        union { double d; uint64_t u; } v;\n",
                "        uint64_t k;\n",
                "        v.d = y[i];\n",
                "        k = ((v.u + ((uint64_t)1 << 51)) >> 52) - 1023u;\n",
                "        v.u = (1023u - k) << 52;\n",
                "        scale[i] = v.d;\n",
                "        /* k as a double: the bits of 1.5 2^52 plus k. */\n",
                "        v.d = 6755399441055744.0;\n",
                "        v.u += k;\n",
                "        kf[i] = v.d - 6755399441055744.0;\n",
                "    }\n",
                "    for (i = 0; i < 2; i++) {\n",
                "        const double f = x[i] * scale[i] + (scale[i] - 1.0);\n",
                "        const double s = f / (2.0 + f);\n",
                "        const double z = s * s;\n",
                "        const double hfsq = 0.5 * f * f;\n",
                "        const double z2 = z * z;\n",
                "        const double q = (0.6666666666666666 + 0.4000000000000794 * z)\n",
                "            + z2 * (0.28571428567275936 + 0.2222222304835159 * z)\n",
                "            + (z2 * z2) * ((0.18181737626302938 + 0.15388867805613718 * z)\n",
                "                + z2 * (0.13209708242059462 + 0.13609030262858499 * z));\n",
                "        out[i] = ((x[i] - f) - kf[i] * 0.6931471805598903)\n",
                "            + ((hfsq - kf[i] * 5.497923018708371e-14) - s * (hfsq + z * q));\n",
                "    }\n",
                "}\n\n",
                "static inline double NAME_phi(double x)\n{\n",
                "    /* The second lane idles (phi(0) = 0). */\n",
                "    const double xs[2] = {x, 0.0};\n",
                "    const double y[2] = {1.0 + x, 1.0};\n",
                "    double out[2];\n",
                "    if (0.0 < y[0] && y[0] < 1e300) {\n",
                "        NAME_phi_lanes(xs, y, out);\n",
                "        return out[0];\n",
                "    }\n",
                "    /* phi(x) rounds to x from 1e300 on; +inf at -1; NaN below -1 or for NaN. */\n",
                "    return y[0] >= 1e300 ? x : y[0] == 0.0 ? HUGE_VAL : NAN;\n",
                "}\n\n",
            )
            .replace("NAME", name)
            .as_str();
        }
        if uses("phi_pair") {
            s += concat!(
                "/* phi of two arguments, bit for bit NAME_phi of each, as blf_runtime::barrier::phi_pair. */\n",
                "static inline void NAME_phi_pair(double a, double b, double *phi_a, double *phi_b)\n{\n",
                "    const double x[2] = {a, b};\n",
                "    const double y[2] = {1.0 + a, 1.0 + b};\n",
                "    double out[2];\n",
                "    if ((0.0 < y[0]) & (y[0] < 1e300) & (0.0 < y[1]) & (y[1] < 1e300)) {\n",
                "        NAME_phi_lanes(x, y, out);\n",
                "    } else {\n",
                "        out[0] = NAME_phi(a);\n",
                "        out[1] = NAME_phi(b);\n",
                "    }\n",
                "    *phi_a = out[0];\n",
                "    *phi_b = out[1];\n",
                "}\n\n",
            )
            .replace("NAME", name)
            .as_str();
        }
        if uses("phi32") {
            let _ = writeln!(
                s,
                "/* phi in float: evaluated in double and rounded once, as blf_runtime's phi32. */\nstatic inline float {name}_phi32(float x)\n{{\n    return (float){name}_phi((double)x);\n}}\n"
            );
        }
        let _ = writeln!(
            s,
            "/* Finite and > 0, as Gains::new and Bounds::new require. */\nstatic inline int {name}_positive({t} v)\n{{\n    return isfinite(v) && v > 0;\n}}\n"
        );
        s + &laws
    }

    /// One planned law function: parameters checked, inputs read and
    /// checked, the bindings, the law's checks, the outputs.
    fn function(&self, lp: &LawPlan<'_>, consts: &ConstValues) -> String {
        let (n, t, name, upper) = (self.order, self.t(), self.name, self.upper());
        let (kind, law, fast) = (lp.kind, lp.law, lp.only_u);
        let mut schedule = Schedule::new(self.graph, &lp.roots, &lp.named);

        let mut f = format!("{}\n{{\n", self.signature(kind, fast));
        let ret = |status: &str| format!("return {upper}_{status};");
        let fail = |check: &Check| ret(status(check.error()));
        let q = self.unknowns;
        // What the Rust law checks when it is built (Gains::new, Bounds::new).
        let bounds: Vec<String> = match (self.moving(), self.constant_barriers().len()) {
            (false, 1) => vec!["ka".into(), "kb".into()],
            (_, k) => (0..k)
                .flat_map(|j| [format!("bounds[{j}][0]"), format!("bounds[{j}][1]")])
                .collect(),
        };
        let positive: Vec<String> = (0..n)
            .map(|i| format!("{name}_positive(kappa[{i}])"))
            .chain(bounds.iter().map(|b| format!("{name}_positive({b})")))
            .chain((0..q).map(|j| format!("{name}_positive(gamma[{j}])")))
            .collect();
        let _ = writeln!(
            f,
            "    if (!({})) {{\n        {}\n    }}",
            positive.join(" && "),
            ret("INVALID_PARAMETER")
        );
        // The parameters in one test (one status for all of them), then
        // each input read into its local and checked.
        let fields = self.params.unwrap_or(&[]);
        let read: Vec<String> = lp
            .input_checks
            .iter()
            .filter_map(|c| match c {
                Check::Param(k) => Some(format!(
                    "isfinite(params->{})",
                    syn::ext::IdentExt::unraw(&fields[*k])
                )),
                _ => None,
            })
            .collect();
        if !read.is_empty() {
            let _ = writeln!(
                f,
                "    if (!({})) {{\n        {}\n    }}",
                read.join(" && "),
                ret(status(ErrorKind::NonFiniteParameter))
            );
        } else if self.params.is_some() {
            // Every field this function could read is an adapted one.
            f += "    (void)params;\n";
        }
        for check in &lp.input_checks {
            let &Check::Input(input, k) = check else {
                continue;
            };
            let (local, array, index) = (input.local(k), input.name(), k - input.first());
            // A moving bound: `ka_t[m]`, its value positive.
            let (array, test) = match input {
                Input::LowerBound | Input::UpperBound if k == 0 => (
                    format!("{array}_t"),
                    format!("isfinite({local}) && {local} > 0"),
                ),
                Input::LowerBound | Input::UpperBound => {
                    (format!("{array}_t"), format!("isfinite({local})"))
                }
                _ => (array.to_string(), format!("isfinite({local})")),
            };
            let _ = writeln!(
                f,
                "    const {t} {local} = {array}[{index}];\n    if (!({test})) {{\n        {}\n    }}",
                fail(check)
            );
        }
        for j in 1..=q {
            if lp.reads(Var::Gamma(j)) {
                let _ = writeln!(f, "    const {t} gamma{j} = gamma[{}];", j - 1);
            }
        }
        for i in 1..=n {
            if lp.reads(Var::Kappa(i)) {
                let _ = writeln!(f, "    const {t} kappa{i} = kappa[{}];", i - 1);
            }
        }
        let multi = self.moving() || self.barriers().len() > 1;
        for (j, &i) in self.constant_barriers().iter().enumerate() {
            let local = |name: &str| names::step_local(name, i).to_string();
            let (ka, kb) = (local("ka"), local("kb"));
            if multi {
                let _ = writeln!(
                    f,
                    "    const {t} {ka} = bounds[{j}][0];\n    const {t} {kb} = bounds[{j}][1];"
                );
            }
            if let Some(Fixed::KappaTilde(kt)) = lp.shape.fixed
                && lp.reads(Var::KappaTilde(i))
            {
                let value = match kt {
                    KappaTilde::Tight => format!("({ka} + {kb}) / {}", self.lit(4.0)),
                    KappaTilde::Paper => {
                        format!("{ka} < {kb} ? {kb} * {kb} / {ka} : {ka} * {ka} / {kb}")
                    }
                };
                let _ = writeln!(f, "    const {t} {} = {value};", local("kappa_tilde"));
            }
            if lp.reads(Var::KMin(i)) || lp.shape.barrier == Barrier::Symmetric {
                let _ = writeln!(
                    f,
                    "    const {t} {} = {ka} < {kb} ? {ka} : {kb};",
                    local("k")
                );
            }
        }
        for (c, value) in self.needed_consts(lp, consts) {
            let _ = writeln!(f, "    const {t} {c} = {value};");
        }

        let mut body = String::new();
        let bind =
            |schedule: &mut Schedule<'_>, targets: &[Id], body: &mut String| {
                schedule.steps(targets, |sched, step| {
                let c = CRender {
                    plan: self,
                    sched: Some(sched),
                };
                let _ = match step {
                    Step::Reciprocal { name, den } => {
                        writeln!(
                            body,
                            "    const {t} {name} = {} / {};",
                            self.lit(1.0),
                            c.operand(den, Prec::Unary)
                        )
                    }
                    Step::Bind { name, id } => {
                        writeln!(body, "    const {t} {name} = {};", c.render_node(id).0)
                    }
                    // f32 laws: two calls of phi32 (the same values).
                    Step::PhiPair { names, ids, .. } if self.scalar == Scalar::F32 => {
                        names.iter().zip(ids).try_for_each(|(n, id)| {
                            writeln!(body, "    const {t} {n} = {};", c.render_node(id).0)
                        })
                    }
                    Step::PhiPair { names: [a, b], args, .. } => {
                        let [x, y] = args.map(|x| c.value(x));
                        let name = &self.name;
                        writeln!(
                            body,
                            "    {t} {a};\n    {t} {b};\n    {name}_phi_pair({x}, {y}, &{a}, &{b});"
                        )
                    }
                };
            });
            };
        // A computed value's check, where its inputs exist.
        let value_check = |c: &CRender<'_>, check: &Check| -> String {
            let failed = match check {
                Check::Barrier { step, z, symmetric } => {
                    let z = c.value(*z);
                    let local = |name: &str| names::step_local(name, *step).to_string();
                    let (a, b) = if *symmetric {
                        (local("k"), local("k"))
                    } else {
                        (local("ka"), local("kb"))
                    };
                    format!("!(-{a} < {z} && {z} < {b})")
                }
                Check::Gain { id, .. } => {
                    let v = c.value(*id);
                    format!("!(isfinite({v}) && ({v} >= g_floor || {v} <= -g_floor))")
                }
                Check::Finite { id, .. } => format!("!isfinite({})", c.value(*id)),
                // Read and checked with the inputs, above.
                Check::Param(_) | Check::Input(..) => return String::new(),
            };
            format!("    if ({failed}) {{\n        {}\n    }}\n", fail(check))
        };
        bind(&mut schedule, &[law.z[0]], &mut body);
        let c = CRender {
            plan: self,
            sched: Some(&schedule),
        };
        body += &value_check(&c, &lp.z1_check);
        if lp.shape.switched && lp.reads(Var::KSwitch) {
            let _ = writeln!(
                body,
                "    const {t} kq = {} > 0 ? kb : ka;",
                c.value(law.z[0])
            );
        }
        bind(&mut schedule, &lp.roots, &mut body);
        let c = CRender {
            plan: self,
            sched: Some(&schedule),
        };
        if lp
            .value_checks
            .iter()
            .any(|c| matches!(c, Check::Gain { .. }))
        {
            let _ = writeln!(body, "    const {t} g_floor = {};", self.lit(1e-6));
        }
        for check in &lp.value_checks {
            body += &value_check(&c, check);
        }
        for output in &lp.outputs {
            for (i, &id) in output.values.iter().enumerate() {
                let value = c.value(id);
                let _ = match (fast, output.array) {
                    (true, _) => writeln!(body, "    *{} = {value};", output.name),
                    (false, false) => writeln!(body, "    out->{} = {value};", output.name),
                    (false, true) => writeln!(body, "    out->{}[{i}] = {value};", output.name),
                };
            }
        }
        f += &body;
        let _ = writeln!(f, "    {}\n}}", ret("OK"));
        f
    }

    /// The consts a function reads, each after the consts its value reads,
    /// with their values in C.
    fn needed_consts(&self, lp: &LawPlan<'_>, consts: &ConstValues) -> Vec<(String, String)> {
        fn visit(consts: &ConstValues, i: usize, seen: &mut [bool], order: &mut Vec<usize>) {
            if std::mem::replace(&mut seen[i], true) {
                return;
            }
            if let Some((_, deps)) = &consts.values[i] {
                for &j in deps {
                    visit(consts, j, seen, order);
                }
            }
            order.push(i);
        }
        let mut order = Vec::new();
        let mut seen = vec![false; self.consts.len()];
        for i in 0..self.consts.len() {
            if lp.reads(Var::Const(i)) {
                visit(consts, i, &mut seen, &mut order);
            }
        }
        order
            .into_iter()
            .filter_map(|i| {
                let (value, _) = consts.values[i].as_ref()?;
                Some((self.consts[i].0.clone(), value.clone()))
            })
            .collect()
    }
}

/// C expressions of a schedule's nodes (without one: every node inlined).
struct CRender<'s> {
    plan: &'s CPlan<'s>,
    sched: Option<&'s Schedule<'s>>,
}

impl CRender<'_> {
    fn value(&self, id: Id) -> String {
        self.render(id).0
    }

    fn render(&self, id: Id) -> (String, Prec) {
        match self.sched.and_then(|s| s.binding(id)) {
            Some(name) => (name.to_string(), Prec::Atom),
            None => self.render_node(id),
        }
    }

    fn operand(&self, id: Id, min: Prec) -> String {
        let (s, prec) = self.render(id);
        if prec < min { format!("({s})") } else { s }
    }

    fn call(&self, f: &str, args: &str) -> String {
        match self.plan.scalar {
            Scalar::F64 => format!("{f}({args})"),
            Scalar::F32 => format!("{f}f({args})"),
        }
    }

    fn render_node(&self, id: Id) -> (String, Prec) {
        let name = self.plan.name;
        match self.plan.graph.node(id) {
            Node::Num(bits) => {
                let v = f64::from_bits(bits);
                let lit = self.plan.lit(v.abs());
                if v.is_sign_negative() {
                    (format!("-{lit}"), Prec::Unary)
                } else {
                    (lit, Prec::Atom)
                }
            }
            Node::Var(Var::Const(i)) => (self.plan.consts[i].0.clone(), Prec::Atom),
            Node::Var(Var::Param(k)) => {
                let field = self
                    .plan
                    .params
                    .map(|f| syn::ext::IdentExt::unraw(&f[k]).to_string());
                (format!("params->{}", field.unwrap_or_default()), Prec::Atom)
            }
            // Every other variable has a local (`var_name`).
            Node::Var(v) => (var_name(v).unwrap_or_default(), Prec::Atom),
            Node::Add(a, b) => (
                format!(
                    "{} + {}",
                    self.operand(a, Prec::Sum),
                    self.operand(b, Prec::Product)
                ),
                Prec::Sum,
            ),
            Node::Sub(a, b) => (
                format!(
                    "{} - {}",
                    self.operand(a, Prec::Sum),
                    self.operand(b, Prec::Product)
                ),
                Prec::Sum,
            ),
            Node::Mul(a, b) => (
                format!(
                    "{} * {}",
                    self.operand(a, Prec::Product),
                    self.operand(b, Prec::Unary)
                ),
                Prec::Product,
            ),
            Node::Div(a, b) => {
                let l = self.operand(a, Prec::Product);
                match self.sched.and_then(|s| s.reciprocal(b)) {
                    Some(inv) if self.plan.graph.num_value(a) == Some(1.0) => {
                        (inv.to_string(), Prec::Atom)
                    }
                    Some(inv) => (format!("{l} * {inv}"), Prec::Product),
                    None => (
                        format!("{l} / {}", self.operand(b, Prec::Unary)),
                        Prec::Product,
                    ),
                }
            }
            Node::Neg(a) => (format!("-{}", self.operand(a, Prec::Atom)), Prec::Unary),
            Node::Powi(a, k) => (format!("{name}_powi({}, {k})", self.value(a)), Prec::Atom),
            Node::Powf(a, c) => (
                self.call("pow", &format!("{}, {}", self.value(a), self.value(c))),
                Prec::Atom,
            ),
            Node::Call(f, a) => {
                let x = self.value(a);
                let s = match f {
                    Func::Phi => match self.plan.scalar {
                        Scalar::F64 => format!("{name}_phi({x})"),
                        Scalar::F32 => format!("{name}_phi32({x})"),
                    },
                    Func::Ln => self.call("log", &x),
                    Func::Ln1p => self.call("log1p", &x),
                    Func::LnRem(k) => match self.plan.scalar {
                        Scalar::F64 => format!("{name}_ln_rem({k}, {x})"),
                        Scalar::F32 => format!("(float){name}_ln_rem({k}, (double)({x}))"),
                    },
                    other => self.call(other.name(), &x),
                };
                (s, Prec::Atom)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// The C of every law of a plant with a const, in f64 and f32.
    fn exported(scalar: &str) -> crate::CFiles {
        let t = scalar;
        let source = format!(
            "#[blf_controller(laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal), scalar = {t})]
            mod arm {{
                const MGL: {t} = 9.81 * 0.2;
                const B: {t} = MGL / 4.0 + core::{t}::consts::PI;
                fn f1(_x1: {t}) -> {t} {{ 0.0 }}
                fn g1(_x1: {t}) -> {t} {{ 1.0 }}
                fn f2(x1: {t}, x2: {t}) -> {t} {{ -MGL * x1.sin() - B * x2 }}
                fn g2(x1: {t}, _x2: {t}) -> {t} {{ 2.0 + x1.cos() }}
            }}"
        );
        let file = syn::parse_file(&source).unwrap();
        crate::plant_modules(&file)[0].export_c().unwrap()
    }

    #[test]
    fn only_math_h_and_stdint_h_no_globals_no_allocation() {
        for t in ["f64", "f32"] {
            let c = exported(t);
            let includes: Vec<&str> = c
                .source
                .lines()
                .filter(|l| l.starts_with("#include"))
                .collect();
            assert_eq!(
                includes,
                [
                    "#include \"arm.h\"",
                    "#include <math.h>",
                    "#include <stdint.h>"
                ]
            );
            for line in c.source.lines().chain(c.header.lines()) {
                // At file scope only preprocessor lines, comments, the enum
                // and struct, the static inline helpers and the laws.
                let file_scope = [
                    "#",
                    "/*",
                    " *",
                    "*/",
                    "{",
                    "}",
                    "static inline ",
                    "enum arm_status {",
                    "typedef struct arm_output {",
                    "extern \"C\" {",
                ];
                let law = line.starts_with("int arm_")
                    && (line.contains("_u(const ") || line.contains("_control(const "));
                assert!(
                    line.is_empty()
                        || line.starts_with("    ")
                        || law
                        || file_scope.iter().any(|p| line.starts_with(p)),
                    "{line}"
                );
                for word in ["malloc", "calloc", "free(", "alloca"] {
                    assert!(!line.contains(word), "{line}");
                }
            }
            // Twelve functions, each returning a status.
            assert_eq!(c.header.matches("int arm_").count(), 12, "{}", c.header);
        }
    }

    /// The export of a one-state plant with `items` added to the module.
    fn export(module: &str, items: &str) -> syn::Result<crate::CFiles> {
        let source = format!(
            "#[blf_controller]
            mod {module} {{
                {items}
                fn f1(x1: f64) -> f64 {{ -X0 * x1 }}
                fn g1(_x1: f64) -> f64 {{ 1.0 }}
            }}"
        );
        let file = syn::parse_file(&source).unwrap();
        crate::plant_modules(&file)[0].export_c()
    }

    #[test]
    fn names_c_reserves_and_untranslatable_consts_are_errors() {
        let ok = "const X0: f64 = 2.0;";
        assert!(export("arm", ok).is_ok());
        let e = export("math", ok).unwrap_err().to_string();
        assert!(e.contains("shadows the C header <math.h>"), "{e}");
        // A lowercase const is legal Rust, but `out` is a C parameter.
        let e = export("arm", "const out: f64 = 1.0; const X0: f64 = out;")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a const named `out` clashes"), "{e}");
        for name in ["ARM_OUTSIDE_BARRIER", "arm_phi", "M_PI", "NAN", "sinf"] {
            let e = export(
                "arm",
                &format!("const {name}: f64 = 1.0; const X0: f64 = {name};"),
            )
            .unwrap_err()
            .to_string();
            assert!(
                e.contains(&format!("a const named `{name}` clashes")),
                "{e}"
            );
        }
        let e = export("arm", "const X0: f64 = 3u8 as f64;")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot translate this const's value"), "{e}");
        // Suffixed and exponent literals stay floating point in C.
        let c = export("arm", "const X0: f64 = 1f64 / 3f64 + 2e-3 * 4.5f64;").unwrap();
        assert!(
            c.source
                .contains("const double X0 = ((1.0 / 3.0) + (2e-3 * 4.5));"),
            "{}",
            c.source
        );
        // Consts the laws do not read need no translation.
        assert!(
            export(
                "arm",
                "const UNUSED: f64 = f64::EPSILON; const X0: f64 = 2.0;"
            )
            .is_ok()
        );
    }

    #[test]
    fn params_become_a_struct_and_c_keywords_or_macros_are_errors() {
        let export = |fields: &str, body: &str| {
            let source = format!(
                "#[blf_controller]
                mod arm {{
                    pub struct Params {{ {fields} }}
                    fn f1(x1: f64, p: &Params) -> f64 {{ {body} }}
                    fn g1(_x1: f64, _p: &Params) -> f64 {{ 1.0 }}
                }}"
            );
            let file = syn::parse_file(&source).unwrap();
            crate::plant_modules(&file)[0].export_c()
        };
        let c = export("pub mass: f64, pub u: f64", "-p.u * x1 / p.mass").unwrap();
        assert!(
            c.header.contains(
                "typedef struct arm_params {\n    double mass;\n    double u;\n} arm_params;"
            ),
            "{}",
            c.header
        );
        assert!(
            c.header
                .contains("double ka, double kb, const arm_params *params,"),
            "{}",
            c.header
        );
        assert!(
            c.source
                .contains("if (!(isfinite(params->u) && isfinite(params->mass))) {")
                || c.source
                    .contains("if (!(isfinite(params->mass) && isfinite(params->u))) {"),
            "{}",
            c.source
        );
        for field in ["double", "M_PI", "ARM_ORDER", "NAN"] {
            let e = export(&format!("pub {field}: f64"), &format!("p.{field} * x1"))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains(&format!(
                    "a parameter named `{field}` is a C keyword or macro"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn consts_come_before_their_uses_in_their_type() {
        // As written, so that C evaluates them as rustc does.
        let c = exported("f64");
        let mgl = c.source.find("const double MGL = (9.81 * 0.2);");
        let b = c
            .source
            .find("const double B = ((MGL / 4.0) + 3.141592653589793);");
        assert!(mgl.is_some() && b.is_some() && mgl < b, "{}", c.source);
        let c = exported("f32");
        assert!(
            c.source.contains("const float MGL = (9.81f * 0.2f);"),
            "{}",
            c.source
        );
        assert!(c.source.contains("+ 3.1415927f);"), "{}", c.source);
        assert!(c.source.contains("sinf(x1)") && c.source.contains("cosf(x1)"));
        assert!(c.header.contains("float v_dot;"));
    }
}
