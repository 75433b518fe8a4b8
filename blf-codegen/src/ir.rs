//! The symbolic IR: an arena of hash-consed expression nodes.
//!
//! Every distinct subexpression exists once (so sharing is structural and
//! common-subexpression elimination is free), and the constructors simplify
//! as they build. Children are always created before their parents, so the
//! arena order is a topological order.

use std::collections::HashMap;

/// Index of a node in a [`Graph`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    /// Position in the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The node at arena position `i` (which must exist).
    pub fn from_index(i: usize) -> Id {
        Id(u32::try_from(i).expect("node index exceeds u32"))
    }
}

/// A leaf that is not a number.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Var {
    /// State x_k (1-based).
    X(usize),
    /// Reference derivative y_d^(m), m = 0 is y_d.
    Yd(usize),
    /// Gain κ_i (1-based), a run-time value.
    Kappa(usize),
    /// Lower barrier distance a_i of the barrier on z_i (1-based; z1's is
    /// ka), a run-time value.
    Ka(usize),
    /// Upper barrier distance b_i of the barrier on z_i (z1's is kb).
    Kb(usize),
    /// κ̃_i of the barrier on z_i, computed once when the law is built.
    KappaTilde(usize),
    /// k_i = min(a_i, b_i) of a symmetric barrier on z_i, computed once.
    KMin(usize),
    /// The switched bound kb for z1 > 0, ka otherwise (piecewise constant).
    KSwitch,
    /// A named `const` of the plant module (index into the module's constants).
    Const(usize),
    /// A field of the module's `Params` (index in declaration order), a
    /// run-time value fixed while the law runs.
    Param(usize),
    /// The estimate θ̂_q (1-based, in `adapt(...)`'s order) of an unknown
    /// parameter: an input of the adaptive law, like the state.
    ThetaHat(usize),
    /// The adaptation gain γ_q (1-based), a run-time value.
    Gamma(usize),
    /// ka⁽ᵐ⁾ of z1's lower bound under `time_varying_bounds` (m = 0 is ka),
    /// an input with each call like y_d⁽ᵐ⁾.
    MovingKa(usize),
    /// kb⁽ᵐ⁾ of z1's upper bound under `time_varying_bounds`.
    MovingKb(usize),
}

impl Var {
    /// Whether the variable is fixed while the law runs (its time derivative is 0).
    pub fn is_parameter(self) -> bool {
        !matches!(
            self,
            Var::X(_) | Var::Yd(_) | Var::ThetaHat(_) | Var::MovingKa(_) | Var::MovingKb(_)
        )
    }
}

/// Smooth functions of one argument.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Func {
    Sqrt,
    Exp,
    Ln,
    Log10,
    Sin,
    Cos,
    Tan,
    Sinh,
    Cosh,
    Tanh,
    Atan,
    /// φ(x) = x − ln(1 + x), the accurate building block of the unified barrier.
    Phi,
    /// ln(1 + x), accurate near 0 (log barriers).
    Ln1p,
    /// R_k(x) = (ln(1 + x) − Σ_(j<k) (−1)^(j+1)·x^j/j)/x^k, the remainder of
    /// ln(1 + x)'s series after k − 1 terms over x^k: smooth at 0, where it
    /// is (−1)^(k+1)/k, and closed under differentiation
    /// (R_k′ = (−1)^k/(1 + x) − k·R_(k+1)). −R_2(x) = φ(x)/x² is what moving
    /// bounds divide without cancellation.
    LnRem(u32),
}

impl Func {
    /// The name in `::blf_runtime::__private::math` (or `__private::phi` for φ).
    pub fn name(self) -> &'static str {
        match self {
            Func::Sqrt => "sqrt",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Log10 => "log10",
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Tanh => "tanh",
            Func::Atan => "atan",
            Func::Phi => "phi",
            Func::Ln1p => "ln_1p",
            Func::LnRem(_) => "ln_rem",
        }
    }

    /// Evaluates the function in f64 (the reference semantics of the IR).
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sqrt => x.sqrt(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Log10 => x.log10(),
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
            Func::Tanh => x.tanh(),
            Func::Atan => x.atan(),
            Func::Phi => x - x.ln_1p(),
            Func::Ln1p => x.ln_1p(),
            Func::LnRem(k) => ln_rem(k, x),
        }
    }
}

/// R_k(x) (see [`Func::LnRem`]) in f64, the IR's reference semantics: its
/// series Σ_(m≥0) (−1)^(m+k+1)·x^m/(m + k) below |x| = 1/2, else R_1 =
/// ln(1 + x)/x and R_(j+1) = (R_j − (−1)^(j+1)/j)/x.
fn ln_rem(k: u32, x: f64) -> f64 {
    let k = f64::from(k.max(1));
    if x.abs() < 0.5 {
        let (mut sum, mut power, mut m) = (0.0, 1.0f64, 0.0);
        while power.abs() > 1e-18 {
            let sign = if (m + k) % 2.0 == 1.0 { 1.0 } else { -1.0 };
            sum += sign * power / (m + k);
            power *= x;
            m += 1.0;
        }
        sum
    } else {
        let mut r = x.ln_1p() / x;
        let mut j = 1.0;
        while j < k {
            let sign = if j % 2.0 == 1.0 { 1.0 } else { -1.0 };
            r = (r - sign / j) / x;
            j += 1.0;
        }
        r
    }
}

/// One node of the expression graph.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A finite number, stored by its bits so the node can be hashed.
    Num(u64),
    Var(Var),
    /// Commutative: operands in canonical order.
    Add(Id, Id),
    Sub(Id, Id),
    /// Commutative: operands in canonical order.
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Powi(Id, i32),
    /// Exponent is a constant expression (no state or reference in it).
    Powf(Id, Id),
    Call(Func, Id),
}

impl Node {
    /// The operands (none for numbers and variables).
    pub fn children(self) -> impl Iterator<Item = Id> {
        let (a, b) = match self {
            Node::Num(_) | Node::Var(_) => (None, None),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Powf(a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Powi(a, _) | Node::Call(_, a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }
}

/// The arena.
#[derive(Default, Debug)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of distinct nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.index.insert(node, id);
        id
    }

    /// The value of a number node.
    pub fn num_value(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Num(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is_num(&self, id: Id, v: f64) -> bool {
        self.num_value(id) == Some(v)
    }

    /// Whether the node depends on no state and no reference.
    pub fn is_constant(&self, id: Id) -> bool {
        // Children precede parents, so one forward sweep up to `id` suffices.
        let mut varying = vec![false; id.index() + 1];
        for i in 0..=id.index() {
            varying[i] = match self.nodes[i] {
                Node::Var(v) => !v.is_parameter(),
                node => node.children().any(|c| varying[c.index()]),
            };
        }
        !varying[id.index()]
    }

    /// Whether `id` reads a variable for which `which` holds.
    pub fn mentions(&self, id: Id, which: impl Fn(Var) -> bool) -> bool {
        let mut hit = vec![false; id.index() + 1];
        for i in 0..=id.index() {
            hit[i] = match self.nodes[i] {
                Node::Var(v) => which(v),
                node => node.children().any(|c| hit[c.index()]),
            };
        }
        hit[id.index()]
    }

    /// A number; `None` for NaN or an infinity, which the IR never holds.
    pub fn num(&mut self, v: f64) -> Id {
        debug_assert!(v.is_finite(), "non-finite constant {v}");
        // One node for +0 and −0.
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Num(v.to_bits()))
    }

    /// The node of `v`, if the graph has one.
    pub fn find_var(&self, v: Var) -> Option<Id> {
        self.index.get(&Node::Var(v)).copied()
    }

    pub fn var(&mut self, v: Var) -> Id {
        self.intern(Node::Var(v))
    }

    /// Canonical operand order: numbers first, then by arena position.
    fn order(&self, a: Id, b: Id) -> (Id, Id) {
        match (self.num_value(a).is_some(), self.num_value(b).is_some()) {
            (false, true) => (b, a),
            (true, false) => (a, b),
            _ if b < a => (b, a),
            _ => (a, b),
        }
    }

    fn fold(&mut self, v: f64) -> Option<Id> {
        v.is_finite().then(|| self.num(v))
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.num_value(a), self.num_value(b))
            && let Some(id) = self.fold(x + y)
        {
            return id;
        }
        if self.is_num(a, 0.0) {
            return b;
        }
        if self.is_num(b, 0.0) {
            return a;
        }
        if a == b {
            let two = self.num(2.0);
            return self.mul(two, a);
        }
        if let Node::Neg(x) = self.node(b) {
            return self.sub(a, x);
        }
        if let Node::Neg(x) = self.node(a) {
            return self.sub(b, x);
        }
        let (a, b) = self.order(a, b);
        self.intern(Node::Add(a, b))
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.num_value(a), self.num_value(b))
            && let Some(id) = self.fold(x - y)
        {
            return id;
        }
        if a == b {
            return self.num(0.0);
        }
        if self.is_num(b, 0.0) {
            return a;
        }
        if self.is_num(a, 0.0) {
            return self.neg(b);
        }
        if let Node::Neg(x) = self.node(b) {
            return self.add(a, x);
        }
        if let Some(y) = self.num_value(b)
            && y < 0.0
        {
            let c = self.num(-y);
            return self.add(a, c);
        }
        // b − a, once known, makes a − b its negation: one subtraction for
        // both, and the sign folds into the products and sums around it.
        if let Some(&flipped) = self.index.get(&Node::Sub(b, a)) {
            return self.intern(Node::Neg(flipped));
        }
        self.intern(Node::Sub(a, b))
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Num(bits) => self.num(-f64::from_bits(bits)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        let (a, b) = self.order(a, b);
        if let Some(x) = self.num_value(a) {
            if let Some(y) = self.num_value(b)
                && let Some(id) = self.fold(x * y)
            {
                return id;
            }
            if x == 0.0 {
                return a;
            }
            if x == 1.0 {
                return b;
            }
            if x == -1.0 {
                return self.neg(b);
            }
            match self.node(b) {
                // c1·(c2·y) = (c1·c2)·y
                Node::Mul(c, y) if self.num_value(c).is_some() => {
                    if let Some(k) = self.fold(x * self.num_value(c).unwrap_or(0.0)) {
                        return self.mul(k, y);
                    }
                }
                Node::Neg(y) => {
                    let k = self.num(-x);
                    return self.mul(k, y);
                }
                _ => {}
            }
            return self.intern(Node::Mul(a, b));
        }
        if let Node::Neg(x) = self.node(a) {
            let p = self.mul(x, b);
            return self.neg(p);
        }
        if let Node::Neg(y) = self.node(b) {
            let p = self.mul(a, y);
            return self.neg(p);
        }
        // Pull a numeric factor out front: (c·x)·y = c·(x·y).
        if let Node::Mul(c, x) = self.node(a)
            && self.num_value(c).is_some()
        {
            let p = self.mul(x, b);
            return self.mul(c, p);
        }
        if let Node::Mul(c, y) = self.node(b)
            && self.num_value(c).is_some()
        {
            let p = self.mul(a, y);
            return self.mul(c, p);
        }
        // Powers of one base merge.
        let (base_a, exp_a) = self.as_power(a);
        let (base_b, exp_b) = self.as_power(b);
        if base_a == base_b
            && let Some(e) = exp_a.checked_add(exp_b)
        {
            return self.powi(base_a, e);
        }
        self.intern(Node::Mul(a, b))
    }

    fn as_power(&self, a: Id) -> (Id, i32) {
        match self.node(a) {
            Node::Powi(x, k) => (x, k),
            _ => (a, 1),
        }
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.num_value(a), self.num_value(b))
            && let Some(id) = self.fold(x / y)
        {
            return id;
        }
        if self.is_num(b, 1.0) {
            return a;
        }
        if self.is_num(b, -1.0) {
            return self.neg(a);
        }
        if self.is_num(a, 0.0) && !self.is_num(b, 0.0) {
            return a;
        }
        // a/a = 1, but a numeric 0/0 must stay a division (NaN at run time).
        if a == b && !self.is_num(a, 0.0) {
            return self.num(1.0);
        }
        if let Some(y) = self.num_value(b) {
            // Exact only for powers of two; other divisions by a number stay divisions.
            // An exact power of two: zero mantissa bits, and an exact finite inverse.
            let inv = 1.0 / y;
            let power_of_two = y != 0.0 && y.to_bits() & ((1u64 << 52) - 1) == 0 && y.is_normal();
            if power_of_two && inv.is_finite() && inv.is_normal() {
                let k = self.num(inv);
                return self.mul(k, a);
            }
        }
        if let Node::Neg(x) = self.node(a) {
            let q = self.div(x, b);
            return self.neg(q);
        }
        if let Node::Neg(y) = self.node(b) {
            let q = self.div(a, y);
            return self.neg(q);
        }
        self.intern(Node::Div(a, b))
    }

    pub fn powi(&mut self, a: Id, k: i32) -> Id {
        if k == 0 {
            return self.num(1.0);
        }
        if k == 1 {
            return a;
        }
        if let Some(x) = self.num_value(a)
            && let Some(id) = self.fold(x.powi(k))
        {
            return id;
        }
        match self.node(a) {
            Node::Powi(x, m) => {
                if let Some(e) = m.checked_mul(k) {
                    return self.powi(x, e);
                }
            }
            Node::Neg(x) if k % 2 == 0 => return self.powi(x, k),
            _ => {}
        }
        self.intern(Node::Powi(a, k))
    }

    /// a^c with a constant exponent c.
    pub fn powf(&mut self, a: Id, c: Id) -> Id {
        if let Some(e) = self.num_value(c) {
            if e.fract() == 0.0 && e.abs() <= 64.0 {
                return self.powi(a, e as i32);
            }
            if e == 0.5 {
                return self.call(Func::Sqrt, a);
            }
            if let Some(x) = self.num_value(a)
                && let Some(id) = self.fold(x.powf(e))
            {
                return id;
            }
        }
        self.intern(Node::Powf(a, c))
    }

    pub fn call(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.num_value(a)
            && let Some(id) = self.fold(f.apply(x))
        {
            return id;
        }
        match (f, self.node(a)) {
            (Func::Ln, Node::Call(Func::Exp, x)) => x,
            _ => self.intern(Node::Call(f, a)),
        }
    }

    /// Evaluates every node up to and including `last` (arena order), with
    /// `env` giving the value of each variable.
    #[cfg(test)]
    pub fn eval_all(&self, last: Id, env: &dyn Fn(Var) -> f64) -> Vec<f64> {
        let mut val: Vec<f64> = Vec::with_capacity(last.index() + 1);
        for i in 0..=last.index() {
            let v = match self.nodes[i] {
                Node::Num(bits) => f64::from_bits(bits),
                Node::Var(v) => env(v),
                Node::Add(a, b) => val[a.index()] + val[b.index()],
                Node::Sub(a, b) => val[a.index()] - val[b.index()],
                Node::Mul(a, b) => val[a.index()] * val[b.index()],
                Node::Div(a, b) => val[a.index()] / val[b.index()],
                Node::Neg(a) => -val[a.index()],
                Node::Powi(a, k) => val[a.index()].powi(k),
                Node::Powf(a, c) => val[a.index()].powf(val[c.index()]),
                Node::Call(f, a) => f.apply(val[a.index()]),
            };
            val.push(v);
        }
        val
    }

    /// The value of one node.
    #[cfg(test)]
    pub fn eval(&self, id: Id, env: &dyn Fn(Var) -> f64) -> f64 {
        self.eval_all(id, env)[id.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_shares_equal_subexpressions() {
        let mut g = Graph::new();
        let x = g.var(Var::X(1));
        let y = g.var(Var::X(2));
        let s1 = g.call(Func::Sin, x);
        let s2 = g.call(Func::Sin, x);
        assert_eq!(s1, s2);
        let a = g.add(x, y);
        let b = g.add(y, x);
        assert_eq!(a, b, "addition is canonicalised");
        let m = g.mul(s1, a);
        let n = g.mul(a, s2);
        assert_eq!(m, n);
        assert_eq!(g.len(), 5);
    }

    #[test]
    fn constructors_simplify() {
        let mut g = Graph::new();
        let x = g.var(Var::X(1));
        let zero = g.num(0.0);
        let one = g.num(1.0);
        let two = g.num(2.0);
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.sub(x, x), zero);
        assert_eq!(g.div(x, x), one);
        let three = g.add(one, two);
        assert_eq!(g.num_value(three), Some(3.0));
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
        let xx = g.mul(x, x);
        assert_eq!(g.node(xx), Node::Powi(x, 2));
        let x3 = g.mul(xx, x);
        assert_eq!(g.node(x3), Node::Powi(x, 3));
        let x6 = g.powi(x3, 2);
        assert_eq!(g.node(x6), Node::Powi(x, 6));
        let half = g.num(0.5);
        let h = g.div(x, two);
        assert_eq!(g.node(h), Node::Mul(half, x));
        let ten = g.num(10.0);
        let t = g.div(x, ten);
        assert_eq!(
            g.node(t),
            Node::Div(x, ten),
            "x/10 is not rewritten to x*0.1"
        );
        let two_x = g.mul(two, x);
        let three_two_x = g.mul(three, two_x);
        let six = g.num(6.0);
        assert_eq!(g.node(three_two_x), Node::Mul(six, x));
        let e = g.call(Func::Exp, x);
        assert_eq!(g.call(Func::Ln, e), x);
        let p = g.powf(x, two);
        assert_eq!(g.node(p), Node::Powi(x, 2));
        let s = g.powf(x, half);
        assert_eq!(g.node(s), Node::Call(Func::Sqrt, x));
        // x − (−y) = x + y, −(a − b) = b − a
        let y = g.var(Var::X(2));
        let ny = g.neg(y);
        assert_eq!(g.sub(x, ny), g.add(x, y));
        let d = g.sub(x, y);
        assert_eq!(g.neg(d), g.sub(y, x));
    }

    #[test]
    fn a_subtraction_and_its_reverse_share_one_node() {
        let mut g = Graph::new();
        let x = g.var(Var::X(1));
        let y = g.var(Var::X(2));
        let d = g.sub(x, y);
        let e = g.sub(y, x);
        assert_eq!(g.node(e), Node::Neg(d));
        assert_eq!(g.neg(e), d);
        assert_eq!(g.neg(d), e, "−(x − y) is the y − x already known");
        // The sign folds away: z·(y − x) + z·(x − y) = z·d − z·d = 0.
        let z = g.var(Var::X(3));
        let p = g.mul(z, e);
        let q = g.mul(z, d);
        let zero = g.num(0.0);
        assert_eq!(g.add(p, q), zero);
        let env = |v: Var| match v {
            Var::X(1) => 0.3,
            Var::X(2) => -1.25,
            _ => 2.0,
        };
        assert_eq!(g.eval(e, &env), -1.25 - 0.3);
    }

    #[test]
    fn folding_never_creates_non_finite_numbers() {
        let mut g = Graph::new();
        let zero = g.num(0.0);
        let one = g.num(1.0);
        let q = g.div(one, zero);
        assert_eq!(g.node(q), Node::Div(one, zero));
        let m = g.num(-1.0);
        let l = g.call(Func::Ln, m);
        assert_eq!(g.node(l), Node::Call(Func::Ln, m));
        assert!(g.eval(q, &|_| 0.0).is_infinite());
        let zz = g.div(zero, zero);
        assert!(g.eval(zz, &|_| 0.0).is_nan(), "0/0 is not folded to 1");
        // 16·(1 + 2^-52) is not a power of two: x/y stays a division.
        let x = g.var(Var::X(1));
        let y = g.num(16.0 * (1.0 + f64::EPSILON));
        let q = g.div(x, y);
        assert!(matches!(g.node(q), Node::Div(..)));
    }

    #[test]
    fn constant_detection() {
        let mut g = Graph::new();
        let k = g.var(Var::Kappa(1));
        let c = g.var(Var::Const(0));
        let x = g.var(Var::X(1));
        let kc = g.mul(k, c);
        assert!(g.is_constant(kc));
        let kx = g.add(kc, x);
        assert!(!g.is_constant(kx));
    }
}
