//! Maximum cardinality matching of equations to unknown variables.
//!
//! Hopcroft & Karp (1973), "An n^{5/2} algorithm for maximum matchings in bipartite graphs",
//! SIAM J. Comput. 2(4):225-231: each phase finds a maximal set of vertex-disjoint shortest
//! augmenting paths (BFS for layers, DFS along them), so there are O(√n) phases of O(edges)
//! work. A greedy pass first matches every equation that has a free unknown, which already
//! settles most rows of a physical model (one equation per new variable). The DFS keeps its own
//! stack so that a 10⁵-equation chain cannot overflow the call stack.

use super::{EqIdx, Incidence, VarIdx};

/// A matching between equations and variables; the two maps are always inverse to each other.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Matching {
    /// `eq_to_var[e]`: the variable equation `e` is solved for. Length = number of equations.
    eq_to_var: Vec<Option<VarIdx>>,
    /// `var_to_eq[v]`: the equation that determines `v`. Length = number of variables.
    var_to_eq: Vec<Option<EqIdx>>,
}

impl Matching {
    /// The empty matching for `n_eqs` equations and `n_vars` variables.
    pub fn empty(n_eqs: usize, n_vars: usize) -> Self {
        Matching {
            eq_to_var: vec![None; n_eqs],
            var_to_eq: vec![None; n_vars],
        }
    }

    /// The variable matched to equation `e`.
    pub fn var_of(&self, e: EqIdx) -> Option<VarIdx> {
        self.eq_to_var[e.index()]
    }

    /// The equation matched to variable `v`.
    pub fn eq_of(&self, v: VarIdx) -> Option<EqIdx> {
        self.var_to_eq[v.index()]
    }

    /// Per-equation map, indexed by `EqIdx::index`.
    pub fn eq_to_var(&self) -> &[Option<VarIdx>] {
        &self.eq_to_var
    }

    /// Per-variable map, indexed by `VarIdx::index`.
    pub fn var_to_eq(&self) -> &[Option<EqIdx>] {
        &self.var_to_eq
    }

    /// Number of matched pairs.
    pub fn size(&self) -> usize {
        self.eq_to_var.iter().filter(|m| m.is_some()).count()
    }

    /// True if every equation is matched and every variable in `unknown` is matched.
    pub fn is_perfect(&self, unknown: &[bool]) -> bool {
        self.eq_to_var.iter().all(Option::is_some)
            && self
                .var_to_eq
                .iter()
                .zip(unknown)
                .all(|(m, &u)| !u || m.is_some())
    }

    /// Pairs `e` with `v`, overwriting both entries (callers flip whole augmenting paths, so
    /// the old partners are re-paired by the same walk).
    pub(crate) fn set(&mut self, e: EqIdx, v: VarIdx) {
        self.eq_to_var[e.index()] = Some(v);
        self.var_to_eq[v.index()] = Some(e);
    }

    /// Leaves equation `e` unpaired (its partner's entry is the caller's business).
    pub(crate) fn unset_eq(&mut self, e: EqIdx) {
        self.eq_to_var[e.index()] = None;
    }

    /// Leaves variable `v` unpaired (its partner's entry is the caller's business).
    pub(crate) fn unset_var(&mut self, v: VarIdx) {
        self.var_to_eq[v.index()] = None;
    }

    /// Makes room for equations and variables appended to the graph (unmatched).
    pub(crate) fn grow(&mut self, n_eqs: usize, n_vars: usize) {
        self.eq_to_var.resize(n_eqs, None);
        self.var_to_eq.resize(n_vars, None);
    }
}

/// Marks "not in the current BFS layering".
const UNREACHED: u32 = u32::MAX;

/// Maximum cardinality matching (Hopcroft–Karp after a greedy start; iterative, so 100k-equation
/// models don't overflow the stack). Only variables in `unknown` (a mask, one entry per column)
/// may be matched.
///
/// # Panics
/// If `unknown.len() != g.n_vars()`.
pub fn maximum_matching(g: &Incidence, unknown: &[bool]) -> Matching {
    assert_eq!(
        unknown.len(),
        g.n_vars(),
        "unknown mask length must equal the number of variables"
    );
    let n = g.n_eqs();
    let mut m = Matching::empty(n, g.n_vars());
    for e in g.eqs() {
        if let Some(&v) = g
            .vars_of(e)
            .iter()
            .find(|v| unknown[v.index()] && m.var_to_eq[v.index()].is_none())
        {
            m.set(e, v);
        }
    }

    let mut dist = vec![UNREACHED; n];
    let mut queue: Vec<EqIdx> = Vec::with_capacity(n);
    let mut next_edge = vec![0usize; n];
    let mut stack: Vec<(EqIdx, VarIdx)> = Vec::new();
    loop {
        // BFS: layer the equations by alternating distance from the free equations.
        queue.clear();
        for e in g.eqs() {
            if m.eq_to_var[e.index()].is_none() {
                dist[e.index()] = 0;
                queue.push(e);
            } else {
                dist[e.index()] = UNREACHED;
            }
        }
        let mut found = false;
        let mut head = 0;
        while head < queue.len() {
            let e = queue[head];
            head += 1;
            for &v in g.vars_of(e) {
                if !unknown[v.index()] {
                    continue;
                }
                match m.var_to_eq[v.index()] {
                    None => found = true,
                    Some(w) if dist[w.index()] == UNREACHED => {
                        dist[w.index()] = dist[e.index()] + 1;
                        queue.push(w);
                    }
                    Some(_) => {}
                }
            }
        }
        if !found {
            return m;
        }

        // DFS along the layers from each free equation; `stack[k] = (eq, var it was entered by)`.
        next_edge.iter_mut().for_each(|i| *i = 0);
        for root in g.eqs() {
            if m.eq_to_var[root.index()].is_some() {
                continue;
            }
            stack.clear();
            stack.push((root, VarIdx(u32::MAX)));
            while let Some(&(e, _)) = stack.last() {
                let row = g.vars_of(e);
                let i = next_edge[e.index()];
                if i == row.len() {
                    // Dead end: never enter `e` again in this phase.
                    dist[e.index()] = UNREACHED;
                    stack.pop();
                    continue;
                }
                next_edge[e.index()] = i + 1;
                let v = row[i];
                if !unknown[v.index()] {
                    continue;
                }
                match m.var_to_eq[v.index()] {
                    None => {
                        // Augment: each equation on the stack takes the variable by which the
                        // next one was entered; the top one takes `v`.
                        let mut take = v;
                        while let Some((f, entered_by)) = stack.pop() {
                            m.set(f, take);
                            take = entered_by;
                        }
                    }
                    Some(w)
                        if dist[w.index()] != UNREACHED
                            && dist[w.index()] == dist[e.index()] + 1 =>
                    {
                        stack.push((w, v));
                    }
                    Some(_) => {}
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(n_vars: usize, rows: &[&[u32]]) -> Incidence {
        let mut g = Incidence::new(n_vars);
        for r in rows {
            g.add_equation(r.iter().map(|&i| VarIdx(i)));
        }
        g
    }

    /// A matching must pair each equation with one of its own unknown columns, one to one.
    fn assert_valid(g: &Incidence, m: &Matching, unknown: &[bool]) {
        for e in g.eqs() {
            if let Some(v) = m.var_of(e) {
                assert!(g.vars_of(e).contains(&v), "{e:?} matched to foreign {v:?}");
                assert!(unknown[v.index()], "{e:?} matched to known {v:?}");
                assert_eq!(m.eq_of(v), Some(e));
            }
        }
        for (i, e) in m.var_to_eq().iter().enumerate() {
            if let Some(e) = e {
                assert_eq!(m.var_of(*e), Some(VarIdx(i as u32)));
            }
        }
    }

    /// Exhaustive maximum matching size, independent of the algorithm under test.
    fn brute_force_size(g: &Incidence, unknown: &[bool]) -> usize {
        fn go(g: &Incidence, unknown: &[bool], e: usize, used: &mut Vec<bool>) -> usize {
            if e == g.n_eqs() {
                return 0;
            }
            let mut best = go(g, unknown, e + 1, used);
            for &v in g.vars_of(EqIdx(e as u32)) {
                if unknown[v.index()] && !used[v.index()] {
                    used[v.index()] = true;
                    best = best.max(1 + go(g, unknown, e + 1, used));
                    used[v.index()] = false;
                }
            }
            best
        }
        go(g, unknown, 0, &mut vec![false; g.n_vars()])
    }

    #[test]
    fn greedy_choice_is_repaired_by_augmenting_path() {
        // Greedy gives v0 to e0, leaving e1 (which only has v0) stuck; the path e1-v0-e0-v1 fixes it.
        let g = graph(2, &[&[0, 1], &[0]]);
        let u = [true, true];
        let m = maximum_matching(&g, &u);
        assert_valid(&g, &m, &u);
        assert_eq!(m.size(), 2);
        assert_eq!(m.var_of(EqIdx(1)), Some(VarIdx(0)));
        assert_eq!(m.var_of(EqIdx(0)), Some(VarIdx(1)));
        assert!(m.is_perfect(&u));
    }

    #[test]
    fn long_augmenting_path_through_a_staircase() {
        // e_i uses {v_i, v_{i+1}} for i < 4, e4 uses only v0: greedy takes v_i for e_i, then e4
        // needs the path e4-v0-e0-v1-e1-…-v4 through every row.
        let g = graph(5, &[&[0, 1], &[1, 2], &[2, 3], &[3, 4], &[0]]);
        let u = [true; 5];
        let m = maximum_matching(&g, &u);
        assert_valid(&g, &m, &u);
        assert_eq!(m.size(), 5);
        for i in 0..4 {
            assert_eq!(m.var_of(EqIdx(i)), Some(VarIdx(i + 1)));
        }
    }

    #[test]
    fn deficient_graphs_have_known_maximum() {
        // Three equations over only two columns: at most 2.
        let g = graph(2, &[&[0, 1], &[0, 1], &[0]]);
        let m = maximum_matching(&g, &[true, true]);
        assert_eq!(m.size(), 2);
        // Two equations sharing one column plus a column used by nobody: 1 of 3.
        let g = graph(3, &[&[1], &[1]]);
        let m = maximum_matching(&g, &[true; 3]);
        assert_eq!(m.size(), 1);
        assert!(!m.is_perfect(&[true; 3]));
    }

    #[test]
    fn known_columns_are_never_matched() {
        // Column 0 is a state (known): e0 = {x, der x} must take der x, e1 = {x} cannot be matched.
        let g = graph(2, &[&[0, 1], &[0]]);
        let u = [false, true];
        let m = maximum_matching(&g, &u);
        assert_valid(&g, &m, &u);
        assert_eq!(m.size(), 1);
        assert_eq!(m.var_of(EqIdx(0)), Some(VarIdx(1)));
        assert_eq!(m.var_of(EqIdx(1)), None);
    }

    #[test]
    fn tridiagonal_chain_of_10k_is_perfect() {
        let n = 10_000u32;
        let mut g = Incidence::new(n as usize);
        for i in 0..n {
            let lo = i.saturating_sub(1);
            let hi = (i + 1).min(n - 1);
            g.add_equation([VarIdx(lo), VarIdx(i), VarIdx(hi)]);
        }
        let u = vec![true; n as usize];
        let m = maximum_matching(&g, &u);
        assert_valid(&g, &m, &u);
        assert!(m.is_perfect(&u));
    }

    #[test]
    fn worst_case_staircase_of_10k_is_perfect() {
        // The staircase above at scale: one augmenting path of length 2·10⁴ (deep DFS).
        let n = 10_000u32;
        let mut g = Incidence::new(n as usize);
        for i in 0..n - 1 {
            g.add_equation([VarIdx(i), VarIdx(i + 1)]);
        }
        g.add_equation([VarIdx(0)]);
        let u = vec![true; n as usize];
        let m = maximum_matching(&g, &u);
        assert!(m.is_perfect(&u));
    }

    mod prop {
        use super::*;
        use proptest::prelude::*;

        fn small_graph() -> impl Strategy<Value = (Incidence, Vec<bool>)> {
            (1usize..7, 1usize..7).prop_flat_map(|(ne, nv)| {
                (
                    proptest::collection::vec(proptest::collection::vec(0..nv as u32, 0..4), ne),
                    proptest::collection::vec(proptest::bool::weighted(0.8), nv),
                )
                    .prop_map(move |(rows, unknown)| {
                        let mut g = Incidence::new(nv);
                        for r in rows {
                            g.add_equation(r.into_iter().map(VarIdx));
                        }
                        (g, unknown)
                    })
            })
        }

        proptest! {
            #[test]
            fn matches_brute_force_maximum((g, unknown) in small_graph()) {
                let m = maximum_matching(&g, &unknown);
                assert_valid(&g, &m, &unknown);
                prop_assert_eq!(m.size(), brute_force_size(&g, &unknown));
            }
        }
    }
}
