//! The 6-DOF golfer swinging the flexible club (models/golf/club_flexible.toml) through the
//! Table-1 swing: the energy balance with the shaft's elastic energy and damping losses, the
//! physiological joint ranges of tests/golfer.rs, the shaft's deflection, the side-by-side
//! numbers with the rigid club (printed; docs/golf-model.md tabulates them) and the
//! shaft-deflection figure (into a temporary directory; `cargo run --release --example
//! shaft_figure` writes docs/figures/shaft_deflection.svg).

mod common;

use std::sync::OnceLock;

use common::{assert_joint_ranges, swing_range, swing_series as series};
use fairway::golf::swing::{self, Swing, SwingModel};

/// The Table-1 swing with the flexible club, simulated once for all tests of this file.
fn flexible_swing() -> &'static Swing {
    static SWING: OnceLock<Swing> = OnceLock::new();
    SWING.get_or_init(|| {
        common::simulate_table1(
            SwingModel::builtin_flexible(),
            "the golfer with the flexible club",
        )
    })
}

#[test]
fn joint_work_equals_the_change_of_mechanical_and_elastic_energy_plus_the_losses() {
    let s = flexible_swing();
    let m = &s.metrics;
    // W_joints = E_mech - E_mech(0) + W_loss, every term integrated by IDA next to the motion at
    // rtol 1e-8 (E_mech holds the shaft's elastic energy, W_loss integrates its damping power):
    // as for the rigid club (tests/golfer.rs), 1e-6 of the energy change is the integrator's
    // tolerance with a margin, and a missing term (the elastic energy, the losses: several J,
    // see below) would be 1e-2.
    assert!(
        m.energy_balance_error < 1e-6,
        "energy balance error {:.3e} of {:.1} J",
        m.energy_balance_error,
        m.energy_change_j
    );
    // The shaft really bends and dissipates: without the loss term the balance would be off by
    // it, far above the 1e-6 asserted.
    assert!(
        m.club_loss_j > 1e-3 * m.energy_change_j,
        "the shaft dissipates {} J",
        m.club_loss_j
    );
    let (w, e, l) = (
        series(s, "W_joints"),
        series(s, "E_mech"),
        series(s, "W_loss"),
    );
    let last = w.len() - 1;
    assert!((w[last] - (e[last] - e[0]) - l[last]).abs() < 1e-6 * m.energy_change_j);
}

#[test]
fn joint_angles_stay_in_their_physiological_ranges_from_address_to_the_lowest_point() {
    assert_joint_ranges(flexible_swing());
}

#[test]
fn the_shaft_deflection_is_finite_and_of_a_plausible_size() {
    let s = flexible_swing();
    let m = &s.metrics;
    let range = swing_range(s);
    for name in ["club.u_lead", "club.u_toe", "club.twist"] {
        let v = series(s, name);
        assert!(v.iter().all(|x| x.is_finite()), "{name} is finite");
    }
    let sh = &m.shaft;
    for (what, d, unit) in [
        ("lead", &sh.u_lead_m, "m"),
        ("toe-down", &sh.u_toe_m, "m"),
        ("twist", &sh.twist_deg, "deg"),
    ] {
        println!(
            "{what:<9} top {:+.4} down-start {:+.4} lowest {:+.4} max {:+.4} at {:.3} s min {:+.4} at {:.3} s [{unit}]",
            d.top, d.downswing_start, d.lowest, d.max, d.max_time_s, d.min, d.min_time_s
        );
    }
    // At the lowest point (the stand-in for impact) a driver shaft is bent by tens of mm: the
    // head's lead and toe-down deflection that club-fitting and motion-capture studies report
    // is a few cm ([McNally2018] ref. 6 validated its beam against such measurements), and the
    // tension of a head at 40 m/s on a 1.6 m arc (about 200 N) stiffens the shaft against more.
    // 0.1 m bounds "tens of mm"; the twist of a shaft of GJ 20 N m^2 under the few N m about
    // its axis that the head's offset CoM exerts is a few degrees: 5 deg.
    assert!(sh.u_lead_m.lowest.abs() < 0.1, "{:?}", sh.u_lead_m);
    assert!(sh.u_toe_m.lowest.abs() < 0.1, "{:?}", sh.u_toe_m);
    assert!(sh.twist_deg.lowest.abs() < 5.0, "{:?}", sh.twist_deg);
    // Over the whole swing the deflection stays inside the moderate range the beam is built
    // for: a tip deflection of half the beam's length is a tip slope of about 40 deg for a
    // cantilever (slope ~ 1.5 u/L). The Table-1 swing comes much nearer to it than a real
    // shaft does (docs/golf-model.md says where and why: the golfer's passive stops).
    let l_beam = 1.14 - 0.127;
    for name in ["club.u_lead", "club.u_toe"] {
        let v = series(s, name);
        let peak = v[range.clone()].iter().fold(0.0f64, |a, &x| a.max(x.abs()));
        assert!(peak < 0.5 * l_beam, "{name} peaks at {peak:.3} m");
    }
}

#[test]
fn the_flexible_swing_beside_the_rigid_one() {
    let flex = flexible_swing();
    let rigid_model = SwingModel::builtin().expect("golfer compiles");
    let rigid = rigid_model
        .simulate(
            &swing::table1().expect("table1"),
            1.1,
            1e-3,
            &rigid_model.params(),
        )
        .expect("rigid swing");
    let (f, r) = (&flex.metrics, &rigid.metrics);
    println!("quantity                        rigid    flexible");
    let rows = [
        (
            "top of backswing [s]",
            r.top_of_backswing_s,
            f.top_of_backswing_s,
        ),
        ("lowest point [s]", r.lowest_time_s, f.lowest_time_s),
        ("tempo", r.tempo, f.tempo),
        (
            "peak clubhead speed [m/s]",
            r.peak_speed_mps,
            f.peak_speed_mps,
        ),
        (
            "peak speed time [s]",
            r.peak_speed_time_s,
            f.peak_speed_time_s,
        ),
        (
            "speed at lowest [m/s]",
            r.lowest_speed_mps,
            f.lowest_speed_mps,
        ),
        ("lowest height [m]", r.lowest_height_m, f.lowest_height_m),
        ("energy change [J]", r.energy_change_j, f.energy_change_j),
        ("dissipated in the club [J]", r.club_loss_j, f.club_loss_j),
        (
            "integrator steps",
            rigid.result.stats.steps as f64,
            flex.result.stats.steps as f64,
        ),
        (
            "Jacobian evaluations",
            rigid.result.stats.jacobian_evals as f64,
            flex.result.stats.jacobian_evals as f64,
        ),
    ];
    for (what, a, b) in rows {
        println!("{what:<28} {a:>10.4} {b:>10.4}");
    }
    println!(
        "energy balance error         {:>10.2e} {:>10.2e}",
        r.energy_balance_error, f.energy_balance_error
    );
    let c = flex_model_sizes();
    println!("flexible golfer: {} states, {} unknowns to IDA", c.0, c.1);
    // Physical sanity of the flexible swing, the bounds of tests/golfer.rs: a golf swing with a
    // 1.5-5 tempo, the head fast through the bottom of the arc. The rigid club's deflection
    // metrics are zero by construction.
    assert!((1.5..5.0).contains(&f.tempo), "tempo {}", f.tempo);
    assert!(
        (30.0..60.0).contains(&f.peak_speed_mps),
        "{}",
        f.peak_speed_mps
    );
    assert_eq!(r.shaft.u_lead_m.max, 0.0);
    // Nothing dissipates in the rigid club: its swing's losses are all the turf's (the head
    // comes down onto it with this club, docs/golf-model.md section 13).
    let club_loss = rigid.series("club.W_loss").expect("club.W_loss");
    assert!(club_loss.iter().all(|&w| w == 0.0));
    // The turf's work at the end of the metrics' window is all it takes: the sole has left it
    // by then, and W_turf stays constant to the integrator's error (atol 1e-10 J: the BDF
    // history of the lift-off, integrated through without a restart, moves it by ~1e-11 J).
    let turf = rigid.series("W_turf").expect("W_turf");
    assert!(
        (r.club_loss_j - turf[turf.len() - 1]).abs() < 1e-9,
        "{} against {}",
        r.club_loss_j,
        turf[turf.len() - 1]
    );
}

/// States and unknowns (states + algebraic) the flexible golfer gives IDA.
fn flex_model_sizes() -> (usize, usize) {
    let m = SwingModel::builtin_flexible().expect("compiles");
    let c = m.compiled();
    (c.n_states(), c.slots().len())
}

/// The figure's drawing code (the `shaft_figure` example writes
/// docs/figures/shaft_deflection.svg; `.ci/run` checks that the committed file is current).
#[path = "../examples/shaft_figure/plot.rs"]
mod shaft_plot;

#[test]
fn shaft_deflection_figure() {
    let s = flexible_swing();
    let g = shaft_plot::ShaftSeries::of(s).unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("shaft_deflection.svg");
    shaft_plot::plot(&out, &g).expect("plot");
    let svg = std::fs::read_to_string(&out).expect("svg written");
    assert!(
        svg.contains("<svg") && svg.contains("toe down"),
        "figure has its curves"
    );
    // The plotted span is the downswing: from its start to the lowest point.
    let m = &s.metrics;
    assert!(g.t[0] >= m.downswing_start_s && *g.t.last().unwrap() <= m.lowest_time_s);
}

#[test]
fn fairway_swing_takes_the_flexible_club_file() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args(["swing", "--json", "--club"])
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/golf/club_flexible.toml"
        ))
        .output()
        .expect("run fairway");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    let m = &v["metrics"];
    // The CLI runs the same model as SwingModel::builtin_flexible: the same swing.
    let lib = &flexible_swing().metrics;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
    assert!(
        close(m["peak_speed_mps"].as_f64().unwrap(), lib.peak_speed_mps),
        "{m}"
    );
    assert!(
        m["shaft"]["u_toe_m"]["lowest"]
            .as_f64()
            .unwrap()
            .is_finite(),
        "{m}"
    );
}
