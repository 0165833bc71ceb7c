//! Optimisation helpers shared by every fit of the project (the aerodynamic calibration, the
//! golfer calibration, later the swing-timing optimizer): one bounded NLopt pass, configured and
//! run the same way everywhere.

use nlopt::{FailState, Nlopt, ObjFn};

/// Sets bounds, the evaluation budget and (when positive) the relative x tolerance of one pass.
pub fn configure<F: ObjFn<()>>(
    opt: &mut Nlopt<F, ()>,
    lower: &[f64],
    upper: &[f64],
    max_evals: u32,
    xtol_rel: f64,
) -> Result<(), FailState> {
    opt.set_lower_bounds(lower)?;
    opt.set_upper_bounds(upper)?;
    opt.set_maxeval(max_evals)?;
    if xtol_rel > 0.0 {
        opt.set_xtol_rel(xtol_rel)?;
    }
    Ok(())
}

/// Runs one pass from `x` (overwritten with the best point) and returns NLopt's status and the
/// best objective. NLopt's failure states (a round-off limit, a forced stop) still leave its best
/// point in `x`, so they are reported, not raised.
pub fn run_pass<F: ObjFn<()>>(opt: &Nlopt<F, ()>, x: &mut [f64]) -> (String, f64) {
    match opt.optimize(x) {
        Ok((s, j)) => (format!("{s:?}"), j),
        Err((s, j)) => (format!("{s:?}"), j),
    }
}
