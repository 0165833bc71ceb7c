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
    /// List every unknown and equation of large blocks (by default a block of more than six
    /// equations shows its first six and a count).
    #[arg(long)]
    verbose: bool,
}

/// How many unknowns and equations of a block are listed without `--verbose`.
const BLOCK_PREVIEW: usize = 6;

/// `items` joined by `sep`, cut after [`BLOCK_PREVIEW`] entries with a count of the rest.
fn preview(items: &[String], sep: &str, all: bool) -> String {
    if all || items.len() <= BLOCK_PREVIEW {
        return items.join(sep);
    }
    format!(
        "{}{sep}... ({} more; --verbose lists them)",
        items[..BLOCK_PREVIEW].join(sep),
        items.len() - BLOCK_PREVIEW
    )
}

/// Runs `fairway check`.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let path = model_path(&a.model);
    let (_, sys) =
        reduce_file(&loader(), &path, a.root.as_deref()).map_err(super::validate::model_failure)?;
    let r = sys.report();
    let mut out = String::new();
    outln!(out, "model `{}` ({})", sys.name(), path.display());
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
        sys.n_states(),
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
            format!(
                "torn: {} left to the integrator",
                preview(&b.tearing, ", ", a.verbose)
            )
        } else {
            "residual".to_string()
        };
        outln!(
            out,
            "  {:>3}. [{how}] {} <- {}",
            i + 1,
            preview(&b.unknowns, ", ", a.verbose),
            preview(&b.equations, "; ", a.verbose)
        );
    }
    for w in &r.warnings {
        outln!(out, "warning: {w}");
    }
    emit(&out)
}
