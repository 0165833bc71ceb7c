//! `fairway check`: the structure report.

use std::path::PathBuf;

use clap::Args;
use fairway::pipeline::reduce_file;

use super::{loader, model_path, Failure};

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
    println!("model `{}` ({})", sys.name, path.display());
    println!(
        "  after flattening:      {} equations, {} variables, {} parameters",
        r.flat_equations, r.flat_variables, r.parameters
    );
    println!(
        "  alias elimination:     {} variables removed, {} equations left",
        r.aliases, r.equations_after_alias
    );
    println!("  states:                {}", r.states);
    println!(
        "  BLT blocks:            {} (largest {})",
        r.blocks.len(),
        r.largest_block
    );
    println!("  solved symbolically:   {}", r.solved);
    println!("  tearing variables:     {}", r.torn);
    println!(
        "  to the integrator:     {} residuals ({} states, {} algebraic)",
        r.residuals, sys.n_states, r.algebraic
    );
    println!(
        "  index:                 {} (structural index <= 1)",
        r.verdict
    );
    println!("blocks in solve order:");
    for (i, b) in r.blocks.iter().enumerate() {
        let how = if b.solved {
            "solved".to_string()
        } else if b.tearing.len() < b.unknowns.len() {
            format!("torn: {} left to the integrator", b.tearing.join(", "))
        } else {
            "residual".to_string()
        };
        println!(
            "  {:>3}. [{how}] {} <- {}",
            i + 1,
            b.unknowns.join(", "),
            b.equations.join("; ")
        );
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
    Ok(())
}
