//! Event-guarded conditions: finding them, numbering them, and walking expressions the way the
//! evaluator does.
//!
//! Between events the integrator must see a smooth function, so an `IfKind::Event` node is not
//! decided by its comparison during residual evaluation: the branch is *held* in `modes[k]`, and
//! the root finder watches the crossing function `lhs - rhs` to tell the driver when to flip it.
//! Identical `(cmp, lhs, rhs)` triples share one index `k`. Conditions whose sides depend on time
//! or the unknowns (*continuous* ones) come first, each with a crossing root function; those
//! over parameters only (the layout puts discrete values among the parameters) follow and get
//! no root function: they change only at events, where the simulator re-evaluates them. Within
//! each group, conditions are numbered in increasing order of the first `if` node that uses them
//! (deterministic for a given arena).
//!
//! Under held semantics an event `if`'s `lhs`/`rhs` are not evaluated at all (they feed only the
//! root functions), so conditions nested inside another condition's sides get no mode of their own
//! unless they are also reached through a value.

use std::collections::HashMap;

use crate::expr::{CmpOp, ExprArena, ExprId, IfKind, Node, Symbol};

/// One distinct event-guarded comparison `lhs cmp rhs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Condition {
    /// The comparison.
    pub cmp: CmpOp,
    /// Left side.
    pub lhs: ExprId,
    /// Right side.
    pub rhs: ExprId,
}

/// The numbered event conditions of a system.
#[derive(Clone, Debug, Default)]
pub(crate) struct Conditions {
    /// Condition `k` is `list[k]`: the continuous ones, then those over parameters only.
    pub list: Vec<Condition>,
    /// How many of `list` are continuous (have a crossing root function).
    pub n_continuous: usize,
    index: HashMap<Condition, u32>,
}

impl Conditions {
    /// Collects every event condition reached from `roots` under held semantics.
    pub fn collect(arena: &ExprArena, roots: &[ExprId]) -> Self {
        let mut seen = std::collections::HashSet::new();
        let (mut continuous, mut discrete) = (Vec::new(), Vec::new());
        for id in reachable(arena, roots, IfSemantics::Held) {
            if let Some((cmp, lhs, rhs)) = arena.node(id).event_comparison() {
                let c = Condition { cmp, lhs, rhs };
                if seen.insert(c) {
                    let params_only = arena
                        .symbols(lhs)
                        .into_iter()
                        .chain(arena.symbols(rhs))
                        .all(|s| matches!(s, Symbol::Param(_)));
                    if params_only {
                        discrete.push(c);
                    } else {
                        continuous.push(c);
                    }
                }
            }
        }
        let n_continuous = continuous.len();
        let list: Vec<Condition> = continuous.into_iter().chain(discrete).collect();
        let index = list
            .iter()
            .enumerate()
            .map(|(k, &c)| (c, k as u32))
            .collect();
        Self {
            list,
            n_continuous,
            index,
        }
    }

    /// The mode index of a condition, if it was collected.
    pub fn mode_of(&self, c: &Condition) -> Option<u32> {
        self.index.get(c).copied()
    }

    /// Number of conditions.
    pub fn len(&self) -> usize {
        self.list.len()
    }
}

/// How `if (lhs cmp rhs)` nodes are decided when walking or compiling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum IfSemantics {
    /// Event `if`s read a held mode; their comparison sides are not evaluated.
    Held,
    /// Every `if` computes its comparison.
    Direct,
}

/// The operands of `node` that are evaluated under `sem`.
pub(crate) fn operands(node: Node, sem: IfSemantics) -> impl Iterator<Item = ExprId> {
    // `children()` lists an `if` as [lhs, rhs, then, otherwise]; held event `if`s skip the sides.
    let skip = match node {
        Node::If {
            kind: IfKind::Event,
            ..
        } if sem == IfSemantics::Held => 2,
        _ => 0,
    };
    node.children().skip(skip)
}

/// Every node evaluated when computing `roots` under `sem`, in increasing id order.
pub(crate) fn reachable(arena: &ExprArena, roots: &[ExprId], sem: IfSemantics) -> Vec<ExprId> {
    let mut seen = vec![false; arena.len()];
    let mut stack: Vec<ExprId> = roots.to_vec();
    let mut found = Vec::new();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.index()], true) {
            continue;
        }
        found.push(id);
        stack.extend(operands(arena.node(id), sem));
    }
    found.sort_unstable();
    found
}
