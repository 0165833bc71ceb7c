//! Whether a mode switch is a discontinuity the integrator must restart at.
//!
//! An event-guarded `if` holds its branch between events, so where its condition crosses, the
//! equations change. Restarting the integrator there (re-initialising it at order 1 with a
//! small step, making the algebraic unknowns consistent again) is required when the residual
//! jumps, and costs a fresh Jacobian and a run-up of small steps. Most switches of a
//! physical model do not make it jump: a muscle torque that starts to rise, a contact force
//! that grows from zero with the penetration, a friction law with a regularised zero are
//! continuous, only their slopes change (the generators of `models/library/actuators.toml`,
//! the volumetric contacts of `library::contact`). Across such a kink the integrator's own
//! error control is all that is needed, and a restart only spends work.
//!
//! The simulator therefore measures the switch in the integrator's own units before it
//! restarts. With `ΔF = F_new − F_old` the change of the residual when the modes flip at one
//! point, and `M(c) = ∂F/∂y + c ∂F/∂y'` the Newton iteration matrix, `M(c)⁻¹ ΔF` is how far the
//! solution moves because of the switch when the integrator steps `1/c` on:
//! - **at the switch**, `c = 1/h`: the correction a step of size `h` would have to make for
//!   the jump itself (for an ODE, `h Δf`; for an algebraic unknown, its jump). `h` is the
//!   largest of the last steps at the run's switches so far, not only the last one: a jump in `y'` stays in the
//!   integrator's history for the next few steps while the step grows back, and the last step
//!   may be tiny (right after another switch, or in a sliding mode, where a jump would look
//!   negligible over it);
//! - **over the step past it**: the integrator located the root inside a step it had already
//!   taken to `t_n` on the old branch; on the differential unknowns, the old branch's error over
//!   that piece `s = t_n − t_root` is about `(s/2) Δy'` for a kink (the difference grows from 0)
//!   and `s Δy'` for a jump, `M(2/s)⁻¹ ΔF(t_n)` with `ΔF` taken at `t_n`.
//!
//! Both are measured in the weighted RMS norm of the integrator's error test (its own error
//! weights; algebraic unknowns left out where the error test leaves them out). A norm of 1 is
//! what one step may err by; a switch whose two measures are both at most
//! [`NEGLIGIBLE`] is continuous at the resolution the run asked for, and the integrator goes on
//! without a restart. Anything else (a step in the residual, a large step over a steep kink, a
//! matrix that cannot be factored) restarts, as before.

use fairway_solver::SolverError;

use super::adapter::Integrator;
use super::dense_lu::Dense;

/// The largest measure (weighted RMS, in units of one step's allowed local error) of a switch
/// the integrator goes on over without a restart: a tenth of what a single accepted step may
/// err by, so that skipping the restart adds at most that to the run's error at each switch.
pub(super) const NEGLIGIBLE: f64 = 0.1;

/// What a switch would do to the solution, in units of one step's allowed error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Jump {
    /// The correction the next step would make for the jump at the switch point.
    pub at_switch: f64,
    /// The old branch's error over the part of the last step past the switch.
    pub over_step: f64,
}

impl Jump {
    /// Whether the switch needs no restart.
    pub(super) fn negligible(&self) -> bool {
        self.at_switch <= NEGLIGIBLE && self.over_step <= NEGLIGIBLE
    }
}

/// Measures switches; buffers sized once per run.
pub(super) struct SwitchCheck {
    n: usize,
    /// The largest last step seen at a switch so far, s.
    largest_step: f64,
    /// The unknowns the error test counts (all states; the algebraic unknowns unless the run
    /// leaves them out of it).
    counted: Vec<bool>,
    /// The differential unknowns (states).
    differential: Vec<bool>,
    weights: Vec<f64>,
    y: Vec<f64>,
    yp: Vec<f64>,
    old: Vec<f64>,
    new: Vec<f64>,
    matrix: Vec<f64>,
}

impl SwitchCheck {
    /// For a system of `n` unknowns whose first `n_states` are the states; `algebraic_counted`:
    /// whether the error test counts the algebraic unknowns.
    pub(super) fn new(n: usize, n_states: usize, algebraic_counted: bool) -> Self {
        Self {
            n,
            largest_step: 0.0,
            counted: (0..n).map(|i| i < n_states || algebraic_counted).collect(),
            differential: (0..n).map(|i| i < n_states).collect(),
            weights: vec![0.0; n],
            y: vec![0.0; n],
            yp: vec![0.0; n],
            old: vec![0.0; n],
            new: vec![0.0; n],
            matrix: vec![0.0; n * n],
        }
    }

    /// Measures the switch from modes `held` to `now` at the root `t`, where the integrator
    /// returned state `integ.state()` and derivative `yp`. Leaves the modes at `now`. `None`
    /// when it cannot be judged (no step taken yet, a singular iteration matrix): restart.
    pub(super) fn measure(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        yp: &[f64],
        held: &[bool],
        now: &[bool],
    ) -> Result<Option<Jump>, SolverError> {
        let stats = integ.stats();
        let last = stats.last_step.abs();
        if stats.steps == 0 || last == 0.0 || !last.is_finite() {
            return Ok(None);
        }
        self.largest_step = self.largest_step.max(last);
        let h = self.largest_step;
        integ.error_weights(&mut self.weights)?;
        self.y.copy_from_slice(integ.state());
        self.yp.copy_from_slice(yp);
        let Some(at_switch) = self.correction(integ, t, 1.0 / h, held, now, Counted::ErrorTest)
        else {
            return Ok(None);
        };
        let tn = stats.current_time;
        let s = (tn - t).abs();
        let over_step = if s > 100.0 * f64::EPSILON * (t.abs() + last) {
            integ.interpolate(tn, 0, &mut self.y)?;
            integ.interpolate(tn, 1, &mut self.yp)?;
            match self.correction(integ, tn, 2.0 / s, held, now, Counted::Differential) {
                Some(v) => v,
                None => return Ok(None),
            }
        } else {
            0.0
        };
        Ok(Some(Jump {
            at_switch,
            over_step,
        }))
    }

    /// `‖M(c)⁻¹ (F_now − F_held)‖` at `(t, self.y, self.yp)` over the unknowns `which`; the modes
    /// are left at `now`. `None` when `M(c)` is singular or a value is not finite.
    fn correction(
        &mut self,
        integ: &mut dyn Integrator,
        t: f64,
        c: f64,
        held: &[bool],
        now: &[bool],
        which: Counted,
    ) -> Option<f64> {
        integ.inputs().modes.copy_from_slice(held);
        integ.residual_at(t, &self.y, &self.yp, &mut self.old);
        integ.inputs().modes.copy_from_slice(now);
        integ.residual_at(t, &self.y, &self.yp, &mut self.new);
        for (d, o) in self.new.iter_mut().zip(&self.old) {
            *d -= o;
        }
        if self.new.iter().all(|&d| d == 0.0) {
            return Some(0.0);
        }
        self.matrix.fill(0.0);
        integ.iteration_matrix(t, &self.y, &self.yp, c, &mut self.matrix);
        let lu = Dense::from_col_major(self.n, self.matrix.clone())
            .lu()
            .ok()?;
        lu.solve(&mut self.new);
        let mask = match which {
            Counted::ErrorTest => &self.counted,
            Counted::Differential => &self.differential,
        };
        let norm = weighted_rms(&self.new, &self.weights, mask);
        norm.is_finite().then_some(norm)
    }
}

/// Which unknowns a measure counts.
#[derive(Clone, Copy)]
enum Counted {
    ErrorTest,
    Differential,
}

/// `sqrt(Σ (v_i w_i)² / n)` over the entries `mask` selects (`n` of them); 0 for none.
fn weighted_rms(v: &[f64], w: &[f64], mask: &[bool]) -> f64 {
    let (sum, n) = v
        .iter()
        .zip(w)
        .zip(mask)
        .filter(|(_, &m)| m)
        .fold((0.0, 0usize), |(s, n), ((v, w), _)| {
            (s + (v * w).powi(2), n + 1)
        });
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::{weighted_rms, Jump, NEGLIGIBLE};

    #[test]
    fn weighted_rms_counts_only_the_masked_entries() {
        let v = [3.0, 100.0, 4.0];
        let w = [1.0, 1.0, 1.0];
        let norm = weighted_rms(&v, &w, &[true, false, true]);
        assert!((norm - (12.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(weighted_rms(&v, &w, &[false; 3]), 0.0);
    }

    #[test]
    fn a_switch_is_negligible_only_when_both_measures_are() {
        let small = NEGLIGIBLE / 2.0;
        assert!(Jump {
            at_switch: small,
            over_step: small
        }
        .negligible());
        assert!(!Jump {
            at_switch: 2.0 * NEGLIGIBLE,
            over_step: 0.0
        }
        .negligible());
        assert!(!Jump {
            at_switch: 0.0,
            over_step: 2.0 * NEGLIGIBLE
        }
        .negligible());
    }
}
