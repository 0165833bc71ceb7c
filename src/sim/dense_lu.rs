//! A small dense LU factorization with partial pivoting, for the matrices the simulator solves
//! with outside the integrator: the linearization's `M` ([`super::linearize`]) and the iteration
//! matrix a mode switch is judged with ([`super::continuity`]). Both are at most a few hundred
//! unknowns and solved a handful of times per run, so a straightforward column-major kernel
//! is enough.

/// A small dense square matrix, column-major.
pub(super) struct Dense {
    n: usize,
    v: Vec<f64>,
}

/// An LU factorization with partial pivoting: `P M = L U`, `L` unit lower (below the
/// diagonal of `lu`), `U` on and above it; `perm[k]`: the row swapped into row `k` at step `k`.
pub(super) struct Lu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
}

impl Dense {
    /// The matrix whose column-major entries are `v` (shape `[n * n]`).
    pub(super) fn from_col_major(n: usize, v: Vec<f64>) -> Self {
        assert_eq!(v.len(), n * n, "a {n}x{n} matrix");
        Self { n, v }
    }

    pub(super) fn from_fn(n: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut v = vec![0.0; n * n];
        for j in 0..n {
            for i in 0..n {
                v[j * n + i] = f(i, j);
            }
        }
        Self { n, v }
    }

    /// Factors the matrix; `Err(column)` when no pivot of column `column` exceeds 1e-13 times
    /// the largest entry of the matrix (singular to round-off: LU's backward error is a few
    /// `ε ‖M‖` per entry, so a smaller pivot is noise).
    pub(super) fn lu(mut self) -> Result<Lu, usize> {
        let n = self.n;
        let tiny = 1e-13 * self.v.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut perm = vec![0; n];
        let a = &mut self.v;
        for k in 0..n {
            let p = (k..n)
                .max_by(|&x, &y| a[k * n + x].abs().total_cmp(&a[k * n + y].abs()))
                .unwrap_or(k);
            if a[k * n + p].abs() <= tiny || !a[k * n + p].is_finite() {
                return Err(k);
            }
            perm[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(j * n + k, j * n + p);
                }
            }
            let piv = a[k * n + k];
            for i in k + 1..n {
                a[k * n + i] /= piv;
            }
            for j in k + 1..n {
                let f = a[j * n + k];
                if f != 0.0 {
                    for i in k + 1..n {
                        a[j * n + i] -= a[k * n + i] * f;
                    }
                }
            }
        }
        Ok(Lu {
            n,
            lu: self.v,
            perm,
        })
    }
}

impl Lu {
    /// Overwrites `b` (shape `[n]`) with `M⁻¹ b`.
    pub(super) fn solve(&self, b: &mut [f64]) {
        let (n, a) = (self.n, &self.lu);
        for k in 0..n {
            b.swap(k, self.perm[k]);
        }
        for j in 0..n {
            for i in j + 1..n {
                b[i] -= a[j * n + i] * b[j];
            }
        }
        for j in (0..n).rev() {
            b[j] /= a[j * n + j];
            for i in 0..j {
                b[i] -= a[j * n + i] * b[j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Dense;

    #[test]
    fn lu_solves_a_pivoting_system_and_reports_a_singular_one() {
        // [[0, 2, 1], [1, 1, 0], [3, 0, 1]] x = (5, 3, 6) has x = (1, 2, 3) (zero first pivot).
        let rows = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let lu = Dense::from_fn(3, |i, j| rows[i][j]).lu().expect("regular");
        let mut b = [7.0, 3.0, 6.0];
        lu.solve(&mut b);
        for (x, want) in b.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - want).abs() < 1e-14, "{b:?}");
        }
        let singular = [[1.0, 2.0], [2.0, 4.0]];
        assert_eq!(Dense::from_fn(2, |i, j| singular[i][j]).lu().err(), Some(1));
    }
}
