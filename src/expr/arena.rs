//! The hash-consed expression arena.
//!
//! Every expression node lives once in a flat vector and is addressed by an [`ExprId`]. Children
//! are always created before their parents, so a node's id is larger than the ids of its
//! children: evaluation is one forward sweep over ids and reverse-mode differentiation one
//! backward sweep. Structurally equal nodes are shared (hash-consing), which gives common
//! subexpression elimination for free: the compiler in `eval` emits each distinct node once.
//!
//! Constructors fold constants and apply light, always-valid simplifications (`x + 0 → x`,
//! `x · 1 → x`, `x · 0 → 0`, `x − x → 0`, `−(−x) → x`, constant ⊕ constant → constant) and put the
//! operands of commutative operators in a canonical order, so `a + b` and `b + a` are one node.

use std::collections::HashMap;

/// Typed index of a node in an [`ExprArena`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(u32);

impl ExprId {
    /// The position of the node in the arena (children have smaller indices than parents).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A leaf that is not a constant: what an expression depends on.
///
/// The integers are indices chosen by whoever builds the arena (the flattener uses flat variable
/// and parameter indices). The arena attaches no meaning to them beyond identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Symbol {
    /// The independent variable `time`.
    Time,
    /// A variable (unknown of the model).
    Var(u32),
    /// The time derivative `der(v)` of variable `v`.
    Der(u32),
    /// A parameter: constant during a simulation, changeable between simulations.
    Param(u32),
    /// A discrete value: constant between events, changed only by an event's assignment (a
    /// mode, a latch, a counter), or a `pre()` value. Not an unknown of the equations.
    Disc(u32),
}

/// Functions of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `sqrt(x)`
    Sqrt,
    /// `exp(x)`
    Exp,
    /// natural logarithm `log(x)`
    Ln,
    /// `sin(x)`
    Sin,
    /// `cos(x)`
    Cos,
    /// `tan(x)`
    Tan,
    /// `asin(x)`
    Asin,
    /// `acos(x)`
    Acos,
    /// `atan(x)`
    Atan,
    /// `sinh(x)`
    Sinh,
    /// `cosh(x)`
    Cosh,
    /// `tanh(x)`
    Tanh,
    /// `abs(x)`
    Abs,
    /// `sign(x)`: −1, 0 or 1.
    Sign,
}

impl UnaryOp {
    /// Applies the function to a number.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            UnaryOp::Neg => -x,
            UnaryOp::Sqrt => x.sqrt(),
            UnaryOp::Exp => x.exp(),
            UnaryOp::Ln => x.ln(),
            UnaryOp::Sin => x.sin(),
            UnaryOp::Cos => x.cos(),
            UnaryOp::Tan => x.tan(),
            UnaryOp::Asin => x.asin(),
            UnaryOp::Acos => x.acos(),
            UnaryOp::Atan => x.atan(),
            UnaryOp::Sinh => x.sinh(),
            UnaryOp::Cosh => x.cosh(),
            UnaryOp::Tanh => x.tanh(),
            UnaryOp::Abs => x.abs(),
            UnaryOp::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// The name used in model-file text (`log` is the natural logarithm).
    pub fn name(self) -> &'static str {
        match self {
            UnaryOp::Neg => "-",
            UnaryOp::Sqrt => "sqrt",
            UnaryOp::Exp => "exp",
            UnaryOp::Ln => "log",
            UnaryOp::Sin => "sin",
            UnaryOp::Cos => "cos",
            UnaryOp::Tan => "tan",
            UnaryOp::Asin => "asin",
            UnaryOp::Acos => "acos",
            UnaryOp::Atan => "atan",
            UnaryOp::Sinh => "sinh",
            UnaryOp::Cosh => "cosh",
            UnaryOp::Tanh => "tanh",
            UnaryOp::Abs => "abs",
            UnaryOp::Sign => "sign",
        }
    }

    /// Every function callable by name in model text (everything but `Neg`).
    pub const NAMED: [UnaryOp; 14] = [
        UnaryOp::Sqrt,
        UnaryOp::Exp,
        UnaryOp::Ln,
        UnaryOp::Sin,
        UnaryOp::Cos,
        UnaryOp::Tan,
        UnaryOp::Asin,
        UnaryOp::Acos,
        UnaryOp::Atan,
        UnaryOp::Sinh,
        UnaryOp::Cosh,
        UnaryOp::Tanh,
        UnaryOp::Abs,
        UnaryOp::Sign,
    ];
}

/// Functions of two arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BinaryOp {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a * b`
    Mul,
    /// `a / b`
    Div,
    /// `a ^ b`
    Pow,
    /// `atan2(a, b)`: the angle of the point `(b, a)`.
    Atan2,
    /// `min(a, b)`
    Min,
    /// `max(a, b)`
    Max,
}

impl BinaryOp {
    /// Applies the operator to two numbers.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            BinaryOp::Add => a + b,
            BinaryOp::Sub => a - b,
            BinaryOp::Mul => a * b,
            BinaryOp::Div => a / b,
            BinaryOp::Pow => pow(a, b),
            BinaryOp::Atan2 => a.atan2(b),
            BinaryOp::Min => a.min(b),
            BinaryOp::Max => a.max(b),
        }
    }

    /// Whether `a ∘ b == b ∘ a`, so operands can be put in canonical order.
    pub fn is_commutative(self) -> bool {
        matches!(
            self,
            BinaryOp::Add | BinaryOp::Mul | BinaryOp::Min | BinaryOp::Max
        )
    }
}

/// `a^b` with integer exponents done by repeated multiplication where that is exact and cheap.
pub fn pow(a: f64, b: f64) -> f64 {
    if b == 2.0 {
        a * a
    } else if b.fract() == 0.0 && b.abs() <= 16.0 {
        a.powi(b as i32)
    } else {
        a.powf(b)
    }
}

/// Comparison operators, used only as the condition of an `if`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CmpOp {
    /// `a < b`
    Lt,
    /// `a <= b`
    Le,
    /// `a > b`
    Gt,
    /// `a >= b`
    Ge,
}

impl CmpOp {
    /// Evaluates the comparison.
    pub fn apply(self, a: f64, b: f64) -> bool {
        match self {
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
        }
    }

    /// The operator as written in model text.
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
        }
    }
}

/// How an `if` switches between its branches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum IfKind {
    /// The condition is watched by a root function; the branch is held between events, so the
    /// integrator never steps across the switch (Modelica's default `if` semantics).
    Event,
    /// The condition is evaluated directly at every call (`noevent(...)` in model text). Use it
    /// only where both branches agree at the switch, or the integrator will struggle.
    NoEvent,
}

/// One node of the arena.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A number, stored as its bit pattern so nodes can be hashed (`-0.0` is stored as `0.0`).
    Const(u64),
    /// A variable, derivative, parameter or time.
    Sym(Symbol),
    /// `op(x)`
    Unary(UnaryOp, ExprId),
    /// `a op b`
    Binary(BinaryOp, ExprId, ExprId),
    /// `if (lhs cmp rhs) then a else b`.
    If {
        /// Switching semantics.
        kind: IfKind,
        /// The comparison.
        cmp: CmpOp,
        /// Left side of the comparison.
        lhs: ExprId,
        /// Right side of the comparison.
        rhs: ExprId,
        /// Value when the comparison holds.
        then: ExprId,
        /// Value otherwise.
        otherwise: ExprId,
    },
}

impl Node {
    /// The comparison `(cmp, lhs, rhs)` of an event-guarded `if`, `None` for any other node.
    pub fn event_comparison(&self) -> Option<(CmpOp, ExprId, ExprId)> {
        match *self {
            Node::If {
                kind: IfKind::Event,
                cmp,
                lhs,
                rhs,
                ..
            } => Some((cmp, lhs, rhs)),
            _ => None,
        }
    }

    /// The node's children in order.
    pub fn children(&self) -> impl Iterator<Item = ExprId> {
        let (arr, n): ([ExprId; 4], usize) = match *self {
            Node::Const(_) | Node::Sym(_) => ([ExprId(0); 4], 0),
            Node::Unary(_, a) => ([a, a, a, a], 1),
            Node::Binary(_, a, b) => ([a, b, b, b], 2),
            Node::If {
                lhs,
                rhs,
                then,
                otherwise,
                ..
            } => ([lhs, rhs, then, otherwise], 4),
        };
        arr.into_iter().take(n)
    }
}

/// The arena: nodes, and the table that shares equal ones.
#[derive(Clone, Debug, Default)]
pub struct ExprArena {
    nodes: Vec<Node>,
    table: HashMap<Node, ExprId>,
}

impl ExprArena {
    /// An empty arena.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of distinct nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> Node {
        self.nodes[id.index()]
    }

    /// The value of a constant node, if it is one.
    pub fn as_const(&self, id: ExprId) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// Whether `id` is the constant `v`.
    pub fn is_const(&self, id: ExprId, v: f64) -> bool {
        self.as_const(id) == Some(v)
    }

    /// The symbol of a leaf node, if it is one.
    pub fn as_symbol(&self, id: ExprId) -> Option<Symbol> {
        match self.node(id) {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.table.get(&node) {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("expression arena overflow"));
        self.nodes.push(node);
        self.table.insert(node, id);
        id
    }

    /// A constant.
    pub fn constant(&mut self, v: f64) -> ExprId {
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    /// A leaf symbol.
    pub fn symbol(&mut self, s: Symbol) -> ExprId {
        self.intern(Node::Sym(s))
    }

    /// Shorthand for `symbol(Symbol::Var(i))`.
    pub fn var(&mut self, i: u32) -> ExprId {
        self.symbol(Symbol::Var(i))
    }

    /// Shorthand for `symbol(Symbol::Der(i))`.
    pub fn der(&mut self, i: u32) -> ExprId {
        self.symbol(Symbol::Der(i))
    }

    /// Shorthand for `symbol(Symbol::Param(i))`.
    pub fn param(&mut self, i: u32) -> ExprId {
        self.symbol(Symbol::Param(i))
    }

    /// Shorthand for `symbol(Symbol::Disc(i))`.
    pub fn disc(&mut self, i: u32) -> ExprId {
        self.symbol(Symbol::Disc(i))
    }

    /// Shorthand for `symbol(Symbol::Time)`.
    pub fn time(&mut self) -> ExprId {
        self.symbol(Symbol::Time)
    }

    /// `op(x)`, folded and simplified.
    pub fn unary(&mut self, op: UnaryOp, x: ExprId) -> ExprId {
        if let Some(c) = self.as_const(x) {
            let v = op.apply(c);
            if v.is_finite() {
                return self.constant(v);
            }
        }
        match (op, self.node(x)) {
            (UnaryOp::Neg, Node::Unary(UnaryOp::Neg, inner)) => return inner,
            (UnaryOp::Abs, Node::Unary(UnaryOp::Abs | UnaryOp::Sqrt | UnaryOp::Exp, _)) => {
                return x
            }
            (UnaryOp::Abs, Node::Unary(UnaryOp::Neg, inner)) => {
                return self.unary(UnaryOp::Abs, inner)
            }
            _ => {}
        }
        self.intern(Node::Unary(op, x))
    }

    /// `a op b`, folded and simplified.
    pub fn binary(&mut self, op: BinaryOp, a: ExprId, b: ExprId) -> ExprId {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb) {
            let v = op.apply(x, y);
            if v.is_finite() {
                return self.constant(v);
            }
        }
        match op {
            BinaryOp::Add => {
                if ca == Some(0.0) {
                    return b;
                }
                if cb == Some(0.0) {
                    return a;
                }
                if let Node::Unary(UnaryOp::Neg, nb) = self.node(b) {
                    return self.binary(BinaryOp::Sub, a, nb);
                }
                if let Node::Unary(UnaryOp::Neg, na) = self.node(a) {
                    return self.binary(BinaryOp::Sub, b, na);
                }
            }
            BinaryOp::Sub => {
                if a == b {
                    return self.constant(0.0);
                }
                if cb == Some(0.0) {
                    return a;
                }
                if ca == Some(0.0) {
                    return self.unary(UnaryOp::Neg, b);
                }
                if let Node::Unary(UnaryOp::Neg, nb) = self.node(b) {
                    return self.binary(BinaryOp::Add, a, nb);
                }
            }
            BinaryOp::Mul => {
                if ca == Some(0.0) || cb == Some(0.0) {
                    return self.constant(0.0);
                }
                if ca == Some(1.0) {
                    return b;
                }
                if cb == Some(1.0) {
                    return a;
                }
                if ca == Some(-1.0) {
                    return self.unary(UnaryOp::Neg, b);
                }
                if cb == Some(-1.0) {
                    return self.unary(UnaryOp::Neg, a);
                }
            }
            BinaryOp::Div => {
                if ca == Some(0.0) {
                    return self.constant(0.0);
                }
                if cb == Some(1.0) {
                    return a;
                }
                if cb == Some(-1.0) {
                    return self.unary(UnaryOp::Neg, a);
                }
                if a == b {
                    return self.constant(1.0);
                }
            }
            BinaryOp::Pow => {
                if cb == Some(0.0) {
                    return self.constant(1.0);
                }
                if cb == Some(1.0) {
                    return a;
                }
                if cb == Some(0.5) {
                    return self.unary(UnaryOp::Sqrt, a);
                }
            }
            BinaryOp::Min | BinaryOp::Max => {
                if a == b {
                    return a;
                }
            }
            BinaryOp::Atan2 => {}
        }
        let (a, b) = if op.is_commutative() && b < a {
            (b, a)
        } else {
            (a, b)
        };
        self.intern(Node::Binary(op, a, b))
    }

    /// `a + b`
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.binary(BinaryOp::Add, a, b)
    }

    /// `a - b`
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.binary(BinaryOp::Sub, a, b)
    }

    /// `a * b`
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.binary(BinaryOp::Mul, a, b)
    }

    /// `a / b`
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.binary(BinaryOp::Div, a, b)
    }

    /// `a ^ b`
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.binary(BinaryOp::Pow, a, b)
    }

    /// `-x`
    pub fn neg(&mut self, x: ExprId) -> ExprId {
        self.unary(UnaryOp::Neg, x)
    }

    /// The sum of several terms (0 for none).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = ExprId>) -> ExprId {
        let mut acc: Option<ExprId> = None;
        for t in terms {
            acc = Some(match acc {
                None => t,
                Some(a) => self.add(a, t),
            });
        }
        acc.unwrap_or_else(|| self.constant(0.0))
    }

    /// `if (lhs cmp rhs) then then else otherwise`; folded when the condition is constant or
    /// both branches are the same node.
    pub fn if_then_else(
        &mut self,
        kind: IfKind,
        cmp: CmpOp,
        lhs: ExprId,
        rhs: ExprId,
        then: ExprId,
        otherwise: ExprId,
    ) -> ExprId {
        if then == otherwise {
            return then;
        }
        if let (Some(l), Some(r)) = (self.as_const(lhs), self.as_const(rhs)) {
            return if cmp.apply(l, r) { then } else { otherwise };
        }
        self.intern(Node::If {
            kind,
            cmp,
            lhs,
            rhs,
            then,
            otherwise,
        })
    }

    /// Rebuilds `id` with every symbol `s` for which `map(s)` is `Some(e)` replaced by `e`.
    ///
    /// Memoised per call, so shared subexpressions are rebuilt once; the result is simplified by
    /// the constructors (substituting a constant folds what it reaches).
    pub fn substitute(
        &mut self,
        id: ExprId,
        map: &mut dyn FnMut(Symbol) -> Option<ExprId>,
    ) -> ExprId {
        let mut memo = HashMap::new();
        self.substitute_memo(id, map, &mut memo)
    }

    /// [`substitute`](Self::substitute) over many roots sharing one memo table.
    pub fn substitute_all(
        &mut self,
        ids: &[ExprId],
        map: &mut dyn FnMut(Symbol) -> Option<ExprId>,
    ) -> Vec<ExprId> {
        let mut memo = HashMap::new();
        ids.iter()
            .map(|&id| self.substitute_memo(id, map, &mut memo))
            .collect()
    }

    /// [`substitute`](Self::substitute) with a memo table the caller keeps across calls: when
    /// `map` stays the same, rebuilding many expressions that share subexpressions costs the
    /// number of distinct nodes once, not once per expression.
    pub fn substitute_with_memo(
        &mut self,
        id: ExprId,
        map: &mut dyn FnMut(Symbol) -> Option<ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        self.substitute_memo(id, map, memo)
    }

    fn substitute_memo(
        &mut self,
        root: ExprId,
        map: &mut dyn FnMut(Symbol) -> Option<ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&done) = memo.get(&root) {
            return done;
        }
        // The nodes below `root` not rebuilt yet (the walk stops at memoised nodes), rebuilt in
        // increasing id order: children have smaller ids, so they come before their parents.
        let mut todo = Vec::new();
        let mut seen: std::collections::HashSet<ExprId> = std::collections::HashSet::new();
        let mut stack = vec![root];
        while let Some(id) = stack.pop() {
            if memo.contains_key(&id) || !seen.insert(id) {
                continue;
            }
            todo.push(id);
            stack.extend(self.node(id).children());
        }
        todo.sort_unstable();
        for id in todo {
            let new = match self.node(id) {
                Node::Const(_) => id,
                Node::Sym(s) => map(s).unwrap_or(id),
                Node::Unary(op, x) => {
                    let x = memo[&x];
                    self.unary(op, x)
                }
                Node::Binary(op, a, b) => {
                    let (a, b) = (memo[&a], memo[&b]);
                    self.binary(op, a, b)
                }
                Node::If {
                    kind,
                    cmp,
                    lhs,
                    rhs,
                    then,
                    otherwise,
                } => {
                    let (l, r, t, o) = (memo[&lhs], memo[&rhs], memo[&then], memo[&otherwise]);
                    self.if_then_else(kind, cmp, l, r, t, o)
                }
            };
            memo.insert(id, new);
        }
        memo[&root]
    }

    /// Every node reachable from `roots`, in increasing id order (children before parents).
    pub fn reachable(&self, roots: &[ExprId]) -> Vec<ExprId> {
        // Cost proportional to the reachable sub-DAG, not to the arena: flattening and reduction
        // call this once per equation of models whose arena holds every equation.
        let mut seen: std::collections::HashSet<ExprId> = std::collections::HashSet::new();
        let mut stack: Vec<ExprId> = roots.to_vec();
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            out.push(id);
            stack.extend(self.node(id).children());
        }
        out.sort_unstable();
        out
    }

    /// The distinct symbols `id` depends on, sorted.
    pub fn symbols(&self, id: ExprId) -> Vec<Symbol> {
        let mut out: Vec<Symbol> = self
            .reachable(&[id])
            .into_iter()
            .filter_map(|n| self.as_symbol(n))
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// Whether `id` depends on `s`.
    pub fn depends_on(&self, id: ExprId, s: Symbol) -> bool {
        self.reachable(&[id])
            .into_iter()
            .any(|n| self.as_symbol(n) == Some(s))
    }

    /// Evaluates `id` with symbol values from `value`. Event-guarded `if`s are evaluated
    /// directly (this is the reference interpreter, used for parameters, tests and start values).
    pub fn eval(&self, id: ExprId, value: &mut dyn FnMut(Symbol) -> f64) -> f64 {
        self.eval_all(&[id], value).1[&id]
    }

    /// Evaluates every node reachable from `roots` with symbol values from `value`, as
    /// [`eval`](Self::eval) does: the nodes in evaluation order (children before parents) and
    /// each node's value, for callers that look at intermediate results (explaining where a
    /// non-finite value arose).
    pub fn eval_all(
        &self,
        roots: &[ExprId],
        value: &mut dyn FnMut(Symbol) -> f64,
    ) -> (Vec<ExprId>, HashMap<ExprId, f64>) {
        let order = self.reachable(roots);
        let mut vals: HashMap<ExprId, f64> = HashMap::with_capacity(order.len());
        for &n in &order {
            let v = match self.node(n) {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Sym(s) => value(s),
                Node::Unary(op, x) => op.apply(vals[&x]),
                Node::Binary(op, a, b) => op.apply(vals[&a], vals[&b]),
                Node::If {
                    cmp,
                    lhs,
                    rhs,
                    then,
                    otherwise,
                    ..
                } => {
                    if cmp.apply(vals[&lhs], vals[&rhs]) {
                        vals[&then]
                    } else {
                        vals[&otherwise]
                    }
                }
            };
            vals.insert(n, v);
        }
        (order, vals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_shares_equal_nodes_and_orders_commutative_operands() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let y = a.var(1);
        let s1 = a.add(x, y);
        let s2 = a.add(y, x);
        assert_eq!(s1, s2);
        let before = a.len();
        let _ = a.add(x, y);
        assert_eq!(a.len(), before);
    }

    #[test]
    fn constructors_fold_and_simplify() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let zero = a.constant(0.0);
        let one = a.constant(1.0);
        let two = a.constant(2.0);
        let three = a.constant(3.0);
        assert_eq!(a.add(x, zero), x);
        assert_eq!(a.mul(x, one), x);
        assert!(a.is_const(a.clone().mul(x, zero), 0.0));
        assert!(a.is_const(a.clone().sub(x, x), 0.0));
        let five = a.add(two, three);
        assert!(a.is_const(five, 5.0));
        let nx = a.neg(x);
        assert_eq!(a.neg(nx), x);
        // x + (-y) becomes x - y.
        let y = a.var(1);
        let ny = a.neg(y);
        let d = a.sub(x, y);
        assert_eq!(a.add(x, ny), d);
    }

    #[test]
    fn substitute_replaces_symbols_and_folds() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let p = a.param(0);
        let e = a.mul(x, p);
        let two = a.constant(2.0);
        let r = a.substitute(e, &mut |s| (s == Symbol::Var(0)).then_some(two));
        let v = a.eval(r, &mut |s| {
            if s == Symbol::Param(0) {
                4.0
            } else {
                f64::NAN
            }
        });
        assert_eq!(v, 8.0);
        assert_eq!(a.symbols(r), vec![Symbol::Param(0)]);
    }

    #[test]
    fn children_precede_parents() {
        let mut a = ExprArena::new();
        let x = a.var(0);
        let s = a.unary(UnaryOp::Sin, x);
        let e = a.mul(s, x);
        for id in a.reachable(&[e]) {
            for c in a.node(id).children() {
                assert!(c < id);
            }
        }
    }
}
