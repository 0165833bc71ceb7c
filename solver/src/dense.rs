//! [`DenseMatMut`]: a safe view of a SUNDIALS dense matrix during a Jacobian callback.

/// A mutable view of SUNDIALS' column-major dense `nrows x ncols` matrix.
///
/// Both IDA (`idaLsSetup`) and CVODE (`cvLsSetup`) call `SUNMatZero` on the matrix before every
/// Jacobian call when the linear solver is direct, as ours is, so a Jacobian only has to write its
/// non-zeros; the tests `ida_robertson::reproduces_the_published_example_output` and
/// `cvode::jacobian_matrix_arrives_zeroed` pin this for the SUNDIALS we link.
#[derive(Debug)]
pub struct DenseMatMut<'a> {
    /// Column-major storage: entry `(i, j)` at `data[j * nrows + i]`; length `nrows * ncols`.
    data: &'a mut [f64],
    nrows: usize,
    ncols: usize,
}

impl<'a> DenseMatMut<'a> {
    /// Wraps column-major storage; `data.len()` must equal `nrows * ncols`.
    ///
    /// Public so that the engine can test its Jacobians against ordinary buffers.
    ///
    /// # Panics
    /// If `data.len() != nrows * ncols` (a programming error, never user input).
    pub fn new(data: &'a mut [f64], nrows: usize, ncols: usize) -> Self {
        assert_eq!(
            data.len(),
            nrows * ncols,
            "DenseMatMut: storage length mismatch"
        );
        DenseMatMut { data, nrows, ncols }
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.nrows
    }

    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Entry `(row, col)`.
    ///
    /// # Panics
    /// If `row >= nrows` or `col >= ncols`.
    #[inline]
    pub fn get(&self, row: usize, col: usize) -> f64 {
        self.data[self.index(row, col)]
    }

    /// Sets entry `(row, col)` to `v`.
    ///
    /// # Panics
    /// If `row >= nrows` or `col >= ncols`.
    #[inline]
    pub fn set(&mut self, row: usize, col: usize, v: f64) {
        let k = self.index(row, col);
        self.data[k] = v;
    }

    /// Adds `v` to entry `(row, col)` (convenient when several terms contribute to one entry).
    ///
    /// # Panics
    /// If `row >= nrows` or `col >= ncols`.
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, v: f64) {
        let k = self.index(row, col);
        self.data[k] += v;
    }

    /// The raw column-major storage (entry `(i, j)` at `j * nrows + i`).
    pub fn as_col_major_mut(&mut self) -> &mut [f64] {
        self.data
    }

    /// The raw column-major storage, read-only.
    pub fn as_col_major(&self) -> &[f64] {
        self.data
    }

    #[inline]
    fn index(&self, row: usize, col: usize) -> usize {
        assert!(
            row < self.nrows && col < self.ncols,
            "DenseMatMut index ({row}, {col}) out of bounds for {}x{}",
            self.nrows,
            self.ncols
        );
        col * self.nrows + row
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_major_layout() {
        let mut buf = [0.0; 6];
        let mut m = DenseMatMut::new(&mut buf, 2, 3);
        m.set(1, 0, 1.0);
        m.set(0, 2, 5.0);
        m.add(0, 2, 0.5);
        assert_eq!(m.get(0, 2), 5.5);
        assert_eq!(m.nrows(), 2);
        assert_eq!(m.ncols(), 3);
        // (1,0) -> 0*2+1 = 1, (0,2) -> 2*2+0 = 4.
        assert_eq!(buf, [0.0, 1.0, 0.0, 0.0, 5.5, 0.0]);
    }

    #[test]
    #[should_panic(expected = "out of bounds")]
    fn out_of_bounds_panics() {
        let mut buf = [0.0; 4];
        let m = DenseMatMut::new(&mut buf, 2, 2);
        let _ = m.get(2, 0);
    }
}
