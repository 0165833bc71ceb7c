//! No command-line value takes the binary down: every option of every subcommand is given bad
//! values -- a table of the known kinds (out of range, wrong unit, not finite, malformed) and
//! values proptest generates (number-like text with a character no number or unit has) -- and
//! the binary must end within a bounded time, by itself (no signal, no abort), with exit code 2
//! and a message that names the option.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;

const BALL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/models/reference/bouncing_ball.toml"
);

/// Wall time one case may take: the slowest case compiles the golfer (about a second in a
/// release build, several in a debug one) before it reads `--set`.
const LIMIT: Duration = Duration::from_secs(120);

/// A subcommand with valid values for its required options, the options to spoil, and for each
/// the text its error must contain.
struct Target {
    base: &'static [&'static str],
    options: &'static [(&'static str, &'static str)],
}

/// Options whose bad values are only found after compiling the golfer (about a second in a
/// release build, far more in a debug one) get this shorter list instead of [`BAD`].
const SLOW_BAD: &[&str] = &["", "g", "nope=1", "=", "H=abc", "H=3 kg"];

const FLIGHT_BASE: &[&str] = &[
    "flight",
    "--ball-speed",
    "60m/s",
    "--launch-angle",
    "12deg",
    "--spin",
    "2500rpm",
];

const TARGETS: &[Target] = &[
    Target {
        base: &["simulate", BALL],
        options: &[
            ("--t-start", "--t-start"),
            ("--t-end", "--t-end"),
            ("--rtol", "--rtol"),
            ("--atol", "--atol"),
            ("--times", "--times"),
            ("--interval", "--interval"),
            ("--solver", "--solver"),
            ("--max-step", "--max-step"),
            ("--set", "--set"),
            ("--redeclare", "--redeclare"),
            ("--model", "--model"),
        ],
    },
    Target {
        base: &["check", BALL],
        options: &[("--model", "--model")],
    },
    Target {
        base: &["modes", BALL],
        options: &[("--at", "--at"), ("--set", "--set"), ("--model", "--model")],
    },
    Target {
        base: FLIGHT_BASE,
        options: &[
            ("--ball-speed", "--ball-speed"),
            ("--launch-angle", "--launch-angle"),
            ("--spin", "--spin"),
            ("--spin-axis", "--spin-axis"),
            ("--azimuth", "--azimuth"),
            ("--aero", "--aero"),
            ("--wind", "--wind"),
            ("--wind-profile", "--wind-profile"),
            ("--temperature", "--temperature"),
            ("--pressure", "--pressure"),
            ("--humidity", "--humidity"),
        ],
    },
    Target {
        base: &["swing"],
        options: &[("--t-end", "--t-end"), ("--set", "--set")],
    },
    Target {
        base: &["fit-aero", "--no-fit"],
        options: &[
            ("--global-evals", "--global-evals"),
            ("--local-evals", "--local-evals"),
            ("--seed", "--seed"),
        ],
    },
    Target {
        base: &["fit-swing", "--no-fit"],
        options: &[("--evals", "--evals"), ("--global-evals", "--global-evals")],
    },
];

/// Known bad values, each refused by every option it is given to.
const BAD: &[&str] = &[
    "",
    "abc",
    "nan",
    "inf",
    "-inf",
    "-1",
    "1e400",
    "0x10",
    "3 kg",
    "1,2,",
    "=",
    "1e9rpm",
    "-300degC",
    "150%",
    "1,1",
    "2,1",
    "Nope",
    "nope=1",
    "g",
    "g=abc",
    "ball=Nope",
];

/// Values of [`BAD`] that a particular option accepts (they mean something valid there: a start
/// time before the stop, an angle of -1 rad or 150 % of a radian, a wind profile at 2 m over a
/// 1 m roughness); the pairs are skipped.
fn accepted(option: &str, value: &str) -> bool {
    matches!(
        (option, value),
        ("--t-start", "-1")
            | ("--spin-axis" | "--azimuth", "-1" | "150%")
            | ("--launch-angle", "150%")
            | ("--wind-profile", "2,1")
    )
}

/// Runs the binary with `args`, killing it after [`LIMIT`]; its exit code and stderr.
fn run(args: &[String]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the fairway binary");
    let began = Instant::now();
    loop {
        match child.try_wait().expect("poll the child") {
            Some(_) => break,
            None if began.elapsed() > LIMIT => {
                let _ = child.kill();
                panic!("{args:?}: still running after {LIMIT:?}");
            }
            None => std::thread::sleep(Duration::from_millis(10)),
        }
    }
    let out = child.wait_with_output().expect("collect the output");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// One case: `target`'s base command with `option` set to `value`.
fn check(target: &Target, option: &str, names: &str, value: &str) -> Result<(), TestCaseError> {
    let mut args: Vec<String> = target.base.iter().map(|s| s.to_string()).collect();
    // Replace a required option's valid value rather than giving it twice.
    if let Some(k) = args.iter().position(|a| a == option) {
        args.drain(k..k + 2);
    }
    args.push(format!("{option}={value}"));
    let (code, stderr) = run(&args);
    prop_assert!(code.is_some(), "{args:?}: killed by a signal; {stderr}");
    prop_assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    prop_assert_eq!(code, Some(2), "{:?}: {}", args, stderr);
    prop_assert!(
        stderr.contains(names),
        "{:?}: the message does not name `{}`: {}",
        args,
        names,
        stderr
    );
    Ok(())
}

#[test]
fn every_known_bad_value_of_every_option_exits_2_naming_the_option() {
    for target in TARGETS {
        for &(option, names) in target.options {
            let slow = target.base[0] == "swing" && option == "--set";
            for &value in if slow { SLOW_BAD } else { BAD } {
                if accepted(option, value) {
                    continue;
                }
                if let Err(e) = check(target, option, names, value) {
                    panic!("{e}");
                }
            }
        }
    }
}

/// Number-like text (digits, signs, exponents, separators, unit letters) with at least one
/// character that no number, unit or name may contain, so every generated value is bad.
fn bad_value() -> impl Strategy<Value = String> {
    (
        "[0-9eE.,+ a-z/*^-]{0,12}",
        prop::sample::select(vec!['!', '@', '#', '&', '?', '~', '|', '$']),
        any::<prop::sample::Index>(),
    )
        .prop_map(|(text, bad, at)| {
            let mut chars: Vec<char> = text.chars().collect();
            chars.insert(at.index(chars.len() + 1), bad);
            chars.into_iter().collect()
        })
}

/// The options of every subcommand but `swing`'s and the fits' (whose bases compile the
/// golfer or fit: slow), to keep a case fast.
fn fast_option() -> impl Strategy<Value = (usize, usize)> {
    let fast: Vec<(usize, usize)> = TARGETS
        .iter()
        .enumerate()
        .filter(|(_, t)| !matches!(t.base[0], "swing" | "fit-swing"))
        .flat_map(|(i, t)| (0..t.options.len()).map(move |j| (i, j)))
        .collect();
    prop::sample::select(fast)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn generated_bad_values_exit_2_naming_the_option((i, j) in fast_option(), value in bad_value()) {
        let target = &TARGETS[i];
        let (option, names) = target.options[j];
        check(target, option, names, &value)?;
    }
}
