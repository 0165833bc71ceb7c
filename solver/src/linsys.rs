//! The matrix and direct linear solver of the Newton iteration ([`LinearSystem`]: dense LU, band
//! LU or KLU sparse LU), and [`Fill`], how a Jacobian callback gets its values into that matrix.
//!
//! Dense systems receive SUNDIALS' column-major storage ([`DenseMatMut`](crate::DenseMatMut)).
//! Band and sparse systems write the values of their pattern
//! ([`DaeSystem::jacobian_values`](crate::DaeSystem::jacobian_values)); for KLU they land
//! straight in the matrix's data when its structure is the pattern, otherwise (and for band
//! storage) they are scattered from a buffer sized once.

use std::os::raw::c_int;

use sundials_sys as sys;

use crate::context::{alloc_error, index_len, Context, NVec};
use crate::error::SolverError;
use crate::options::LinearSolver;
use crate::pattern::Pattern;

extern "C" {
    /// SUNDIALS' KLU linear solver (`sunlinsol/sunlinsol_klu.h`). `sundials-sys` binds it only
    /// with its `klu` feature, which pulls in a SuiteSparse crate that builds KLU from source;
    /// Debian's `libsundials_sunlinsolklu` is already linked against the system's KLU, so the one
    /// declaration is made here and the library is linked by `build.rs`.
    fn SUNLinSol_KLU(
        y: sys::N_Vector,
        a: sys::SUNMatrix,
        ctx: sys::SUNContext,
    ) -> sys::SUNLinearSolver;
}

/// How the Jacobian's values reach the matrix (kept in the callbacks' user data).
#[derive(Debug)]
pub(crate) enum Fill {
    /// The system fills SUNDIALS' dense storage itself.
    Dense,
    /// The system writes its pattern's values into `values`, scattered to band storage.
    Band {
        /// Index in `SUNBandMatrix_Data` of each pattern entry.
        positions: Vec<usize>,
        /// The pattern's values, length `nnz`.
        values: Vec<f64>,
    },
    /// Compressed sparse columns: the structure is rewritten before every call (SUNDIALS zeroes
    /// the index arrays with the values, `SUNMatZero_Sparse`).
    Sparse {
        colptrs: Vec<sys::sunindextype>,
        rowvals: Vec<sys::sunindextype>,
        /// Where each pattern entry is stored; `None`: the structure is the pattern, so the
        /// values are written in place.
        positions: Option<Vec<usize>>,
        /// Buffer for the values when they are scattered (empty otherwise).
        values: Vec<f64>,
    },
}

impl Fill {
    /// Runs a Jacobian callback `f` against matrix `mat` of `n` unknowns: it receives the
    /// storage to write ([`Storage`]) and returns SUNDIALS' code (the trampolines wrap the
    /// user's method in `guarded`); the values are scattered afterwards when that succeeded.
    ///
    /// # Safety
    /// `mat` is the live matrix created with this fill by [`LinearSystem::new`], not otherwise
    /// borrowed during the call.
    pub(crate) unsafe fn run(
        &mut self,
        mat: sys::SUNMatrix,
        n: usize,
        f: impl FnOnce(Storage<'_>) -> c_int,
    ) -> c_int {
        match self {
            Fill::Dense => {
                // SAFETY: a dense n x n matrix (the contract) stores n * n contiguous f64s.
                let data =
                    unsafe { std::slice::from_raw_parts_mut(sys::SUNDenseMatrix_Data(mat), n * n) };
                f(Storage::Dense(data))
            }
            Fill::Band { positions, values } => {
                let code = f(Storage::Values(values));
                if code == 0 {
                    // SAFETY: a band matrix stores ldim * n contiguous f64s; `positions` were
                    // computed from this matrix's ldim and stored upper bandwidth.
                    let data = unsafe { band_data(mat, n) };
                    for (&p, &v) in positions.iter().zip(values.iter()) {
                        data[p] = v;
                    }
                }
                code
            }
            Fill::Sparse {
                colptrs,
                rowvals,
                positions,
                values,
            } => {
                // SAFETY: a CSC matrix created with n columns and rowvals.len() entries (the
                // contract) has index arrays of n + 1 and rowvals.len() entries and as many
                // values.
                let (ptrs, rows, data) = unsafe {
                    (
                        std::slice::from_raw_parts_mut(
                            sys::SUNSparseMatrix_IndexPointers(mat),
                            colptrs.len(),
                        ),
                        std::slice::from_raw_parts_mut(
                            sys::SUNSparseMatrix_IndexValues(mat),
                            rowvals.len(),
                        ),
                        std::slice::from_raw_parts_mut(
                            sys::SUNSparseMatrix_Data(mat),
                            rowvals.len(),
                        ),
                    )
                };
                ptrs.copy_from_slice(colptrs);
                rows.copy_from_slice(rowvals);
                match positions {
                    None => f(Storage::Values(data)),
                    Some(positions) => {
                        let code = f(Storage::Values(values));
                        if code == 0 {
                            for (&p, &v) in positions.iter().zip(values.iter()) {
                                data[p] = v;
                            }
                        }
                        code
                    }
                }
            }
        }
    }
}

/// What a Jacobian callback writes into.
pub(crate) enum Storage<'a> {
    /// SUNDIALS' column-major dense `n x n` storage.
    Dense(&'a mut [f64]),
    /// The values of the system's pattern, in its order.
    Values(&'a mut [f64]),
}

/// # Safety
/// `mat` is a live band matrix with `n` columns.
unsafe fn band_data<'a>(mat: sys::SUNMatrix, n: usize) -> &'a mut [f64] {
    // SAFETY: per the contract; band storage is `ldim * n` contiguous column-major f64s.
    unsafe {
        let ldim = sys::SUNBandMatrix_LDim(mat) as usize;
        std::slice::from_raw_parts_mut(sys::SUNBandMatrix_Data(mat), ldim * n)
    }
}

/// The matrix and linear solver SUNDIALS' Newton iteration uses, and the fill that matches them.
#[derive(Debug)]
pub(crate) struct LinearSystem {
    // Field order is drop order: the solver references the matrix, so it goes first.
    ls: LinSol,
    mat: Mat,
}

#[derive(Debug)]
struct LinSol(sys::SUNLinearSolver);
#[derive(Debug)]
struct Mat(sys::SUNMatrix);

impl LinearSystem {
    /// Creates the matrix and solver of `kind` for template vector `y` (length `n`). Band and
    /// sparse need the system's Jacobian `pattern`, sparse also its Jacobian (`has_jacobian`);
    /// `add_diagonal` asks for the diagonal in the sparse structure (CVODE, which forms
    /// `I - γJ` in place).
    pub(crate) fn new(
        ctx: &Context,
        y: &NVec,
        kind: LinearSolver,
        pattern: Option<&[(u32, u32)]>,
        has_jacobian: bool,
        add_diagonal: bool,
    ) -> Result<(Self, Fill), SolverError> {
        let n = y.as_slice().len();
        let ni = index_len(n)?;
        let checked = |what: &str| match pattern {
            Some(p) => Pattern::new(n, p),
            None => Err(SolverError::bad_input(format!(
                "the {what} linear solver needs the system's Jacobian pattern \
                 (jacobian_pattern returned None)"
            ))),
        };
        let (mat, fill) = match kind {
            LinearSolver::Dense => {
                // SAFETY: `ctx` is live; returns null on failure.
                let mat = unsafe { sys::SUNDenseMatrix(ni, ni, ctx.raw()) };
                (Mat::new(mat, "SUNDenseMatrix")?, Fill::Dense)
            }
            LinearSolver::Band => {
                let p = checked("band")?;
                let (mu, ml) = p.bandwidths();
                let (mu_i, ml_i) = (index_len(mu)?, index_len(ml)?);
                // SAFETY: `ctx` is live; SUNBandMatrix keeps mu + ml super-diagonals of storage
                // for the LU fill-in; returns null on failure.
                let mat = Mat::new(
                    unsafe { sys::SUNBandMatrix(ni, mu_i, ml_i, ctx.raw()) },
                    "SUNBandMatrix",
                )?;
                // SAFETY: a live band matrix.
                let (ldim, smu) = unsafe {
                    (
                        sys::SUNBandMatrix_LDim(mat.0) as usize,
                        sys::SUNBandMatrix_StoredUpperBandwidth(mat.0) as usize,
                    )
                };
                let fill = Fill::Band {
                    positions: p.band_positions(ldim, smu),
                    values: vec![0.0; p.len()],
                };
                (mat, fill)
            }
            LinearSolver::Sparse => {
                if !has_jacobian {
                    // SUNDIALS' difference quotients fill dense and band matrices only.
                    return Err(SolverError::bad_input(
                        "the sparse linear solver needs the system's Jacobian \
                         (has_jacobian returned false)",
                    ));
                }
                let p = checked("sparse")?;
                let csc = p.csc(add_diagonal);
                let nnz = index_len(csc.rowvals.len().max(1))?;
                // SAFETY: `ctx` is live; returns null on failure.
                let mat = Mat::new(
                    unsafe { sys::SUNSparseMatrix(ni, ni, nnz, sys::CSC_MAT as c_int, ctx.raw()) },
                    "SUNSparseMatrix",
                )?;
                let to_index = |v: &[usize]| -> Result<Vec<sys::sunindextype>, SolverError> {
                    v.iter().map(|&i| index_len(i)).collect()
                };
                let values = match &csc.positions {
                    Some(_) => vec![0.0; p.len()],
                    None => Vec::new(),
                };
                let fill = Fill::Sparse {
                    colptrs: to_index(&csc.colptrs)?,
                    rowvals: to_index(&csc.rowvals)?,
                    positions: csc.positions,
                    values,
                };
                (mat, fill)
            }
        };
        // SAFETY: `y` and `mat` are live and of matching size; each constructor returns null on
        // failure (or on a matrix of the wrong kind, which cannot happen here).
        let (ls, name) = unsafe {
            match kind {
                LinearSolver::Dense => (
                    sys::SUNLinSol_Dense(y.raw(), mat.0, ctx.raw()),
                    "SUNLinSol_Dense",
                ),
                LinearSolver::Band => (
                    sys::SUNLinSol_Band(y.raw(), mat.0, ctx.raw()),
                    "SUNLinSol_Band",
                ),
                LinearSolver::Sparse => (SUNLinSol_KLU(y.raw(), mat.0, ctx.raw()), "SUNLinSol_KLU"),
            }
        };
        if ls.is_null() {
            return Err(alloc_error(name, -1));
        }
        Ok((
            LinearSystem {
                ls: LinSol(ls),
                mat,
            },
            fill,
        ))
    }

    pub(crate) fn linear_solver(&self) -> sys::SUNLinearSolver {
        self.ls.0
    }

    pub(crate) fn matrix(&self) -> sys::SUNMatrix {
        self.mat.0
    }
}

impl Mat {
    fn new(raw: sys::SUNMatrix, what: &'static str) -> Result<Self, SolverError> {
        if raw.is_null() {
            Err(alloc_error(what, -1))
        } else {
            Ok(Mat(raw))
        }
    }
}

impl Drop for LinSol {
    fn drop(&mut self) {
        // SAFETY: created by a SUNLinSol constructor, freed once, after the integrator memory
        // using it.
        unsafe {
            sys::SUNLinSolFree(self.0);
        }
    }
}

impl Drop for Mat {
    fn drop(&mut self) {
        // SAFETY: created by a SUNMatrix constructor, destroyed once, after the solver
        // referencing it.
        unsafe { sys::SUNMatDestroy(self.0) }
    }
}

/// SUNDIALS' fixed-point nonlinear solver (CVODE's alternative to Newton for non-stiff runs),
/// freed after the integrator memory that uses it.
#[derive(Debug)]
pub(crate) struct FixedPoint(sys::SUNNonlinearSolver);

impl FixedPoint {
    /// A fixed-point solver for template `y` with Anderson acceleration depth `m`.
    pub(crate) fn new(ctx: &Context, y: &NVec, m: c_int) -> Result<Self, SolverError> {
        // SAFETY: `ctx` and `y` are live; returns null on failure.
        let nls = unsafe { sys::SUNNonlinSol_FixedPoint(y.raw(), m, ctx.raw()) };
        if nls.is_null() {
            return Err(alloc_error("SUNNonlinSol_FixedPoint", -1));
        }
        Ok(FixedPoint(nls))
    }

    pub(crate) fn raw(&self) -> sys::SUNNonlinearSolver {
        self.0
    }
}

impl Drop for FixedPoint {
    fn drop(&mut self) {
        // SAFETY: created by SUNNonlinSol_FixedPoint, freed once, after the integrator memory
        // (SUNDIALS does not free a nonlinear solver attached by the user).
        unsafe {
            sys::SUNNonlinSolFree(self.0);
        }
    }
}
