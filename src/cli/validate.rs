//! Checking values before anything runs: the command line's (a refused one names its option and
//! exits 2) and a model file's `[simulation]` section (names its file:line and exits 1). Each
//! message says the range the value must lie in and, for the physical inputs of the golf
//! commands, why (which model or data set the range comes from).

use std::fmt::Display;

use anyhow::anyhow;
use fairway::flatten::FlattenError;
use fairway::model::{Located, Location, Value};
use fairway::pipeline;
use fairway::sim::LinearSolverChoice;
use fairway::units::{quantity_in, Dimension};

use super::Failure;

/// Where a value was given.
#[derive(Clone, Copy, Debug)]
pub enum Origin<'a> {
    /// A command-line option (`--rtol`).
    Option(&'a str),
    /// A key of a model file's `[simulation]` section, at its location.
    File(&'a str, &'a Location),
}

impl Origin<'_> {
    /// The failure for a bad value from here: a usage error (exit 2) for an option, a model
    /// error (exit 1) for a file.
    pub fn fail(&self, message: impl Display) -> Failure {
        match self {
            Origin::Option(name) => Failure::Usage(anyhow!("{name}: {message}")),
            Origin::File(key, loc) => Failure::Run(anyhow!("{loc}: [simulation] {key}: {message}")),
        }
    }
}

/// A failure to build the model: a usage error (exit 2) when a command-line value caused it (a
/// `--model` or `--redeclare` naming a type or instance the model does not have: the error's
/// location is that option), a model error (exit 1) otherwise.
pub fn model_failure(e: pipeline::Error) -> Failure {
    let from_option = match &e {
        pipeline::Error::Flatten(
            FlattenError::UnknownType { loc, .. } | FlattenError::BadRedeclare { loc, .. },
        ) => matches!(loc, Location::Builtin(what) if what.starts_with("--")),
        _ => false,
    };
    if from_option {
        Failure::Usage(e.into())
    } else {
        Failure::Run(e.into())
    }
}

/// A finite quantity of dimension `dim` from `text`.
pub fn quantity(text: &str, dim: &Dimension, origin: Origin<'_>) -> Result<f64, Failure> {
    let v = quantity_in(text.trim(), dim).map_err(|e| origin.fail(e))?;
    if !v.is_finite() {
        return Err(origin.fail(format!("`{text}` is not finite")));
    }
    Ok(v)
}

/// A model file's value (a bare number in SI, or a quantity with a unit) with its origin.
pub fn file_value<'a>(
    v: &'a Located<Value>,
    dim: &Dimension,
    key: &'a str,
) -> Result<(f64, Origin<'a>), Failure> {
    let origin = Origin::File(key, &v.loc);
    let x = match &v.value {
        Value::Number(x) if x.is_finite() => *x,
        Value::Number(x) => return Err(origin.fail(format!("{x} is not finite"))),
        Value::Text(t) => quantity(&t.text, dim, origin)?,
    };
    Ok((x, origin))
}

/// An interval a value must lie in, how to show values, and why.
#[derive(Clone, Copy, Debug)]
pub struct Range {
    /// Lower end (SI).
    pub min: f64,
    /// Upper end (SI).
    pub max: f64,
    /// Whether `min` itself is excluded.
    pub min_open: bool,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
    /// A value in the unit users write (SI in, text out).
    pub show: fn(f64) -> String,
    /// Where the range comes from (empty: self-evident).
    pub why: &'static str,
}

impl Range {
    /// Whether `v` is a finite number inside.
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        v.is_finite() && above && below
    }

    /// `v` if it is inside, else the failure for `origin`, with the range and its reason.
    pub fn check(&self, v: f64, origin: Origin<'_>) -> Result<f64, Failure> {
        if self.contains(v) {
            return Ok(v);
        }
        let open = if self.min_open { "(" } else { "[" };
        let close = if self.max_open { ")" } else { "]" };
        let hi = if self.max.is_finite() {
            (self.show)(self.max)
        } else {
            "inf".to_string()
        };
        let why = if self.why.is_empty() {
            String::new()
        } else {
            format!(": {}", self.why)
        };
        Err(origin.fail(format!(
            "{} is outside {open}{}, {hi}{close}{why}",
            (self.show)(v),
            (self.show)(self.min)
        )))
    }
}

/// `v` to at most six decimals, or in scientific notation when very large or small.
fn num(v: f64) -> String {
    if v == 0.0 || (1e-4..1e7).contains(&v.abs()) {
        format!("{}", (v * 1e6).round() / 1e6)
    } else {
        format!("{v:e}")
    }
}

fn seconds(v: f64) -> String {
    format!("{} s", num(v))
}

fn plain(v: f64) -> String {
    num(v)
}

fn degrees(v: f64) -> String {
    format!("{} deg", num(v.to_degrees()))
}

/// A relative tolerance: a fraction of each value.
pub const RTOL: Range = Range {
    min: 0.0,
    max: 1.0,
    min_open: true,
    max_open: true,
    show: plain,
    why: "a relative tolerance is a fraction of each value (1e-6 asks for about six digits)",
};

/// An absolute tolerance, in the SI units of the unknowns, so any positive size.
pub const ATOL: Range = Range {
    min: 0.0,
    max: f64::INFINITY,
    min_open: true,
    max_open: true,
    show: plain,
    why: "",
};

/// A step or output spacing, s.
pub const SPAN: Range = Range {
    min: 0.0,
    max: f64::INFINITY,
    min_open: true,
    max_open: true,
    show: seconds,
    why: "",
};

/// Ball speed, m/s.
pub const BALL_SPEED: Range = Range {
    min: 0.0,
    max: 100.0,
    min_open: true,
    max_open: false,
    show: |v| format!("{} m/s", num(v)),
    why: "every aerodynamic model is an incompressible-flow fit, valid below Mach 0.3 (about \
          100 m/s in air at 15 degC); the TrackMan data reach 75 m/s and Smits & Smith's range \
          ends near 72 m/s (docs/components/aero.md)",
};

/// Launch angle above the horizontal.
pub const LAUNCH_ANGLE: Range = Range {
    min: 0.0,
    max: std::f64::consts::FRAC_PI_2,
    min_open: true,
    max_open: true,
    show: degrees,
    why: "the ball must leave the ground climbing (it lands at its launch height)",
};

/// Spin rate, rad/s.
pub const SPIN: Range = Range {
    min: 0.0,
    max: 15_000.0 * std::f64::consts::TAU / 60.0,
    min_open: false,
    max_open: false,
    show: |v| format!("{} rpm", num(v * 60.0 / std::f64::consts::TAU)),
    why: "a rate, not negative (--spin-axis gives its direction), and at most 1.6 times the \
          highest spin of the fitted TrackMan data (9304 rpm): past that the lift and drag fits \
          extrapolate far beyond any data (docs/components/aero.md)",
};

/// Spin-axis tilt and launch azimuth.
pub const TILT: Range = Range {
    min: -std::f64::consts::FRAC_PI_2,
    max: std::f64::consts::FRAC_PI_2,
    min_open: false,
    max_open: false,
    show: degrees,
    why: "+-90 deg is a quarter turn (pure side spin, or a launch square to the target line)",
};

/// Air temperature, K.
pub const TEMPERATURE: Range = Range {
    min: 273.15 - 20.0,
    max: 273.15 + 50.0,
    min_open: false,
    max_open: false,
    show: |v| format!("{} degC", num(v - 273.15)),
    why: "the saturation vapour pressure of the atmosphere model (Buck 1981, \
          models/library/atmosphere.toml) is accurate to 0.05 % over -20..50 degC",
};

/// Air pressure, Pa.
pub const PRESSURE: Range = Range {
    min: 50_000.0,
    max: 110_000.0,
    min_open: false,
    max_open: false,
    show: |v| format!("{} hPa", num(v / 100.0)),
    why: "from about the standard-atmosphere pressure at 5500 m to above any sea-level pressure \
          (the atmosphere model's ideal-gas density holds over all of it; outside it a value is \
          most likely a unit slip, e.g. kPa for hPa)",
};

/// Relative humidity.
pub const HUMIDITY: Range = Range {
    min: 0.0,
    max: 1.0,
    min_open: false,
    max_open: false,
    show: plain,
    why: "a fraction of saturation (50 % or 0.5)",
};

/// Wind speed (magnitude of the wind vector), m/s.
pub const WIND: Range = Range {
    min: 0.0,
    max: 30.0,
    min_open: false,
    max_open: false,
    show: |v| format!("{} m/s", num(v)),
    why: "a storm (108 km/h): beyond it the ball's airspeed leaves the aerodynamic models' range",
};

/// Reference height of the logarithmic wind profile, m.
pub const PROFILE_HEIGHT: Range = Range {
    min: 0.0,
    max: 200.0,
    min_open: true,
    max_open: false,
    show: |v| format!("{} m", num(v)),
    why: "the logarithmic profile describes the surface layer, the lowest 100-200 m of the \
          atmosphere (Stull 1988); 10 m is the anemometer height",
};

/// Roughness length of the logarithmic wind profile, m.
pub const ROUGHNESS: Range = Range {
    min: 0.0,
    max: 2.0,
    min_open: true,
    max_open: false,
    show: |v| format!("{} m", num(v)),
    why: "roughness lengths run from about 0.0002 m (water) to 2 m (city centres); open short \
          grass is 0.03 m (WMO No. 8)",
};

/// Checks a time span: both ends finite and the stop after the start. The stop time's origin is
/// blamed unless only the start was given.
pub fn time_span(
    (t_start, start): (f64, Option<Origin<'_>>),
    (t_end, end): (f64, Option<Origin<'_>>),
) -> Result<(), Failure> {
    if t_end > t_start {
        return Ok(());
    }
    let origin = match (end, start) {
        (Some(Origin::Option(o)), _) | (_, Some(Origin::Option(o))) => Origin::Option(o),
        (Some(o), _) | (None, Some(o)) => o,
        (None, None) => Origin::Option("--t-end"),
    };
    Err(origin.fail(format!(
        "the stop time ({t_end} s) must be after the start time ({t_start} s)"
    )))
}

/// Checks explicit output times: strictly ascending (no repeats) and inside `[t_start, t_end]`.
pub fn output_times(times: &[(f64, Origin<'_>)], t_start: f64, t_end: f64) -> Result<(), Failure> {
    for (k, &(t, origin)) in times.iter().enumerate() {
        if !(t_start..=t_end).contains(&t) {
            return Err(origin.fail(format!(
                "output time {t} s is outside the simulated interval [{t_start}, {t_end}] s"
            )));
        }
        if let Some(&(prev, _)) = k.checked_sub(1).and_then(|j| times.get(j)) {
            if t <= prev {
                let what = if t == prev { "repeats" } else { "comes before" };
                return Err(origin.fail(format!(
                    "output times must be ascending without repeats: {t} s {what} {prev} s"
                )));
            }
        }
    }
    Ok(())
}

/// Checks an evaluation budget pair of a fit: each may be 0 (that pass is skipped), not both,
/// unless the command was told not to fit.
pub fn budgets(passes: &[(&str, u32)], no_fit: bool) -> Result<(), Failure> {
    if no_fit || passes.iter().any(|&(_, n)| n > 0) {
        return Ok(());
    }
    let names: Vec<&str> = passes.iter().map(|&(o, _)| o).collect();
    Err(Failure::Usage(anyhow!(
        "{}: every pass has a budget of 0 evaluations, so nothing would be fitted; give one of \
         them a budget, or pass --no-fit to only score the committed values",
        names.join(" and ")
    )))
}

/// The `--linear-solver` value of `simulate`, `swing`, `drive` and `modes` (`None`: not given);
/// an unknown name is a usage error naming the choices.
pub fn linear_solver(arg: Option<&str>) -> Result<Option<LinearSolverChoice>, Failure> {
    arg.map(|s| {
        LinearSolverChoice::parse(s).ok_or_else(|| {
            Failure::Usage(anyhow!(
                "--linear-solver: unknown linear solver `{s}` (auto, dense, band, sparse)"
            ))
        })
    })
    .transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(f: Failure) -> (u8, String) {
        match f {
            Failure::Usage(e) => (2, e.to_string()),
            Failure::Run(e) => (1, e.to_string()),
        }
    }

    #[test]
    fn a_range_names_the_option_the_value_the_range_and_why() {
        let e = SPIN.check(1e9, Origin::Option("--spin")).unwrap_err();
        let (code, text) = message(e);
        assert_eq!(code, 2);
        assert!(
            text.starts_with("--spin: 9.549296585513721e9 rpm"),
            "{text}"
        );
        assert!(
            text.contains("outside [0 rpm, 15000 rpm]: a rate"),
            "{text}"
        );
        assert!(RTOL.check(1e-6, Origin::Option("--rtol")).is_ok());
        for bad in [0.0, 1.0, 1e300, f64::NAN, -1e-6] {
            assert!(RTOL.check(bad, Origin::Option("--rtol")).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_file_value_names_its_location_and_is_a_model_error() {
        let loc = Location::builtin("m.toml");
        let (code, text) = message(RTOL.check(2.0, Origin::File("rtol", &loc)).unwrap_err());
        assert_eq!(code, 1);
        assert!(text.starts_with("<built-in m.toml>: [simulation] rtol: 2 is outside (0, 1)"));
    }

    #[test]
    fn output_times_must_ascend_strictly_inside_the_span() {
        let o = Origin::Option("--times");
        assert!(output_times(&[(0.0, o), (0.5, o), (1.0, o)], 0.0, 1.0).is_ok());
        let (_, text) = message(output_times(&[(0.5, o), (0.5, o)], 0.0, 1.0).unwrap_err());
        assert!(text.contains("0.5 s repeats 0.5 s"), "{text}");
        let (_, text) = message(output_times(&[(0.7, o), (0.5, o)], 0.0, 1.0).unwrap_err());
        assert!(text.contains("0.5 s comes before 0.7 s"), "{text}");
        let (_, text) = message(output_times(&[(2.0, o)], 0.0, 1.0).unwrap_err());
        assert!(
            text.contains("outside the simulated interval [0, 1] s"),
            "{text}"
        );
    }

    #[test]
    fn a_span_blames_the_option_given() {
        let loc = Location::builtin("m.toml");
        let file = Some(Origin::File("t_end", &loc));
        let (code, text) =
            message(time_span((5.0, Some(Origin::Option("--t-start"))), (3.0, file)).unwrap_err());
        assert_eq!((code, text.starts_with("--t-start:")), (2, true), "{text}");
        let (code, _) = message(time_span((0.0, None), (-1.0, file)).unwrap_err());
        assert_eq!(code, 1);
    }

    #[test]
    fn zero_budgets_everywhere_are_refused_unless_not_fitting() {
        assert!(budgets(&[("--evals", 0), ("--global-evals", 0)], true).is_ok());
        assert!(budgets(&[("--evals", 0), ("--global-evals", 5)], false).is_ok());
        let (code, text) =
            message(budgets(&[("--evals", 0), ("--global-evals", 0)], false).unwrap_err());
        assert_eq!(code, 2);
        assert!(text.starts_with("--evals and --global-evals:"), "{text}");
    }
}
