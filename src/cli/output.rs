//! Writing results: CSV trajectories and JSON summaries. Files are written atomically (a
//! temporary file in the same directory, then renamed), so a failed run never leaves half a
//! result over a good one.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use fairway::sim::{CompiledModel, SimResult};
use serde_json::{json, Value};

/// Writes `contents` to `path` atomically.
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().context("output path has no file name")?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write()
        .inspect_err(|_| {
            let _ = std::fs::remove_file(&tmp);
        })
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The trajectory as CSV: header `time,<names>`, one row per recorded time.
pub fn csv(result: &SimResult) -> String {
    let mut s = String::with_capacity(result.rows.len() * (result.names.len() + 1) * 12);
    s.push_str("time");
    for n in &result.names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (t, row) in result.times.iter().zip(&result.rows) {
        s.push_str(&format!("{t}"));
        for v in row {
            s.push_str(&format!(",{v}"));
        }
        s.push('\n');
    }
    s
}

/// A machine-readable summary: final values, events, integrator statistics.
pub fn summary(model: &CompiledModel, result: &SimResult) -> Value {
    let finals: serde_json::Map<String, Value> = result
        .names
        .iter()
        .zip(result.rows.last().into_iter().flatten())
        .map(|(n, &v)| (n.clone(), json!(v)))
        .collect();
    let s = &result.stats;
    json!({
        "model": model.name(),
        "solver": result.solver,
        "t_final": result.times.last(),
        "stopped_by": result.stopped_by,
        "final": finals,
        "events": result.events.iter().map(|e| json!({"t": e.t, "name": e.name})).collect::<Vec<_>>(),
        "stats": {
            "steps": s.steps,
            "residual_evals": s.residual_evals,
            "jacobian_evals": s.jacobian_evals,
            "nonlinear_iterations": s.nonlinear_iterations,
            "error_test_failures": s.error_test_failures,
            "nonlinear_failures": s.nonlinear_failures,
            "root_evals": s.root_evals,
            "last_order": s.last_order,
            "last_step": s.last_step,
        },
        "structure": {
            "states": model.n_states(),
            "unknowns": model.report().residuals,
            "verdict": model.report().verdict.to_string(),
        },
    })
}
