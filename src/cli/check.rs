//! `fairway check`: the structure report.

use std::path::PathBuf;

use clap::Args;
use fairway::pipeline::reduce_file;

use super::{emit, loader, model_path, outln, Failure};

/// Arguments of `fairway check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Model file (TOML). Default: the built-in RLC circuit.
    model: Option<PathBuf>,
    /// Component type to check (default: the file's `model` key).
    #[arg(long = "model")]
    root: Option<String>,
}

/// Runs `fairway check`.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let path = model_path(&a.model);
    let (_, sys) = reduce_file(&loader(), &path, a.root.as_deref())?;
    let r = &sys.report;
    let mut out = String::new();
    outln!(out, "model `{}` ({})", sys.name, path.display());
    outln!(
        out,
        "  after flattening:      {} equations, {} variables, {} parameters",
        r.flat_equations,
        r.flat_variables,
        r.parameters
    );
    outln!(
        out,
        "  alias elimination:     {} variables removed, {} equations left",
        r.aliases,
        r.equations_after_alias
    );
    outln!(out, "  states:                {}", r.states);
    outln!(
        out,
        "  BLT blocks:            {} (largest {})",
        r.blocks.len(),
        r.largest_block
    );
    outln!(out, "  solved symbolically:   {}", r.solved);
    outln!(out, "  tearing variables:     {}", r.torn);
    outln!(
        out,
        "  to the integrator:     {} residuals ({} states, {} algebraic)",
        r.residuals,
        sys.n_states,
        r.algebraic
    );
    outln!(
        out,
        "  index:                 {} (structural index <= 1)",
        r.verdict
    );
    outln!(out, "blocks in solve order:");
    for (i, b) in r.blocks.iter().enumerate() {
        let how = if b.solved {
            "solved".to_string()
        } else if b.tearing.len() < b.unknowns.len() {
            format!("torn: {} left to the integrator", b.tearing.join(", "))
        } else {
            "residual".to_string()
        };
        outln!(
            out,
            "  {:>3}. [{how}] {} <- {}",
            i + 1,
            b.unknowns.join(", "),
            b.equations.join("; ")
        );
    }
    for w in &r.warnings {
        outln!(out, "warning: {w}");
    }
    emit(&out)
}
