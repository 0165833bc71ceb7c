//! The command line: argument definitions and dispatch. Errors get their context here
//! (`anyhow`); the library below reports typed errors.

mod check;
mod drive;
mod drive_setup;
mod fit_aero;
mod fit_swing;
mod flight;
pub mod interrupt;
mod modes;
mod optimize;
mod output;
mod progress;
mod recording;
mod simulate;
mod swing;
mod validate;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use fairway::format::Loader;
use fairway::optimize::StopReason;

/// Exit code for a model, simulation or file error.
const EXIT_FAILURE: u8 = 1;
/// Exit code for a bad command-line value (clap uses 2 for its own usage errors too).
const EXIT_USAGE: u8 = 2;

/// Fairway: equation-based modelling and simulation of DAE systems.
#[derive(Debug, Parser)]
#[command(name = "fairway", version, about)]
pub struct Cli {
    /// Which code evaluates the compiled model: machine code made with Cranelift (compiled in
    /// the background; the interpreter runs until it is ready, with the same results) or the
    /// tape interpreter only.
    #[arg(long, global = true, value_enum, default_value_t = BackendArg::Native)]
    backend: BackendArg,
    /// Where the integrator restarts at a switch of an event-guarded `if` that no event acts
    /// on: only where the switch makes the residual jump at the run's tolerances (a continuous
    /// switch, a kink, is integrated through), or at every switch the equations read.
    #[arg(long, global = true, value_enum, default_value_t = RestartsArg::AtDiscontinuities)]
    restarts: RestartsArg,
    #[command(subcommand)]
    command: Command,
}

/// `--backend`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum BackendArg {
    Native,
    Interpreter,
}

/// `--restarts`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum RestartsArg {
    AtDiscontinuities,
    EverySwitch,
}

impl From<RestartsArg> for fairway::sim::RestartPolicy {
    fn from(a: RestartsArg) -> Self {
        match a {
            RestartsArg::AtDiscontinuities => Self::AtDiscontinuities,
            RestartsArg::EverySwitch => Self::EverySwitch,
        }
    }
}

/// Makes `--backend` the default of every model the command compiles, with a note on stderr when
/// native code cannot be made on this host.
fn select_backend(arg: BackendArg) {
    let backend = match arg {
        BackendArg::Native => match fairway::eval::native_supported() {
            Ok(()) => fairway::eval::Backend::Native,
            Err(why) => {
                eprintln!("note: {why}; using the interpreter");
                fairway::eval::Backend::Interpreter
            }
        },
        BackendArg::Interpreter => fairway::eval::Backend::Interpreter,
    };
    fairway::eval::set_default_backend(backend);
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a model file (default: the built-in RLC circuit reference model).
    Simulate(Box<simulate::SimulateArgs>),
    /// Print the structure report of a model: counts before and after simplification, BLT
    /// blocks, index verdict.
    Check(check::CheckArgs),
    /// Linearize a model at its initial point (or after simulating to --at T) and print its
    /// modes: natural frequency (Hz), damping ratio, eigenvalue, dominant states.
    Modes(modes::ModesArgs),
    /// Fly a golf ball from launch-monitor numbers: carry, apex, landing (bare numbers are SI).
    Flight(Box<flight::FlightArgs>),
    /// Fit the calibrated ball's coefficients to launch-monitor averages and print the residuals
    /// of every aero model (docs/components/aero.md).
    FitAero(fit_aero::FitAeroArgs),
    /// Calibrate the golfer's unpublished [P] parameters against the paper's swing (impact
    /// 0.968 s, 164 km/h, 3:1 tempo) with the Table-1 timings fixed (docs/golf-model.md).
    FitSwing(fit_swing::FitSwingArgs),
    /// Swing the 6-DOF golfer (models/golf/golfer.toml) from address with a swing file's
    /// generator timings: top of backswing, tempo, clubhead speed, lowest point, energy balance.
    Swing(Box<swing::SwingArgs>),
    /// The paper's drive: swing once, strike a teed ball at the candidate instants, fly each
    /// launch, keep the longest carry; printed beside the paper's numbers.
    Drive(Box<drive::DriveArgs>),
    /// The paper's swing optimization: search the 13 Table-1 variables for the longest legal
    /// carry (global then local NLopt pass, seeded starts on the cores, a resumable log), and
    /// write the best swing as a swing file.
    Optimize(Box<optimize::OptimizeArgs>),
}

/// A failure, classified for the exit code.
pub enum Failure {
    /// A bad value on the command line.
    Usage(anyhow::Error),
    /// Anything else.
    Run(anyhow::Error),
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Run(e.into())
    }
}

/// Appends a line to a `String` buffer (formatting into a `String` cannot fail).
macro_rules! outln {
    ($buf:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($buf, $($arg)*);
    }};
}
pub(crate) use outln;

/// Writes a command's output to stdout. A closed pipe (`fairway ... | head`) is not an error:
/// the reader has what it wanted.
pub fn emit(text: &str) -> Result<(), Failure> {
    use std::io::Write as _;
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::Run(anyhow::anyhow!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

/// The model built into the binary, so `fairway simulate` works anywhere.
pub const DEFAULT_MODEL: &str = fairway::pipeline::RLC.path;

/// A loader that knows every built-in model ([`fairway::pipeline::BUILTIN_MODELS`]).
pub fn loader() -> Loader {
    fairway::pipeline::builtin_loader()
}

/// How `fit-aero` and `fit-swing` name a pass's stop reason, in text and JSON: NLopt's names
/// (`MaxEvalReached`, `XtolReached`, ...) as the commands have always printed them, and
/// `skipped` for a pass with no budget.
pub fn stop_reason(r: StopReason) -> &'static str {
    match r {
        StopReason::Skipped => "skipped",
        StopReason::Success => "Success",
        StopReason::StopValueReached => "StopValReached",
        StopReason::FtolReached => "FtolReached",
        StopReason::XtolReached => "XtolReached",
        StopReason::MaxEvalsReached => "MaxEvalReached",
        StopReason::MaxTimeReached => "MaxTimeReached",
        StopReason::RoundoffLimited => "RoundoffLimited",
        StopReason::ForcedStop => "ForcedStop",
        StopReason::Failure => "Failure",
        StopReason::Interrupted => "Interrupted",
    }
}

/// The model file to use: the one given, or the built-in default.
fn model_path(given: &Option<PathBuf>) -> PathBuf {
    given
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_MODEL))
}

/// Parses `INSTANCE=TYPE` redeclarations from the command line.
fn redeclarations(args: &[String]) -> Result<Vec<fairway::flatten::Redeclare>, Failure> {
    args.iter()
        .map(|a| {
            let (path, ty) = a.split_once('=').ok_or_else(|| {
                Failure::Usage(anyhow::anyhow!("--redeclare `{a}`: expected INSTANCE=TYPE"))
            })?;
            Ok(fairway::flatten::Redeclare {
                path: path.trim().to_string(),
                type_name: ty.trim().to_string(),
                loc: fairway::model::Location::builtin("--redeclare"),
            })
        })
        .collect()
}

/// Parses the arguments, runs the command and returns the process exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    select_backend(cli.backend);
    fairway::sim::RestartPolicy::from(cli.restarts).set_process_default();
    if let Err(e) = interrupt::install() {
        eprintln!("warning: {e:#}");
    }
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Check(a) => check::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Flight(a) => flight::run(a),
        Command::Swing(a) => swing::run(a),
        Command::Drive(a) => drive::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::FitAero(a) => fit_aero::run(a),
        Command::FitSwing(a) => fit_swing::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(e)) => {
            eprintln!("error: {}", report(&e));
            ExitCode::from(EXIT_USAGE)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {}", report(&e));
            ExitCode::from(EXIT_FAILURE)
        }
    }
}

/// The error and its causes joined by `: `, skipping a cause whose text the message already
/// shows (the library's errors print their source in their own message, as `thiserror` users
/// usually do, so anyhow's `{:#}` would print it twice).
fn report(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.is_empty() {
            text = part;
        } else if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    text
}
