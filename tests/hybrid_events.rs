//! The semantics of discrete variables and `when` clauses (docs/model-format.md, "Events"):
//! events fire on the false -> true edge of their condition, an assignment that makes another
//! condition true fires it in the same instant (event iteration) while a cycle of assignments
//! stops with a bounded-iteration error, `pre()` is the value before the event, and an `if` on a
//! discrete value needs no root function.

mod common;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimError, SimResult};

fn compile_text(name: &str, text: &str) -> (tempfile::TempDir, CompiledModel) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    let (_, model) = compile_file(&Loader::new(), &path, None).expect("compiles");
    (dir, model)
}

fn run(model: &CompiledModel) -> Result<SimResult, SimError> {
    let opts = common::options(1.0, 1e-10, 1e-12, OutputTimes::Interval(0.1));
    simulate(model, &model.default_parameters(), &opts)
}

const CHAIN: &str = r#"
model = "Chain"

[component.Chain]
variables.x = { unit = "1", start = 0 }
variables.y = { unit = "1", start = 0 }
discrete.a = { type = "Boolean", start = false }
discrete.b = { type = "Boolean" }
discrete.n = { type = "Integer", start = 0 }
discrete.m = { type = "Integer", start = 0 }
discrete.t_b = { type = "Real", unit = "s", start = -1 }
equations = ["der(x) = 1", "der(y) = if(b, 2, 1)"]

[[component.Chain.events]]
name = "first"
when = "x > 0.5"
assign = { a = true, n = "n + 1" }

[[component.Chain.events]]
name = "second"
when = "a and not b"
assign = { b = "true", n = "n + 10", m = "pre(n) + 100", t_b = "time" }

[[component.Chain.events]]
name = "true at the start"
when = "x > -1 or b"
assign = { m = 7 }
"#;

#[test]
fn an_assignment_fires_another_event_in_the_same_instant_and_pre_is_the_value_before_it() {
    let (_dir, model) = compile_text("chain", CHAIN);
    // `x > 0.5` and `x > -1` have root functions; `a`, `b` and `not b` are discrete: none.
    assert_eq!(model.ode().expect("an ODE").n_crossing_roots(), 2);
    let r = run(&model).expect("simulates");
    let log: Vec<(&str, f64)> = r.events.iter().map(|e| (e.name.as_str(), e.t)).collect();
    assert_eq!(log.len(), 2, "{log:?}");
    assert_eq!(log[0].0, "first");
    assert_eq!(log[1].0, "second");
    assert!(
        (log[0].1 - 0.5).abs() < 1e-9 && log[1].1 == log[0].1,
        "{log:?}"
    );
    // `second` sees `first`'s n (1) as n, and the value before the event (0) as pre(n).
    assert_eq!(r.final_value("n"), Some(11.0));
    assert_eq!(r.final_value("m"), Some(100.0));
    assert_eq!(r.final_value("a"), Some(1.0));
    assert_eq!(r.final_value("b"), Some(1.0));
    assert!((r.final_value("t_b").expect("t_b") - 0.5).abs() < 1e-9);
    // The if on b: y' = 1 until 0.5 s, 2 after.
    assert!((r.final_value("y").expect("y") - 1.5).abs() < 1e-8);
}

#[test]
fn a_condition_true_at_the_start_fires_only_after_it_was_false() {
    let (_dir, model) = compile_text("chain", CHAIN);
    let r = run(&model).expect("simulates");
    assert!(r.events.iter().all(|e| e.name != "true at the start"));
    // Edge semantics: `x > 0.5` stays true after 0.5 s and fires once.
    assert_eq!(r.events.iter().filter(|e| e.name == "first").count(), 1);
}

#[test]
fn a_cycle_of_assignments_stops_with_the_bounded_iteration_error() {
    let text = r#"
model = "Cycle"

[component.Cycle]
variables.x = { unit = "1", start = 0 }
discrete.a = { type = "Boolean", start = false }
equations = ["der(x) = 1"]

[[component.Cycle.events]]
when = "x > 0.5"
assign = { a = true }

[[component.Cycle.events]]
name = "off"
when = "a"
assign = { a = false }

[[component.Cycle.events]]
name = "on"
when = "not a"
assign = { a = true }
"#;
    let (_dir, model) = compile_text("cycle", text);
    match run(&model) {
        Err(SimError::EventIteration {
            t,
            iterations,
            events,
            ..
        }) => {
            assert!((t - 0.5).abs() < 1e-9, "{t}");
            assert_eq!(iterations, 50);
            assert!(
                events == ["a"] || events == ["not a"],
                "the event that keeps firing: {events:?}"
            );
        }
        other => panic!("expected the event-iteration error, got {other:?}"),
    }
}

#[test]
fn discrete_misuse_is_a_located_error() {
    let cases = [
        (
            r#"equations = ["der(x) = if(x, 1, 0)"]"#,
            "`x` is not a Boolean discrete variable",
        ),
        (
            r#"equations = ["der(x) = pre(x)"]"#,
            "pre() of a continuous variable is only allowed in events",
        ),
        (
            "equations = [\"der(x) = 1\"]\n[[component.M.events]]\nwhen = \"x > 1\"\nassign = { x = 0 }",
            "`x` is not a discrete variable of M",
        ),
    ];
    for (body, want) in cases {
        let text = format!(
            "model = \"M\"\n[component.M]\nvariables.x = {{ unit = \"1\", start = 0 }}\ndiscrete.k = {{ type = \"Boolean\" }}\n{body}\n"
        );
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("m.toml");
        std::fs::write(&path, &text).expect("write");
        let e = compile_file(&Loader::new(), &path, None)
            .map(|_| ())
            .expect_err(want)
            .to_string();
        assert!(e.contains(want), "{e}");
        assert!(e.contains("m.toml:"), "names the file and line: {e}");
    }
}
