//! Side view (x-z) of the paper's launch flown with each aero model, written to
//! `docs/components/aero-trajectory.svg`.
//!
//! Launch: McNally & McPhee (2018), section 3: ball speed 241 km/h, launch angle 20.5 deg,
//! 1620 rpm of backspin, straight at the target, ISA sea-level air, no wind. The paper's own
//! carry (257 yd) is drawn as a dashed line; its aerodynamic coefficients are not published.
//!
//! Run from the repository root: `cargo run --example aero_plot` (an optional argument overrides
//! the output path). It also prints the carry of each model, the numbers docs/components/aero.md
//! quotes next to the figure.

use std::error::Error;
use std::f64::consts::TAU;

use fairway::golf::flight::{AeroModel, Air, FlightModel, FlightResult, Launch};
use plotters::prelude::*;

/// 1 yd = 0.9144 m exactly (International Yard and Pound Agreement, 1959).
const YARD: f64 = 0.9144;
/// The paper's carry, yd.
const PAPER_CARRY_YD: f64 = 257.0;

/// A flown trajectory: label, colour, (x, z) points in m, and the flight result.
struct Curve {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    result: FlightResult,
}

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/components/aero-trajectory.svg".to_string());
    let launch = Launch::from_monitor(
        241.0 / 3.6,
        20.5f64.to_radians(),
        0.0,
        1620.0 * TAU / 60.0,
        0.0,
    );
    let colors = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
    ];
    let mut curves = Vec::new();
    for (aero, color) in AeroModel::ALL.into_iter().zip(colors) {
        let model = FlightModel::new(aero)?;
        let (result, sim) = model.trajectory(&launch, &Air::default(), &model.params(), 0.02)?;
        let x = sim.series("ball.x").ok_or("no ball.x")?;
        let z = sim.series("ball.z").ok_or("no ball.z")?;
        let label = match aero {
            AeroModel::SmitsSmith1994 => "Smits & Smith 1994",
            AeroModel::Lyu2018 => "Lyu et al. 2018",
            AeroModel::Calibrated => "calibrated (TrackMan fit)",
        };
        println!(
            "{:<26} carry {:6.1} m = {:5.1} yd, apex {:5.1} m, flight {:4.2} s, landing {:4.1} deg",
            label,
            result.carry_m,
            result.carry_yd(),
            result.apex_m,
            result.flight_time_s,
            result.landing_angle_deg
        );
        curves.push(Curve {
            label: format!("{label}: carry {:.0} yd", result.carry_yd()),
            color,
            points: x.into_iter().zip(z).collect(),
            result,
        });
    }
    draw(&out, &curves)?;
    println!("wrote {out}");
    Ok(())
}

fn draw(path: &str, curves: &[Curve]) -> Result<(), Box<dyn Error>> {
    let x_max = curves
        .iter()
        .map(|c| c.result.carry_m)
        .fold(PAPER_CARRY_YD * YARD, f64::max)
        * 1.08;
    let z_max = curves.iter().map(|c| c.result.apex_m).fold(0.0, f64::max) * 1.35;
    let root = SVGBackend::new(path, (960, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Paper's launch (241 km/h, 20.5 deg, 1620 rpm), ISA air, no wind",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..x_max, 0.0..z_max)?;
    chart
        .configure_mesh()
        .x_desc("x, along the target line [m]")
        .y_desc("height z [m]")
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let paper_x = PAPER_CARRY_YD * YARD;
    chart
        .draw_series(DashedLineSeries::new(
            [(paper_x, 0.0), (paper_x, 0.55 * z_max)],
            6,
            4,
            BLACK.stroke_width(1),
        ))?
        .label(format!(
            "paper: carry {PAPER_CARRY_YD:.0} yd ({paper_x:.1} m)"
        ))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
    for c in curves {
        let color = c.color;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().copied(),
                color.stroke_width(2),
            ))?
            .label(&c.label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2)));
        let landing = (c.result.carry_along_m, 0.0);
        chart.draw_series([Circle::new(landing, 4, color.filled())])?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()?;
    root.present()?;
    Ok(())
}
