//! Emit: the designed law → straight-line Rust.
//!
//! Nodes that are used more than once (or are outputs) become `let`
//! bindings in arena order, which is topological; single-use nodes are
//! inlined into their one parent. No allocation, no loops, no panics.

use std::collections::HashMap;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::design::Law;
use crate::ir::{Func, Graph, Id, Node, Var};
use crate::names;

/// Operation counts, as `blf_runtime::Cost` counts them.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct Cost {
    pub add: usize,
    pub mul: usize,
    pub div: usize,
    pub call: usize,
}

impl Cost {
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.call
    }

    fn count(&mut self, node: Node) {
        match node {
            Node::Num(_) | Node::Var(_) => {}
            Node::Add(..) | Node::Sub(..) | Node::Neg(_) => self.add += 1,
            Node::Mul(..) => self.mul += 1,
            Node::Div(..) => self.div += 1,
            Node::Powi(_, k) => {
                // Repeated squaring: ⌊log2 k⌋ squarings, popcount(k) − 1 products.
                let m = k.unsigned_abs();
                self.mul += (31 - m.leading_zeros() + m.count_ones() - 1) as usize;
                if k < 0 {
                    self.div += 1;
                }
            }
            Node::Powf(..) | Node::Call(..) => self.call += 1,
        }
    }
}

/// Precedence of a rendered expression (higher binds tighter); C orders
/// these operators as Rust does.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Prec {
    Sum,
    Product,
    Unary,
    Atom,
}

/// Inlining deeper than this binds a temporary, to keep expressions readable.
const MAX_INLINE_DEPTH: usize = 12;

/// What becomes a named binding, under which name, and in which order:
/// the part of emission that does not depend on the target language, so
/// that the Rust and the C of a law bind the same values.
pub struct Schedule<'a> {
    pub graph: &'a Graph,
    names: HashMap<Id, String>,
    /// What the emitted code computes (given values are not looked into).
    reachable: Vec<bool>,
    bound: Vec<bool>,
    emitted: Vec<bool>,
    next_temp: usize,
    /// Denominators of two or more divisions, and the name of their
    /// reciprocal once it is bound: one division, then products.
    reciprocals: HashMap<Id, Option<String>>,
    /// Two φ calls created next to each other (V₁ of the unified law) and
    /// their arguments, bound together by one `phi_pair`.
    phi_pair: Option<([Id; 2], [Id; 2])>,
    pub cost: Cost,
}

/// One binding, in emission order.
pub enum Step {
    /// `name = 1 / den`.
    Reciprocal { name: String, den: Id },
    /// `name = <node id>`.
    Bind { name: String, id: Id },
    /// `names[k] = <node ids[k]>` for two φ calls `ids` of `args`,
    /// evaluated together.
    PhiPair {
        names: [String; 2],
        ids: [Id; 2],
        args: [Id; 2],
    },
}

/// The Rust of a law: a [`Schedule`] rendered as `let` statements.
pub struct Emitter<'a> {
    schedule: Schedule<'a>,
    /// The runtime module of the elementary functions (`math` or `math32`).
    math: Ident,
    /// φ in that scalar (`phi` or `phi32`).
    phi: Ident,
    /// R_k in that scalar (`ln_rem` or `ln_rem32`).
    ln_rem: Ident,
    consts: &'a [Ident],
    /// The fields of `Params`, read as `self.params.<field>`.
    params: &'a [Ident],
    pub cost: Cost,
}

impl<'a> Schedule<'a> {
    /// Prepares to emit everything `roots` need; `named` gives readable
    /// names to outputs (first name wins for a shared node).
    pub fn new(graph: &'a Graph, roots: &[Id], named: &[(Id, Ident)]) -> Self {
        Self::with_given(graph, roots, named, &[], roots)
    }

    /// As [`Schedule::new`], with `given` values already computed (the
    /// law's constant part, see [`setup_values`]): read by their names,
    /// neither emitted nor counted, nor what only they need. A denominator
    /// gets a reciprocal when what `decide_over` needs divides by it twice
    /// or more.
    pub fn with_given(
        graph: &'a Graph,
        roots: &[Id],
        named: &[(Id, Ident)],
        given: &[SetupValue],
        decide_over: &[Id],
    ) -> Self {
        let n = graph.len();
        let given_ids: Vec<Id> = given
            .iter()
            .filter(|g| !g.reciprocal)
            .map(|g| g.id)
            .collect();
        let reachable_full = reach(graph, roots, &[]);
        let reachable = reach(graph, roots, &given_ids);
        let mut uses = vec![0u32; n];
        let mut cost = Cost::default();
        for (i, &live) in reachable.iter().enumerate() {
            if live && !given_ids.contains(&Id::from_index(i)) {
                let node = graph.node(Id::from_index(i));
                cost.count(node);
                for c in node.children() {
                    uses[c.index()] += 1;
                }
            }
        }
        // Per denominator: the divisions by it, and those of 1 (which are
        // the reciprocal itself, no product). Which denominators get a
        // reciprocal is decided over all that `decide_over` needs, so that
        // the constant part, the per-call part and the C (which computes
        // both per call) divide the same way, bit for bit.
        let count = |live: &[bool], skip: &[Id]| {
            let mut divisions: HashMap<Id, (usize, usize)> = HashMap::new();
            for (i, &live) in live.iter().enumerate() {
                if let (true, Node::Div(a, b)) = (live, graph.node(Id::from_index(i)))
                    && graph.num_value(b).is_none()
                    && !skip.contains(&Id::from_index(i))
                {
                    let entry = divisions.entry(b).or_default();
                    entry.0 += 1;
                    entry.1 += usize::from(graph.num_value(a) == Some(1.0));
                }
            }
            divisions
        };
        let shared = if decide_over == roots {
            count(&reachable_full, &[])
        } else {
            count(&reach(graph, decide_over, &[]), &[])
        };
        let mut reciprocals = HashMap::new();
        for (b, (k, ones)) in count(&reachable, &given_ids) {
            let known = given.iter().find(|g| g.reciprocal && g.id == b);
            if let Some(g) = known {
                // 1/b is in the constant part: products only.
                cost.div -= k;
                cost.mul += k - ones;
                reciprocals.insert(b, Some(g.name.clone()));
            } else if shared.get(&b).is_some_and(|&(all, _)| all >= 2) {
                cost.div -= k - 1;
                cost.mul += k - ones;
                reciprocals.insert(b, None);
            }
        }
        let mut names = HashMap::new();
        for g in given.iter().filter(|g| !g.reciprocal) {
            names.insert(g.id, g.name.clone());
        }
        for (id, name) in named {
            if !is_atom(graph.node(*id)) {
                names.entry(*id).or_insert_with(|| name.to_string());
            }
        }
        let phis: Vec<(Id, Id)> = (0..n)
            .map(Id::from_index)
            .filter(|id| reachable[id.index()])
            .filter_map(|id| match graph.node(id) {
                Node::Call(Func::Phi, x) => Some((id, x)),
                _ => None,
            })
            .collect();
        let phi_pair = match phis[..] {
            [(a, x), (b, y)] if b.index() == a.index() + 1 => {
                for (k, id) in [a, b].into_iter().enumerate() {
                    names
                        .entry(id)
                        .or_insert_with(|| names::numbered("phi", k + 1).to_string());
                }
                Some(([a, b], [x, y]))
            }
            _ => None,
        };
        // Bind shared and named nodes; inline the rest unless that nests too deep.
        let mut bound = vec![false; n];
        let mut depth = vec![0usize; n];
        let mut emitted = vec![false; n];
        for i in 0..n {
            if !reachable[i] {
                continue;
            }
            let id = Id::from_index(i);
            let node = graph.node(id);
            if is_atom(node) {
                continue;
            }
            if given_ids.contains(&id) {
                bound[i] = true;
                emitted[i] = true;
                continue;
            }
            let d = node
                .children()
                .map(|c| {
                    if bound[c.index()] {
                        0
                    } else {
                        depth[c.index()]
                    }
                })
                .max()
                .unwrap_or(0)
                + 1;
            depth[i] = d;
            let paired = phi_pair.is_some_and(|(p, _)| p.contains(&id));
            if uses[i] > 1 || names.contains_key(&id) || paired || d > MAX_INLINE_DEPTH {
                bound[i] = true;
                depth[i] = 0;
            }
        }
        Schedule {
            graph,
            names,
            reachable,
            bound,
            emitted,
            next_temp: 0,
            reciprocals,
            phi_pair,
            cost,
        }
    }

    /// Every binding that `targets` need and that is not emitted yet, in
    /// arena (topological) order, each handed to `emit` as it is decided
    /// (a reciprocal right before the first division by it).
    pub fn steps(&mut self, targets: &[Id], mut emit: impl FnMut(&Self, Step)) {
        let mut need = vec![false; self.graph.len()];
        let mut stack: Vec<Id> = targets.to_vec();
        // Either φ of the pair brings the other (and what it needs).
        for pass in 0..2 {
            while let Some(id) = stack.pop() {
                if need[id.index()] || self.emitted[id.index()] {
                    continue;
                }
                need[id.index()] = true;
                stack.extend(self.graph.node(id).children());
            }
            if let (0, Some((pair, _))) = (pass, self.phi_pair)
                && pair.iter().any(|p| need[p.index()])
            {
                stack.extend(pair);
            }
        }
        for (i, &needed) in need.iter().enumerate() {
            if !needed || self.emitted[i] {
                continue;
            }
            let id = Id::from_index(i);
            if let Node::Div(_, b) = self.graph.node(id)
                && let Some(None) = self.reciprocals.get(&b)
            {
                let atom = match self.graph.node(b) {
                    Node::Var(v) => var_name(v),
                    _ => None,
                };
                let name = match (self.names.get(&b), atom) {
                    (Some(name), _) => names::reciprocal(name),
                    (None, Some(atom)) => names::reciprocal(&atom),
                    (None, None) => {
                        self.next_temp += 1;
                        names::numbered("inv", self.next_temp)
                    }
                }
                .to_string();
                emit(
                    self,
                    Step::Reciprocal {
                        name: name.clone(),
                        den: b,
                    },
                );
                self.reciprocals.insert(b, Some(name));
            }
            if !self.bound[i] {
                continue;
            }
            if let Some((pair, args)) = self.phi_pair.filter(|(p, _)| p.contains(&id)) {
                // Bound where the second is: the first's neighbour in the
                // arena, so nothing between them can read either.
                if id == pair[1] {
                    let names = pair.map(|p| self.names[&p].clone());
                    emit(
                        self,
                        Step::PhiPair {
                            names,
                            ids: pair,
                            args,
                        },
                    );
                    for p in pair {
                        self.emitted[p.index()] = true;
                    }
                }
                continue;
            }
            let name = match self.names.get(&id) {
                Some(name) => name.clone(),
                None => {
                    self.next_temp += 1;
                    let name = names::numbered("t", self.next_temp).to_string();
                    self.names.insert(id, name.clone());
                    name
                }
            };
            emit(self, Step::Bind { name, id });
            self.emitted[i] = true;
        }
    }

    /// The name `id` is bound to, if it is.
    pub fn binding(&self, id: Id) -> Option<&str> {
        self.bound[id.index()].then(|| self.names[&id].as_str())
    }

    /// The bound reciprocal of the denominator `den`, if there is one.
    pub fn reciprocal(&self, den: Id) -> Option<&str> {
        self.reciprocals.get(&den)?.as_deref()
    }
}

/// The local a variable is read from in generated code (`x1`, `yd0`,
/// `kappa2`, `ka`, …), the same in Rust and C; `None` for a module const
/// or a parameter, which each language names in its own way.
pub fn var_name(v: Var) -> Option<String> {
    Some(match v {
        Var::X(k) => names::numbered("x", k).to_string(),
        Var::Yd(m) => names::numbered("yd", m).to_string(),
        Var::Kappa(i) => names::numbered("kappa", i).to_string(),
        Var::Ka(i) => names::step_local("ka", i).to_string(),
        Var::Kb(i) => names::step_local("kb", i).to_string(),
        Var::KappaTilde(i) => names::step_local("kappa_tilde", i).to_string(),
        Var::KMin(i) => names::step_local("k", i).to_string(),
        Var::KSwitch => "kq".into(),
        Var::ThetaHat(q) => names::numbered("theta_hat", q).to_string(),
        Var::MovingKa(0) => "ka".into(),
        Var::MovingKb(0) => "kb".into(),
        Var::MovingKa(m) => names::numbered("dka", m).to_string(),
        Var::MovingKb(m) => names::numbered("dkb", m).to_string(),
        Var::Gamma(q) => names::numbered("gamma", q).to_string(),
        Var::Const(_) | Var::Param(_) => return None,
    })
}

impl<'a> Emitter<'a> {
    /// Prepares to emit everything `roots` need; `named` gives readable
    /// names to outputs (first name wins for a shared node).
    pub fn new(
        graph: &'a Graph,
        consts: &'a [Ident],
        params: &'a [Ident],
        roots: &[Id],
        named: &[(Id, Ident)],
        (given, decide_over): (&[SetupValue], &[Id]),
        scalar: crate::attr::Scalar,
    ) -> Self {
        let schedule = Schedule::with_given(graph, roots, named, given, decide_over);
        let f32 = scalar == crate::attr::Scalar::F32;
        Emitter {
            cost: schedule.cost,
            schedule,
            math: scalar.math(),
            phi: format_ident!("{}", if f32 { "phi32" } else { "phi" }),
            ln_rem: format_ident!("{}", if f32 { "ln_rem32" } else { "ln_rem" }),
            consts,
            params,
        }
    }

    /// `let` statements for every bound node that `targets` need and that
    /// is not emitted yet, in arena (topological) order.
    pub fn bindings(&mut self, targets: &[Id]) -> TokenStream {
        let mut out = TokenStream::new();
        let (math, phi, ln_rem) = (&self.math, &self.phi, &self.ln_rem);
        let (consts, params) = (self.consts, self.params);
        self.schedule.steps(targets, |schedule, step| {
            let rust = Rust {
                schedule,
                math,
                phi,
                ln_rem,
                consts,
                params,
            };
            out.extend(match step {
                Step::Reciprocal { name, den } => {
                    let (name, den) = (Ident::new(&name, Span::call_site()), rust.value(den));
                    quote! { let #name = 1.0 / #den; }
                }
                Step::Bind { name, id } => {
                    let (name, (value, _)) =
                        (Ident::new(&name, Span::call_site()), rust.render_node(id));
                    quote! { let #name = #value; }
                }
                Step::PhiPair { names, args, .. } => {
                    let [a, b] = names.map(|n| Ident::new(&n, Span::call_site()));
                    let [x, y] = args.map(|x| rust.value(x));
                    let pair = format_ident!("{}_pair", phi);
                    quote! { let [#a, #b] = ::blf_runtime::__private::#pair([#x, #y]); }
                }
            });
        });
        out
    }

    /// The expression for `id`: its name if bound, else the inlined expression.
    pub fn value(&self, id: Id) -> TokenStream {
        Rust {
            schedule: &self.schedule,
            math: &self.math,
            phi: &self.phi,
            ln_rem: &self.ln_rem,
            consts: self.consts,
            params: self.params,
        }
        .value(id)
    }

    /// 1/`den`: its bound reciprocal if there is one, else the division
    /// (one more `div` than `cost` counts).
    pub fn reciprocal_of(&self, den: Id) -> (TokenStream, bool) {
        match self.schedule.reciprocal(den) {
            Some(name) => (ident_tokens(Ident::new(name, Span::call_site())), false),
            None => {
                let den = Rust {
                    schedule: &self.schedule,
                    math: &self.math,
                    phi: &self.phi,
                    ln_rem: &self.ln_rem,
                    consts: self.consts,
                    params: self.params,
                }
                .operand(den, Prec::Unary);
                (quote!(1.0 / #den), true)
            }
        }
    }
}

/// The Rust rendering of a schedule's nodes.
struct Rust<'s> {
    schedule: &'s Schedule<'s>,
    math: &'s Ident,
    phi: &'s Ident,
    ln_rem: &'s Ident,
    consts: &'s [Ident],
    params: &'s [Ident],
}

impl Rust<'_> {
    /// The expression for `id`: its name if bound, else the inlined expression.
    pub fn value(&self, id: Id) -> TokenStream {
        self.render(id).0
    }

    fn render(&self, id: Id) -> (TokenStream, Prec) {
        if let Some(name) = self.schedule.binding(id) {
            let name = Ident::new(name, Span::call_site());
            return (quote!(#name), Prec::Atom);
        }
        self.render_node(id)
    }

    fn operand(&self, id: Id, min: Prec) -> TokenStream {
        let (tokens, prec) = self.render(id);
        if prec < min {
            quote!((#tokens))
        } else {
            tokens
        }
    }

    fn render_node(&self, id: Id) -> (TokenStream, Prec) {
        debug_assert!(self.schedule.reachable[id.index()]);
        match self.schedule.graph.node(id) {
            Node::Num(bits) => {
                let v = f64::from_bits(bits);
                let lit = Literal::f64_unsuffixed(v.abs());
                if v.is_sign_negative() {
                    (quote!(-#lit), Prec::Unary)
                } else {
                    (quote!(#lit), Prec::Atom)
                }
            }
            Node::Var(v) => (self.var(v), Prec::Atom),
            Node::Add(a, b) => {
                let (l, r) = (self.operand(a, Prec::Sum), self.operand(b, Prec::Product));
                (quote!(#l + #r), Prec::Sum)
            }
            Node::Sub(a, b) => {
                let (l, r) = (self.operand(a, Prec::Sum), self.operand(b, Prec::Product));
                (quote!(#l - #r), Prec::Sum)
            }
            Node::Mul(a, b) => {
                let (l, r) = (self.operand(a, Prec::Product), self.operand(b, Prec::Unary));
                (quote!(#l * #r), Prec::Product)
            }
            Node::Div(a, b) => {
                if let Some(inv) = self.schedule.reciprocal(b) {
                    let inv = Ident::new(inv, Span::call_site());
                    if self.schedule.graph.num_value(a) == Some(1.0) {
                        return (quote!(#inv), Prec::Atom);
                    }
                    let l = self.operand(a, Prec::Product);
                    return (quote!(#l * #inv), Prec::Product);
                }
                let l = self.operand(a, Prec::Product);
                let r = self.operand(b, Prec::Unary);
                (quote!(#l / #r), Prec::Product)
            }
            Node::Neg(a) => {
                let x = self.operand(a, Prec::Atom);
                (quote!(-#x), Prec::Unary)
            }
            Node::Powi(a, k) => {
                let x = self.value(a);
                let math = self.math;
                let k = proc_macro2::Literal::i32_unsuffixed(k);
                (
                    quote!(::blf_runtime::__private::#math::powi(#x, #k)),
                    Prec::Atom,
                )
            }
            Node::Powf(a, c) => {
                let (x, e) = (self.value(a), self.value(c));
                let math = self.math;
                (
                    quote!(::blf_runtime::__private::#math::powf(#x, #e)),
                    Prec::Atom,
                )
            }
            Node::Call(f, a) => {
                let x = self.value(a);
                if f == Func::Phi {
                    let phi = self.phi;
                    (quote!(::blf_runtime::__private::#phi(#x)), Prec::Atom)
                } else if let Func::LnRem(k) = f {
                    let ln_rem = self.ln_rem;
                    let k = proc_macro2::Literal::u32_unsuffixed(k);
                    (
                        quote!(::blf_runtime::__private::#ln_rem(#k, #x)),
                        Prec::Atom,
                    )
                } else {
                    let name = Ident::new(f.name(), Span::call_site());
                    let math = self.math;
                    (
                        quote!(::blf_runtime::__private::#math::#name(#x)),
                        Prec::Atom,
                    )
                }
            }
        }
    }

    fn var(&self, v: Var) -> TokenStream {
        if let Var::Const(i) = v {
            let name = &self.consts[i];
            return quote!(self::#name);
        }
        if let Var::Param(i) = v {
            let field = &self.params[i];
            return quote!(self.params.#field);
        }
        // Every other variable has a local (`var_name`).
        var_name(v)
            .map(|name| ident_tokens(Ident::new(&name, Span::call_site())))
            .unwrap_or_default()
    }
}

fn ident_tokens(ident: Ident) -> TokenStream {
    quote!(#ident)
}

/// The nodes `roots` depend on, not looking into `stop`.
pub(crate) fn reach(graph: &Graph, roots: &[Id], stop: &[Id]) -> Vec<bool> {
    let mut seen = vec![false; graph.len()];
    let mut stack: Vec<Id> = roots.to_vec();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.index()], true) || stop.contains(&id) {
            continue;
        }
        stack.extend(graph.node(id).children());
    }
    seen
}

/// Whether a variable keeps its value for the life of a law: the gains,
/// the bounds and what is computed from them once (κ̃₁, k), module consts,
/// `Params` fields (replaced only by `set_params`) and Γ.
fn is_fixed(v: Var) -> bool {
    v.is_parameter() && v != Var::KSwitch
}

/// One value of a law's constant part.
#[derive(Clone, Debug)]
pub struct SetupValue {
    /// The node, or with `reciprocal` the denominator.
    pub id: Id,
    pub name: String,
    /// The value is 1/`id`: a fixed denominator that the per-call part
    /// divides by, and that is shared (so divided by through a reciprocal).
    pub reciprocal: bool,
}

/// The law's constant part: the values that only fixed variables feed
/// (ka + kb, κ₁·κ̃₁, a ratio of parameters, …) and that the per-call
/// arithmetic of `roots` reads, in arena order, each with its name (an
/// output's, else `s1`, `s2`, …), then the reciprocals of fixed shared
/// denominators the per-call part divides by. The generated constructors
/// compute them and `control` and `u` read them, so the per-call `COST`
/// leaves them out. Numbers and module consts alone are left to the
/// compiler, which folds them.
pub fn setup_values(graph: &Graph, roots: &[Id], named: &[(Id, Ident)]) -> Vec<SetupValue> {
    let n = graph.len();
    let reachable = reach(graph, roots, &[]);
    let mut fixed = vec![false; n];
    let mut literal = vec![false; n];
    for i in 0..n {
        let node = graph.node(Id::from_index(i));
        (fixed[i], literal[i]) = match node {
            Node::Num(_) => (true, true),
            Node::Var(v) => (is_fixed(v), matches!(v, Var::Const(_))),
            _ => (
                node.children().all(|c| fixed[c.index()]),
                node.children().all(|c| literal[c.index()]),
            ),
        };
    }
    let candidate = |id: Id| {
        let i = id.index();
        fixed[i] && !literal[i] && !is_atom(graph.node(id))
    };
    let mut setup = vec![false; n];
    for &r in roots {
        setup[r.index()] |= candidate(r);
    }
    for i in (0..n).filter(|&i| reachable[i] && !fixed[i]) {
        for c in graph.node(Id::from_index(i)).children() {
            setup[c.index()] |= candidate(c);
        }
    }
    // Fixed denominators of per-call divisions that get a reciprocal (two
    // or more divisions by them, as `Schedule` decides over `roots`).
    let mut divisions: HashMap<Id, (usize, bool)> = HashMap::new();
    for i in (0..n).filter(|&i| reachable[i]) {
        if let Node::Div(_, b) = graph.node(Id::from_index(i))
            && fixed[b.index()]
            && !literal[b.index()]
        {
            let entry = divisions.entry(b).or_default();
            entry.0 += 1;
            entry.1 |= !fixed[i];
        }
    }
    let mut recips: Vec<Id> = divisions
        .into_iter()
        .filter(|&(_, (k, per_call))| k >= 2 && per_call)
        .map(|(b, _)| b)
        .collect();
    recips.sort();
    let mut next = 0;
    let mut fresh = || {
        next += 1;
        names::numbered("s", next).to_string()
    };
    let mut values: Vec<SetupValue> = (0..n)
        .filter(|&i| setup[i])
        .map(|i| {
            let id = Id::from_index(i);
            let name = match named.iter().find(|(n, _)| *n == id) {
                Some((_, name)) => name.to_string(),
                None => fresh(),
            };
            SetupValue {
                id,
                name,
                reciprocal: false,
            }
        })
        .collect();
    values.extend(recips.into_iter().map(|id| SetupValue {
        id,
        name: fresh(),
        reciprocal: true,
    }));
    values
}

fn is_atom(node: Node) -> bool {
    matches!(node, Node::Num(_) | Node::Var(_))
}

/// What a law's function computes: every named output for `control`
/// (a barrier step's slope only where something reads it: the last step's
/// is read by V̇ₙ of the unified law, by nothing of sblf's); for the `u`
/// fast path only z1, the g_i (checked) and u.
pub fn law_roots(law: &Law, named: &[(Id, Ident)], only_u: bool) -> Vec<Id> {
    let mut roots: Vec<Id> = if only_u {
        std::iter::once(law.z[0])
            .chain(law.g.iter().copied())
            .chain(law.barriers.iter().skip(1).map(|&i| law.z[i - 1]))
            .chain(law.alpha.last().copied())
            .collect()
    } else {
        let slopes: Vec<Id> = law
            .barriers
            .iter()
            .skip(1)
            .map(|&i| law.slopes[i - 1])
            .collect();
        named
            .iter()
            .map(|(id, _)| *id)
            .filter(|id| !slopes.contains(id) || named.iter().filter(|(o, _)| o == id).count() > 1)
            .collect()
    };
    roots.dedup();
    roots
}

/// Names of the law's outputs, in the order that wins for shared nodes.
pub fn output_names(law: &Law, slope: &str) -> Vec<(Id, Ident)> {
    let mut named = vec![(law.z[0], names::numbered("z", 1))];
    for (i, &g) in law.g.iter().enumerate() {
        named.push((g, names::numbered("g", i + 1)));
    }
    named.push((law.r, names::numbered(slope, 1)));
    for i in 0..law.alpha.len() {
        named.push((law.alpha[i], names::numbered("alpha", i + 1)));
        if i + 1 < law.z.len() {
            named.push((law.z[i + 1], names::numbered("z", i + 2)));
            if law.barriers.contains(&(i + 2)) {
                named.push((law.slopes[i + 1], names::numbered(slope, i + 2)));
            }
            named.push((law.alpha_dot[i], names::alpha_dot(i + 1)));
        }
    }
    named.push((law.v, names::local("v")));
    named.push((law.v_dot, names::local("v_dot")));
    for (q, &d) in law.theta_hat_dot.iter().enumerate() {
        named.push((d, names::numbered("theta_hat_dot", q + 1)));
    }
    named
}

#[cfg(test)]
mod tests {
    use super::*;

    const EX1: &str = "mod ex1 { pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 } pub fn g1(_x1: f64) -> f64 { 1.0 } pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 } pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) } }";
    const PENDULUM: &str = "mod pendulum { pub struct Params { pub mgl: f64, pub j: f64, pub b: f64 } pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 } pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 } pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 { -p.mgl / p.j * x1.sin() - p.b / p.j * x2 } pub fn g2(_x1: f64, _x2: f64, p: &Params) -> f64 { 1.0 / p.j } }";
    /// The same pendulum with its f2 divided by J as a whole: a per-call
    /// division by a parameter.
    const PENDULUM_DIV: &str = "mod pendulum { pub struct Params { pub mgl: f64, pub j: f64, pub b: f64 } pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 } pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 } pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 { (-p.mgl * x1.sin() - p.b * x2) / p.j } pub fn g2(_x1: f64, _x2: f64, p: &Params) -> f64 { 1.0 / p.j } }";

    /// The constant part of `source`'s unified law, and the costs of
    /// computing everything per call, of the per-call part and of the
    /// constant part (its reciprocals included, as the generated
    /// `setup_values` computes them).
    fn split(source: &str) -> (Vec<(SetupValue, Node)>, [Cost; 3]) {
        let c = crate::compile(TokenStream::new(), source.parse().unwrap()).unwrap();
        let (graph, law) = (&c.graph, c.law());
        let named = output_names(law, "r");
        let roots = law_roots(law, &named, false);
        let given = setup_values(graph, &roots, &named);
        let ids: Vec<Id> = given.iter().map(|g| g.id).collect();
        let mut setup = Schedule::with_given(graph, &ids, &[], &[], &roots);
        let mut setup_cost = setup.cost;
        setup.steps(&ids, |_, _| {});
        for g in given.iter().filter(|g| g.reciprocal) {
            setup_cost.div += usize::from(setup.reciprocal(g.id).is_none());
        }
        let costs = [
            Schedule::new(graph, &roots, &named).cost,
            Schedule::with_given(graph, &roots, &named, &given, &roots).cost,
            setup_cost,
        ];
        let values = given
            .iter()
            .map(|g| (g.clone(), graph.node(g.id)))
            .collect();
        (values, costs)
    }

    #[test]
    fn the_constant_part_moves_operations_out_of_the_call() {
        let (values, [all, per_call, setup]) = split(EX1);
        // ka + kb and κ1·κ̃1, nothing that reads the state.
        assert_eq!(values.len(), 2, "{values:?}");
        assert!(
            matches!(values[0].1, Node::Add(..)) && matches!(values[1].1, Node::Mul(..)),
            "{values:?}"
        );
        assert_eq!(setup.total(), 2);
        assert_eq!(per_call.total() + setup.total(), all.total());
        // The pendulum's parameters: 1/J once, mgl/J and b/J as products by it.
        let (values, [all, per_call, setup]) = split(PENDULUM);
        assert!(values.iter().any(|(g, _)| g.name == "g2"), "{values:?}");
        assert_eq!((setup.div, values.len()), (1, 5), "{values:?}");
        assert_eq!(per_call.total() + setup.total(), all.total());
        // Divided by J on every call: 1/J joins the constant part, and the
        // call multiplies by it.
        let (values, [all, per_call, setup]) = split(PENDULUM_DIV);
        assert!(values.iter().any(|(g, _)| g.reciprocal), "{values:?}");
        assert_eq!((setup.div, per_call.div + 1), (1, all.div), "{values:?}");
        assert_eq!(per_call.total() + setup.total(), all.total());
    }
}
