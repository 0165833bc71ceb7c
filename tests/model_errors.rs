//! Every way a model file can be wrong, each with a small bad model under tests/models/: the
//! error names the file, the right line and the offending name, and the CLI exits with 1 without
//! panicking. Also the CLI's own usage errors (exit 2).

mod common;

use std::process::{Command, Output};

use common::repo_path;
use fairway::format::Loader;
use fairway::pipeline::compile_file;

/// One bad model and what its error must say.
struct Case {
    /// File under tests/models/.
    file: &'static str,
    /// The 1-based line the error must point at.
    line: usize,
    /// Text that must appear on that line of the file (checks the expected line itself).
    on_line: &'static str,
    /// Texts the message must contain (the offending name, suggestions, ...).
    says: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        file: "syntax_error.toml",
        line: 6,
        on_line: "\"1 m }",
        says: &["string"],
    },
    Case {
        file: "unknown_key.toml",
        line: 7,
        on_line: "strat",
        says: &["unknown field `strat`", "`start`"],
    },
    Case {
        file: "undefined_variable.toml",
        line: 9,
        on_line: "sped",
        says: &["unknown name `sped`", "did you mean `speed`"],
    },
    Case {
        file: "unit_typo.toml",
        line: 6,
        on_line: "rmp",
        says: &["`rmp`", "did you mean `rpm`", "`w`"],
    },
    Case {
        file: "value_unit_typo.toml",
        line: 8,
        on_line: "3 kgg",
        says: &["`kgg`", "parameter `m`", "did you mean `kg`"],
    },
    Case {
        file: "dimension_mismatch.toml",
        line: 10,
        on_line: "der(v) = -g + h",
        says: &["dimension mismatch", "der(v) = -g + h", "m/s^2"],
    },
    Case {
        file: "too_few_equations.toml",
        line: 8,
        on_line: "variables.z",
        says: &["2 equations for 3 unknowns", "z (declared at"],
    },
    Case {
        file: "too_many_equations.toml",
        line: 11,
        on_line: "y = 3*x",
        says: &["3 equations for 2 unknowns", "over-determined", "y = 3*x"],
    },
    Case {
        file: "higher_index.toml",
        line: 19,
        on_line: "x^2 + y^2 = L^2",
        // Pantelides differentiates the constraint twice: index 3.
        says: &["index above 1", "[2] `x^2 + y^2 = L^2`"],
    },
    Case {
        file: "unknown_component_type.toml",
        line: 9,
        on_line: "Resitor",
        says: &[
            "unknown component type `Resitor`",
            "did you mean `Resistor`",
        ],
    },
    Case {
        file: "bad_connection.toml",
        line: 22,
        on_line: "wall.flange",
        says: &["wall.flange", "Flange", "Pin"],
    },
    Case {
        file: "parameter_cycle.toml",
        line: 6,
        on_line: "parameters.a",
        says: &["depend on each other", "a -> b -> a"],
    },
    Case {
        file: "final_modified.toml",
        line: 13,
        on_line: "T_v = \"60 N*m\"",
        says: &[
            "parameter `split.T_v` is final",
            "final_modified.toml:9:",
            "cannot be changed",
        ],
    },
    Case {
        file: "reinit_not_state.toml",
        line: 11,
        on_line: "[[component.Ball.events]]",
        says: &["`bounce`", "`a`", "not a state"],
    },
];

fn model(file: &str) -> std::path::PathBuf {
    repo_path(&format!("tests/models/{file}"))
}

/// The engine's message for a bad model (compiling must fail).
fn api_error(file: &str) -> String {
    match compile_file(&Loader::new(), &model(file), None) {
        Ok(_) => panic!("{file} compiled, but it is a bad model"),
        Err(e) => e.to_string(),
    }
}

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run the fairway binary")
}

/// Checks that `message` names `case`'s file and line and says what it must.
fn check_message(case: &Case, message: &str) {
    let path = model(case.file);
    let text = std::fs::read_to_string(&path).expect("read the bad model");
    let line_text = text.lines().nth(case.line - 1).unwrap_or("");
    assert!(
        line_text.contains(case.on_line),
        "test setup: line {} of {} is `{line_text}`, not the one with `{}`",
        case.line,
        case.file,
        case.on_line
    );
    let place = format!("{}:{}:", case.file, case.line);
    assert!(
        message.contains(&place),
        "{}: message does not point at {place}:\n{message}",
        case.file
    );
    for s in case.says {
        assert!(
            message.contains(s),
            "{}: message does not say `{s}`:\n{message}",
            case.file
        );
    }
}

#[test]
fn errors_name_the_file_the_line_and_the_culprit() {
    for case in CASES {
        check_message(case, &api_error(case.file));
    }
}

#[test]
fn cli_reports_bad_models_with_exit_code_1_and_no_panic() {
    for case in CASES {
        let path = model(case.file);
        for cmd in ["simulate", "check"] {
            let out = fairway(&[cmd, path.to_str().expect("UTF-8 path")]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(
                out.status.code(),
                Some(1),
                "fairway {cmd} {}: stderr {stderr}",
                case.file
            );
            assert!(!stderr.contains("panicked"), "{}: {stderr}", case.file);
            assert!(stderr.starts_with("error: "), "{}: {stderr}", case.file);
            check_message(case, &stderr);
        }
    }
}

#[test]
fn missing_model_file_is_an_error_not_a_panic() {
    let out = fairway(&["simulate", "tests/models/no_such_file.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("no_such_file.toml"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A bad command-line value: exit code 2, a message naming the option or the value, no panic.
fn assert_usage_error(args: &[&str], says: &[&str]) {
    let ball = repo_path("models/reference/bouncing_ball.toml");
    let mut all = vec!["simulate", ball.to_str().expect("UTF-8 path")];
    all.extend_from_slice(args);
    let out = fairway(&all);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}: printed a result");
    for s in says {
        assert!(
            stderr.contains(s),
            "{args:?}: stderr does not say `{s}`: {stderr}"
        );
    }
}

#[test]
fn cli_usage_errors_exit_with_2() {
    assert_usage_error(&["--set", "nosuch=1"], &["no parameter `nosuch`"]);
    assert_usage_error(&["--set", "e=abc"], &["--set e", "abc"]);
    assert_usage_error(&["--set", "e"], &["NAME=VALUE"]);
    assert_usage_error(&["--set", "h0=3 kg"], &["--set h0"]);
    assert_usage_error(&["--t-end", "-1"], &["--t-end", "-1"]);
    assert_usage_error(&["--t-end=-1"], &["--t-end", "-1"]);
    assert_usage_error(&["--t-end", "3 kg"], &["--t-end"]);
    assert_usage_error(&["--solver", "foo"], &["--solver", "foo"]);
    assert_usage_error(&["--rtol", "0"], &["--rtol"]);
    assert_usage_error(&["--times", "1,abc"], &["--times"]);
}

/// `--set` of a `final` parameter (derived from others) is a bad command-line value too, for
/// `simulate` and `swing` alike: exit 2, and the message names the parameter.
#[test]
fn a_set_of_a_final_parameter_exits_with_2_and_names_it() {
    let golfer = repo_path("models/golf/golfer.toml");
    let golfer = golfer.to_str().expect("UTF-8 path");
    for (args, name) in [
        (
            vec!["simulate", golfer, "--set", "split.T_h=5"],
            "split.T_h",
        ),
        (vec!["simulate", golfer, "--set", "L_arm=0.6 m"], "L_arm"),
        (vec!["swing", "--set", "split.T_h=5"], "split.T_h"),
        (vec!["swing", "--set", "P_on_down=0.7"], "P_on_down"),
    ] {
        let out = fairway(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}: printed a result");
        assert!(
            stderr.contains(&format!("parameter `{name}`")) && stderr.contains("is final"),
            "{args:?}: {stderr}"
        );
    }
    // What the final ones are derived from can be set.
    let out = fairway(&["simulate", golfer, "--set", "T_s=110", "--t-end", "1 ms"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
