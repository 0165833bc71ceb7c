//! The compiled evaluators seen as SUNDIALS systems, and a common face for both integrators so
//! that one event loop drives either.

use fairway_solver::{
    CallbackError, Cvode, DaeSystem, DenseMatMut, Ida, Mode, OdeSystem, SolverError, Stats,
    StepOutcome,
};

use crate::eval::{CompiledDae, CompiledOde, Point, Workspace};

/// Parameters, held event modes and scratch: what a callback needs beside the state.
pub struct Inputs {
    /// Parameter vector, shape `[n_p]`.
    pub p: Vec<f64>,
    /// Held branch of each event-guarded `if`, shape `[n_crossings]`.
    pub modes: Vec<bool>,
    /// Evaluator scratch.
    pub ws: Workspace,
}

impl Inputs {
    /// Runs `f` with the scratch and the evaluation point `(t, y, yp)` built from these
    /// parameters and modes (one place that splits the borrows, for every callback).
    fn at<R>(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        f: impl FnOnce(&mut Workspace, &Point<'_>) -> R,
    ) -> R {
        let at = Point {
            t,
            y,
            yp,
            p: &self.p,
            modes: &self.modes,
        };
        f(&mut self.ws, &at)
    }
}

fn finite(out: &[f64]) -> Result<(), CallbackError> {
    // A non-finite residual asks the integrator to retry with a smaller step; if it persists,
    // the integrator reports a residual failure at that time.
    if out.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CallbackError::Recoverable)
    }
}

/// The residual system for IDA.
pub struct DaeAdapter<'m> {
    /// The compiled residual.
    pub model: &'m CompiledDae,
    /// Inputs.
    pub inputs: Inputs,
}

impl DaeSystem for DaeAdapter<'_> {
    fn len(&self) -> usize {
        self.model.n_y()
    }

    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| m.residual(ws, at, out));
        finite(out)
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        t: f64,
        cj: f64,
        y: &[f64],
        yp: &[f64],
        jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| {
            m.jacobian_dense(ws, at, cj, jac.as_col_major_mut())
        });
        finite(jac.as_col_major())
    }

    fn num_roots(&self) -> usize {
        self.model.n_roots()
    }

    fn roots(
        &mut self,
        t: f64,
        y: &[f64],
        yp: &[f64],
        out: &mut [f64],
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, yp, |ws, at| m.roots(ws, at, out));
        Ok(())
    }
}

/// The explicit ODE for CVODE.
pub struct OdeAdapter<'m> {
    /// The compiled right-hand side.
    pub model: &'m CompiledOde,
    /// Inputs.
    pub inputs: Inputs,
}

impl OdeSystem for OdeAdapter<'_> {
    fn len(&self) -> usize {
        self.model.n_y()
    }

    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| m.rhs(ws, at, ydot));
        finite(ydot)
    }

    fn has_jacobian(&self) -> bool {
        true
    }

    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        _fy: &[f64],
        jac: &mut DenseMatMut<'_>,
    ) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| {
            m.jacobian_dense(ws, at, jac.as_col_major_mut())
        });
        finite(jac.as_col_major())
    }

    fn num_roots(&self) -> usize {
        self.model.n_roots()
    }

    fn roots(&mut self, t: f64, y: &[f64], out: &mut [f64]) -> Result<(), CallbackError> {
        let m = self.model;
        self.inputs.at(t, y, &[], |ws, at| m.roots(ws, at, out));
        Ok(())
    }
}

/// What the event loop needs from an integrator.
pub trait Integrator {
    /// Advances to `tout` (or a root).
    fn advance(&mut self, tout: f64) -> Result<StepOutcome, SolverError>;
    /// Takes one internal step towards `tout`.
    fn step(&mut self, tout: f64) -> Result<StepOutcome, SolverError>;
    /// Current time.
    fn time(&self) -> f64;
    /// Current state, shape `[n_y]`.
    fn state(&self) -> &[f64];
    /// Current derivative, written into `out` (shape `[n_y]`).
    fn derivative(&mut self, out: &mut [f64]);
    /// Restarts at `t` from `y` after an event (makes algebraic unknowns consistent first for IDA).
    fn restart(&mut self, t: f64, y: &[f64], t_next: f64) -> Result<(), SolverError>;
    /// Parameters, modes and scratch.
    fn inputs(&mut self) -> &mut Inputs;
    /// Statistics since the last restart.
    fn stats(&self) -> Stats;
    /// Evaluates the recorded outputs at the current point into `out`.
    fn outputs(&mut self, yp: &[f64], out: &mut [f64]);
    /// Evaluates every event-guarded condition directly at the current point.
    fn conditions(&mut self, yp: &[f64], out: &mut [bool]);
    /// Evaluates every root function (user events, then crossings) at the current point.
    fn roots(&mut self, yp: &[f64], out: &mut [f64]);
}

/// The parts of [`Integrator`] that are the same for both integrators: evaluations of the
/// compiled model at the integrator's current point (not a hot path: once per output or event).
macro_rules! evaluations_at_current_point {
    ($yp:ident => $yp_used:expr) => {
        fn outputs(&mut self, $yp: &[f64], out: &mut [f64]) {
            let (t, y) = (self.t(), self.y().to_vec());
            let sys = self.system_mut();
            let m = sys.model;
            sys.inputs
                .at(t, &y, $yp_used, |ws, at| m.outputs(ws, at, out));
        }
        fn conditions(&mut self, $yp: &[f64], out: &mut [bool]) {
            let (t, y) = (self.t(), self.y().to_vec());
            let sys = self.system_mut();
            let m = sys.model;
            sys.inputs
                .at(t, &y, $yp_used, |ws, at| m.conditions(ws, at, out));
        }
        fn roots(&mut self, $yp: &[f64], out: &mut [f64]) {
            let (t, y) = (self.t(), self.y().to_vec());
            let sys = self.system_mut();
            let m = sys.model;
            sys.inputs
                .at(t, &y, $yp_used, |ws, at| m.roots(ws, at, out));
        }
        fn inputs(&mut self) -> &mut Inputs {
            &mut self.system_mut().inputs
        }
        fn time(&self) -> f64 {
            self.t()
        }
        fn state(&self) -> &[f64] {
            self.y()
        }
        fn advance(&mut self, tout: f64) -> Result<StepOutcome, SolverError> {
            self.solve(tout, Mode::Normal)
        }
        fn step(&mut self, tout: f64) -> Result<StepOutcome, SolverError> {
            self.solve(tout, Mode::OneStep)
        }
    };
}

impl Integrator for Ida<DaeAdapter<'_>> {
    evaluations_at_current_point!(yp => yp);

    fn derivative(&mut self, out: &mut [f64]) {
        out.copy_from_slice(self.yp());
    }
    fn restart(&mut self, t: f64, y: &[f64], t_next: f64) -> Result<(), SolverError> {
        let yp = self.yp().to_vec();
        self.reinit(t, y, &yp)?;
        self.calc_ic(t_next)
    }
    fn stats(&self) -> Stats {
        Ida::stats(self)
    }
}

impl Integrator for Cvode<OdeAdapter<'_>> {
    evaluations_at_current_point!(_yp => &[]);

    fn derivative(&mut self, out: &mut [f64]) {
        let (t, y) = (self.t(), self.y().to_vec());
        let sys = self.system_mut();
        let m = sys.model;
        sys.inputs.at(t, &y, &[], |ws, at| m.rhs(ws, at, out));
    }
    fn restart(&mut self, t: f64, y: &[f64], _t_next: f64) -> Result<(), SolverError> {
        self.reinit(t, y)
    }
    fn stats(&self) -> Stats {
        Cvode::stats(self)
    }
}
