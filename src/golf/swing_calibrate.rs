//! Calibrating the golfer's unpublished (\[P]) parameters against the swing the paper reports.
//!
//! McNally & McPhee (2018) publish the optimal generator timings (Table 1) and the outcome of
//! that swing (section 3): impact at t = 0.968 s, clubhead 164 km/h at impact, a ≈ 3:1 tempo,
//! the ball teed far forward and as high as a 4 in (101.6 mm) tee allows. They do not publish
//! the shoulder, arm and wrist generator constants, Γ, τ_act or the address posture (golf-data
//! §2.5, §9). This module fits those \[P] values ([`PARAMETERS`]) so that the golfer, swung with
//! the paper's Table-1 timings held **fixed**, reproduces the paper's outcome.
//!
//! # Impact
//! The model has no ball. Its impact is defined as the first instant **after the clubhead's
//! lowest point** at which the face centre rises to [`TEE_REACH_M`] = 101.6 mm: the paper's ball
//! was teed "as high as possible" within a 4 in tee's reach, and its attack angle was +11.9°
//! (the head rising), so impact is on the way up, not at or before the lowest point. If the
//! lowest point is itself above the tee's reach, the swing would miss; impact is then taken at
//! the lowest point (where the two definitions meet, so the objective stays continuous) and the
//! height residual says how far the head passes above the tee. Times and speeds at impact are
//! interpolated linearly between the 1 ms samples.
//!
//! # Objective
//! `J = Σ_k (r_k)²` over seven residuals ([`Residuals`]), each a multiple of its σ
//! ([`Sigmas`]): impact speed − 164 km/h, impact time − 0.968 s, tempo − 3 (backswing : top to
//! impact), how far the lowest point passes above the tee's reach (101.6 mm; zero below it),
//! how deep the head strikes the ground before impact (the drive's ground rule,
//! [`crate::golf::drive::ground`]: the sole pressing into the turf after it has lifted off,
//! [`crate::golf::drive::GROUND_TOLERANCE_M`] allowed; zero above),
//! the face angle relative to the club path at impact (the drive's sidespin rule: a face
//! square to the path gives no sidespin on a centred strike), and how far the joints go outside
//! their physiological ranges ([`JOINT_RANGES_DEG`]) before impact (zero inside).
//!
//! # Procedure
//! [`SwingCalibration::fit`]: [`crate::optimize::fit`] with optionally a short global CRS2-LM
//! pass (fixed seed), then a BOBYQA polish, both inside the bounds; each pass's point is kept
//! only if it is better than the one before. The golfer is compiled once; every evaluation is one swing
//! with the \[P] values set through parameter overrides (dependent parameters, e.g. the address
//! wrist angle from `sole_clearance`, follow). A failed swing scores [`FAILED_OBJECTIVE`].

use std::ops::ControlFlow;

use serde::Serialize;

use crate::optimize::{self, Bound, OptimizeError};

use super::drive::ground;
use super::drive::{angles, GROUND_TOLERANCE_M};
use super::swing::{Swing, SwingError, SwingFile, SwingModel};
use crate::sim::{FlatVarId, ParamId, ParamSet, ParamSetError};

/// The paper's clubhead speed at impact: 164 km/h (\[McNally2018] §3), m/s.
pub const TARGET_IMPACT_SPEED_MPS: f64 = 164.0 / 3.6;
/// The paper's impact time from address, s (\[McNally2018] §3).
pub const TARGET_IMPACT_TIME_S: f64 = 0.968;
/// The paper's tempo, backswing : downswing (\[McNally2018] §2.2, "a realistic 3:1 tempo").
pub const TARGET_TEMPO: f64 = 3.0;
/// Highest reach of a 4 in tee, m (\[McNally2018] §2.3: 101.6 mm).
pub const TEE_REACH_M: f64 = 0.1016;

/// Stop time of every calibration swing, s (as `fairway swing`: past the paper's impact).
pub const T_END: f64 = 1.1;
/// Output spacing, s (the metrics refine extremes between samples).
pub const DT: f64 = 1e-3;
/// Objective value of a point whose swing failed or has no impact (the optimizer's failure
/// value).
pub const FAILED_OBJECTIVE: f64 = optimize::FAILURE_VALUE;

/// Physiological joint ranges, degrees, in the joint angles of docs/golf-model.md section 1
/// (the ranges of its section 7 and of tests/golfer.rs, with their sources there): the fit
/// must not buy speed with a joint the body does not have.
pub const JOINT_RANGES_DEG: [(&str, f64, f64); 6] = [
    ("j_pelvis.q", -70.0, 70.0),
    ("j_torso.q", -70.0, 70.0),
    ("j_sh_h.q", -55.0, 120.0),
    ("j_sh_v.q", -80.0, 140.0),
    ("j_arm.q", -150.0, 150.0),
    ("j_wrist.q", 60.0, 180.0),
];

/// The fit keeps every joint this far inside [`JOINT_RANGES_DEG`], degrees: the penalty is a
/// soft wall, so its optimum may sit a fraction of σ past its edge; the margin keeps that inside
/// the ranges themselves.
pub const RANGE_MARGIN_DEG: f64 = 1.0;

/// A free \[P] parameter of the golfer model and its plausible range (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwingParam {
    /// Top-level parameter name in models/golf/golfer.toml.
    pub name: &'static str,
    /// Lower bound (SI).
    pub lower: f64,
    /// Upper bound (SI).
    pub upper: f64,
}

/// Number of fitted parameters.
pub const N_PARAMS: usize = 12;

/// The fitted \[P] parameters, in the order of every value array of this module. Ranges (the
/// reasoning is in docs/golf-model.md, "Calibration against the paper's swing"):
/// - `T_s` 60-140 N m, `Tm_arm` 30-80 N m, `Tm_wrist` 25-60 N m: isometric strength
///   (golf-data §2.5: shoulder horizontal adduction 80-120, arm rotation 40-60, two wrists about
///   40, widened by about a third both ways for a strong elite golfer or a weak one);
/// - `wmax_*` (rad/s): ω_max must exceed an elite swing's peak joint speed (golf-data §2.5:
///   lead arm 15-18, wrist release 25-35 rad/s) or the generator gives no torque near impact;
///   ranges from about 1.4 to 3 times those peaks: shoulder and arm 25-55, wrist 45-100;
/// - `Gamma` 3-4: between the Figure 2 example of \[McNally2018] (3) and Hill's a/F₀ = 0.25 (4),
///   golf-data §2.5;
/// - `tau_act` 20-60 ms: around the verified τ_deact = 40 ms;
/// - `spine_tilt` 32-45°: forward bend at a driver address (golf-data §9 proposes 40°);
/// - `sole_clearance` 0-10 mm: the sole's lowest point above the turf at address, from soled
///   to hovered by a centimetre;
/// - `pas_arm_lim` 1.1-1.6 rad: where the passive torque of the lead arm's rotation about its
///   long axis sets in, around the forearm's ±80° pronation-supination (golf-data §4.3); with
///   both hands on the grip the trail arm limits it, which the one-armed model cannot show;
/// - `pas_trunk_lim` 0.8-1.15 rad: where the passive torque of the pelvis's and the torso's
///   axial rotation sets in, around the ±50° of golf-data §4.3 (thoraco-lumbar axial rotation
///   is 40-60° each way; the pelvis turns on the hips and knees); the joint-range residual keeps
///   both rotations inside ±70°.
pub const PARAMETERS: [SwingParam; N_PARAMS] = [
    SwingParam {
        name: "T_s",
        lower: 60.0,
        upper: 140.0,
    },
    SwingParam {
        name: "Tm_arm",
        lower: 30.0,
        upper: 80.0,
    },
    SwingParam {
        name: "Tm_wrist",
        lower: 25.0,
        upper: 60.0,
    },
    SwingParam {
        name: "wmax_shoulder",
        lower: 25.0,
        upper: 55.0,
    },
    SwingParam {
        name: "wmax_arm",
        lower: 25.0,
        upper: 55.0,
    },
    SwingParam {
        name: "wmax_wrist",
        lower: 45.0,
        upper: 100.0,
    },
    SwingParam {
        name: "Gamma",
        lower: 3.0,
        upper: 4.0,
    },
    SwingParam {
        name: "tau_act",
        lower: 0.020,
        upper: 0.060,
    },
    SwingParam {
        name: "spine_tilt",
        lower: 32.0 * DEG,
        upper: 45.0 * DEG,
    },
    SwingParam {
        name: "sole_clearance",
        lower: 0.0,
        upper: 0.01,
    },
    SwingParam {
        name: "pas_arm_lim",
        lower: 1.1,
        upper: 1.6,
    },
    SwingParam {
        name: "pas_trunk_lim",
        lower: 0.8,
        upper: 1.15,
    },
];

/// The start of the fit: the golfer file's values before this calibration (golf-data §2.5 and §9:
/// T_s 100, arm 50, wrist 40 N m; ω_max 40, 40, 60 rad/s; Γ 3; τ_act 40 ms; spine tilt 40°;
/// the club soled at address; the arm's passive range ±1.4 rad, the trunk's ±0.87 rad), so `fairway fit-swing` reproduces the
/// committed values from where they were proposed.
pub const PRE_CALIBRATION_START: [f64; N_PARAMS] = [
    100.0,
    50.0,
    40.0,
    40.0,
    40.0,
    60.0,
    3.0,
    0.040,
    40.0 * DEG,
    0.0,
    1.4,
    0.87,
];

/// One degree in radians.
const DEG: f64 = std::f64::consts::PI / 180.0;

/// Standard deviations that scale the residuals (docs/golf-model.md gives the reasons).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sigmas {
    /// Impact speed, m/s (0.5: the paper's 164 km/h is given to ±0.5 km/h = 0.14 m/s; the
    /// club model (its shaft's stiffness and damping are \[P]) is worth a few tenths more).
    pub speed_mps: f64,
    /// Impact time, s (0.005: five output samples; the paper's impact instant depends on where
    /// its optimiser put the ball, a few ms either way).
    pub time_s: f64,
    /// Tempo (0.15: "≈ 3:1" is a round number, and its nearest rounder neighbours 2.5 and 3.5
    /// bound it to ±0.25, whose uniform spread has σ = 0.25/√3 ≈ 0.15; the paper does not say
    /// how it times the top of the backswing).
    pub tempo: f64,
    /// Lowest-point height above the tee's reach, m (0.01: a centimetre).
    pub height_m: f64,
    /// Ground strike beyond the ground rule's tolerance, m (0.002: the drive discards any
    /// strike deeper than 1 mm, so a fit that leaves a millimetre or two has failed).
    pub ground_m: f64,
    /// Face angle relative to the club path at impact, degrees (1: on a centred strike the
    /// spin axis tilts by about three to four times the face-to-path angle at the drive's spin
    /// lofts of 15-20° (measured on the Table-1 drive: 5.6° to path gave a 21.9° spin axis),
    /// so 1° keeps it at 3-4°, well inside the drive's 15° sidespin rule).
    pub face_deg: f64,
    /// Joint excursion outside its range, degrees (0.5: half a degree, a hard limit).
    pub range_deg: f64,
}

impl Default for Sigmas {
    fn default() -> Self {
        Self {
            speed_mps: 0.5,
            time_s: 0.005,
            tempo: 0.15,
            height_m: 0.01,
            ground_m: 0.002,
            face_deg: 1.0,
            range_deg: 0.5,
        }
    }
}

/// What the fit compares with the paper, for one swing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SwingOutcome {
    /// Top of the backswing, s (docs/golf-model.md section 6).
    pub top_s: f64,
    /// Impact (module doc), s.
    pub impact_time_s: f64,
    /// Face-centre speed at impact, m/s.
    pub impact_speed_mps: f64,
    /// Face-centre height at impact, m (the tee's reach unless the head never gets that low).
    pub impact_height_m: f64,
    /// Attack angle at impact: the face centre's velocity above the horizontal, degrees.
    pub attack_angle_deg: f64,
    /// Whether the head reached the tee's reach after the lowest point (otherwise impact is the
    /// lowest point).
    pub on_tee: bool,
    /// Backswing : downswing with the downswing ending at impact.
    pub tempo: f64,
    /// Time of the lowest point after the top, s.
    pub lowest_time_s: f64,
    /// Face-centre height there, m.
    pub lowest_height_m: f64,
    /// Lowest face-centre height from address to the top (the takeaway), m.
    pub takeaway_min_height_m: f64,
    /// Deepest ground strike before impact as the drive's ground rule measures it
    /// ([`ground::deepest`]: the sole's penetration into the turf after lift-off), m (positive
    /// into the ground; negative: the closest the sole came to it; −∞ if it never lifted off).
    pub ground_depth_m: f64,
    /// Face angle at impact, degrees (+ open, docs/conventions.md).
    pub face_angle_deg: f64,
    /// Club path at impact, degrees (+ to the right).
    pub club_path_deg: f64,
    /// Largest clubhead speed, m/s.
    pub peak_speed_mps: f64,
    /// Sum over the joints of each one's largest excursion outside [`JOINT_RANGES_DEG`] narrowed
    /// by [`RANGE_MARGIN_DEG`], from address to impact, degrees (0 when every joint stays inside).
    pub range_excess_deg: f64,
}

/// The residuals of the objective, each in units of its σ.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Residuals {
    /// (impact speed − 164 km/h) / σ.
    pub speed: f64,
    /// (impact time − 0.968 s) / σ.
    pub time: f64,
    /// (tempo − 3) / σ.
    pub tempo: f64,
    /// Distance of the lowest point above the tee's reach (101.6 mm) / σ (≥ 0).
    pub height: f64,
    /// Ground strike beyond the ground rule's tolerance / σ (≥ 0).
    pub ground: f64,
    /// (face angle − club path at impact) / σ.
    pub face: f64,
    /// Joint-range excess / σ (≥ 0).
    pub range: f64,
}

impl Residuals {
    /// The residuals of `o` with `s`.
    pub fn of(o: &SwingOutcome, s: &Sigmas) -> Self {
        let above = (o.lowest_height_m - TEE_REACH_M).max(0.0);
        let sunk = (o.ground_depth_m - GROUND_TOLERANCE_M).max(0.0);
        Self {
            speed: (o.impact_speed_mps - TARGET_IMPACT_SPEED_MPS) / s.speed_mps,
            time: (o.impact_time_s - TARGET_IMPACT_TIME_S) / s.time_s,
            tempo: (o.tempo - TARGET_TEMPO) / s.tempo,
            height: above / s.height_m,
            ground: sunk / s.ground_m,
            face: (o.face_angle_deg - o.club_path_deg) / s.face_deg,
            range: o.range_excess_deg / s.range_deg,
        }
    }

    /// The objective: the sum of squares.
    pub fn objective(&self) -> f64 {
        self.speed.powi(2)
            + self.time.powi(2)
            + self.tempo.powi(2)
            + self.height.powi(2)
            + self.ground.powi(2)
            + self.face.powi(2)
            + self.range.powi(2)
    }
}

/// Why a calibration could not run or a swing could not be scored.
#[derive(Debug, thiserror::Error)]
pub enum SwingCalibrateError {
    /// The golfer did not compile or a swing failed.
    #[error(transparent)]
    Swing(#[from] SwingError),
    /// A fitted parameter is not a parameter of the golfer model.
    #[error("the golfer model has no parameter `{name}` (models/golf/golfer.toml)")]
    MissingParameter {
        /// The name.
        name: &'static str,
    },
    /// A recorded variable the impact needs is missing.
    #[error("the golfer model records no variable `{name}`")]
    MissingVariable {
        /// The name.
        name: &'static str,
    },
    /// A start outside the bounds.
    #[error("bad fit input: {what}")]
    BadInput {
        /// What is wrong.
        what: String,
    },
    /// The optimizer could not run.
    #[error(transparent)]
    Optimize(OptimizeError),
}

/// Settings of [`SwingCalibration::fit`]; the defaults are `fairway fit-swing`'s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FitSettings {
    /// Residual scales.
    pub sigmas: Sigmas,
    /// Evaluations of the optional global CRS2-LM pass (0: none).
    pub global_evals: u32,
    /// Evaluations of the BOBYQA polish.
    pub local_evals: u32,
    /// Relative parameter tolerance that stops BOBYQA.
    pub xtol_rel: f64,
    /// BOBYQA's initial step as a fraction of each parameter's range.
    pub step_fraction: f64,
    /// Seed of the global pass.
    pub seed: u64,
}

impl FitSettings {
    /// The optimizer's settings: CRS2-LM without a tolerance (it runs its budget), then BOBYQA.
    pub fn optimizer(&self) -> optimize::Settings {
        optimize::Settings {
            failure_value: FAILED_OBJECTIVE,
            ..optimize::Settings::crs2_then_bobyqa(
                self.global_evals,
                self.local_evals,
                self.xtol_rel,
                self.step_fraction,
                self.seed,
            )
        }
    }
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            sigmas: Sigmas::default(),
            global_evals: 0,
            local_evals: 150,
            xtol_rel: 1e-4,
            step_fraction: 0.1,
            seed: 20_180_243, // the paper's article number, Proceedings 2(6), 243
        }
    }
}

/// What a fit found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// Fitted values, in the order of [`PARAMETERS`] (SI).
    pub values: [f64; N_PARAMS],
    /// The objective there.
    pub objective: f64,
    /// The optimizer's report: the objective at the start and after each pass, each pass's
    /// stop reason and evaluations (swings simulated), the total, the wall time.
    pub search: optimize::Fit,
}

/// The compiled golfer, the swing whose timings stay fixed, and the fitted parameters' slots.
#[derive(Clone, Debug)]
pub struct SwingCalibration {
    model: SwingModel,
    swing: SwingFile,
    slots: Vec<ParamId>,
    head_z: usize,
    head_v: [usize; 3],
    face_n: [usize; 3],
    joints: [usize; 6],
}

impl SwingCalibration {
    /// Uses `model` swung with `swing`'s timings (the paper's: `swing::table1()`).
    pub fn new(model: SwingModel, swing: SwingFile) -> Result<Self, SwingCalibrateError> {
        let c = model.compiled();
        let slots = PARAMETERS
            .iter()
            .map(|p| {
                c.param_id(p.name)
                    .ok_or(SwingCalibrateError::MissingParameter { name: p.name })
            })
            .collect::<Result<Vec<ParamId>, _>>()?;
        let var = |name: &'static str| {
            c.var_id(name)
                .map(FlatVarId::index)
                .ok_or(SwingCalibrateError::MissingVariable { name })
        };
        let head_z = var("head_pos.r_z")?;
        let head_v = [
            var("head_vel.v_x")?,
            var("head_vel.v_y")?,
            var("head_vel.v_z")?,
        ];
        let face_n = [
            var("face_rot.R_11")?,
            var("face_rot.R_12")?,
            var("face_rot.R_13")?,
        ];
        let mut joints = [0; 6];
        for (j, (name, _, _)) in joints.iter_mut().zip(JOINT_RANGES_DEG) {
            *j = var(name)?;
        }
        Ok(Self {
            model,
            swing,
            slots,
            head_z,
            head_v,
            face_n,
            joints,
        })
    }

    /// The values in the compiled golfer file (its defaults), in the order of [`PARAMETERS`].
    pub fn committed(&self) -> [f64; N_PARAMS] {
        let p = self.model.compiled().default_parameters();
        std::array::from_fn(|i| p[self.slots[i].index()])
    }

    /// The parameter overrides that set the fitted parameters to `values`.
    pub fn overrides(&self, values: &[f64; N_PARAMS]) -> Result<ParamSet<'_>, ParamSetError> {
        let mut set = self.model.params();
        for (&k, &v) in self.slots.iter().zip(values) {
            set.set(k, v)?;
        }
        Ok(set)
    }

    /// Swings the golfer with `values` and the fixed timings.
    pub fn swing(&self, values: &[f64; N_PARAMS]) -> Result<Swing, SwingCalibrateError> {
        let set = self.overrides(values).map_err(SwingError::from)?;
        Ok(self.model.simulate(&self.swing, T_END, DT, &set)?)
    }

    /// The outcome of a simulated swing (impact as in the module doc).
    pub fn outcome(&self, s: &Swing) -> SwingOutcome {
        let t = &s.result.times;
        let row = |k: usize, j: usize| s.result.rows[k][j];
        let m = &s.metrics;
        let z: Vec<f64> = (0..t.len()).map(|k| row(k, self.head_z)).collect();
        let top = t.partition_point(|&x| x <= m.top_of_backswing_s);
        let takeaway_min_height_m = z[..top].iter().copied().fold(f64::INFINITY, f64::min);
        let low = t.partition_point(|&x| x <= m.lowest_time_s);
        // First sample at or above the tee's reach after the lowest point; impact between it
        // and the one before.
        let crossing = if m.lowest_height_m < TEE_REACH_M {
            (low.max(1)..t.len()).find(|&k| z[k] >= TEE_REACH_M && z[k - 1] < TEE_REACH_M)
        } else {
            None
        };
        let (time, w) = match crossing {
            Some(k) => {
                let f = (TEE_REACH_M - z[k - 1]) / (z[k] - z[k - 1]);
                (t[k - 1] + f * (t[k] - t[k - 1]), Some((k, f)))
            }
            None => (m.lowest_time_s, None),
        };
        let at_impact = |cols: [usize; 3]| -> [f64; 3] {
            match w {
                Some((k, f)) => cols.map(|j| row(k - 1, j) + f * (row(k, j) - row(k - 1, j))),
                None => {
                    let k = low.min(t.len() - 1);
                    cols.map(|j| row(k, j))
                }
            }
        };
        let v = at_impact(self.head_v);
        let n = at_impact(self.face_n);
        let horizontal = v[0].hypot(v[1]);
        let until = t.partition_point(|&x| x <= time);
        let (kind, gap) = ground::clearance(&s.result, &z);
        let ground_depth_m =
            ground::deepest(t, &gap, kind, time).map_or(f64::NEG_INFINITY, |d| d.0);
        let range_excess_deg = self
            .joints
            .iter()
            .zip(JOINT_RANGES_DEG)
            .map(|(&j, (_, lo, hi))| {
                (0..until).fold(0.0f64, |e, k| {
                    let q = row(k, j).to_degrees();
                    e.max(lo + RANGE_MARGIN_DEG - q)
                        .max(q - (hi - RANGE_MARGIN_DEG))
                })
            })
            .sum();
        SwingOutcome {
            top_s: m.top_of_backswing_s,
            impact_time_s: time,
            impact_speed_mps: (horizontal * horizontal + v[2] * v[2]).sqrt(),
            impact_height_m: if w.is_some() {
                TEE_REACH_M
            } else {
                m.lowest_height_m
            },
            attack_angle_deg: v[2].atan2(horizontal).to_degrees(),
            on_tee: w.is_some(),
            tempo: m.top_of_backswing_s / (time - m.top_of_backswing_s),
            lowest_time_s: m.lowest_time_s,
            lowest_height_m: m.lowest_height_m,
            takeaway_min_height_m,
            ground_depth_m,
            face_angle_deg: angles::face_angle_deg(n),
            club_path_deg: angles::club_path_deg(v),
            peak_speed_mps: m.peak_speed_mps,
            range_excess_deg,
        }
    }

    /// The swing's outcome with `values`.
    pub fn evaluate(&self, values: &[f64; N_PARAMS]) -> Result<SwingOutcome, SwingCalibrateError> {
        Ok(self.outcome(&self.swing(values)?))
    }

    /// The objective at `values` ([`FAILED_OBJECTIVE`] if the swing fails).
    pub fn objective(&self, values: &[f64; N_PARAMS], sigmas: &Sigmas) -> f64 {
        match self.evaluate(values) {
            Ok(o) => {
                let j = Residuals::of(&o, sigmas).objective();
                if j.is_finite() {
                    j
                } else {
                    FAILED_OBJECTIVE
                }
            }
            Err(_) => FAILED_OBJECTIVE,
        }
    }

    /// Fits from `start` (inside the bounds of [`PARAMETERS`]; see the module doc).
    pub fn fit(
        &self,
        start: &[f64; N_PARAMS],
        settings: &FitSettings,
    ) -> Result<Fit, SwingCalibrateError> {
        self.fit_controlled(start, settings, |_| ControlFlow::Continue(()))
    }

    /// [`Self::fit`], calling `observer` after every evaluation (progress reports) and stopping
    /// early, with the best point so far, when it returns [`ControlFlow::Break`] (a Ctrl-C; the
    /// fit's passes then report [`optimize::StopReason::Interrupted`]).
    pub fn fit_controlled(
        &self,
        start: &[f64; N_PARAMS],
        settings: &FitSettings,
        observer: impl FnMut(&optimize::Evaluation) -> ControlFlow<()>,
    ) -> Result<Fit, SwingCalibrateError> {
        let bounds = PARAMETERS.map(|p| Bound::new(p.lower, p.upper));
        let objective = |x: &[f64]| match <&[f64; N_PARAMS]>::try_from(x) {
            Ok(v) => self.objective(v, &settings.sigmas),
            Err(_) => FAILED_OBJECTIVE,
        };
        let search =
            optimize::fit_controlled(objective, start, &bounds, &settings.optimizer(), observer)
                .map_err(|e| match e {
                    OptimizeError::StartOutsideBounds {
                        index,
                        value,
                        lower,
                        upper,
                    } => SwingCalibrateError::BadInput {
                        what: format!(
                            "{} = {value} is outside [{lower}, {upper}]",
                            PARAMETERS[index].name
                        ),
                    },
                    e => SwingCalibrateError::Optimize(e),
                })?;
        Ok(Fit {
            values: std::array::from_fn(|i| search.x[i]),
            objective: search.value,
            search,
        })
    }
}

/// `x` moved into the bounds of [`PARAMETERS`].
pub fn clamp(x: &[f64; N_PARAMS]) -> [f64; N_PARAMS] {
    std::array::from_fn(|i| x[i].clamp(PARAMETERS[i].lower, PARAMETERS[i].upper))
}
