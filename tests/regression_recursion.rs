//! Issue 7, item 4: a component that contains itself, two that contain each other, an `extends`
//! cycle, or a 5000-deep chain of `uses`, sub-components or `extends` overflowed the stack
//! (abort, exit 134) in `fairway simulate` and `fairway check`. Each is now a named error at
//! the file and line of the declaration that closes the cycle or passes the depth limit, with
//! exit code 1.

use std::path::Path;
use std::process::{Command, Output};

use fairway::flatten::{MAX_EXTENDS_DEPTH, MAX_INSTANCE_DEPTH};
use fairway::format::MAX_USES_DEPTH;

/// How deep the generated chains go: far past every limit, and deep enough to overflow the
/// main thread's 8 MiB stack before the limits existed.
const DEEP: usize = 5000;

fn fairway(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(args)
        .output()
        .expect("run the fairway binary")
}

/// Runs `check` and `simulate` on `path`; both must fail with exit 1, no panic or abort, and a
/// message containing each of `expected`.
#[track_caller]
fn assert_named_error(path: &Path, expected: &[&str]) {
    let p = path.to_str().expect("UTF-8 path");
    for cmd in ["check", "simulate"] {
        let out = fairway(&[cmd, p]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{cmd} {p}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!stderr.contains("overflow"), "{stderr}");
        for e in expected {
            assert!(stderr.contains(e), "{cmd}: expected `{e}` in: {stderr}");
        }
    }
}

/// A component with one state, so the models would be valid but for their structure.
const DECAY: &str = "variables.x = { unit = \"1\", start = 1 }\n\
                     parameters.k = { unit = \"1/s\", value = 1 }\n\
                     equations = [\"der(x) = -k*x\"]\n";

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write model file");
    path
}

#[test]
fn a_component_that_contains_itself_is_named_with_its_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text =
        format!("model = \"A\"\n[component.A]\n{DECAY}components.inner = {{ type = \"A\" }}\n");
    let path = write(dir.path(), "self.toml", &text);
    assert_named_error(
        &path,
        &[
            "self.toml:6:12",
            "component type `A` contains itself: A -> inner (A)",
        ],
    );
}

#[test]
fn two_components_that_contain_each_other_show_the_cycle() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "model = \"A\"\n[component.A]\n{DECAY}components.b = {{ type = \"B\" }}\n\
         [component.B]\ncomponents.a = {{ type = \"A\" }}\n"
    );
    let path = write(dir.path(), "mutual.toml", &text);
    assert_named_error(&path, &["mutual.toml:8:12", "A -> b (B) -> a (A)"]);
}

#[test]
fn an_extends_cycle_shows_the_cycle() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "model = \"A\"\n[component.A]\nextends = [\"B\"]\n{DECAY}\
         [component.B]\nextends = [\"C\"]\n[component.C]\nextends = [\"A\"]\n"
    );
    let path = write(dir.path(), "ext.toml", &text);
    assert_named_error(
        &path,
        &["ext.toml:10:12", "`extends` cycle: A -> B -> C -> A"],
    );
}

#[test]
fn a_uses_cycle_shows_the_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    write(dir.path(), "b.toml", "uses = [\"a.toml\"]\n");
    let text = format!("uses = [\"b.toml\"]\nmodel = \"A\"\n[component.A]\n{DECAY}");
    let path = write(dir.path(), "a.toml", &text);
    assert_named_error(
        &path,
        &["b.toml:1:9", "`uses` cycle:", "a.toml -> ", "b.toml -> "],
    );
}

#[test]
fn a_5000_deep_uses_chain_stops_at_the_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    for i in 1..DEEP {
        let next = if i + 1 < DEEP {
            format!("uses = [\"f{}.toml\"]\n", i + 1)
        } else {
            String::new()
        };
        write(dir.path(), &format!("f{i}.toml"), &next);
    }
    let text = format!("uses = [\"f1.toml\"]\nmodel = \"A\"\n[component.A]\n{DECAY}");
    let path = write(dir.path(), "f0.toml", &text);
    let last = MAX_USES_DEPTH - 1;
    assert_named_error(
        &path,
        &[
            &format!("f{last}.toml:1:9"),
            &format!("`uses` nested more than {MAX_USES_DEPTH} files deep"),
        ],
    );
}

#[test]
fn a_5000_deep_instance_chain_stops_at_the_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut text = String::from("model = \"C0\"\n");
    for i in 0..DEEP {
        text.push_str(&format!("[component.C{i}]\n{DECAY}"));
        if i + 1 < DEEP {
            text.push_str(&format!("components.c = {{ type = \"C{}\" }}\n", i + 1));
        }
    }
    let path = write(dir.path(), "deep.toml", &text);
    assert_named_error(
        &path,
        &[&format!(
            "sub-components nested more than {MAX_INSTANCE_DEPTH} levels deep"
        )],
    );
}

#[test]
fn a_5000_deep_extends_chain_stops_at_the_limit() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut text = String::from("model = \"C0\"\n");
    for i in 0..DEEP {
        text.push_str(&format!("[component.C{i}]\n"));
        if i + 1 < DEEP {
            text.push_str(&format!("extends = [\"C{}\"]\n", i + 1));
        } else {
            text.push_str(DECAY);
        }
    }
    let path = write(dir.path(), "deep.toml", &text);
    assert_named_error(
        &path,
        &[
            &format!("`extends` nested more than {MAX_EXTENDS_DEPTH} levels deep"),
            &format!("(at `C{MAX_EXTENDS_DEPTH}`)"),
        ],
    );
}

/// Chains just inside the limits still load: the limits refuse only what would be unbounded.
#[test]
fn chains_at_the_limits_still_work() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut text = String::from("model = \"C0\"\n");
    for i in 0..=MAX_INSTANCE_DEPTH {
        text.push_str(&format!("[component.C{i}]\n{DECAY}"));
        if i < MAX_INSTANCE_DEPTH {
            text.push_str(&format!("components.c = {{ type = \"C{}\" }}\n", i + 1));
        }
    }
    let path = write(dir.path(), "ok.toml", &text);
    let out = fairway(&["check", path.to_str().expect("UTF-8 path")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!(
            "states:                {}",
            MAX_INSTANCE_DEPTH + 1
        )),
        "{stdout}"
    );
}

/// Long chains of equations (`y_i = sin(y_{i-1})`, which solving and substitution turn into
/// one expression 3000 levels deep) and of parameter values (`p_i = sin(p_{i-1})`) are not
/// bounded by a limit: substitution, differentiation, printing and compilation walk the
/// expression arena without recursion, so they compile and run.
#[test]
fn deep_chains_of_equations_and_parameters_compile_and_run() {
    const N: usize = 3000;
    let dir = tempfile::tempdir().expect("temp dir");
    let mut text = String::from("model = \"A\"\n[component.A]\n");
    text.push_str("variables.x = { unit = \"1\", start = 1 }\n");
    text.push_str("parameters.k = { unit = \"1/s\", value = 1 }\n");
    text.push_str("parameters.p0 = { unit = \"1\", value = 1 }\n");
    for i in 1..N {
        text.push_str(&format!(
            "parameters.p{i} = {{ unit = \"1\", value = \"sin(p{})\" }}\n",
            i - 1
        ));
    }
    for i in 0..N {
        text.push_str(&format!("variables.y{i} = {{ unit = \"1\" }}\n"));
    }
    let mut eqs = vec![
        format!("der(x) = -k*p{}*y{}", N - 1, N - 1),
        "y0 = x + 1".to_string(),
    ];
    eqs.extend((1..N).map(|i| format!("y{i} = sin(y{})", i - 1)));
    let quoted: Vec<String> = eqs.iter().map(|e| format!("\"{e}\"")).collect();
    text.push_str(&format!("equations = [\n{}\n]\n", quoted.join(",\n")));
    text.push_str("[simulation]\nt_end = 0.01\n");
    let path = write(dir.path(), "chain.toml", &text);
    let out = fairway(&["simulate", path.to_str().expect("UTF-8 path")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(&format!("y{} = ", N - 1)), "{stdout}");
}
