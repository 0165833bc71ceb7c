//! Block lower triangular (BLT) ordering of a matched system.
//!
//! With every equation paired to the unknown it is solved for, equation `e` *depends on*
//! equation `e'` when `e` uses the unknown matched to `e'`. The strongly connected components of
//! that dependency graph are the blocks: a block of one equation can be solved explicitly for its
//! variable once the earlier blocks are known; a larger block is an algebraic loop that needs a
//! simultaneous (Newton) solve. Tarjan (1972), "Depth-first search and linear graph algorithms",
//! SIAM J. Comput. 1(2):146-160, emits each component only after every component it reaches, i.e.
//! directly in solve order (dependencies first). The DFS keeps an explicit stack.

use super::{EqIdx, Incidence, Matching, VarIdx};

/// One block of the BLT order: `eqs[i]` is solved for `vars[i]` (both have the same length).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Block {
    /// Equations of the block.
    pub eqs: Vec<EqIdx>,
    /// Their matched variables, in the same order.
    pub vars: Vec<VarIdx>,
}

impl Block {
    /// Number of equations (= unknowns) in the block.
    pub fn len(&self) -> usize {
        self.eqs.len()
    }

    /// True for a block without equations (never produced by [`blt`]).
    pub fn is_empty(&self) -> bool {
        self.eqs.is_empty()
    }

    /// True if the block is a single equation, solvable for its variable alone.
    pub fn is_scalar(&self) -> bool {
        self.eqs.len() == 1
    }
}

const UNVISITED: u32 = u32::MAX;

/// Tarjan SCC (iterative) on the graph eq → eq' when eq uses a variable matched to eq'; returns
/// blocks in solve order (dependencies first). Requires a perfect matching over the unknowns.
///
/// If the matching is not perfect, unmatched equations are left out of every block and unknown
/// variables without an equation contribute no dependency; the result is then the BLT order of
/// the matched subsystem (this is what index reduction wants for the highest-order equations).
///
/// # Panics
/// If `unknown` or `m` do not have the graph's dimensions.
pub fn blt(g: &Incidence, m: &Matching, unknown: &[bool]) -> Vec<Block> {
    let n = g.n_eqs();
    assert_eq!(unknown.len(), g.n_vars(), "unknown mask length");
    assert_eq!(
        m.eq_to_var().len(),
        n,
        "matching has a different number of equations"
    );
    assert_eq!(
        m.var_to_eq().len(),
        g.n_vars(),
        "matching has a different number of variables"
    );

    // The dependency of `e` through its `k`-th column, if any.
    let dep = |e: EqIdx, k: usize| -> Option<EqIdx> {
        let v = g.vars_of(e)[k];
        if unknown[v.index()] {
            m.eq_of(v)
        } else {
            None
        }
    };

    let mut index = vec![UNVISITED; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut scc_stack: Vec<EqIdx> = Vec::new();
    // DFS frames: (equation, next column to look at).
    let mut frames: Vec<(EqIdx, usize)> = Vec::new();
    let mut counter = 0u32;
    let mut blocks = Vec::new();

    for root in g.eqs() {
        if index[root.index()] != UNVISITED || m.var_of(root).is_none() {
            continue;
        }
        frames.push((root, 0));
        index[root.index()] = counter;
        low[root.index()] = counter;
        counter += 1;
        scc_stack.push(root);
        on_stack[root.index()] = true;

        while let Some(frame) = frames.last_mut() {
            let (e, k) = *frame;
            if k < g.vars_of(e).len() {
                frame.1 += 1;
                let Some(w) = dep(e, k) else { continue };
                if index[w.index()] == UNVISITED {
                    index[w.index()] = counter;
                    low[w.index()] = counter;
                    counter += 1;
                    scc_stack.push(w);
                    on_stack[w.index()] = true;
                    frames.push((w, 0));
                } else if on_stack[w.index()] {
                    low[e.index()] = low[e.index()].min(index[w.index()]);
                }
                continue;
            }
            // All successors done: `e` closes a component if it is its root.
            frames.pop();
            if let Some(&(parent, _)) = frames.last() {
                low[parent.index()] = low[parent.index()].min(low[e.index()]);
            }
            if low[e.index()] == index[e.index()] {
                let mut eqs = Vec::new();
                while let Some(f) = scc_stack.pop() {
                    on_stack[f.index()] = false;
                    eqs.push(f);
                    if f == e {
                        break;
                    }
                }
                eqs.reverse();
                let vars = eqs.iter().filter_map(|&f| m.var_of(f)).collect();
                blocks.push(Block { eqs, vars });
            }
        }
    }
    blocks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::maximum_matching;

    fn graph(n_vars: usize, rows: &[&[u32]]) -> Incidence {
        let mut g = Incidence::new(n_vars);
        for r in rows {
            g.add_equation(r.iter().map(|&i| VarIdx(i)));
        }
        g
    }

    /// The defining BLT property: each block uses only unknowns solved in itself or earlier,
    /// every matched equation appears exactly once, and each block is strongly connected (so,
    /// together with the first property, the blocks are exactly the SCCs).
    fn assert_blt(g: &Incidence, m: &Matching, unknown: &[bool], blocks: &[Block]) {
        let mut block_of = vec![usize::MAX; g.n_eqs()];
        for (b, blk) in blocks.iter().enumerate() {
            assert_eq!(blk.eqs.len(), blk.vars.len());
            for (&e, &v) in blk.eqs.iter().zip(&blk.vars) {
                assert_eq!(m.var_of(e), Some(v));
                assert_eq!(block_of[e.index()], usize::MAX, "{e:?} in two blocks");
                block_of[e.index()] = b;
            }
        }
        for e in g.eqs() {
            assert_eq!(m.var_of(e).is_some(), block_of[e.index()] != usize::MAX);
        }
        for (b, blk) in blocks.iter().enumerate() {
            for &e in &blk.eqs {
                for &v in g.vars_of(e) {
                    if let (true, Some(src)) = (unknown[v.index()], m.eq_of(v)) {
                        assert!(block_of[src.index()] <= b, "{e:?} uses {v:?} solved later");
                    }
                }
            }
            // Strong connectivity: every equation reaches every other within the block, forwards
            // and backwards (checked from the first equation).
            for forward in [true, false] {
                let mut seen = vec![blk.eqs[0]];
                let mut i = 0;
                while i < seen.len() {
                    let cur = seen[i];
                    i += 1;
                    for &other in &blk.eqs {
                        let (from, to) = if forward { (cur, other) } else { (other, cur) };
                        let edge = g
                            .vars_of(from)
                            .iter()
                            .any(|&v| unknown[v.index()] && m.eq_of(v) == Some(to));
                        if edge && !seen.contains(&other) {
                            seen.push(other);
                        }
                    }
                }
                assert_eq!(seen.len(), blk.len(), "block {b} not strongly connected");
            }
        }
    }

    #[test]
    fn lower_triangular_gives_scalar_blocks_in_order() {
        // e_i uses x_0..=x_i, equations listed in reverse: the solve order must be x0, x1, x2, x3.
        let g = graph(4, &[&[0, 1, 2, 3], &[0, 1, 2], &[0, 1], &[0]]);
        let u = [true; 4];
        let m = maximum_matching(&g, &u);
        assert!(m.is_perfect(&u));
        let blocks = blt(&g, &m, &u);
        assert_blt(&g, &m, &u, &blocks);
        let order: Vec<_> = blocks
            .iter()
            .map(|b| (b.eqs.clone(), b.vars.clone()))
            .collect();
        let expect: Vec<_> = (0..4u32)
            .map(|i| (vec![EqIdx(3 - i)], vec![VarIdx(i)]))
            .collect();
        assert_eq!(order, expect);
    }

    #[test]
    fn two_cycle_is_one_block_after_its_inputs() {
        // e0: x0 ; e1: x1, x2, x0 ; e2: x1, x2 ; e3: x3, x1. Loop {e1, e2} needs x0, feeds e3.
        let g = graph(4, &[&[0], &[0, 1, 2], &[1, 2], &[1, 3]]);
        let u = [true; 4];
        let m = maximum_matching(&g, &u);
        let blocks = blt(&g, &m, &u);
        assert_blt(&g, &m, &u, &blocks);
        let sizes: Vec<_> = blocks.iter().map(Block::len).collect();
        assert_eq!(sizes, [1, 2, 1]);
        assert_eq!(blocks[0].eqs, [EqIdx(0)]);
        let mut loop_eqs = blocks[1].eqs.clone();
        loop_eqs.sort();
        assert_eq!(loop_eqs, [EqIdx(1), EqIdx(2)]);
        assert_eq!(blocks[2].eqs, [EqIdx(3)]);
    }

    #[test]
    fn known_columns_create_no_dependency() {
        // ODE x' = -x with x known: e0 = {x, der x}; the single block is scalar.
        let g = graph(2, &[&[0, 1]]);
        let u = [false, true];
        let m = maximum_matching(&g, &u);
        let blocks = blt(&g, &m, &u);
        assert_eq!(
            blocks,
            vec![Block {
                eqs: vec![EqIdx(0)],
                vars: vec![VarIdx(1)]
            }]
        );
    }

    #[test]
    fn chain_of_10k_is_iterative() {
        // Upper bidiagonal: e_i uses x_i, x_{i+1}, e_{n-1} uses x_{n-1}; e_i ↔ x_i. The DFS from
        // e0 goes 10⁴ deep (e0 → e1 → … ) and the solve order is the reverse of the rows.
        let n = 10_000u32;
        let mut g = Incidence::new(n as usize);
        for i in 0..n - 1 {
            g.add_equation([VarIdx(i), VarIdx(i + 1)]);
        }
        g.add_equation([VarIdx(n - 1)]);
        let u = vec![true; n as usize];
        let mut m = Matching::empty(g.n_eqs(), g.n_vars());
        for i in 0..n {
            m.set(EqIdx(i), VarIdx(i));
        }
        let blocks = blt(&g, &m, &u);
        assert_eq!(blocks.len(), n as usize);
        assert!(blocks
            .iter()
            .enumerate()
            .all(|(k, b)| b.eqs == [EqIdx(n - 1 - k as u32)]));

        // Tridiagonal: everything couples, one block of 10⁴.
        let mut g = Incidence::new(n as usize);
        for i in 0..n {
            g.add_equation([
                VarIdx(i.saturating_sub(1)),
                VarIdx(i),
                VarIdx((i + 1).min(n - 1)),
            ]);
        }
        let m = maximum_matching(&g, &u);
        let blocks = blt(&g, &m, &u);
        assert_eq!(blocks.len(), 1);
        assert_eq!(blocks[0].len(), n as usize);
    }

    mod prop {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn random_matched_systems_satisfy_blt(
                (n, extra, perm) in (1usize..9).prop_flat_map(|n| (
                    Just(n),
                    proptest::collection::vec((0..n as u32, 0..n as u32), 0..3 * n),
                    Just((0..n as u32).collect::<Vec<_>>()).prop_shuffle(),
                ))
            ) {
                // Row i contains column perm[i] (so a perfect matching exists) plus random extras.
                let mut rows: Vec<Vec<VarIdx>> = perm.iter().map(|&p| vec![VarIdx(p)]).collect();
                for (r, c) in extra {
                    rows[r as usize].push(VarIdx(c));
                }
                let mut g = Incidence::new(n);
                for r in rows {
                    g.add_equation(r);
                }
                let u = vec![true; n];
                let m = maximum_matching(&g, &u);
                prop_assert!(m.is_perfect(&u));
                let blocks = blt(&g, &m, &u);
                assert_blt(&g, &m, &u, &blocks);
            }
        }
    }
}
