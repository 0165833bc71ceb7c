//! Runs the model examples of `docs/model-format.md` and `docs/conventions.md` through the
//! `fairway` binary, so the documentation cannot drift from the engine.
//!
//! Every ```` ```toml ```` block of those files is read. Its first line says what it is (the
//! convention is documented in `docs/model-format.md`, section "About the examples"):
//!
//! - `# file: NAME.toml`: a file that examples use (a library); written, not run on its own.
//! - `# example: NAME`: a complete model, written as `NAME.toml` and run with
//!   `fairway simulate NAME.toml --json`. Further comment lines directly below say what must
//!   happen:
//!   - `# args: ...` extra command-line arguments (split at whitespace);
//!   - `# expect: VAR = VALUE +- TOL`: the final value of `VAR`;
//!   - `# expect-event: NAME at T +- TOL`: an event `NAME` happened at `T`;
//!   - `# check: TEXT`: the report of `fairway check NAME.toml` contains `TEXT`;
//!   - `# error: TEXT`: the run fails with exit code 1 and its message contains `TEXT` (may
//!     be repeated: every `TEXT` must appear).
//! - anything else is a fragment: it must still be valid TOML.
//!
//! All files of one document are written to one temporary directory before any example runs,
//! so examples may `uses` each other's libraries; the repository's `models/library/` is copied
//! there too. Every failure is collected and reported at
//! once, with the line of the block in the document.

use std::path::Path;
use std::process::Command;

/// A fenced TOML block: its text and the document line of its first line.
struct Block {
    line: usize,
    text: String,
}

/// The ```` ```toml ```` blocks of a Markdown text.
fn toml_blocks(md: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut current: Option<Block> = None;
    for (i, line) in md.lines().enumerate() {
        let fence = line.trim_start();
        match &mut current {
            None if fence.starts_with("```toml") => {
                current = Some(Block {
                    line: i + 2,
                    text: String::new(),
                });
            }
            Some(_) if fence.starts_with("```") => blocks.extend(current.take()),
            Some(b) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            None => {}
        }
    }
    assert!(current.is_none(), "unclosed ```toml block");
    blocks
}

/// What an example must do.
#[derive(Default)]
struct Expectations {
    args: Vec<String>,
    finals: Vec<(String, f64, f64)>,
    events: Vec<(String, f64, f64)>,
    errors: Vec<String>,
    check: Vec<String>,
}

/// What a block is.
enum Kind {
    File(String),
    Example(String, Expectations),
    Fragment,
}

/// `VALUE +- TOL`.
fn value_and_tolerance(text: &str) -> Result<(f64, f64), String> {
    let (v, tol) = text
        .split_once("+-")
        .ok_or_else(|| format!("`{text}`: expected `VALUE +- TOL`"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|e| format!("`{}`: {e}", s.trim()))
    };
    Ok((parse(v)?, parse(tol)?))
}

fn classify(block: &Block) -> Result<Kind, String> {
    let mut lines = block.text.lines();
    let first = lines.next().unwrap_or("");
    if let Some(name) = first.strip_prefix("# file:") {
        return Ok(Kind::File(name.trim().to_string()));
    }
    let Some(name) = first.strip_prefix("# example:") else {
        return Ok(Kind::Fragment);
    };
    let mut e = Expectations::default();
    for line in lines.take_while(|l| l.starts_with('#')) {
        let line = line.trim_start_matches('#').trim();
        if let Some(a) = line.strip_prefix("args:") {
            e.args = a.split_whitespace().map(str::to_string).collect();
        } else if let Some(x) = line.strip_prefix("expect:") {
            let (var, rest) = x
                .split_once('=')
                .ok_or_else(|| format!("`{line}`: expected `expect: VAR = VALUE +- TOL`"))?;
            let (v, tol) = value_and_tolerance(rest)?;
            e.finals.push((var.trim().to_string(), v, tol));
        } else if let Some(x) = line.strip_prefix("expect-event:") {
            let (ev, rest) = x
                .rsplit_once(" at ")
                .ok_or_else(|| format!("`{line}`: expected `expect-event: NAME at T +- TOL`"))?;
            let (t, tol) = value_and_tolerance(rest)?;
            e.events.push((ev.trim().to_string(), t, tol));
        } else if let Some(x) = line.strip_prefix("check:") {
            e.check.push(x.trim().to_string());
        } else if let Some(x) = line.strip_prefix("error:") {
            e.errors.push(x.trim().to_string());
        }
    }
    if e.errors.is_empty() && e.finals.is_empty() && e.events.is_empty() {
        return Err(
            "an example must state what it computes (`# expect:`, `# expect-event:`) \
                    or the error it shows (`# error:`)"
                .into(),
        );
    }
    Ok(Kind::Example(name.trim().to_string(), e))
}

/// Runs one example in `dir`; returns what went wrong, if anything.
fn run_example(dir: &Path, name: &str, e: &Expectations) -> Result<(), String> {
    if !e.check.is_empty() {
        let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
            .current_dir(dir)
            .arg("check")
            .arg(format!("{name}.toml"))
            .output()
            .map_err(|err| format!("cannot run fairway: {err}"))?;
        let report = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(format!(
                "fairway check failed: {}",
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        if let Some(want) = e.check.iter().find(|w| !report.contains(w.as_str())) {
            return Err(format!(
                "the check report does not contain `{want}`:\n{report}"
            ));
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_fairway"))
        .current_dir(dir)
        .arg("simulate")
        .arg(format!("{name}.toml"))
        .arg("--json")
        .args(&e.args)
        .output()
        .map_err(|err| format!("cannot run fairway: {err}"))?;
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !e.errors.is_empty() {
        if out.status.code() != Some(1) {
            return Err(format!(
                "expected failure (exit code 1), got {:?}; stderr: {stderr}",
                out.status.code()
            ));
        }
        if let Some(want) = e.errors.iter().find(|w| !stderr.contains(w.as_str())) {
            return Err(format!(
                "the error message does not contain `{want}`:\n{stderr}"
            ));
        }
        return Ok(());
    }
    if !out.status.success() {
        return Err(format!("simulation failed: {stderr}"));
    }
    let json: serde_json::Value = serde_json::from_slice(&out.stdout)
        .map_err(|err| format!("the --json output does not parse: {err}"))?;
    let mut problems = Vec::new();
    for (var, want, tol) in &e.finals {
        match json["final"][var.as_str()].as_f64() {
            Some(got) if (got - want).abs() <= *tol => {}
            Some(got) => problems.push(format!(
                "final {var} = {got}, documented {want} +- {tol} (off by {:e})",
                (got - want).abs()
            )),
            None => problems.push(format!("no final value of `{var}`")),
        }
    }
    let events = json["events"].as_array().cloned().unwrap_or_default();
    for (ev, t, tol) in &e.events {
        let hit = events.iter().any(|x| {
            x["name"].as_str() == Some(ev.as_str())
                && x["t"].as_f64().is_some_and(|tx| (tx - t).abs() <= *tol)
        });
        if !hit {
            problems.push(format!(
                "no event `{ev}` at {t} +- {tol}; events: {}",
                serde_json::to_string(&events).unwrap_or_default()
            ));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("\n    "))
    }
}

/// Copies `models/library/*.toml` to `dir/models/library/`, so examples can use the real
/// component libraries (`uses = ["models/library/electrical.toml"]`) as they would from the
/// repository root.
fn copy_libraries(dir: &Path) {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/library");
    let to = dir.join("models/library");
    std::fs::create_dir_all(&to).expect("create models/library");
    for entry in std::fs::read_dir(&from).expect("read models/library") {
        let path = entry.expect("a directory entry").path();
        if let Some(name) = path
            .file_name()
            .filter(|_| path.extension() == Some("toml".as_ref()))
        {
            std::fs::copy(&path, to.join(name)).expect("copy a library file");
        }
    }
}

/// Writes every file and example of `doc` to a temporary directory, runs the examples and
/// returns the number that ran.
fn check_document(doc: &str) -> usize {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(doc);
    let md = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{doc}: {e}"));
    let dir = tempfile::tempdir().expect("a temporary directory");
    copy_libraries(dir.path());
    let mut failures = Vec::new();
    let mut examples = Vec::new();
    let mut written: Vec<String> = Vec::new();
    for block in toml_blocks(&md) {
        if let Err(e) = toml::from_str::<toml::Table>(&block.text) {
            failures.push(format!("{doc}:{}: not valid TOML: {e}", block.line));
            continue;
        }
        let (file, kind) = match classify(&block) {
            Ok(Kind::Fragment) => continue,
            Ok(Kind::File(f)) => (f, None),
            Ok(Kind::Example(name, e)) => (format!("{name}.toml"), Some((name, e))),
            Err(e) => {
                failures.push(format!("{doc}:{}: {e}", block.line));
                continue;
            }
        };
        if written.contains(&file) {
            failures.push(format!("{doc}:{}: `{file}` is defined twice", block.line));
            continue;
        }
        std::fs::write(dir.path().join(&file), &block.text).expect("write an example file");
        written.push(file);
        if let Some((name, e)) = kind {
            examples.push((block.line, name, e));
        }
    }
    for (line, name, e) in &examples {
        if let Err(msg) = run_example(dir.path(), name, e) {
            failures.push(format!("{doc}:{line}: example `{name}`:\n    {msg}"));
        }
    }
    assert!(
        failures.is_empty(),
        "{} problem(s) with the examples of {doc}:\n{}",
        failures.len(),
        failures.join("\n")
    );
    examples.len()
}

#[test]
fn model_format_examples_run_as_documented() {
    let n = check_document("docs/model-format.md");
    // The reference walks through a dozen examples; losing them silently would defeat the test.
    assert!(n >= 10, "only {n} examples found in docs/model-format.md");
}

#[test]
fn conventions_examples_run_as_documented() {
    let n = check_document("docs/conventions.md");
    assert!(n >= 1, "no examples found in docs/conventions.md");
}

#[test]
fn block_extraction_and_markers() {
    let md = "text\n```toml\n# example: a\n# args: --t-end 2\n# expect: x = 1 +- 0.5\nx = 1\n```\n\
              ```toml\n# file: lib.toml\n```\n```sh\nnot toml\n```\n```toml\nk = 2\n```\n";
    let blocks = toml_blocks(md);
    assert_eq!(blocks.len(), 3);
    assert_eq!(blocks[0].line, 3);
    match classify(&blocks[0]) {
        Ok(Kind::Example(name, e)) => {
            assert_eq!(name, "a");
            assert_eq!(e.args, ["--t-end", "2"]);
            assert_eq!(e.finals, [("x".to_string(), 1.0, 0.5)]);
        }
        _ => panic!("the first block is an example"),
    }
    assert!(matches!(classify(&blocks[1]), Ok(Kind::File(f)) if f == "lib.toml"));
    assert!(matches!(classify(&blocks[2]), Ok(Kind::Fragment)));
    // An example that checks nothing is refused.
    let bare = Block {
        line: 1,
        text: "# example: b\nx = 1\n".into(),
    };
    assert!(classify(&bare).is_err());
}
