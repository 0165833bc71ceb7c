//! The options that define a drive's problem (golfer, club, impact and flight models, golfer
//! overrides, linear solver, candidates), shared by `fairway drive` and `fairway optimize` so
//! that both accept and check them the same way and build the same [`Driver`].

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;
use fairway::golf::drive::{DriveOptions, Driver, ImpactKind, DEFAULT_CANDIDATES};
use fairway::golf::flight::{AeroModel, FlightModel};
use fairway::golf::swing::{SwingModel, CLUB_FLEXIBLE};
use fairway::sim::{LinearSolverChoice, ParamSet};
use serde_json::{json, Value};

use super::simulate::overrides;
use super::{validate, Failure};

/// Options that define the drive: everything but the swing's timings.
#[derive(Debug, Args)]
pub struct DriveProblemArgs {
    /// Golfer model file (default: the built-in models/golf/golfer.toml; another golfer needs
    /// `--impact momentum`, because the volumetric impact model extends the built-in one).
    #[arg(long)]
    pub golfer: Option<PathBuf>,
    /// Club model file whose `model` replaces the golfer's `club` (default: the built-in
    /// flexible club, models/golf/club_flexible.toml; `models/golf/club_rigid.toml` for the
    /// rigid one).
    #[arg(long)]
    pub club: Option<PathBuf>,
    /// Impact model: `volumetric` (the ball in volumetric contact with the face, simulated with
    /// golfer and club through the impact) or `momentum` (rigid free-body impulse, e = 0.83,
    /// the head's full inertia; the fast option).
    #[arg(long, default_value = "volumetric")]
    pub impact: String,
    /// Aerodynamic coefficient model of the flight: calibrated, smits-smith or lyu.
    #[arg(long, default_value = "calibrated")]
    pub aero: String,
    /// Set a golfer parameter: `--set H=1.9m` (repeatable; applied after the swing file's
    /// timings).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Linear solver of the integrator's Newton iteration: auto (from the Jacobian's size and
    /// structure), dense, band, sparse (KLU); for the swing and the volumetric impacts.
    #[arg(long)]
    pub linear_solver: Option<String>,
    /// Number of candidate impact instants spread over the window a teed ball can be in.
    #[arg(long, default_value_t = DEFAULT_CANDIDATES)]
    pub candidates: usize,
}

/// A drive's problem, built and checked: the compiled driver and the drive's options (the
/// golfer overrides borrow the driver: [`DriveProblemArgs::overrides`]).
pub struct DriveProblem {
    /// The compiled swing, impact and flight models.
    pub driver: Driver,
    /// Candidates and impact model.
    pub options: DriveOptions,
    /// The club model file (the built-in flexible club's name when none was given).
    pub club: PathBuf,
}

fn usage(msg: String) -> Failure {
    Failure::Usage(anyhow!(msg))
}

/// The options of [`DriveProblemArgs`] parsed and checked ([`DriveProblemArgs::check`]).
#[derive(Clone, Copy, Debug)]
pub struct CheckedProblem {
    impact: ImpactKind,
    aero: AeroModel,
    linear_solver: Option<LinearSolverChoice>,
}

impl DriveProblemArgs {
    /// The impact and aerodynamic models and the linear solver named, and the other options
    /// checked, before anything compiles (a refused option exits 2 at once).
    pub fn check(&self) -> Result<CheckedProblem, Failure> {
        let aero = AeroModel::parse(&self.aero).ok_or_else(|| {
            usage(format!(
                "--aero: unknown model `{}` (calibrated, smits-smith, lyu)",
                self.aero
            ))
        })?;
        let impact = ImpactKind::parse(&self.impact).ok_or_else(|| {
            usage(format!(
                "--impact: unknown model `{}` (volumetric, momentum)",
                self.impact
            ))
        })?;
        if impact == ImpactKind::Volumetric && self.golfer.is_some() {
            return Err(usage(
                "--golfer: the volumetric impact model extends the built-in golfer \
                 (models/golf/drive_impact.toml); use --impact momentum with another golfer"
                    .into(),
            ));
        }
        if self.candidates == 0 {
            return Err(usage("--candidates: at least 1".into()));
        }
        let linear_solver = validate::linear_solver(self.linear_solver.as_deref())?;
        Ok(CheckedProblem {
            impact,
            aero,
            linear_solver,
        })
    }

    /// The club model file the drive uses.
    pub fn club(&self) -> PathBuf {
        self.club
            .clone()
            .unwrap_or_else(|| PathBuf::from(CLUB_FLEXIBLE))
    }

    /// The problem as a run's log keeps it (the keys `fairway optimize --resume` checks).
    pub fn to_json(&self) -> Value {
        json!({
            "golfer": self.golfer.as_deref().map(|p| p.display().to_string()),
            "club": self.club().display().to_string(),
            "impact": self.impact,
            "aero": self.aero,
            "candidates": self.candidates,
            "set": self.set,
            "linear_solver": self.linear_solver,
        })
    }

    /// Compiles the models and applies the options `checked` by [`check`](Self::check).
    pub fn build(&self, checked: CheckedProblem) -> Result<DriveProblem, Failure> {
        let CheckedProblem {
            impact,
            aero,
            linear_solver,
        } = checked;
        let club = self.club();
        let model = SwingModel::new(self.golfer.as_deref(), Some(&club))?;
        let mut driver = Driver::new(model, FlightModel::new(aero)?);
        if let Some(choice) = linear_solver {
            driver.set_linear_solver(choice);
        }
        if impact == ImpactKind::Volumetric {
            driver = driver.with_volumetric_club(Some(&club));
        }
        let options = DriveOptions {
            candidates: self.candidates,
            impact,
            ..DriveOptions::default()
        };
        Ok(DriveProblem {
            driver,
            options,
            club,
        })
    }

    /// The `--set` overrides of the golfer's parameters in `driver`'s swing model.
    pub fn overrides<'d>(&self, driver: &'d Driver) -> Result<ParamSet<'d>, Failure> {
        overrides(driver.swing_model().compiled(), &self.set)
    }
}
