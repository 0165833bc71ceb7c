//! The drive of McNally & McPhee (2018) §2.3: swing → impact → launch → flight → carry, with the
//! paper's rule for where the ball is (docs/golf-model.md, "The drive").
//!
//! [`Driver::drive`] simulates the swing once, finds the instants at which a teed ball can meet
//! the face centre ([`window`]), strikes a ball at rest touching the face centre at each of `N`
//! of them, flies each launch and keeps the longest carry among the candidates that no discard
//! rule ([`Discard`]) rejects. Files: [`window`] (candidate instants), [`ground`] (the ground
//! rule), [`state`] (the recorded swing at an instant, the head as a rigid body), [`angles`]
//! (launch-monitor numbers).
//!
//! Impact model: the momentum (rigid free-body) model of golf::impact (e = 0.83, the head's full
//! inertia, friction 0.35), applied to the ball and the club head at the candidate instant.

pub mod angles;
pub mod ground;
pub mod state;
pub mod volumetric;
pub mod window;

use serde::Serialize;
use thiserror::Error;

use crate::golf::flight::{FlightError, FlightModel, FlightResult, FlightSession};
use crate::golf::impact::linalg::{add, scale, M3, V3};
use crate::golf::impact::{momentum_impact, Body, ImpactError};
use crate::golf::launch::{Air, Launch};
use crate::golf::swing::{Swing, SwingError, SwingFile, SwingModel};
use crate::sim::{LinearSolverChoice, ParamSet};

pub use angles::{launch_numbers, LaunchNumbers};
pub use ground::{GROUND_TOLERANCE_M, LIFT_OFF_M};
pub use state::Face;
pub use volumetric::{ImpactModel, ImpactSession};

/// How the ball and the face meet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ImpactKind {
    /// The volumetric contact simulated through the impact with golfer and club
    /// (models/golf/drive_impact.toml; [`volumetric`]).
    Volumetric,
    /// The rigid free-body impulse of golf::impact ([`RESTITUTION`], [`FRICTION`]).
    Momentum,
}

impl ImpactKind {
    /// `volumetric` or `momentum`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "volumetric" => Some(Self::Volumetric),
            "momentum" => Some(Self::Momentum),
            _ => None,
        }
    }
}

/// USGA ball mass, kg: 45.93 g at most (\[USGA2019], golf-data §5.4).
pub const BALL_MASS_KG: f64 = 0.04593;
/// USGA ball radius, m: the 42.67 mm minimum diameter halved (\[USGA2019], golf-data §5.4).
pub const BALL_RADIUS_M: f64 = 0.021335;
/// Coefficient of restitution of the momentum impact: the USGA limit 0.83 (issue's
/// specification; golf-model notes §5.2).
pub const RESTITUTION: f64 = 0.83;
/// Friction coefficient of the momentum impact: the volumetric contact's sliding value
/// `mu_d` = 0.35 \[P] (docs/components/contact.md), so both models share it.
pub const FRICTION: f64 = 0.35;
/// Default number of candidate instants (docs/golf-model.md, "The drive": the carry of the best
/// candidate against N).
pub const DEFAULT_CANDIDATES: usize = 16;
/// Stop time of the swing, s: past the paper's impact (0.968 s) and the end of its downswing.
pub const SWING_T_END: f64 = 1.1;
/// Spacing of the recorded swing, s (the candidates interpolate between samples: [`state`]).
pub const SWING_DT: f64 = 1e-3;
/// Body rule: the smallest horizontal distance of the face centre from the vertical through
/// the hip-joint centre (the golfer model's origin) at impact, m \[P]: 0.5 m, about the pelvis's
/// half width plus a forearm; the Table-1 swing strikes at about 0.8 m.
pub const BODY_CLEARANCE_M: f64 = 0.5;
/// Sidespin rule: the largest spin-axis tilt of the launch, deg \[P]: 15°, a sidespin of
/// sin 15° = 26 % of the spin, a strong fade or draw.
pub const MAX_SPIN_AXIS_DEG: f64 = 15.0;

/// Why a drive could not be computed.
#[derive(Debug, Error)]
pub enum DriveError {
    /// The swing failed.
    #[error(transparent)]
    Swing(#[from] SwingError),
    /// The flight model failed to compile or a flight failed.
    #[error(transparent)]
    Flight(#[from] FlightError),
    /// The golfer model lacks a variable or parameter the drive reads.
    #[error("golfer model has no {kind} `{name}` (the drive needs it)")]
    Missing {
        /// `parameter` or `variable`.
        kind: &'static str,
        /// Its flat name.
        name: String,
    },
    /// The volumetric impact did not end in a launch within [`volumetric::DURATION_S`]: the
    /// face never touched the ball, or held it (a glancing or slow strike). The drive counts
    /// the candidate as one that makes no shot ([`Discard::NoImpact`]).
    #[error("the ball is not released within {} s of the impact at {impact_s} s ({}; normal force at the end {force_n} N)", volumetric::DURATION_S, if *touched { "the face touched it" } else { "the face never touched it" })]
    NoRelease {
        /// The candidate instant, s.
        impact_s: f64,
        /// Whether the contact began.
        touched: bool,
        /// Normal contact force at the end of the simulated interval, N.
        force_n: f64,
    },
    /// A meaningless request.
    #[error("bad drive input: {what}")]
    BadInput {
        /// What is wrong.
        what: String,
    },
}

/// A discard rule of \[McNally2018] §2.3 that a candidate (or the whole swing) broke.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum Discard {
    /// The ball centre placed on the face never comes within a teed ball's window.
    HeadTooHigh {
        /// Lowest ball-centre height after the top, m.
        lowest_m: f64,
    },
    /// The head came down onto the ground before the impact: after lifting off, the sole pressed
    /// more than [`GROUND_TOLERANCE_M`] into the turf (or, for a golfer model without turf, the
    /// face centre sank that far below its address height): [`ground`].
    GroundContact {
        /// Deepest penetration, m (positive).
        depth_m: f64,
        /// When, s.
        time_s: f64,
    },
    /// The face centre closer than [`BODY_CLEARANCE_M`] to the body's vertical axis.
    TooClose {
        /// Its horizontal distance from the axis at impact, m.
        distance_m: f64,
    },
    /// The launch's spin axis tilted beyond [`MAX_SPIN_AXIS_DEG`].
    Sidespin {
        /// The tilt, deg.
        spin_axis_deg: f64,
    },
    /// The impact could not happen (the face does not approach the ball, or the volumetric
    /// contact does not release the ball: [`DriveError::NoRelease`]) or the ball does not
    /// climb.
    NoImpact {
        /// Why.
        what: String,
    },
}

impl std::fmt::Display for Discard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::HeadTooHigh { lowest_m } => write!(
                f,
                "head_too_high: the ball centre on the face is never below {:.1} mm (lowest {:.1} mm)",
                (BALL_RADIUS_M + window::TEE_MAX_M) * 1e3,
                lowest_m * 1e3
            ),
            Self::GroundContact { depth_m, time_s } => write!(
                f,
                "ground_contact: the head strikes the ground {:.1} mm deep at {time_s:.3} s, before the ball (tolerance {:.0} mm)",
                depth_m * 1e3,
                GROUND_TOLERANCE_M * 1e3
            ),
            Self::TooClose { distance_m } => write!(
                f,
                "too_close: the face centre is {distance_m:.3} m from the body's axis at impact (minimum {BODY_CLEARANCE_M} m)"
            ),
            Self::Sidespin { spin_axis_deg } => write!(
                f,
                "sidespin: spin axis {spin_axis_deg:.1} deg (limit ±{MAX_SPIN_AXIS_DEG} deg)"
            ),
            Self::NoImpact { what } => write!(f, "no_impact: {what}"),
        }
    }
}

/// One candidate instant and what came of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// Impact time, s.
    pub impact_time_s: f64,
    /// Tee height: the ball's lowest point above the ground, m.
    pub tee_height_m: f64,
    /// The launch and its outcome (None when the impact could not happen).
    pub shot: Option<Shot>,
    /// The first discard rule it broke (in the order of [`Discard`]'s variants).
    pub discarded: Option<Discard>,
    /// Every discard rule it broke, in that order.
    pub broken: Vec<Discard>,
}

/// Club delivery, launch and flight of one candidate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shot {
    /// Face-centre speed before impact, m/s.
    pub clubhead_speed_mps: f64,
    /// Ball speed, m/s.
    pub ball_speed_mps: f64,
    /// Ball speed / clubhead speed.
    pub smash_factor: f64,
    /// Launch angle, deg.
    pub launch_angle_deg: f64,
    /// Launch direction, deg, positive right.
    pub launch_direction_deg: f64,
    /// Spin rate, rpm.
    pub spin_rpm: f64,
    /// Spin-axis tilt, deg, positive curves right.
    pub spin_axis_deg: f64,
    /// Attack angle, deg, positive up.
    pub attack_angle_deg: f64,
    /// Club path, deg, positive right.
    pub club_path_deg: f64,
    /// Dynamic loft, deg.
    pub dynamic_loft_deg: f64,
    /// Face angle, deg, positive open.
    pub face_angle_deg: f64,
    /// Carry (point to point, to the ball resting on the ground), m.
    pub carry_m: f64,
    /// Lateral offset at landing, m, positive right.
    pub lateral_m: f64,
    /// Contact time of the volumetric impact, s (None: the momentum model's impulse has none).
    pub contact_time_s: Option<f64>,
    /// Peak normal contact force of the volumetric impact, N (None for the momentum model).
    pub peak_force_n: Option<f64>,
    /// The ball's state after impact (flight axes: x target, y left, z up).
    #[serde(skip)]
    pub launch: Launch,
}

/// The outcome of a drive.
#[derive(Clone, Debug)]
pub struct Drive {
    /// The swing.
    pub swing: Swing,
    /// Every candidate, in time order.
    pub candidates: Vec<Candidate>,
    /// Index of the winner in `candidates`: the longest carry among those not discarded, or, if
    /// every one is, the longest carry of all (then `discarded` says why).
    pub best: Option<usize>,
    /// Why the drive is discarded (None: the winner broke no rule).
    pub discarded: Option<Discard>,
    /// Wall-clock time of each phase (for benches/drive.rs; never asserted).
    pub phases: Phases,
}

/// Wall-clock time spent in each phase of a drive, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Phases {
    /// The swing simulation.
    pub swing_s: f64,
    /// Every candidate's impact.
    pub impacts_s: f64,
    /// Every candidate's flight.
    pub flights_s: f64,
}

impl Drive {
    /// The winning candidate.
    pub fn winner(&self) -> Option<&Candidate> {
        self.best.map(|k| &self.candidates[k])
    }
}

/// What a drive needs besides the swing file.
#[derive(Clone, Debug)]
pub struct DriveOptions {
    /// Number of candidate instants, ≥ 1.
    pub candidates: usize,
    /// The air the ball flies through.
    pub air: Air,
    /// The impact model ([`ImpactKind::Volumetric`] needs [`Driver::with_volumetric`]).
    pub impact: ImpactKind,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            candidates: DEFAULT_CANDIDATES,
            air: Air::default(),
            impact: ImpactKind::Momentum,
        }
    }
}

/// The compiled golfer (with its club) and flight model. Compile once, drive many times.
#[derive(Clone, Debug)]
pub struct Driver {
    swing: SwingModel,
    flight: FlightModel,
    impact: std::sync::OnceLock<ImpactModel>,
    /// The club file the volumetric impact model is compiled with when first needed.
    impact_club: Option<Option<std::path::PathBuf>>,
}

/// Flat names of the face frame's recorded variables.
const FACE_VARS: [&str; 3] = ["head_pos.r_", "head_vel.v_", "club.face.w_"];

impl Driver {
    /// A driver from a compiled golfer and flight model.
    pub fn new(swing: SwingModel, flight: FlightModel) -> Self {
        Self {
            swing,
            flight,
            impact: std::sync::OnceLock::new(),
            impact_club: None,
        }
    }

    /// Adds the volumetric impact model (compiled with the same club file as `swing`).
    pub fn with_volumetric(self, impact: ImpactModel) -> Self {
        let _ = self.impact.set(impact);
        self
    }

    /// Adds the volumetric impact model with club file `club` (None: the rigid club), compiled
    /// only when a drive first strikes a ball with it (a swing without candidates never needs
    /// it), with the golfer's backend and linear solver.
    pub fn with_volumetric_club(mut self, club: Option<&std::path::Path>) -> Self {
        self.impact_club = Some(club.map(std::path::Path::to_path_buf));
        self
    }

    fn impact_model(&self) -> Result<&ImpactModel, DriveError> {
        if let Some(m) = self.impact.get() {
            return Ok(m);
        }
        let club = self
            .impact_club
            .as_ref()
            .ok_or_else(|| DriveError::BadInput {
                what: "the volumetric impact needs Driver::with_volumetric".into(),
            })?;
        let path = std::path::Path::new(volumetric::IMPACT_MODEL);
        let backend = self.swing.compiled().dae().backend();
        let mut m = ImpactModel::from_file_with_backend(path, club.as_deref(), backend)?;
        m.set_linear_solver(self.swing.linear_solver());
        Ok(self.impact.get_or_init(|| m))
    }

    /// Sets the linear solver of the integrator's Newton iteration for the swings and the
    /// volumetric impacts from now on (`fairway drive --linear-solver`; the flights use the
    /// fixed-point iteration of CVODE Adams, which has none).
    pub fn set_linear_solver(&mut self, choice: LinearSolverChoice) {
        self.swing.set_linear_solver(choice);
        if let Some(m) = self.impact.get_mut() {
            m.set_linear_solver(choice);
        }
    }

    /// The golfer model.
    pub fn swing_model(&self) -> &SwingModel {
        &self.swing
    }

    /// The flight model.
    pub fn flight_model(&self) -> &FlightModel {
        &self.flight
    }

    /// Drives `file` with golfer overrides `extra` (applied after the swing's timings).
    pub fn drive(
        &self,
        file: &SwingFile,
        extra: &ParamSet,
        opts: &DriveOptions,
    ) -> Result<Drive, DriveError> {
        if opts.candidates == 0 {
            return Err(DriveError::BadInput {
                what: "at least one candidate instant is needed".into(),
            });
        }
        let clock = std::time::Instant::now();
        let swing = self.swing.simulate(file, SWING_T_END, SWING_DT, extra)?;
        let mut phases = Phases {
            swing_s: clock.elapsed().as_secs_f64(),
            ..Phases::default()
        };
        let timings = swing.timings;
        let p = self.swing.overrides(&timings, extra)?.values();
        let head = self.head_parameters(&p)?;
        let cols = self.face_columns(&swing)?;
        let res = &swing.result;
        let face_at = |row: &[f64]| face_of(row, &cols);
        let rows_face: Vec<Face> = res.rows.iter().map(|r| face_at(r)).collect();
        let h: Vec<f64> = rows_face.iter().map(|f| f.r[2]).collect();
        let zb: Vec<f64> = rows_face
            .iter()
            .map(|f| f.r[2] + BALL_RADIUS_M * f.normal()[2])
            .collect();
        let (clearance, gap) = ground::clearance(&swing.result, &h);
        let t = &res.times;
        let start = t.partition_point(|&s| s < swing.metrics.top_of_backswing_s);
        let low = t
            .partition_point(|&s| s < swing.metrics.lowest_time_s)
            .min(t.len() - 1);
        let bounds = (BALL_RADIUS_M, BALL_RADIUS_M + window::TEE_MAX_M);
        let iv = window::intervals(t, &zb, bounds, start, low);
        if iv.is_empty() {
            let lowest_m = zb[start..].iter().copied().fold(f64::INFINITY, f64::min);
            return Ok(Drive {
                swing,
                candidates: Vec::new(),
                best: None,
                discarded: Some(Discard::HeadTooHigh { lowest_m }),
                phases,
            });
        }
        // One integrator for every candidate's impact and one for every flight (`sim::Session`):
        // the candidates are short runs of the same two models.
        let mut flights = self.flight.session();
        let mut impacts = match opts.impact {
            ImpactKind::Momentum => None,
            ImpactKind::Volumetric => {
                // Compiled on the first drive that strikes a ball (there is a candidate).
                let clock = std::time::Instant::now();
                let model = self.impact_model()?;
                phases.impacts_s += clock.elapsed().as_secs_f64();
                Some(model.session())
            }
        };
        let mut candidates = Vec::new();
        for tc in window::spread(&iv, opts.candidates) {
            let row = state::row_at(res, tc);
            let face = face_at(&row);
            let ground = ground::deepest_touch(t, &gap, clearance, tc)
                .map(|(depth_m, time_s)| Discard::GroundContact { depth_m, time_s });
            let strike = match &mut impacts {
                None => Strike::Momentum(&head),
                Some(session) => Strike::Volumetric {
                    session,
                    params: &p,
                    names: &res.names,
                    row: &row,
                },
            };
            let sessions = (strike, &mut flights);
            candidates.push(self.candidate(tc, &face, sessions, ground, &opts.air, &mut phases)?);
        }
        let carry = |c: &Candidate| c.shot.as_ref().map_or(f64::NEG_INFINITY, |s| s.carry_m);
        let longest = |ok: &dyn Fn(&Candidate) -> bool| {
            (0..candidates.len())
                .filter(|&k| ok(&candidates[k]) && candidates[k].shot.is_some())
                .max_by(|&a, &b| carry(&candidates[a]).total_cmp(&carry(&candidates[b])))
        };
        let best = longest(&|c| c.discarded.is_none()).or_else(|| longest(&|_| true));
        let discarded = match best {
            Some(k) => candidates[k].discarded.clone(),
            None => candidates.first().and_then(|c| c.discarded.clone()),
        };
        Ok(Drive {
            swing,
            candidates,
            best,
            discarded,
            phases,
        })
    }

    /// The ball struck at `tc` by the head `face` moves; the discard rules that apply.
    fn candidate(
        &self,
        tc: f64,
        face: &Face,
        (strike, flights): (Strike<'_, '_>, &mut FlightSession<'_>),
        ground: Option<Discard>,
        air: &Air,
        phases: &mut Phases,
    ) -> Result<Candidate, DriveError> {
        let clock = std::time::Instant::now();
        let n = face.normal();
        let centre = add(face.r, scale(BALL_RADIUS_M, n));
        let tee_height_m = centre[2] - BALL_RADIUS_M;
        let distance_m = face.r[0].hypot(face.r[1]);
        let too_close = (distance_m < BODY_CLEARANCE_M).then_some(Discard::TooClose { distance_m });
        // The ground and body rules do not need a launch, so a candidate without one lists them
        // too (before `no_impact`, in the table's order).
        let no_shot = |what: String| {
            let broken: Vec<Discard> = [ground.clone(), too_close.clone()]
                .into_iter()
                .flatten()
                .chain([Discard::NoImpact { what }])
                .collect();
            Candidate {
                impact_time_s: tc,
                tee_height_m,
                shot: None,
                discarded: broken.first().cloned(),
                broken,
            }
        };
        let (velocity, spin, contact) = match strike {
            Strike::Momentum(head) => {
                let ball = Body {
                    mass: BALL_MASS_KG,
                    inertia: diag(0.4 * BALL_MASS_KG * BALL_RADIUS_M * BALL_RADIUS_M),
                    position: centre,
                    velocity: [0.0; 3],
                    angular_velocity: [0.0; 3],
                };
                let club = face.head(head.mass, head.cm, &head.inertia);
                match momentum_impact(&ball, &club, face.r, n, RESTITUTION, FRICTION) {
                    Ok(o) => (o.ball.velocity, o.ball.angular_velocity, None),
                    Err(e @ ImpactError::NotApproaching { .. }) => {
                        return Ok(no_shot(e.to_string()))
                    }
                    Err(e) => {
                        return Err(DriveError::BadInput {
                            what: format!("impact at {tc} s: {e}"),
                        })
                    }
                }
            }
            Strike::Volumetric {
                session,
                params,
                names,
                row,
            } => {
                let placed = add(face.r, scale(BALL_RADIUS_M + volumetric::GAP_M, n));
                let s =
                    match session.strike((self.swing.compiled(), params), (names, row), tc, placed)
                    {
                        Ok(s) => s,
                        Err(e @ DriveError::NoRelease { .. }) => {
                            phases.impacts_s += clock.elapsed().as_secs_f64();
                            return Ok(no_shot(e.to_string()));
                        }
                        Err(e) => return Err(e),
                    };
                (
                    s.velocity,
                    s.spin,
                    Some((s.contact_time_s(), s.peak_force_n)),
                )
            }
        };
        phases.impacts_s += clock.elapsed().as_secs_f64();
        let launch = Launch {
            position: [0.0, 0.0, centre[2]],
            velocity,
            spin,
        };
        if launch.velocity[2] <= 0.0 {
            return Ok(no_shot(format!(
                "the ball leaves downward ({:.2} m/s)",
                launch.velocity[2]
            )));
        }
        let clock = std::time::Instant::now();
        let flight = self.fly_in(flights, &launch, air)?;
        phases.flights_s += clock.elapsed().as_secs_f64();
        let shot = shot(face, &launch, &flight, contact);
        let broken: Vec<Discard> = [
            ground,
            too_close,
            (shot.spin_axis_deg.abs() > MAX_SPIN_AXIS_DEG).then_some(Discard::Sidespin {
                spin_axis_deg: shot.spin_axis_deg,
            }),
        ]
        .into_iter()
        .flatten()
        .collect();
        Ok(Candidate {
            impact_time_s: tc,
            tee_height_m,
            shot: Some(shot),
            discarded: broken.first().cloned(),
            broken,
        })
    }

    /// Flies `launch` to the ground: landing when the ball centre comes down to one radius.
    pub fn fly(&self, launch: &Launch, air: &Air) -> Result<FlightResult, DriveError> {
        self.fly_in(&mut self.flight.session(), launch, air)
    }

    /// [`fly`](Self::fly) on the integrator of `flights`, a session of this driver's flight
    /// model.
    fn fly_in(
        &self,
        flights: &mut FlightSession<'_>,
        launch: &Launch,
        air: &Air,
    ) -> Result<FlightResult, DriveError> {
        let mut set = self.flight.params();
        let z_land = self
            .flight
            .parameter_id("z_land")
            .ok_or_else(|| DriveError::Missing {
                kind: "parameter",
                name: "z_land".into(),
            })?;
        set.set(z_land, BALL_RADIUS_M).map_err(FlightError::from)?;
        Ok(flights.fly_with(launch, air, &set)?)
    }

    /// The face frame of the recorded `swing` at time `t` (interpolated: [`state::row_at`]).
    pub fn face_at(&self, swing: &Swing, t: f64) -> Result<Face, DriveError> {
        let cols = self.face_columns(swing)?;
        Ok(face_of(&state::row_at(&swing.result, t), &cols))
    }

    fn head_parameters(&self, p: &[f64]) -> Result<HeadParameters, DriveError> {
        let m = self.swing.compiled();
        let get = |name: &str| {
            m.param_id(name)
                .map(|k| p[k.index()])
                .ok_or_else(|| DriveError::Missing {
                    kind: "parameter",
                    name: name.into(),
                })
        };
        let i = |a: usize, b: usize| get(&format!("club.head_I_{}{}", a.min(b), a.max(b)));
        let mut inertia = [[0.0; 3]; 3];
        for (a, row) in inertia.iter_mut().enumerate() {
            for (b, e) in row.iter_mut().enumerate() {
                *e = i(a + 1, b + 1)?;
            }
        }
        Ok(HeadParameters {
            mass: get("club.m_head")?,
            cm: [
                get("club.head_cm_x")?,
                get("club.head_cm_y")?,
                get("club.head_cm_z")?,
            ],
            inertia,
        })
    }

    fn face_columns(&self, swing: &Swing) -> Result<FaceColumns, DriveError> {
        let col = |name: String| {
            swing.result.column(&name).ok_or(DriveError::Missing {
                kind: "variable",
                name,
            })
        };
        let xyz = |prefix: &str| -> Result<[usize; 3], DriveError> {
            Ok([
                col(format!("{prefix}x"))?,
                col(format!("{prefix}y"))?,
                col(format!("{prefix}z"))?,
            ])
        };
        let mut rot = [[0; 3]; 3];
        for (i, row) in rot.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = col(format!("face_rot.R_{}{}", i + 1, j + 1))?;
            }
        }
        Ok(FaceColumns {
            r: xyz(FACE_VARS[0])?,
            v: xyz(FACE_VARS[1])?,
            w: xyz(FACE_VARS[2])?,
            rot,
        })
    }
}

/// How one candidate's ball is struck.
enum Strike<'a, 's> {
    /// The momentum model with these head properties.
    Momentum(&'a HeadParameters),
    /// The volumetric contact (on the drive's impact session), from the swing's parameters and
    /// its recorded row at the instant.
    Volumetric {
        session: &'a mut ImpactSession<'s>,
        params: &'a [f64],
        names: &'a [String],
        row: &'a [f64],
    },
}

/// The club head's mass properties, face-frame axes (the club interface's `head_*` parameters).
#[derive(Clone, Copy, Debug)]
struct HeadParameters {
    mass: f64,
    cm: V3,
    inertia: M3,
}

/// Columns of the face frame's variables in the recorded swing.
#[derive(Clone, Copy, Debug)]
struct FaceColumns {
    r: [usize; 3],
    v: [usize; 3],
    w: [usize; 3],
    rot: [[usize; 3]; 3],
}

fn face_of(row: &[f64], c: &FaceColumns) -> Face {
    Face {
        r: c.r.map(|k| row[k]),
        v: c.v.map(|k| row[k]),
        w: c.w.map(|k| row[k]),
        rot: c.rot.map(|r| r.map(|k| row[k])),
    }
}

fn diag(x: f64) -> M3 {
    [[x, 0.0, 0.0], [0.0, x, 0.0], [0.0, 0.0, x]]
}

/// The launch-monitor numbers of a shot; `contact` the volumetric impact's contact time (s) and
/// peak force (N).
fn shot(face: &Face, launch: &Launch, flight: &FlightResult, contact: Option<(f64, f64)>) -> Shot {
    let ln = launch_numbers(launch.velocity, launch.spin);
    let speed = crate::golf::impact::linalg::norm(face.v);
    let n = face.normal();
    Shot {
        clubhead_speed_mps: speed,
        ball_speed_mps: ln.speed_mps,
        smash_factor: ln.speed_mps / speed,
        launch_angle_deg: ln.angle_deg,
        launch_direction_deg: ln.direction_deg,
        spin_rpm: ln.spin_rpm,
        spin_axis_deg: ln.spin_axis_deg,
        attack_angle_deg: angles::attack_angle_deg(face.v),
        club_path_deg: angles::club_path_deg(face.v),
        dynamic_loft_deg: angles::dynamic_loft_deg(n),
        face_angle_deg: angles::face_angle_deg(n),
        carry_m: flight.carry_m,
        lateral_m: -flight.lateral_m,
        contact_time_s: contact.map(|c| c.0),
        peak_force_n: contact.map(|c| c.1),
        launch: *launch,
    }
}
