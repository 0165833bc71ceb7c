//! `fairway flight`: one ball flight from launch-monitor numbers, printed as text or JSON, the
//! trajectory optionally written as CSV.

use std::path::PathBuf;

use anyhow::anyhow;
use clap::Args;
use fairway::golf::flight::{
    AeroModel, Air, FlightError, FlightModel, FlightResult, Launch, LogProfile,
};
use fairway::sim::{SimResult, Sink, VarSelection};
use fairway::units::Dimension;
use serde_json::json;

use super::output::{CsvSink, Output};
use super::validate::{self, Origin, Range};
use super::{emit, outln, Failure};

/// Spacing of the CSV trajectory, s (10 ms: about 700 rows for a drive, smooth enough to plot).
const CSV_INTERVAL: f64 = 0.01;

/// Arguments of `fairway flight`. Every quantity takes a unit suffix (`67m/s`, `241km/h`,
/// `150mph`; `20.5deg`, `0.36rad`; `1620rpm`, `170rad/s`; `20degC`; `1013hPa`); a bare number
/// means SI (m/s, rad, rad/s, K, Pa, m).
#[derive(Debug, Args)]
pub struct FlightArgs {
    /// Ball speed (e.g. `241km/h`, `150mph`, `67m/s`; bare number: m/s).
    #[arg(long, allow_hyphen_values = true)]
    ball_speed: String,
    /// Launch angle above the horizontal (e.g. `20.5deg`; bare number: rad).
    #[arg(long, allow_hyphen_values = true)]
    launch_angle: String,
    /// Spin rate (e.g. `1620rpm`, `170rad/s`; bare number: rad/s).
    #[arg(long, allow_hyphen_values = true)]
    spin: String,
    /// Spin-axis tilt; positive curves the ball to the RIGHT (fade/slice for a right-hander,
    /// TrackMan's sign). Default 0 (pure backspin); bare number: rad.
    #[arg(long, allow_hyphen_values = true, default_value = "0")]
    spin_axis: String,
    /// Launch direction about the vertical, positive to the LEFT of the target line. Default 0;
    /// bare number: rad.
    #[arg(long, allow_hyphen_values = true, default_value = "0")]
    azimuth: String,
    /// Aerodynamic coefficient model: calibrated, smits-smith or lyu.
    #[arg(long, default_value = "calibrated")]
    aero: String,
    /// Wind vector `vx,vy,vz` (x: tail wind, y: towards the left, z: up), e.g. `3m/s,-1m/s,0`;
    /// bare numbers: m/s. Default: calm.
    #[arg(long, allow_hyphen_values = true)]
    wind: Option<String>,
    /// Logarithmic wind profile `href,z0`: the wind is given at height href over roughness
    /// length z0 (e.g. `10m,0.03m`; bare numbers: m). Default: the same wind at every height.
    #[arg(long)]
    wind_profile: Option<String>,
    /// Air temperature (e.g. `20degC`; bare number: K). Default 15 degC (ISA sea level).
    #[arg(long, allow_hyphen_values = true)]
    temperature: Option<String>,
    /// Air pressure (e.g. `1013hPa`; bare number: Pa). Default 101325 Pa (ISA sea level).
    #[arg(long)]
    pressure: Option<String>,
    /// Relative humidity, 0..1 or a percentage (`50%`). Default 0 (dry, ISA).
    #[arg(long, allow_hyphen_values = true)]
    humidity: Option<String>,
    /// Print the result as JSON (keys carry their units: carry_m, carry_yd, apex_m, ...).
    #[arg(long)]
    json: bool,
    /// Write the trajectory (every 10 ms, plus apex and landing) to this CSV file (`-`:
    /// standard output, the summary then goes to standard error).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Variables of the trajectory, comma separated glob patterns on flat names (`ball.r_*`)
    /// or `all` (the default: a flight is a few hundred rows).
    #[arg(long, value_delimiter = ',', value_name = "PATTERN,...")]
    vars: Option<Vec<String>>,
}

fn usage(msg: String) -> Failure {
    Failure::Usage(anyhow!(msg))
}

/// A finite quantity of dimension `dim` from option `--what`, inside `range`.
fn quantity(text: &str, dim: &Dimension, what: &str, range: &Range) -> Result<f64, Failure> {
    let option = format!("--{what}");
    let v = validate::quantity(text, dim, Origin::Option(&option))?;
    range.check(v, Origin::Option(&option))
}

/// `n` comma-separated finite quantities.
fn list<const N: usize>(text: &str, dim: &Dimension, what: &str) -> Result<[f64; N], Failure> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != N {
        return Err(usage(format!(
            "--{what}: expected {N} comma-separated values, got `{text}`"
        )));
    }
    let option = format!("--{what}");
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = validate::quantity(p, dim, Origin::Option(&option))?;
    }
    Ok(out)
}

/// The launch-monitor numbers, checked.
struct Inputs {
    speed: f64,
    angle: f64,
    azimuth: f64,
    spin: f64,
    tilt: f64,
}

fn inputs(a: &FlightArgs) -> Result<Inputs, Failure> {
    let angle = Dimension::NONE;
    Ok(Inputs {
        speed: quantity(
            &a.ball_speed,
            &Dimension::VELOCITY,
            "ball-speed",
            &validate::BALL_SPEED,
        )?,
        angle: quantity(
            &a.launch_angle,
            &angle,
            "launch-angle",
            &validate::LAUNCH_ANGLE,
        )?,
        azimuth: quantity(&a.azimuth, &angle, "azimuth", &validate::TILT)?,
        spin: quantity(&a.spin, &Dimension::FREQUENCY, "spin", &validate::SPIN)?,
        tilt: quantity(&a.spin_axis, &angle, "spin-axis", &validate::TILT)?,
    })
}

fn air(a: &FlightArgs) -> Result<Air, Failure> {
    let mut air = Air::default();
    if let Some(t) = &a.temperature {
        air.temperature = quantity(
            t,
            &Dimension::TEMPERATURE,
            "temperature",
            &validate::TEMPERATURE,
        )?;
    }
    if let Some(p) = &a.pressure {
        air.pressure = quantity(p, &Dimension::PRESSURE, "pressure", &validate::PRESSURE)?;
    }
    if let Some(h) = &a.humidity {
        air.humidity = quantity(h, &Dimension::NONE, "humidity", &validate::HUMIDITY)?;
    }
    if let Some(w) = &a.wind {
        air.wind = list::<3>(w, &Dimension::VELOCITY, "wind")?;
        let speed = air.wind.iter().map(|c| c * c).sum::<f64>().sqrt();
        validate::WIND.check(speed, Origin::Option("--wind (its magnitude)"))?;
    }
    if let Some(p) = &a.wind_profile {
        let [reference_height, roughness] = list::<2>(p, &Dimension::LENGTH, "wind-profile")?;
        let height = Origin::Option("--wind-profile (reference height)");
        validate::PROFILE_HEIGHT.check(reference_height, height)?;
        let z0 = Origin::Option("--wind-profile (roughness length)");
        validate::ROUGHNESS.check(roughness, z0)?;
        if roughness >= reference_height {
            return Err(usage(format!(
                "--wind-profile: the roughness length ({roughness} m) must be below the \
                 reference height ({reference_height} m)"
            )));
        }
        air.log_profile = Some(LogProfile {
            reference_height,
            roughness,
        });
    }
    Ok(air)
}

/// Bad physical input is the user's; anything else is a run failure.
fn flight_failure(e: FlightError) -> Failure {
    match e {
        FlightError::BadInput { .. } => Failure::Usage(e.into()),
        other => Failure::Run(other.into()),
    }
}

/// Runs `fairway flight`.
pub fn run(a: &FlightArgs) -> Result<(), Failure> {
    let aero = AeroModel::parse(&a.aero).ok_or_else(|| {
        usage(format!(
            "--aero: unknown model `{}` (calibrated, smits-smith, lyu)",
            a.aero
        ))
    })?;
    let i = inputs(a)?;
    let air = air(a)?;
    let launch = Launch::from_monitor(i.speed, i.angle, i.azimuth, i.spin, i.tilt);
    let model = FlightModel::new(aero).map_err(flight_failure)?;
    let mut to_stdout = false;
    let r = match &a.output {
        Some(path) => {
            let selection = match a.vars.as_deref() {
                None => VarSelection::All,
                Some([one]) if one.trim() == "all" => VarSelection::All,
                Some(p) => VarSelection::Patterns(p.iter().map(|s| s.trim().to_string()).collect()),
            };
            let columns = model
                .compiled()
                .select_vars(&selection)
                .map_err(|e| usage(format!("--vars: {e}")))?;
            let (r, traj) = model
                .trajectory(&launch, &air, &model.params(), CSV_INTERVAL)
                .map_err(flight_failure)?;
            let mut out = Output::create(path)?;
            to_stdout = out.is_stdout();
            let cols: Vec<usize> = columns.iter().map(|v| v.index()).collect();
            replay(&traj, &cols, &mut CsvSink::new(&mut out, None))?;
            out.commit()?;
            r
        }
        None => model.fly(&launch, &air).map_err(flight_failure)?,
    };
    let text = report(a, aero, &i, &launch, &air, &r)?;
    if to_stdout {
        eprint!("{text}");
        Ok(())
    } else {
        emit(&text)
    }
}

/// Writes the columns `cols` of an in-memory result into `sink`.
fn replay(res: &SimResult, cols: &[usize], sink: &mut dyn Sink) -> Result<(), Failure> {
    let names: Vec<String> = cols.iter().map(|&j| res.names[j].clone()).collect();
    sink.begin(&names)?;
    let mut row = vec![0.0; cols.len()];
    for (&t, values) in res.times.iter().zip(&res.rows) {
        for (r, &j) in row.iter_mut().zip(cols) {
            *r = values[j];
        }
        sink.row(t, &row)?;
    }
    sink.end()?;
    Ok(())
}

/// The text or JSON report of a flight.
fn report(
    a: &FlightArgs,
    aero: AeroModel,
    i: &Inputs,
    launch: &Launch,
    air: &Air,
    r: &FlightResult,
) -> Result<String, Failure> {
    let mut out = String::new();
    if a.json {
        let v = json!({
            "aero": aero.name(),
            "carry_m": r.carry_m,
            "carry_yd": r.carry_yd(),
            "carry_along_m": r.carry_along_m,
            "lateral_m": r.lateral_m,
            "apex_m": r.apex_m,
            "apex_time_s": r.apex_time_s,
            "flight_time_s": r.flight_time_s,
            "landing_speed_mps": r.landing_speed_mps,
            "landing_angle_deg": r.landing_angle_deg,
            "landing_spin_rpm": r.landing_spin_rpm,
            "landing_position_m": r.landing_position,
            "input": {
                "ball_speed_mps": i.speed,
                "launch_angle_rad": i.angle,
                "azimuth_rad": i.azimuth,
                "spin_rad_per_s": i.spin,
                "spin_axis_rad": i.tilt,
                "launch_velocity_mps": launch.velocity,
                "launch_spin_rad_per_s": launch.spin,
                "temperature_k": air.temperature,
                "pressure_pa": air.pressure,
                "humidity": air.humidity,
                "wind_mps": air.wind,
                "wind_profile_m": air.log_profile.map(|p| [p.reference_height, p.roughness]),
            },
        });
        outln!(out, "{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(out, "aero model      {}", aero.name());
        outln!(
            out,
            "carry           {:.2} m ({:.1} yd): {:.2} m along the target line, {:.2} m {}",
            r.carry_m,
            r.carry_yd(),
            r.carry_along_m,
            r.lateral_m.abs(),
            if r.lateral_m >= 0.0 { "left" } else { "right" }
        );
        outln!(
            out,
            "apex            {:.2} m at {:.3} s",
            r.apex_m,
            r.apex_time_s
        );
        outln!(out, "flight time     {:.3} s", r.flight_time_s);
        outln!(
            out,
            "landing         {:.2} m/s at {:.1} deg below horizontal, {:.0} rpm",
            r.landing_speed_mps,
            r.landing_angle_deg,
            r.landing_spin_rpm
        );
    }
    Ok(out)
}
