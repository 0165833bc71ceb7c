//! The grip kinematics of the Table-1 swing, drawn as the paper's Figure 3 ([McNally2018]):
//! `docs/figures/grip_kinematics.svg`, shown in docs/golf-model.md.
//!
//! Run from the repository root: `cargo run --release --example grip_figure [OUT]` (the optional
//! argument overrides the output path). `.ci/run` draws it into a temporary directory and fails if
//! it differs from the committed file, so the figure cannot drift from the model.

mod plot;

use std::error::Error;
use std::path::PathBuf;

use fairway::golf::swing::{self, SwingModel};

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args().nth(1).map_or_else(
        || PathBuf::from("docs/figures/grip_kinematics.svg"),
        PathBuf::from,
    );
    let model = SwingModel::builtin()?;
    // The swing of tests/golfer.rs: 1.1 s (past the lowest point), 1 ms records.
    let swing = model.simulate(&swing::table1()?, 1.1, 1e-3, &model.params())?;
    let series = plot::GripSeries::of(&swing)?;
    plot::plot(&out, &series)?;
    println!("wrote {}", out.display());
    Ok(())
}
