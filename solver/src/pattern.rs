//! [`Pattern`]: a system's Jacobian structure, checked once, and what the band and sparse linear
//! solvers derive from it (bandwidths, compressed-sparse-column indices).
//!
//! The system hands its structural non-zeros as `(row, col)` pairs in column-major order and
//! later writes the Jacobian's values in the same order
//! ([`DaeSystem::jacobian_values`](crate::DaeSystem::jacobian_values)). That order is exactly the data order of a
//! compressed-sparse-column (CSC) matrix, so when the structure SUNDIALS needs is the pattern
//! itself the values go straight into the matrix. A pattern that is out of range, out of order
//! or has a duplicate is rejected when the integrator is created ([`SolverError::BadInput`]
//! naming the entry): a wrong entry would otherwise put values in the wrong place of the
//! matrix, silently.

use crate::error::SolverError;

/// A checked Jacobian pattern of an `n x n` matrix.
#[derive(Debug, Clone)]
pub(crate) struct Pattern {
    n: usize,
    entries: Vec<(usize, usize)>,
}

impl Pattern {
    /// Checks `entries` (`(row, col)`, column-major, rows increasing within a column, each
    /// `< n`).
    pub(crate) fn new(n: usize, entries: &[(u32, u32)]) -> Result<Self, SolverError> {
        let mut checked = Vec::with_capacity(entries.len());
        let mut prev: Option<(usize, usize)> = None;
        for (k, &(r, c)) in entries.iter().enumerate() {
            let (r, c) = (r as usize, c as usize);
            if r >= n || c >= n {
                return Err(SolverError::bad_input(format!(
                    "Jacobian pattern entry {k} is ({r}, {c}), outside the {n} x {n} matrix"
                )));
            }
            if let Some(p) = prev {
                if (c, r) <= (p.1, p.0) {
                    return Err(SolverError::bad_input(format!(
                        "Jacobian pattern entry {k} ({r}, {c}) does not follow entry {} ({}, {}) \
                         in column-major order (or repeats it)",
                        k - 1,
                        p.0,
                        p.1
                    )));
                }
            }
            prev = Some((r, c));
            checked.push((r, c));
        }
        Ok(Pattern {
            n,
            entries: checked,
        })
    }

    /// Number of entries.
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }

    /// `(upper, lower)` bandwidths: the largest `col - row` and `row - col` of any entry.
    pub(crate) fn bandwidths(&self) -> (usize, usize) {
        self.entries.iter().fold((0, 0), |(u, l), &(r, c)| {
            (u.max(c.saturating_sub(r)), l.max(r.saturating_sub(c)))
        })
    }

    /// Positions of the entries in SUNDIALS' band storage: entry `(i, j)` at
    /// `j * ldim + i - j + smu` (`SM_ELEMENT_B`), `smu` the stored upper bandwidth.
    pub(crate) fn band_positions(&self, ldim: usize, smu: usize) -> Vec<usize> {
        self.entries
            .iter()
            .map(|&(r, c)| c * ldim + smu + r - c)
            .collect()
    }

    /// The CSC structure of the pattern, with every diagonal entry added when `with_diagonal`
    /// (CVODE adds the identity to the matrix in place, `SUNMatScaleAddI`, which would otherwise
    /// reallocate it with a new structure under the factorisation KLU analysed), and where each
    /// entry of the pattern lands in it (`None` when the structure is the pattern itself).
    pub(crate) fn csc(&self, with_diagonal: bool) -> Csc {
        let n = self.n;
        let mut colptrs = Vec::with_capacity(n + 1);
        let mut rowvals = Vec::with_capacity(self.entries.len() + n);
        let mut positions = Vec::with_capacity(self.entries.len());
        let mut k = 0;
        for col in 0..n {
            colptrs.push(rowvals.len());
            let mut diagonal_done = !with_diagonal;
            while k < self.entries.len() && self.entries[k].1 == col {
                let row = self.entries[k].0;
                if !diagonal_done && row >= col {
                    if row > col {
                        rowvals.push(col);
                    }
                    diagonal_done = true;
                }
                positions.push(rowvals.len());
                rowvals.push(row);
                k += 1;
            }
            if !diagonal_done {
                rowvals.push(col);
            }
        }
        colptrs.push(rowvals.len());
        let identity = rowvals.len() == self.entries.len();
        Csc {
            colptrs,
            rowvals,
            positions: (!identity).then_some(positions),
        }
    }
}

/// A compressed-sparse-column structure and the map from pattern entries into it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Csc {
    /// Start of each column in `rowvals`, length `n + 1`.
    pub colptrs: Vec<usize>,
    /// Row of each stored entry.
    pub rowvals: Vec<usize>,
    /// Where each pattern entry is stored, when the structure has more entries than the pattern.
    pub positions: Option<Vec<usize>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_out_of_range_out_of_order_and_repeated_entries() {
        let err = Pattern::new(2, &[(0, 0), (2, 1)]).unwrap_err();
        assert!(err.to_string().contains("entry 1 is (2, 1)"), "{err}");
        let err = Pattern::new(2, &[(0, 1), (0, 0)]).unwrap_err();
        assert!(err.to_string().contains("column-major"), "{err}");
        let err = Pattern::new(2, &[(1, 0), (1, 0)]).unwrap_err();
        assert!(err.to_string().contains("repeats"), "{err}");
        let err = Pattern::new(2, &[(1, 0), (0, 0)]).unwrap_err();
        assert!(err.to_string().contains("entry 1 (0, 0)"), "{err}");
    }

    #[test]
    fn bandwidths_and_band_positions() {
        // Tridiagonal 3 x 3 with one extra upper entry (0, 2).
        let p = Pattern::new(
            3,
            &[
                (0, 0),
                (1, 0),
                (0, 1),
                (1, 1),
                (2, 1),
                (0, 2),
                (1, 2),
                (2, 2),
            ],
        )
        .unwrap();
        assert_eq!(p.bandwidths(), (2, 1));
        // smu = min(n - 1, mu + ml) = 2, ldim = smu + ml + 1 = 4.
        let pos = p.band_positions(4, 2);
        // (0,0) -> 0*4 + 2 + 0 = 2; (1,0) -> 3; (0,1) -> 4 + 2 - 1 = 5; (0,2) -> 8 + 0 = 8.
        assert_eq!(pos, vec![2, 3, 5, 6, 7, 8, 9, 10]);
    }

    #[test]
    fn csc_adds_missing_diagonals_only_when_asked() {
        // [[0, a], [b, 0]]: no diagonal.
        let p = Pattern::new(2, &[(1, 0), (0, 1)]).unwrap();
        let plain = p.csc(false);
        assert_eq!(plain.colptrs, vec![0, 1, 2]);
        assert_eq!(plain.rowvals, vec![1, 0]);
        assert_eq!(plain.positions, None);
        let diag = p.csc(true);
        assert_eq!(diag.colptrs, vec![0, 2, 4]);
        assert_eq!(diag.rowvals, vec![0, 1, 0, 1]);
        assert_eq!(diag.positions, Some(vec![1, 2]));
        // A pattern with its diagonal is its own structure.
        let full = Pattern::new(2, &[(0, 0), (1, 1)]).unwrap();
        assert_eq!(full.csc(true).positions, None);
    }
}
