//! The convergence of the swing optimizer (docs/figures/optimization_convergence.svg, shown in
//! docs/optimization.md): the best legal carry found against the drives spent, (a) for each
//! global algorithm on the fast problem (rigid club, momentum impact; several seeds each), (b)
//! for each start of the default runs (flexible club, volumetric impact) beside the carry of the
//! Table-1 swing in the same model.
//!
//! The curves are read from the `--json` reports of `scripts/optimization-study` in
//! docs/optimization/runs/; the Table-1 carry is driven here. Run from the repository root:
//! `cargo run --release --example optimization_figure [OUT]`. `.ci/run` draws it into a
//! temporary directory and fails if it differs from the committed file.

use std::error::Error;
use std::path::{Path, PathBuf};

use fairway::golf::drive::{DriveOptions, Driver, ImpactKind};
use fairway::golf::flight::{AeroModel, FlightModel};
use fairway::golf::swing::{self, SwingModel, CLUB_FLEXIBLE};
use plotters::prelude::*;
use serde_json::Value;

/// One curve: best legal carry (yd) after each drive, None before the first legal one.
struct Curve {
    label: String,
    group: usize,
    best: Vec<Option<f64>>,
}

fn curve(label: String, group: usize, best_after: &Value) -> Curve {
    let best = best_after
        .as_array()
        .map(|a| {
            a.iter()
                .map(|v| v.as_f64().filter(|s| *s < 0.0).map(|s| -s))
                .collect()
        })
        .unwrap_or_default();
    Curve { label, group, best }
}

fn reports(dir: &Path, prefix: &str) -> Result<Vec<(String, Value)>, Box<dyn Error>> {
    let mut names: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "json")
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(prefix))
        })
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|p| {
            let stem = p
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string();
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&p)?)?;
            Ok((stem, v))
        })
        .collect()
}

const GLOBALS: [&str; 4] = ["crs2", "esch", "isres", "direct-l"];

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args().nth(1).map_or_else(
        || PathBuf::from("docs/figures/optimization_convergence.svg"),
        PathBuf::from,
    );
    let dir = Path::new("docs/optimization/runs");
    // (a): the global passes alone, `fast-<global>-s<seed>`.
    let mut fast = Vec::new();
    for (name, v) in reports(dir, "fast-")? {
        let Some(alg) = name
            .strip_prefix("fast-")
            .and_then(|n| n.rsplit_once("-s"))
            .map(|(a, _)| a)
        else {
            continue;
        };
        if let Some(group) = GLOBALS.iter().position(|g| *g == alg) {
            fast.push(curve(alg.to_string(), group, &v["starts"][0]["best_after"]));
        }
    }
    // (b): every start of the default runs.
    let mut default = Vec::new();
    for (k, (name, v)) in reports(dir, "default-")?.into_iter().enumerate() {
        for s in v["starts"].as_array().into_iter().flatten() {
            default.push(curve(
                format!("{name}, start {}", s["start"]),
                k,
                &s["best_after"],
            ));
        }
    }
    let model = SwingModel::new(None, Some(Path::new(CLUB_FLEXIBLE)))?;
    let driver = Driver::new(model, FlightModel::new(AeroModel::Calibrated)?)
        .with_volumetric_club(Some(Path::new(CLUB_FLEXIBLE)));
    let opts = DriveOptions {
        impact: ImpactKind::Volumetric,
        ..DriveOptions::default()
    };
    let d = driver.drive(&swing::table1()?, &driver.swing_model().params(), &opts)?;
    let table1 = d
        .winner()
        .filter(|_| d.discarded.is_none())
        .and_then(|c| c.shot.as_ref())
        .map(|s| s.carry_m / 0.9144);
    plot(&out, &fast, &default, table1)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn plot(
    out: &Path,
    fast: &[Curve],
    default: &[Curve],
    table1: Option<f64>,
) -> Result<(), Box<dyn Error>> {
    let root = SVGBackend::new(out, (1000, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(500);
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
    ];
    let panels = [
        (&left, fast, "(a) fast problem: global pass alone", true),
        (&right, default, "(b) default problem: each start", false),
    ];
    for (area, curves, title, by_algorithm) in panels {
        let n = curves
            .iter()
            .map(|c| c.best.len())
            .max()
            .unwrap_or(1)
            .max(1);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..n as f64, 100.0..250.0)?;
        chart
            .configure_mesh()
            .x_desc("drives of the run (start)")
            .y_desc("best legal carry [yd]")
            .draw()?;
        let mut labelled = [false; 8];
        for c in curves {
            let color = colors[c.group % colors.len()];
            let points: Vec<(f64, f64)> = c
                .best
                .iter()
                .enumerate()
                .filter_map(|(k, b)| b.map(|v| ((k + 1) as f64, v.max(100.0))))
                .collect();
            let series = chart.draw_series(LineSeries::new(points, color.stroke_width(2)))?;
            let first = !labelled[c.group % labelled.len()];
            if first {
                labelled[c.group % labelled.len()] = true;
                let label = if by_algorithm {
                    c.label.clone()
                } else {
                    c.label.split(',').next().unwrap_or("").to_string()
                };
                series.label(label).legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 18, py)], color.stroke_width(2))
                });
            }
        }
        if let (false, Some(t)) = (by_algorithm, table1) {
            chart
                .draw_series(LineSeries::new(
                    [(0.0, t), (n as f64, t)],
                    BLACK.stroke_width(1),
                ))?
                .label(format!("Table-1 swing, {t:.1} yd"))
                .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 18, py)], BLACK));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
