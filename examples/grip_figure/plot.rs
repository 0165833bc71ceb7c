//! The grip-kinematics figure (docs/figures/grip_kinematics.svg): the series it shows and the
//! drawing. Shared by the `grip_figure` example, which writes the committed file, and by
//! tests/golfer.rs, which draws it into a temporary directory.

use std::path::Path;

use fairway::golf::swing::Swing;
use plotters::prelude::*;

/// What the figure shows, from address to the clubhead's lowest point.
pub struct GripSeries {
    /// Swing progress, 0 % at address to 100 % at the lowest point; one entry per record.
    pub progress: Vec<f64>,
    /// Grip position `[x, y, z]` (m), each the length of `progress`.
    pub pos: [Vec<f64>; 3],
    /// Grip Y-X-Z Euler angles `[alpha, beta, gamma]` (deg), each the length of `progress`.
    pub ang: [Vec<f64>; 3],
}

impl GripSeries {
    /// Extracts the series from a simulated swing; the error names a grip variable the swing
    /// did not record.
    pub fn of(s: &Swing) -> Result<Self, String> {
        let t = &s.result.times;
        let n = t.partition_point(|&x| x <= s.metrics.lowest_time_s);
        let t_end = s.metrics.lowest_time_s;
        let get = |name: &str| -> Result<Vec<f64>, String> {
            let v = s
                .series(name)
                .ok_or_else(|| format!("no variable `{name}`"))?;
            Ok(v[..n].to_vec())
        };
        let deg = |name: &str| -> Result<Vec<f64>, String> {
            Ok(get(name)?.into_iter().map(f64::to_degrees).collect())
        };
        Ok(Self {
            progress: t[..n].iter().map(|x| 100.0 * x / t_end).collect(),
            pos: [
                get("grip_pos.r_x")?,
                get("grip_pos.r_y")?,
                get("grip_pos.r_z")?,
            ],
            ang: [
                deg("grip_euler.alpha")?,
                deg("grip_euler.beta")?,
                deg("grip_euler.gamma")?,
            ],
        })
    }
}

/// Two panels as the paper's Figure 3 ([McNally2018]): (a) grip position, (b) grip Y-X-Z Euler
/// angles, against swing progress from address (0 %) to the clubhead's lowest point (100 %).
pub fn plot(out: &Path, g: &GripSeries) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(out, (1000, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(500);
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
    ];
    let panels = [
        (
            &left,
            &g.pos,
            "(a) grip position",
            "position [m]",
            [
                "grip x (to target)",
                "grip y (away from ball)",
                "grip z (up)",
            ],
        ),
        (
            &right,
            &g.ang,
            "(b) grip orientation, Y-X-Z Euler",
            "angle [deg]",
            [
                "alpha (about Y)",
                "beta (about new X)",
                "gamma (about newest Z)",
            ],
        ),
    ];
    for (area, series, title, ylabel, labels) in panels {
        let (lo, hi) = series
            .iter()
            .flatten()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let pad = 0.05 * (hi - lo).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..100.0, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("swing progress, address -> lowest clubhead point [%]")
            .y_desc(ylabel)
            .draw()?;
        for ((v, label), color) in series.iter().zip(labels).zip(colors) {
            chart
                .draw_series(LineSeries::new(
                    g.progress.iter().cloned().zip(v.iter().cloned()),
                    color.stroke_width(2),
                ))?
                .label(label)
                .legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 18, py)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()?;
    }
    root.present()?;
    Ok(())
}
