//! Lower: the bodies of f_i and g_i → IR nodes over x1..x_i.
//!
//! Only smooth real expressions are accepted; everything else is rejected
//! with a span, never silently mis-differentiated.

use syn::spanned::Spanned;
use syn::{BinOp, Block, Expr, ExprLit, Ident, Lit, Pat, Stmt, UnOp};

use crate::attr::Scalar;
use crate::check::{CheckedFn, Model};
use crate::errors::Errors;
use crate::ir::{Func, Graph, Id, Var};
use crate::names;
use crate::parse::ModuleConst;

const SUPPORTED: &str =
    "sqrt, exp, ln, log10, sin, cos, tan, sinh, cosh, tanh, atan, recip, powi, powf";

/// Methods that exist on f64 but are not smooth everywhere.
const NON_SMOOTH: &[&str] = &[
    "abs",
    "signum",
    "min",
    "max",
    "floor",
    "ceil",
    "round",
    "round_ties_even",
    "trunc",
    "fract",
    "clamp",
    "rem_euclid",
    "div_euclid",
    "copysign",
    "maximum",
    "minimum",
];

/// What to write instead of a non-smooth method (eps > 0 small, k large).
fn smooth_hint(name: &str) -> &'static str {
    match name {
        "abs" => "use a smooth approximation such as `(x * x + eps).sqrt()`",
        "min" | "minimum" => {
            "use a smooth approximation such as `0.5 * (a + b - ((a - b).powi(2) + eps).sqrt())` for `a.min(b)`"
        }
        "max" | "maximum" => {
            "use a smooth approximation such as `0.5 * (a + b + ((a - b).powi(2) + eps).sqrt())` for `a.max(b)`"
        }
        "clamp" => {
            "use a smooth approximation such as `m + h * ((x - m) / h).tanh()` with m = (lo + hi) / 2, h = (hi - lo) / 2 for `x.clamp(lo, hi)`"
        }
        "signum" => {
            "use a smooth approximation such as `(k * x).tanh()` with a large k for `x.signum()`"
        }
        "copysign" => {
            "use a smooth approximation such as `(a * a + eps).sqrt() * (k * b).tanh()` with a large k for `a.copysign(b)`"
        }
        _ => "it has no smooth approximation: model the quantity as continuous",
    }
}

fn func_of(name: &str) -> Option<Func> {
    Some(match name {
        "sqrt" => Func::Sqrt,
        "exp" => Func::Exp,
        "ln" => Func::Ln,
        "log10" => Func::Log10,
        "sin" => Func::Sin,
        "cos" => Func::Cos,
        "tan" => Func::Tan,
        "sinh" => Func::Sinh,
        "cosh" => Func::Cosh,
        "tanh" => Func::Tanh,
        "atan" => Func::Atan,
        _ => return None,
    })
}

struct Lowerer<'a, 'g> {
    graph: &'g mut Graph,
    scalar: Scalar,
    consts: &'a [ModuleConst<'a>],
    /// The fields of `Params`, if the module declares it.
    fields: Option<&'a [Ident]>,
    /// Per field, its index in `adapt(...)` when it is unknown.
    adapted: &'a [Option<usize>],
    /// The name the function binds `&Params` to (`Some(None)` for `_`).
    plant_params: Option<Option<Ident>>,
    /// Names in scope, innermost last (parameters, then `let`s).
    scope: Vec<(Ident, Id)>,
    errors: &'g mut Errors,
    fn_name: String,
}

type Lowered = Result<Id, ()>;

impl Lowerer<'_, '_> {
    fn error(&mut self, tokens: impl quote::ToTokens, message: impl std::fmt::Display) -> Lowered {
        self.errors.push_spanned(tokens, message);
        Err(())
    }

    fn block(&mut self, block: &Block) -> Lowered {
        let depth = self.scope.len();
        let result = self.stmts(block);
        self.scope.truncate(depth);
        result
    }

    fn stmts(&mut self, block: &Block) -> Lowered {
        let Some((last, init)) = block.stmts.split_last() else {
            return self.error(
                block,
                format!(
                    "`{}` has an empty body: it must end with an f64 expression",
                    self.fn_name
                ),
            );
        };
        let mut ok = true;
        for stmt in init {
            match stmt {
                Stmt::Local(local) => {
                    let value = match &local.init {
                        Some(init) if init.diverge.is_none() => self.expr(&init.expr),
                        Some(init) => {
                            let _ = self.error(
                                &local.pat,
                                "`let ... else` is not allowed in a plant function",
                            );
                            let _ = &init.expr;
                            Err(())
                        }
                        None => self.error(
                            local,
                            "a `let` in a plant function needs a value: `let s = x1.sin();`",
                        ),
                    };
                    let ident = match &local.pat {
                        Pat::Ident(p) if p.by_ref.is_none() && p.subpat.is_none() => {
                            Some(p.ident.clone())
                        }
                        Pat::Type(t) => match &*t.pat {
                            Pat::Ident(p) if p.by_ref.is_none() && p.subpat.is_none() => {
                                Some(p.ident.clone())
                            }
                            _ => None,
                        },
                        _ => None,
                    };
                    match (ident, value) {
                        (Some(ident), Ok(id)) => self.scope.push((ident, id)),
                        (None, _) => {
                            let _ = self.error(
                                &local.pat,
                                "a `let` in a plant function binds one name: `let s = ...;`",
                            );
                            ok = false;
                        }
                        (_, Err(())) => ok = false,
                    }
                }
                Stmt::Expr(Expr::Return(r), _) => {
                    let _ = self.error(r, "`return` is not allowed in a plant function: make the value the block's last expression");
                    ok = false;
                }
                other => {
                    let _ = self.error(
                        other,
                        "only `let` bindings may precede the value of a plant function",
                    );
                    ok = false;
                }
            }
        }
        let value = match last {
            Stmt::Expr(e, None) => self.expr(e),
            Stmt::Expr(Expr::Return(r), Some(_)) => {
                self.error(r, "`return` is not allowed in a plant function: make the value the block's last expression")
            }
            other => self.error(other, "a plant function must end with an f64 expression (no trailing `;`)"),
        };
        if ok { value } else { Err(()) }
    }

    fn literal(&mut self, lit: &ExprLit) -> Lowered {
        let t = self.scalar.name();
        let value = match &lit.lit {
            Lit::Float(f) if f.suffix().is_empty() || f.suffix() == t => {
                f.base10_parse::<f64>().ok()
            }
            // `3f64` is a float literal in Rust.
            Lit::Int(i) if i.suffix() == t => i.base10_parse::<f64>().ok(),
            Lit::Int(i) if i.suffix().is_empty() => {
                // Rust does not turn an integer into a float: rustc would
                // answer with every type that can be multiplied.
                return self.error(
                    lit,
                    format!(
                        "integer literal `{i}` in an {t} expression: write `{}.0`",
                        i.base10_digits()
                    ),
                );
            }
            Lit::Float(_) | Lit::Int(_) => {
                return self.error(
                    lit,
                    format!(
                        "numeric literals in a plant function must be {t} (no suffix or `{t}`)"
                    ),
                );
            }
            _ => return self.error(lit, "only numeric literals are allowed in a plant function"),
        };
        match value {
            Some(v) if v.is_finite() => Ok(self.graph.num(v)),
            _ => self.error(lit, "this literal does not fit in a finite f64"),
        }
    }

    fn path(&mut self, expr: &syn::ExprPath) -> Lowered {
        if expr.qself.is_some() {
            return self.error(expr, "qualified paths are not allowed in a plant function");
        }
        let path = &expr.path;
        if let Some(ident) = path.get_ident() {
            if let Some((_, id)) = self.scope.iter().rev().find(|(name, _)| name == ident) {
                return Ok(*id);
            }
            if self.is_params_name(ident) {
                let example = self
                    .fields
                    .and_then(|f| f.first())
                    .map_or("mass".to_string(), ToString::to_string);
                return self.error(
                    ident,
                    format!("`{ident}` is the plant's parameters: a body reads one of its fields, `{ident}.{example}`"),
                );
            }
            if let Some((index, c)) = self
                .consts
                .iter()
                .enumerate()
                .find(|(_, c)| c.ident == ident)
            {
                if c.ty.as_deref() == Some(self.scalar.name()) {
                    return Ok(self.graph.var(Var::Const(index)));
                }
                return self.error(
                    ident,
                    format!(
                        "`{ident}` is not an `{0}` const; plant functions compute in {0}",
                        self.scalar.name()
                    ),
                );
            }
            return self.error(
                ident,
                format!(
                    "unknown name `{ident}` in `{}`: a body may use its parameters (x1..x_i by position), its `let` bindings and `f64` consts of the module",
                    self.fn_name
                ),
            );
        }
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        if let [first, last] = segments.as_slice()
            && first == "self"
        {
            return self.error(
                expr,
                format!("write `{last}` instead of `self::{last}`: plant bodies name the module's consts directly"),
            );
        }
        if let [first, .., last] = segments.as_slice()
            && matches!(first.as_str(), "super" | "crate")
        {
            return self.error(
                expr,
                format!(
                    "`{}` refers outside the plant module: the macro sees only the module's own items; move `const {last}: {}` into the module",
                    segments.join("::"),
                    self.scalar.name()
                ),
            );
        }
        let tail = segments.iter().map(String::as_str).collect::<Vec<_>>();
        let is_consts =
            matches!(tail.as_slice(), ["std" | "core", t, "consts", _] if *t == self.scalar.name());
        if is_consts
            && path.segments.iter().all(|s| s.arguments.is_none())
            && let Some(v) = tail.last().and_then(|n| names::float_const(n))
        {
            return Ok(self.graph.num(v));
        }
        self.error(
            expr,
            format!("unknown path `{}` in a plant function", segments.join("::")),
        )
    }

    /// Whether `ident` names the function's `&Params` (and no `let` shadows it).
    fn is_params_name(&self, ident: &Ident) -> bool {
        matches!(&self.plant_params, Some(Some(p)) if p == ident)
            && !self.scope.iter().any(|(name, _)| name == ident)
    }

    /// `p.field`: a parameter of the plant.
    fn field(&mut self, e: &syn::ExprField) -> Lowered {
        let base = match &*e.base {
            Expr::Path(p) if p.qself.is_none() => p.path.get_ident(),
            _ => None,
        };
        let member = match &e.member {
            syn::Member::Named(m) => Some(m),
            syn::Member::Unnamed(_) => None,
        };
        let (Some(base), Some(member)) = (base, member) else {
            return self.error(
                e,
                "a field access in a plant function reads a parameter, `p.mass`, where `p: &Params` is the function's last parameter",
            );
        };
        let fn_name = self.fn_name.clone();
        if self.is_params_name(base) {
            let fields = self.fields.unwrap_or(&[]);
            if let Some(k) = fields.iter().position(|f| f == member) {
                return Ok(match self.adapted.get(k).copied().flatten() {
                    Some(q) => self.graph.var(Var::ThetaHat(q)),
                    None => self.graph.var(Var::Param(k)),
                });
            }
            let known = fields
                .iter()
                .map(|f| format!("`{f}`"))
                .collect::<Vec<_>>()
                .join(", ");
            return self.error(
                member,
                format!("`Params` has no field `{member}`; its fields are {known}"),
            );
        }
        if self.scope.iter().any(|(name, _)| name == base) {
            return self.error(
                e,
                format!("`{base}` is an {} value and has no fields; the parameters are read through the `&Params` parameter", self.scalar.name()),
            );
        }
        let t = self.scalar.name();
        match (self.fields, &self.plant_params) {
            (Some(_), None) => self.error(
                e,
                format!("`{fn_name}` reads `{base}.{member}` but does not take the parameters: add `{base}: &Params` as its last parameter"),
            ),
            (Some(_), Some(Some(name))) => {
                let name = name.clone();
                self.error(
                    base,
                    format!("unknown name `{base}` in `{fn_name}`: its parameters are `{name}`, write `{name}.{member}`"),
                )
            }
            (Some(_), Some(None)) => self.error(
                base,
                format!("unknown name `{base}` in `{fn_name}`: it takes `&Params` as `_`; name it, `{base}: &Params`, to read `{base}.{member}`"),
            ),
            (None, _) => self.error(
                e,
                format!("`{base}.{member}` reads a run-time parameter, but the module declares no `Params`: add `pub struct Params {{ pub {member}: {t} }}` and take `{base}: &Params` as the last parameter of `{fn_name}`"),
            ),
        }
    }

    /// An integer exponent for `powi`: a literal, possibly negated.
    fn int_exponent(&mut self, e: &Expr) -> Result<i32, ()> {
        match e {
            Expr::Lit(ExprLit {
                lit: Lit::Int(i), ..
            }) => i.base10_parse::<i32>().map_err(|_| {
                self.errors
                    .push_spanned(i, "this `powi` exponent does not fit in i32");
            }),
            Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => {
                self.int_exponent(&u.expr).map(|k| -k)
            }
            Expr::Paren(p) => self.int_exponent(&p.expr),
            Expr::Group(g) => self.int_exponent(&g.expr),
            other => {
                self.errors.push_spanned(
                    other,
                    "`powi` needs an integer literal exponent, e.g. `x1.powi(2)`",
                );
                Err(())
            }
        }
    }

    /// `receiver.method(args)` or `f64::method(receiver, args)`.
    fn method(
        &mut self,
        method: &Ident,
        receiver: &Expr,
        args: &[&Expr],
        whole: &dyn quote::ToTokens,
    ) -> Lowered {
        let name = method.to_string();
        let arity = |this: &mut Self, n: usize| -> Result<(), ()> {
            if args.len() == n {
                Ok(())
            } else {
                let _ = this.error(
                    whole,
                    format!(
                        "`{name}` takes {n} argument{} here",
                        if n == 1 { "" } else { "s" }
                    ),
                );
                Err(())
            }
        };
        if let Some(f) = func_of(&name) {
            let x = self.expr(receiver);
            arity(self, 0)?;
            return Ok(self.graph.call(f, x?));
        }
        match name.as_str() {
            "recip" => {
                let x = self.expr(receiver);
                arity(self, 0)?;
                let one = self.graph.num(1.0);
                Ok(self.graph.div(one, x?))
            }
            "powi" => {
                let x = self.expr(receiver);
                arity(self, 1)?;
                let k = self.int_exponent(args[0]);
                Ok(self.graph.powi(x?, k?))
            }
            "powf" => {
                let x = self.expr(receiver);
                arity(self, 1)?;
                let c = self.expr(args[0])?;
                if self.graph.mentions(c, |v| matches!(v, Var::ThetaHat(_))) {
                    return self.error(
                        args[0],
                        "an unknown parameter (`adapt(...)`) in a `powf` exponent is not affine: an adaptive law needs each f_i linear in the unknown parameters",
                    );
                }
                if !self.graph.is_constant(c) {
                    return self.error(
                        args[0],
                        "the exponent of `powf` must be a constant (a literal or an f64 const), not depend on a state; for a^b(x) write `(b * a.ln()).exp()`",
                    );
                }
                Ok(self.graph.powf(x?, c))
            }
            n if NON_SMOOTH.contains(&n) => self.error(
                method,
                format!(
                    "`{n}` is not smooth: the law differentiates f_i and g_i up to n times, so kinks and jumps are not allowed; {}",
                    smooth_hint(n)
                ),
            ),
            n => self.error(method, format!("unknown method `{n}` in a plant function; supported: {SUPPORTED}")),
        }
    }

    fn expr(&mut self, e: &Expr) -> Lowered {
        match e {
            Expr::Lit(lit) => self.literal(lit),
            Expr::Paren(p) => self.expr(&p.expr),
            Expr::Group(g) => self.expr(&g.expr),
            Expr::Path(p) => self.path(p),
            Expr::Unary(u) => match u.op {
                UnOp::Neg(_) => {
                    let x = self.expr(&u.expr)?;
                    Ok(self.graph.neg(x))
                }
                _ => self.error(u, "only unary `-` is allowed on f64 values in a plant function"),
            },
            Expr::Binary(b) => {
                let l = self.expr(&b.left);
                let r = self.expr(&b.right);
                match b.op {
                    BinOp::Add(_) => Ok(self.graph.add(l?, r?)),
                    BinOp::Sub(_) => Ok(self.graph.sub(l?, r?)),
                    BinOp::Mul(_) => Ok(self.graph.mul(l?, r?)),
                    BinOp::Div(_) => Ok(self.graph.div(l?, r?)),
                    BinOp::Rem(t) => self.error(t, "the remainder `%` is not smooth; plant functions allow + - * / and smooth functions"),
                    _ => self.error(b.op, "only `+ - * /` are allowed between f64 values in a plant function"),
                }
            }
            Expr::MethodCall(m) => {
                if let Some(t) = &m.turbofish {
                    return self.error(t, "turbofish is not allowed here");
                }
                let args: Vec<&Expr> = m.args.iter().collect();
                self.method(&m.method, &m.receiver, &args, m)
            }
            Expr::Call(c) => {
                let Expr::Path(p) = &*c.func else {
                    return self.error(&c.func, "only `f64::name(x)` calls are allowed in a plant function");
                };
                let segs: Vec<&syn::PathSegment> = p.path.segments.iter().collect();
                match segs.as_slice() {
                    [ty, f] if p.qself.is_none() && ty.ident == self.scalar.name() && ty.arguments.is_none() => {
                        let mut args = c.args.iter();
                        let Some(receiver) = args.next() else {
                            return self.error(c, format!("`f64::{}` needs an argument", f.ident));
                        };
                        let rest: Vec<&Expr> = args.collect();
                        self.method(&f.ident, receiver, &rest, c)
                    }
                    _ => {
                        let name = p.path.segments.iter().map(|s| s.ident.to_string()).collect::<Vec<_>>().join("::");
                        self.error(
                            &c.func,
                            format!(
                                "unknown function `{name}` in a plant function: calls are limited to smooth f64 math ({SUPPORTED}), as `x.sin()` or `f64::sin(x)`; inline helper functions into the body"
                            ),
                        )
                    }
                }
            }
            Expr::Field(f) => self.field(f),
            Expr::Block(b) if b.label.is_none() => self.block(&b.block),
            Expr::If(i) => self.error(
                i.if_token,
                "`if` is not allowed in a plant function: a branch makes f_i non-smooth, and the law differentiates it; use one smooth expression",
            ),
            Expr::Match(m) => self.error(
                m.match_token,
                "`match` is not allowed in a plant function: a branch makes f_i non-smooth, and the law differentiates it; use one smooth expression",
            ),
            Expr::Cast(c) => self.error(c, "casts are not allowed in a plant function: use f64 values throughout"),
            Expr::Return(r) => self.error(r, "`return` is not allowed in a plant function: make the value the block's last expression"),
            other => self.error(
                other,
                "unsupported expression in a plant function: use numbers, parameters, `let` names, f64 consts, `+ - * /`, unary `-` and smooth f64 math",
            ),
        }
    }
}

/// The plant as IR: f_i and g_i (index i−1) on the graph every later
/// stage builds on.
pub struct LoweredPlant {
    pub graph: Graph,
    pub f: Vec<Id>,
    pub g: Vec<Id>,
}

/// Lowers every f_i and g_i onto a new graph.
pub fn lower(
    model: &Model<'_>,
    consts: &[ModuleConst<'_>],
    scalar: Scalar,
) -> syn::Result<LoweredPlant> {
    let mut graph = Graph::new();
    let (f, g) = lower_into(model, consts, scalar, &mut graph)?;
    Ok(LoweredPlant { graph, f, g })
}

fn lower_into(
    model: &Model<'_>,
    consts: &[ModuleConst<'_>],
    scalar: Scalar,
    graph: &mut Graph,
) -> syn::Result<(Vec<Id>, Vec<Id>)> {
    let mut errors = Errors::default();
    let mut lower_fn = |f: &CheckedFn<'_>, errors: &mut Errors| -> Option<Id> {
        let scope = f
            .params
            .iter()
            .enumerate()
            .filter_map(|(k, name)| name.clone().map(|n| (n, k + 1)))
            .collect::<Vec<_>>();
        let scope = scope
            .into_iter()
            .map(|(n, k)| (n, graph.var(Var::X(k))))
            .collect();
        let mut l = Lowerer {
            graph,
            scalar,
            consts,
            fields: model.params.as_ref().map(|p| p.fields.as_slice()),
            adapted: model.params.as_ref().map_or(&[], |p| p.adapted.as_slice()),
            plant_params: f.plant_params.clone(),
            scope,
            errors,
            fn_name: f.item.sig.ident.to_string(),
        };
        l.block(&f.item.block).ok()
    };
    let mut fs = Vec::with_capacity(model.order);
    let mut gs = Vec::with_capacity(model.order);
    for i in 0..model.order {
        fs.push(lower_fn(&model.f[i], &mut errors));
        gs.push(lower_fn(&model.g[i], &mut errors));
    }
    for (i, g) in gs.iter().enumerate() {
        if let Some(id) = *g
            && graph.num_value(id) == Some(0.0)
        {
            errors.push(syn::Error::new(
                model.g[i].item.block.span(),
                format!(
                    "`g{}` is identically zero: the plant is not controllable through {}",
                    i + 1,
                    if i + 1 == model.order {
                        "u".to_string()
                    } else {
                        format!("x{}", i + 2)
                    }
                ),
            ));
        }
    }
    let fs: Option<Vec<Id>> = fs.into_iter().collect();
    let gs: Option<Vec<Id>> = gs.into_iter().collect();
    match (fs, gs) {
        (Some(f), Some(g)) => errors.finish((f, g)),
        _ => {
            // Every failed body pushed an error.
            debug_assert!(!errors.is_empty());
            errors.finish((Vec::new(), Vec::new()))
        }
    }
}

#[cfg(test)]
mod tests {
    use quote::quote;

    use crate::ir::Var;

    /// Lowers a one-state plant and evaluates f1 and g1 at x1.
    fn eval_f1_g1(module: proc_macro2::TokenStream, x1: f64, consts: &[f64]) -> (f64, f64) {
        let c = crate::compile(quote!(), module).unwrap_or_else(|e| panic!("{e}"));
        let env = |v: Var| match v {
            Var::X(1) => x1,
            Var::Const(i) => consts[i],
            other => panic!("unexpected {other:?}"),
        };
        (
            c.graph.eval(c.law().f[0], &env),
            c.graph.eval(c.law().g[0], &env),
        )
    }

    #[test]
    fn the_whole_grammar_lowers_to_the_same_values_as_rust() {
        const A: f64 = 0.7;
        const P: f64 = 1.5;
        let f = |x1: f64| {
            let s = x1.sin();
            let c = f64::cos(x1);
            s * s - c / 2.0 + A * x1.powi(3) + (1.0 + x1 * x1).powf(P) + x1.exp() - (2.0 + x1).ln()
                + (3.0 + x1).log10()
                + x1.tan()
                + x1.sinh() * x1.cosh()
                - x1.tanh()
                + x1.atan()
                + (1.0 + x1).sqrt()
                + (2.0 + x1).recip()
                + -x1
                + std::f64::consts::PI * x1
                + 3.0
        };
        let g = |x1: f64| {
            let y = x1 * 2.0;
            let y = y + 1.0;
            f64::powi(y, -2) + f64::exp(x1) + { x1 * 4.0 }
        };
        let module = quote! {
            mod m {
                const A: f64 = 0.7;
                const P: f64 = 1.5;
                fn f1(q: f64) -> f64 {
                    let s = q.sin();
                    let c = f64::cos(q);
                    s * s - c / 2.0 + A * q.powi(3) + (1.0 + q * q).powf(P) + q.exp() - (2.0 + q).ln()
                        + (3.0 + q).log10() + q.tan() + q.sinh() * q.cosh() - q.tanh() + q.atan()
                        + (1.0 + q).sqrt() + (2.0 + q).recip() + -q + std::f64::consts::PI * q + 3f64
                }
                fn g1(x1: f64) -> f64 {
                    let y = x1 * 2.0;
                    let y = y + 1.0;
                    f64::powi(y, -2) + f64::exp(x1) + { x1 * 4.0 }
                }
            }
        };
        for x1 in [-0.4, 0.0, 0.3, 0.9] {
            let (fv, gv) = eval_f1_g1(module.clone(), x1, &[A, P]);
            assert!(
                (fv - f(x1)).abs() <= 1e-13 * f(x1).abs().max(1.0),
                "f1({x1}): {fv} vs {}",
                f(x1)
            );
            assert!(
                (gv - g(x1)).abs() <= 1e-13 * g(x1).abs().max(1.0),
                "g1({x1}): {gv} vs {}",
                g(x1)
            );
        }
    }

    #[test]
    fn parameters_bind_by_position_and_underscore_is_unbound() {
        let c = crate::compile(
            quote!(),
            quote! {
                mod m {
                    fn f1(a: f64) -> f64 { a }
                    fn g1(_: f64) -> f64 { 2.0 }
                    fn f2(b: f64, a: f64) -> f64 { a - b }
                    fn g2(_a: f64, _b: f64) -> f64 { 1.0 }
                }
            },
        )
        .unwrap();
        let env = |v: Var| match v {
            Var::X(1) => 10.0,
            Var::X(2) => 3.0,
            _ => 0.0,
        };
        assert_eq!(c.graph.eval(c.law().f[0], &env), 10.0);
        assert_eq!(
            c.graph.eval(c.law().f[1], &env),
            -7.0,
            "f2's first parameter is x1"
        );
        assert_eq!(c.graph.eval(c.law().g[0], &env), 2.0);
    }

    /// Regression (found by the random-plant generator): `-0.72.powi(2)` is
    /// −(0.72²) in Rust, `(-0.72).powi(2)` is 0.72²; lowering follows Rust.
    #[test]
    fn unary_minus_binds_looser_than_a_method_call() {
        let (f, g) = eval_f1_g1(
            quote! { mod m { fn f1(_x1: f64) -> f64 { -0.72.powi(2) } fn g1(_x1: f64) -> f64 { (-0.72).powi(2) } } },
            0.0,
            &[],
        );
        assert_eq!(f, -(0.72f64.powi(2)));
        assert_eq!(g, (-0.72f64).powi(2));
    }

    #[test]
    fn non_f64_consts_are_rejected_by_name() {
        let e = crate::compile(
            quote!(),
            quote! {
                mod m {
                    const N: usize = 3;
                    fn f1(x1: f64) -> f64 { N * x1 }
                    fn g1(_x1: f64) -> f64 { 1.0 }
                }
            },
        )
        .err()
        .expect("rejected");
        assert!(e.to_string().contains("`N` is not an `f64` const"), "{e}");
    }

    #[test]
    fn all_errors_of_one_phase_are_reported() {
        let e = crate::compile(
            quote!(),
            quote! {
                mod m {
                    fn f1(x1: f64) -> f64 { x1.abs() + y }
                    fn g1(x1: f64) -> f64 { x1.floor() }
                }
            },
        )
        .err()
        .expect("rejected");
        let messages: Vec<String> = e.into_iter().map(|e| e.to_string()).collect();
        assert_eq!(messages.len(), 3, "{messages:#?}");
    }
}
