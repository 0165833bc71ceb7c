//! Issue 7, item 5: run-time faults name their cause. Each model of `tests/models/fault_*.toml`
//! fails at t = 0 in one operation; the error must name the file and line of the equation (or
//! parameter) as written, its text, the offending variable or parameter with its value, and the
//! time, both through the library and through the binary (exit code 1). The step budget is a
//! `[simulation]` key and a command-line option, and the error of a run that exhausts it names
//! both.

mod common;

use std::process::Command;

use common::{compile, repo_path};
use fairway::sim::{simulate, SimError, SimOptions};

/// The 1-based line of the first line of `rel` containing `needle`.
fn line_of(rel: &str, needle: &str) -> usize {
    let text = std::fs::read_to_string(repo_path(rel)).expect("read model");
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in {rel}"))
}

/// Runs the binary; returns (exit code, stderr).
fn run(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run fairway");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The library's error for the model's default run.
fn library_error(rel: &str) -> SimError {
    let (_, model) = compile(rel);
    let p = model.default_parameters();
    match simulate(&model, &p, &SimOptions::default()) {
        Ok(_) => panic!("{rel} simulated although it divides by zero or worse"),
        Err(e) => e,
    }
}

/// Checks that `text` names `file:line:`, every needle, and says so at t = 0.
fn assert_names(text: &str, rel: &str, line: usize, needles: &[&str]) {
    let at = format!("{rel}:{line}:");
    assert!(text.contains(&at), "no `{at}` in:\n{text}");
    for n in needles {
        assert!(text.contains(n), "no `{n}` in:\n{text}");
    }
}

/// Both faces of one fault: the library's message, then the binary's stderr and exit code.
fn check_fault(rel: &str, written: &str, needles: &[&str]) {
    let line = line_of(rel, written);
    let e = library_error(rel);
    assert_names(&e.to_string(), rel, line, needles);
    let (code, stderr) = run(&["simulate", rel]);
    assert_eq!(code, 1, "{stderr}");
    assert_names(&stderr, rel, line, needles);
    assert!(!stderr.contains("recoverable"), "{stderr}");
}

#[test]
fn division_by_zero_names_the_equation_the_divisor_and_the_time() {
    let rel = "tests/models/fault_division_by_zero.toml";
    check_fault(
        rel,
        "der(v) = g - k*v/z",
        &[
            "`der(v) = g - k*v/z`",
            "division by zero",
            "`z` = 0",
            "t = 0 s",
        ],
    );
    let SimError::NonFinite { culprit, t, .. } = library_error(rel) else {
        panic!("not a NonFinite error");
    };
    assert_eq!(t, 0.0);
    let c = culprit.expect("a culprit");
    assert_eq!(c.equations.len(), 1);
    assert!(c.inputs.iter().any(|v| v.name == "z" && v.value == 0.0));
}

#[test]
fn an_overflowing_power_names_the_power() {
    check_fault(
        "tests/models/fault_overflow.toml",
        "10^400",
        &[
            "`der(x) = r*(10^400 + x)`",
            "overflow",
            "`10^400`",
            "t = 0 s",
        ],
    );
}

#[test]
fn the_square_root_of_a_negative_number_names_its_argument() {
    check_fault(
        "tests/models/fault_sqrt_negative.toml",
        "sqrt(a - x)",
        &[
            "`der(x) = -r*sqrt(a - x)`",
            "square root of a negative number",
            "= -1",
            "x = 1",
            "a = 0",
            "t = 0 s",
        ],
    );
}

#[test]
fn the_logarithm_of_zero_names_the_algebraic_equation_it_is_in() {
    check_fault(
        "tests/models/fault_log_zero.toml",
        "w = log(c*x)",
        &[
            "`w = log(c*x)`",
            "logarithm",
            "c = 0",
            "w = -inf",
            "t = 0 s",
        ],
    );
}

#[test]
fn a_failed_initialisation_lists_the_unsatisfied_equations_and_the_values_tried() {
    let rel = "tests/models/fault_initialisation.toml";
    let line = line_of(rel, "y^2 = -1 - x^2");
    let (_, model) = compile(rel);
    let p = model.default_parameters();
    let opts = SimOptions {
        solver: fairway::sim::SolverChoice::Ida,
        ..SimOptions::default()
    };
    let e = simulate(&model, &p, &opts).expect_err("no real solution");
    let SimError::InitialConditions {
        residuals,
        unknowns,
        ..
    } = &e
    else {
        panic!("not an initialisation error: {e}");
    };
    // The unsatisfiable equation comes first, with a residual that is not zero.
    assert!(residuals[0].0.describe.contains("y^2 = -1 - x^2"), "{e}");
    assert!(residuals[0].1.abs() > 0.5, "{e}");
    assert!(unknowns.iter().any(|u| u.name == "y"), "{e}");
    let (code, stderr) = run(&["simulate", rel]);
    assert_eq!(code, 1, "{stderr}");
    assert_names(
        &stderr,
        rel,
        line,
        &[
            "`y^2 = -1 - x^2`",
            "algebraic unknowns tried: y = ",
            "t = 0 s",
        ],
    );
    assert!(!stderr.contains("marked differential"), "{stderr}");
}

#[test]
fn a_nan_start_value_from_a_parameter_expression_names_the_parameter() {
    let rel = "tests/models/fault_nan_start.toml";
    let line = line_of(rel, "sqrt(a)");
    let e = library_error(rel);
    assert!(matches!(e, SimError::Parameter { .. }), "{e}");
    let needles = [
        "`x0 = sqrt(a)`",
        "square root of a negative number",
        "a = -1",
    ];
    assert_names(&e.to_string(), rel, line, &needles);
    let (code, stderr) = run(&["simulate", rel]);
    assert_eq!(code, 1, "{stderr}");
    assert_names(&stderr, rel, line, &needles);
}

#[test]
fn the_step_budget_is_a_key_and_an_option_and_its_error_names_both() {
    let rel = "tests/models/step_budget.toml";
    let (code, stderr) = run(&["simulate", rel]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("20 internal steps"), "{stderr}");
    assert!(stderr.contains("--max-steps"), "{stderr}");
    assert!(stderr.contains("max_num_steps"), "{stderr}");
    assert!(stderr.contains("now 20"), "{stderr}");
    // The command line overrides the file, and the run then needs about a thousand steps.
    let (code, stderr) = run(&["simulate", rel, "--max-steps", "100000"]);
    assert_eq!(code, 0, "{stderr}");
    let (code, stderr) = run(&["simulate", rel, "--max-steps", "999"]);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("now 999"), "{stderr}");
    // Bad values are usage errors that name the option.
    for (opt, bad) in [
        ("--max-steps", "0"),
        ("--max-steps", "-3"),
        ("--initial-step", "-1"),
        ("--initial-step", "0"),
        ("--max-step", "0"),
    ] {
        let (code, stderr) = run(&["simulate", rel, opt, bad]);
        assert_eq!(code, 2, "{opt} {bad}: {stderr}");
        assert!(stderr.contains(opt), "{opt} {bad}: {stderr}");
    }
    // An initial step is honoured (a run with a tiny first step still reaches the end).
    let (code, stderr) = run(&[
        "simulate",
        rel,
        "--max-steps",
        "100000",
        "--initial-step",
        "1e-9",
    ]);
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn the_library_refuses_a_step_budget_below_one() {
    let (_, model) = compile("tests/models/step_budget.toml");
    let p = model.default_parameters();
    let opts = SimOptions {
        max_steps: 0,
        ..SimOptions::default()
    };
    let e = simulate(&model, &p, &opts).expect_err("budget 0");
    assert!(e.to_string().contains("max_num_steps"), "{e}");
    let opts = SimOptions {
        initial_step: Some(-1.0),
        ..SimOptions::default()
    };
    let e = simulate(&model, &p, &opts).expect_err("negative initial step");
    assert!(e.to_string().contains("initial_step"), "{e}");
}
