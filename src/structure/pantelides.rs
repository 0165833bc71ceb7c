//! Pantelides' algorithm: which equations a higher-index DAE must have differentiated.
//!
//! Pantelides (1988), "The consistent initialization of differential-algebraic systems", SIAM J.
//! Sci. Stat. Comput. 9(2):213-231, Section 5 (algorithm) with the notation kept here: `A(j)` is
//! the derivative column of variable `j`, `B(i)` the differentiated copy of equation `i`, and
//! only *highest* derivatives (`A(j)` undefined) may be assigned. Each original equation in turn
//! looks for an augmenting path; when none exists, the equations and variables the failed search
//! visited (the *coloured* ones) form a structurally singular subset: each coloured variable gets
//! a derivative column, each coloured equation is differentiated, the assignments move to the
//! derivatives, and the search repeats from the differentiated equation.
//!
//! Termination: the algorithm loops forever exactly when the system is structurally singular
//! with derivatives ignored (Pryce (2001), "A simple structural analysis method for DAEs", BIT
//! 41(2):364-394, Sect. 5). [`pantelides`] therefore first checks for a perfect matching in the
//! *merged* graph, where every column stands for its whole derivative chain, and reports
//! [`StructureError::Singular`] with a diagnosis instead of looping.
//!
//! The result is the augmented graph plus the "derivative of" maps for equations and columns,
//! which is everything index reduction (dummy derivatives, later) needs without re-analysis.

use super::{
    diagnose, maximum_matching, DerivativeChain, EqIdx, Incidence, Matching, StructureError, VarIdx,
};

/// Outcome of [`pantelides`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PantelidesResult {
    /// How many times each original equation must be differentiated (0 for all => index <= 1).
    /// Length = number of original equations.
    pub eq_differentiations: Vec<u32>,
    /// The augmented graph: original + differentiated equations, original + new derivative
    /// variables. Original ids are unchanged; new rows and columns are appended.
    pub graph: Incidence,
    /// `eq_derivative_of[e] = Some(f)`: equation `e` is `d/dt` of equation `f`.
    /// Length = `graph.n_eqs()`.
    pub eq_derivative_of: Vec<Option<EqIdx>>,
    /// `var_derivative_of[v] = Some(w)`: column `v` is `der(w)` (the input map, extended).
    /// Length = `graph.n_vars()`.
    pub var_derivative_of: Vec<Option<VarIdx>>,
    /// Matching of the highest-order equations (those not differentiated further) to the
    /// highest-derivative columns of the augmented graph. It is perfect on that subsystem;
    /// equations that were differentiated are left unmatched.
    pub matching: Matching,
}

impl PantelidesResult {
    /// The unknown mask of the augmented system: highest derivative of each chain.
    pub fn unknown_mask(&self) -> Vec<bool> {
        let mut mask = vec![true; self.graph.n_vars()];
        for w in self.var_derivative_of.iter().flatten() {
            mask[w.index()] = false;
        }
        mask
    }

    /// The differentiated copy of equation `e` in the augmented graph, if it was differentiated.
    pub fn derivative_eq(&self, e: EqIdx) -> Option<EqIdx> {
        // The reverse map is built on demand: this is a reporting helper, not a hot path.
        self.eq_derivative_of
            .iter()
            .position(|&f| f == Some(e))
            .map(|i| EqIdx(i as u32))
    }
}

/// Runs Pantelides' algorithm. Differentiating an equation: its incidence becomes its variables
/// plus the derivative of each (creating new derivative variables where missing). Stops with an
/// error if the system is structurally singular (under/over-determined: no number of
/// differentiations helps), or after max_passes.
///
/// `max_passes` bounds the differentiation order of any one equation; exceeding it gives
/// [`StructureError::PassLimit`]. It is a safety net only: after the singularity check the
/// algorithm always terminates (Pryce 2001); [`classify`](super::classify()) passes a bound that
/// no nonsingular system reaches.
///
/// # Errors
/// Malformed `var_derivative_of` (see [`DerivativeChain::new`]), [`StructureError::Singular`],
/// [`StructureError::PassLimit`].
pub fn pantelides(
    g: &Incidence,
    var_derivative_of: &[Option<VarIdx>],
    max_passes: usize,
) -> Result<PantelidesResult, StructureError> {
    if var_derivative_of.len() != g.n_vars() {
        return Err(StructureError::DerivativeMapLength {
            expected: g.n_vars(),
            found: var_derivative_of.len(),
        });
    }
    let chain = DerivativeChain::new(var_derivative_of)?;
    check_nonsingular(g, &chain)?;
    run(g, chain, max_passes)
}

/// The algorithm proper, for a validated chain of a system already known to be nonsingular in
/// the merged graph (otherwise it stops only at `max_passes`).
pub(crate) fn run(
    g: &Incidence,
    chain: DerivativeChain,
    max_passes: usize,
) -> Result<PantelidesResult, StructureError> {
    let n_orig = g.n_eqs();
    let mut st = State {
        graph: g.clone(),
        chain,
        eq_derivative: vec![None; n_orig],
        eq_derivative_of: vec![None; n_orig],
        eq_order: vec![0; n_orig],
        matching: Matching::empty(n_orig, g.n_vars()),
        eq_mark: vec![0; n_orig],
        var_mark: vec![0; g.n_vars()],
        stamp: 0,
        colored_eqs: Vec::new(),
        colored_vars: Vec::new(),
        frames: Vec::new(),
    };
    for k in g.eqs() {
        let mut i = k;
        while !st.augment(i) {
            i = st.differentiate_colored(i, k, max_passes)?;
        }
    }

    let mut eq_differentiations = vec![0u32; n_orig];
    for (e, &order) in st.eq_order.iter().enumerate() {
        if let Some(base) = (e >= n_orig).then(|| st.base_eq(EqIdx(e as u32))) {
            let d = &mut eq_differentiations[base.index()];
            *d = (*d).max(order);
        }
    }
    Ok(PantelidesResult {
        eq_differentiations,
        var_derivative_of: st.chain.as_slice().to_vec(),
        eq_derivative_of: st.eq_derivative_of,
        graph: st.graph,
        matching: st.matching,
    })
}

/// The graph with every column replaced by the highest derivative of its chain, so a variable
/// and all its derivatives are one unknown (Pryce's signature-matrix sparsity pattern).
pub(crate) fn merged_graph(g: &Incidence, chain: &DerivativeChain) -> Incidence {
    let mut merged = Incidence::new(g.n_vars());
    for e in g.eqs() {
        merged.add_equation(g.vars_of(e).iter().map(|&v| chain.highest(v)));
    }
    merged
}

/// Errors with [`StructureError::Singular`] unless the merged graph has a perfect matching.
fn check_nonsingular(g: &Incidence, chain: &DerivativeChain) -> Result<(), StructureError> {
    let merged = merged_graph(g, chain);
    let unknown = chain.unknown_mask();
    let m = maximum_matching(&merged, &unknown);
    if m.is_perfect(&unknown) {
        return Ok(());
    }
    Err(StructureError::Singular {
        n_eqs: g.n_eqs(),
        n_unknowns: unknown.iter().filter(|&&u| u).count(),
        diagnosis: Box::new(diagnose(&merged, &m, &unknown)),
    })
}

/// Working state of the algorithm; the graph and all per-row/column arrays grow together.
struct State {
    graph: Incidence,
    chain: DerivativeChain,
    /// `B(i)`: the differentiated copy of equation `i`.
    eq_derivative: Vec<Option<EqIdx>>,
    /// Inverse of `B`.
    eq_derivative_of: Vec<Option<EqIdx>>,
    /// Differentiation order of each equation relative to its original.
    eq_order: Vec<u32>,
    matching: Matching,
    /// Colouring by stamp: a row/column is coloured in the current search iff its mark equals
    /// `stamp`, so starting a search costs O(1) instead of clearing the arrays.
    eq_mark: Vec<u32>,
    var_mark: Vec<u32>,
    stamp: u32,
    colored_eqs: Vec<EqIdx>,
    colored_vars: Vec<VarIdx>,
    /// DFS frames: (equation, next column index, column it was entered through).
    frames: Vec<(EqIdx, usize, VarIdx)>,
}

impl State {
    /// Pantelides' AUGMENTPATH from equation `root`, iteratively. On success the matching is
    /// augmented; on failure `colored_eqs`/`colored_vars` hold the visited rows and columns.
    fn augment(&mut self, root: EqIdx) -> bool {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            // After 2³² searches the stamps wrap: reset so no stale mark equals a live stamp.
            self.eq_mark.iter_mut().for_each(|m| *m = 0);
            self.var_mark.iter_mut().for_each(|m| *m = 0);
            self.stamp = 1;
        }
        self.colored_eqs.clear();
        self.colored_vars.clear();
        self.frames.clear();
        if self.enter(root, VarIdx(u32::MAX)) {
            return true;
        }
        while let Some(&mut (e, ref mut k, _)) = self.frames.last_mut() {
            let row = self.graph.vars_of(e);
            if *k == row.len() {
                self.frames.pop();
                continue;
            }
            let v = row[*k];
            *k += 1;
            if !self.chain.is_highest(v) || self.var_mark[v.index()] == self.stamp {
                continue;
            }
            self.var_mark[v.index()] = self.stamp;
            self.colored_vars.push(v);
            // Every highest column of a coloured row that reaches here is assigned (enter()
            // took any free one), so `eq_of` is Some; a None would be a free column: take it.
            match self.matching.eq_of(v) {
                Some(w) => {
                    if self.enter(w, v) {
                        return true;
                    }
                }
                None => {
                    self.flip_path(v);
                    return true;
                }
            }
        }
        false
    }

    /// Colours `e` and pushes its frame; if `e` has a free highest column, augments at once
    /// (the paper's look-ahead, which keeps paths short).
    fn enter(&mut self, e: EqIdx, via: VarIdx) -> bool {
        self.eq_mark[e.index()] = self.stamp;
        self.colored_eqs.push(e);
        self.frames.push((e, 0, via));
        let free = self
            .graph
            .vars_of(e)
            .iter()
            .copied()
            .find(|&v| self.chain.is_highest(v) && self.matching.eq_of(v).is_none());
        match free {
            Some(v) => {
                self.flip_path(v);
                true
            }
            None => false,
        }
    }

    /// Flips the alternating path on the frame stack, the top equation taking `last`.
    fn flip_path(&mut self, last: VarIdx) {
        let mut take = last;
        while let Some((f, _, via)) = self.frames.pop() {
            self.matching.set(f, take);
            take = via;
        }
    }

    /// The failed search from `i` coloured a singular subset: differentiate it. Returns `B(i)`.
    fn differentiate_colored(
        &mut self,
        i: EqIdx,
        original: EqIdx,
        max_passes: usize,
    ) -> Result<EqIdx, StructureError> {
        for j in 0..self.colored_vars.len() {
            let v = self.colored_vars[j];
            let dv = self.chain.push_derivative(v);
            let added = self.graph.add_var();
            debug_assert_eq!(dv, added);
        }
        for j in 0..self.colored_eqs.len() {
            let l = self.colored_eqs[j];
            let order = self.eq_order[l.index()] + 1;
            if order as usize > max_passes {
                return Err(StructureError::PassLimit {
                    eq: original,
                    max_passes,
                });
            }
            let mut row: Vec<VarIdx> = self.graph.vars_of(l).to_vec();
            for &v in self.graph.vars_of(l) {
                // Coloured columns got a derivative above; the others were not highest, so the
                // derivative exists already. `None` cannot happen but costs nothing to skip.
                if let Some(dv) = self.chain.derivative(v) {
                    row.push(dv);
                }
            }
            let dl = self.graph.add_equation(row);
            self.eq_derivative.push(None);
            self.eq_derivative_of.push(Some(l));
            self.eq_order.push(order);
            self.eq_derivative[l.index()] = Some(dl);
        }
        let (n_eqs, n_vars) = (self.graph.n_eqs(), self.graph.n_vars());
        self.matching.grow(n_eqs, n_vars);
        self.eq_mark.resize(n_eqs, 0);
        self.var_mark.resize(n_vars, 0);
        for j in 0..self.colored_vars.len() {
            let v = self.colored_vars[j];
            if let (Some(e), Some(dv)) = (self.matching.eq_of(v), self.chain.derivative(v)) {
                if let Some(de) = self.eq_derivative[e.index()] {
                    self.matching.set(de, dv);
                }
            }
        }
        // The old rows/columns are no longer highest: drop their pairing so the matching only
        // pairs highest equations with highest columns.
        for j in 0..self.colored_eqs.len() {
            let l = self.colored_eqs[j];
            self.matching.unset_eq(l);
        }
        for j in 0..self.colored_vars.len() {
            self.matching.unset_var(self.colored_vars[j]);
        }
        Ok(self.eq_derivative[i.index()].unwrap_or(i))
    }

    /// The original equation `e` was derived from.
    fn base_eq(&self, e: EqIdx) -> EqIdx {
        let mut cur = e;
        while let Some(f) = self.eq_derivative_of[cur.index()] {
            cur = f;
        }
        cur
    }
}
