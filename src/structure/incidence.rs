//! The bipartite incidence graph: which variables (columns) each equation (row) contains.
//!
//! Stored in compressed-row form (one flat column vector plus row offsets) because every
//! algorithm here scans whole rows and models reach 10⁵ equations: one allocation for all rows
//! keeps the scans cache-friendly, and appending a row is amortised O(row length).

use super::{EqIdx, VarIdx};

/// Bipartite incidence graph: for each equation, the variables (columns) it contains.
///
/// Rows are kept sorted and free of duplicates, so [`Incidence::vars_of`] can be binary-searched
/// and two graphs built from the same equations compare equal.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Incidence {
    n_vars: usize,
    /// `row_start[e]..row_start[e + 1]` indexes `cols` for equation `e`; length `n_eqs + 1`.
    row_start: Vec<usize>,
    /// All rows' columns, concatenated; length = number of edges.
    cols: Vec<VarIdx>,
}

impl Incidence {
    /// An empty graph over `n_vars` columns (variables `VarIdx(0)..VarIdx(n_vars)`).
    pub fn new(n_vars: usize) -> Self {
        Incidence {
            n_vars,
            row_start: vec![0],
            cols: Vec::new(),
        }
    }

    /// Appends an equation containing `vars` (any order, duplicates allowed) and returns its id.
    ///
    /// # Panics
    /// If a variable is not below [`Incidence::n_vars`]. Columns come from the flattener's own
    /// numbering, so an out-of-range column is a bug in the caller, not a modelling error; use
    /// [`Incidence::add_var`] first to make room for new columns.
    pub fn add_equation(&mut self, vars: impl IntoIterator<Item = VarIdx>) -> EqIdx {
        let id = EqIdx(to_u32(self.n_eqs()));
        let start = self.cols.len();
        self.cols.extend(vars);
        let row = &mut self.cols[start..];
        row.sort_unstable();
        if let Some(&bad) = row.iter().find(|v| v.index() >= self.n_vars) {
            panic!(
                "equation {} uses variable {} but the graph has only {} variables",
                id.0, bad.0, self.n_vars
            );
        }
        let mut kept = 0;
        for i in 0..row.len() {
            if kept == 0 || row[i] != row[kept - 1] {
                row[kept] = row[i];
                kept += 1;
            }
        }
        self.cols.truncate(start + kept);
        self.row_start.push(self.cols.len());
        id
    }

    /// Adds a new column (e.g. a derivative created by index reduction) and returns its id.
    pub fn add_var(&mut self) -> VarIdx {
        let id = VarIdx(to_u32(self.n_vars));
        self.n_vars += 1;
        id
    }

    /// Number of equations (rows).
    pub fn n_eqs(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Number of variables (columns), including ones that appear in no equation.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Number of (equation, variable) incidences.
    pub fn n_edges(&self) -> usize {
        self.cols.len()
    }

    /// The variables of equation `e`, sorted ascending and without duplicates.
    ///
    /// # Panics
    /// If `e` is not an equation of this graph.
    pub fn vars_of(&self, e: EqIdx) -> &[VarIdx] {
        let i = e.index();
        &self.cols[self.row_start[i]..self.row_start[i + 1]]
    }

    /// Iterator over all equation ids, in order.
    pub fn eqs(&self) -> impl ExactSizeIterator<Item = EqIdx> {
        (0..to_u32(self.n_eqs())).map(EqIdx)
    }
}

/// The transpose of an [`Incidence`]: for each variable, the equations containing it.
///
/// Built in O(edges) by counting sort; used by the algorithms that walk from variables to
/// equations (diagnosis of the under-determined part).
pub(crate) struct Transposed {
    col_start: Vec<usize>,
    rows: Vec<EqIdx>,
}

impl Transposed {
    pub(crate) fn of(g: &Incidence) -> Self {
        let mut col_start = vec![0usize; g.n_vars() + 1];
        for v in &g.cols {
            col_start[v.index() + 1] += 1;
        }
        for i in 0..g.n_vars() {
            col_start[i + 1] += col_start[i];
        }
        let mut fill = col_start.clone();
        let mut rows = vec![EqIdx(0); g.cols.len()];
        for e in g.eqs() {
            for v in g.vars_of(e) {
                rows[fill[v.index()]] = e;
                fill[v.index()] += 1;
            }
        }
        Transposed { col_start, rows }
    }

    /// Equations containing `v`, ascending.
    pub(crate) fn eqs_of(&self, v: VarIdx) -> &[EqIdx] {
        &self.rows[self.col_start[v.index()]..self.col_start[v.index() + 1]]
    }
}

/// Ids are `u32` to halve the memory of the graphs; 4·10⁹ equations is far beyond any model.
fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or_else(|_| panic!("more than u32::MAX rows or columns ({n})"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(i: u32) -> VarIdx {
        VarIdx(i)
    }

    #[test]
    fn rows_are_sorted_and_deduplicated() {
        let mut g = Incidence::new(4);
        let e0 = g.add_equation([v(3), v(1), v(3), v(0), v(1)]);
        let e1 = g.add_equation([]);
        let e2 = g.add_equation([v(2)]);
        assert_eq!((e0, e1, e2), (EqIdx(0), EqIdx(1), EqIdx(2)));
        assert_eq!(g.vars_of(e0), &[v(0), v(1), v(3)]);
        assert!(g.vars_of(e1).is_empty());
        assert_eq!(g.vars_of(e2), &[v(2)]);
        assert_eq!((g.n_eqs(), g.n_vars(), g.n_edges()), (3, 4, 4));
    }

    #[test]
    fn add_var_extends_columns() {
        let mut g = Incidence::new(1);
        let w = g.add_var();
        assert_eq!(w, v(1));
        g.add_equation([w, v(0)]);
        assert_eq!(g.vars_of(EqIdx(0)), &[v(0), v(1)]);
    }

    #[test]
    #[should_panic(expected = "uses variable 5")]
    fn out_of_range_column_panics() {
        Incidence::new(2).add_equation([v(5)]);
    }

    #[test]
    fn transpose_lists_equations_per_variable() {
        let mut g = Incidence::new(3);
        g.add_equation([v(0), v(2)]);
        g.add_equation([v(2)]);
        g.add_equation([v(0)]);
        let t = Transposed::of(&g);
        assert_eq!(t.eqs_of(v(0)), &[EqIdx(0), EqIdx(2)]);
        assert!(t.eqs_of(v(1)).is_empty());
        assert_eq!(t.eqs_of(v(2)), &[EqIdx(0), EqIdx(1)]);
    }
}
