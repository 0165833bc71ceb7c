//! The volumetric impact of a drive: the golfer, club and ball of models/golf/drive_impact.toml
//! simulated through the contact from the swing's state at the candidate instant.
//!
//! The impact model extends the golfer, so its parameters and states have the swing's flat
//! names: every settable parameter takes the swing's value and every integrator unknown that
//! the swing recorded takes its value at the instant (sim::simulate_from); the ball starts at
//! rest, [`GAP_M`] in front of the face centre along the normal, not spinning. The run lasts
//! [`DURATION_S`]; the ball's velocity and spin at its end are the launch, after checking that
//! the contact has released the ball (zero force, positive gap).

use std::path::Path;

use crate::golf::impact::linalg::V3;
use crate::golf::swing::{club_algebraic_atol, club_options, SwingError};
use crate::pipeline::{builtin_loader, compile_file_with};
use crate::sim::{simulate_from, CompiledModel, OutputTimes, SimOptions, VarSelection};

use super::DriveError;

/// Path of the built-in impact model (`pipeline::DRIVE_IMPACT`).
pub const IMPACT_MODEL: &str = crate::pipeline::DRIVE_IMPACT.path;
/// Initial gap between ball and face centre along the normal, m: the contact then starts by its
/// event, a few microseconds into the run (docs/components/contact.md).
pub const GAP_M: f64 = 1e-4;
/// Simulated time from the placement, s: the contact lasts about 0.5 ms
/// (docs/components/contact.md); 1 ms leaves the ball clear of the face.
pub const DURATION_S: f64 = 1e-3;
/// Output times over the run, evenly spaced and ending at its end, for the peak contact force:
/// 5 µs apart, so a force pulse of about 0.47 ms (close to half a sine) is sampled within
/// `1 - cos(π 5 µs / 0.94 ms)` ≈ 1.4e-4 of its peak. The touch and the release are not
/// sampled but located: the contact's `delta > 0` switches by root finding, and the run records
/// a row at each switch.
pub const FORCE_SAMPLES: usize = 200;

/// The ball after the impact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strike {
    /// Ball-centre velocity, m/s, world.
    pub velocity: V3,
    /// Ball spin, rad/s, world.
    pub spin: V3,
    /// Ball-centre position, m, world.
    pub position: V3,
    /// IDA steps the impact took.
    pub steps: u64,
    /// Contact time, s: from the touch to the release (the contact's switches).
    pub contact_time_s: f64,
    /// Largest recorded normal contact force, N ([`FORCE_SAMPLES`]).
    pub peak_force_n: f64,
}

/// Whether an unknown of the impact model belongs to what it adds to the golfer.
fn is_ball_part(slot: &str) -> bool {
    ["ball_joint.", "ball.", "contact."]
        .iter()
        .any(|p| slot.starts_with(p))
}

/// The compiled impact model.
#[derive(Clone, Debug)]
pub struct ImpactModel {
    model: CompiledModel,
    atol_of: Vec<(String, f64)>,
    vars: Vec<crate::sim::FlatVarId>,
    /// How the swing's parameters and recorded columns map onto this model, worked out by
    /// name on the first strike (the swing model and its columns are the same for every
    /// candidate of a driver) instead of once per candidate.
    plan: std::sync::OnceLock<StartPlan>,
}

/// The swing-to-impact mapping of [`ImpactModel::strike`].
#[derive(Clone, Debug)]
struct StartPlan {
    /// (index in the swing's parameter vector, this model's parameter) for every settable
    /// parameter both have.
    params: Vec<(usize, crate::sim::ParamId)>,
    /// (this model's integrator unknown, column of the swing's recorded row).
    slots: Vec<(String, usize)>,
}

/// Recorded variables: ball position, velocity, spin, the contact's normal force and
/// penetration.
const VARS: [&str; 11] = [
    "ball.frame_a.r_x",
    "ball.frame_a.r_y",
    "ball.frame_a.r_z",
    "ball.frame_a.v_x",
    "ball.frame_a.v_y",
    "ball.frame_a.v_z",
    "ball.frame_a.w_x",
    "ball.frame_a.w_y",
    "ball.frame_a.w_z",
    "contact.F_n",
    "contact.delta",
];

impl ImpactModel {
    /// Compiles models/golf/drive_impact.toml with the club of `club` (as
    /// [`SwingModel::new`](crate::golf::swing::SwingModel::new) does).
    pub fn new(club: Option<&Path>) -> Result<Self, DriveError> {
        let loader = builtin_loader();
        let opts = club_options(&loader, club)?;
        let (_, model) =
            compile_file_with(&loader, Path::new(IMPACT_MODEL), &opts).map_err(SwingError::from)?;
        let vars = VARS
            .iter()
            .map(|n| {
                model.var_id(n).ok_or_else(|| DriveError::Missing {
                    kind: "variable",
                    name: (*n).into(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let atol_of = club_algebraic_atol(&model, "club.");
        Ok(Self {
            model,
            atol_of,
            vars,
            plan: std::sync::OnceLock::new(),
        })
    }

    /// The compiled model.
    pub fn compiled(&self) -> &CompiledModel {
        &self.model
    }

    /// Maps the swing's settable parameters and recorded columns onto this model by name.
    fn start_plan(
        &self,
        swing_model: &CompiledModel,
        names: &[String],
    ) -> Result<StartPlan, DriveError> {
        let params = swing_model
            .params()
            .iter()
            .filter(|(_, _, info)| info.settable)
            .filter_map(|(id, name, _)| self.model.param_id(name).map(|k| (id.index(), k)))
            .collect();
        let column: std::collections::HashMap<&str, usize> = names
            .iter()
            .enumerate()
            .map(|(j, n)| (n.as_str(), j))
            .collect();
        let mut slots = Vec::new();
        for (_, slot) in self.model.slots().iter() {
            match column.get(slot) {
                Some(&j) => slots.push((slot.to_string(), j)),
                // Only the ball and the contact are new; every other unknown must be the
                // swing's (the model extends the golfer), or the start would be the address.
                None if is_ball_part(slot) => {}
                None => {
                    return Err(DriveError::Missing {
                        kind: "variable",
                        name: format!("{slot} (in the recorded swing)"),
                    })
                }
            }
        }
        Ok(StartPlan { params, slots })
    }

    /// Strikes a ball at rest whose centre is at `centre` (already [`GAP_M`] off the face)
    /// at time `tc`, the golfer and club starting from `state` (the swing's recorded row at
    /// `tc`, columns `names`) with the swing's parameters `swing_params` of `swing_model`.
    pub fn strike(
        &self,
        (swing_model, swing_params): (&CompiledModel, &[f64]),
        (names, state): (&[String], &[f64]),
        tc: f64,
        centre: V3,
    ) -> Result<Strike, DriveError> {
        let plan = match self.plan.get() {
            Some(plan) => plan,
            None => {
                let plan = self.start_plan(swing_model, names)?;
                self.plan.get_or_init(|| plan)
            }
        };
        let mut set = self.model.param_set();
        for &(j, k) in &plan.params {
            set.set(k, swing_params[j]).map_err(SwingError::from)?;
        }
        let p = set.values();
        let mut start: Vec<(String, f64)> = plan
            .slots
            .iter()
            .map(|(slot, j)| (slot.clone(), state[*j]))
            .collect();
        for (axis, c) in ["x", "y", "z"].iter().zip(centre) {
            start.push((format!("ball_joint.r_rel_{axis}"), c));
        }
        let t_end = tc + DURATION_S;
        let n = FORCE_SAMPLES as f64;
        let times = (1..=FORCE_SAMPLES)
            .map(|k| {
                if k == FORCE_SAMPLES {
                    t_end
                } else {
                    tc + DURATION_S * k as f64 / n
                }
            })
            .collect();
        let opts = SimOptions {
            t_start: tc,
            t_end,
            rtol: 1e-8,
            atol: 1e-10,
            atol_of: self.atol_of.clone(),
            output: OutputTimes::Times(times),
            algebraic_error_test: false,
            vars: VarSelection::Ids(self.vars.clone()),
            ..SimOptions::default()
        };
        let res = simulate_from(&self.model, &p, &start, &opts).map_err(SwingError::from)?;
        let last = res.rows.last().ok_or_else(|| DriveError::BadInput {
            what: format!("the impact at {tc} s recorded nothing"),
        })?;
        let (f_n, delta) = (last[9], last[10]);
        if f_n != 0.0 || delta > 0.0 {
            return Err(DriveError::BadInput {
                what: format!(
                    "the ball is still in contact {DURATION_S} s after the impact at {tc} s (force {f_n} N)"
                ),
            });
        }
        let (contact_time_s, peak_force_n) = contact_of(&res.times, &res.rows, tc)?;
        Ok(Strike {
            position: [last[0], last[1], last[2]],
            velocity: [last[3], last[4], last[5]],
            spin: [last[6], last[7], last[8]],
            steps: res.stats.steps,
            contact_time_s,
            peak_force_n,
        })
    }
}

/// Contact time (s) and peak normal force (N) of an impact's recorded rows (columns of
/// [`VARS`]): the touch is the row before the first loaded one and the release the row after
/// the last (the contact's switch rows, at its roots); the peak is the largest sampled force.
fn contact_of(times: &[f64], rows: &[Vec<f64>], tc: f64) -> Result<(f64, f64), DriveError> {
    let loaded = |r: &Vec<f64>| r[9] > 0.0;
    let (Some(first), Some(last)) = (rows.iter().position(loaded), rows.iter().rposition(loaded))
    else {
        return Err(DriveError::BadInput {
            what: format!("the ball never touched the face in the impact at {tc} s"),
        });
    };
    let touch = times[first.saturating_sub(1)];
    let release = times[(last + 1).min(times.len() - 1)];
    let peak = rows[first..=last].iter().map(|r| r[9]).fold(0.0, f64::max);
    Ok((release - touch, peak))
}
