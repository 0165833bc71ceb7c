//! The drive (golf::drive, `fairway drive`): the Table-1 swing end to end with the momentum
//! impact and both clubs, the discard rules it meets, the convergence of the best carry in the
//! number of candidates, and the CLI's JSON keys (docs/golf-model.md, "The drive").

use std::path::Path;

use fairway::golf::drive::volumetric::{Strike, GAP_M};
use fairway::golf::drive::{
    Discard, Drive, DriveOptions, Driver, ImpactKind, ImpactModel, BALL_MASS_KG, BALL_RADIUS_M,
    GROUND_TOLERANCE_M, MAX_SPIN_AXIS_DEG, RESTITUTION, SWING_DT, SWING_T_END,
};
use fairway::golf::swing::{table1, SwingFile, SwingModel, CLUB_FLEXIBLE, CLUB_RIGID};
use fairway::golf::{AeroModel, FlightModel};
use fairway::pipeline::{builtin_loader, compile_file_with, CompileOptions, RLC};
use fairway::sim::{simulate_from, OptionsError, SimError, SimOptions, SimResult};

fn drive_file(driver: &Driver, file: &SwingFile, candidates: usize, impact: ImpactKind) -> Drive {
    let opts = DriveOptions {
        candidates,
        impact,
        ..DriveOptions::default()
    };
    let p = driver.swing_model().params();
    driver.drive(file, &p, &opts).unwrap()
}

fn drive(model: SwingModel, candidates: usize) -> Drive {
    let driver = Driver::new(model, FlightModel::new(AeroModel::Calibrated).unwrap());
    drive_file(
        &driver,
        &table1().unwrap(),
        candidates,
        ImpactKind::Momentum,
    )
}

#[test]
fn volumetric_and_momentum_ball_speeds_agree_within_a_few_percent() {
    let club = Path::new(CLUB_RIGID);
    let driver = Driver::new(
        SwingModel::new(None, Some(club)).unwrap(),
        FlightModel::new(AeroModel::Calibrated).unwrap(),
    )
    .with_volumetric(ImpactModel::new(Some(club)).unwrap());
    let file = table1().unwrap();
    let m = drive_file(&driver, &file, 8, ImpactKind::Momentum);
    let v = drive_file(&driver, &file, 8, ImpactKind::Volumetric);
    let mut compared = 0;
    for (a, b) in m.candidates.iter().zip(&v.candidates) {
        assert_eq!(a.impact_time_s, b.impact_time_s);
        // A glancing candidate (the face moving across the ball, early in this swing's window)
        // may leave no shot in one model: only strikes both models make are compared.
        let (Some(sa), Some(sb)) = (a.shot.as_ref(), b.shot.as_ref()) else {
            continue;
        };
        if sa.smash_factor < 1.0 {
            continue;
        }
        compared += 1;
        let rel = sb.ball_speed_mps / sa.ball_speed_mps - 1.0;
        // The momentum model strikes with the free 204 g head; in the volumetric run the head
        // stays on the rigid shaft held by the golfer's arm through the 0.5 ms contact, so the
        // effective mass at the face is larger and the ball leaves faster (measured +3.8 to
        // +5.6 %); the two share e = 0.83 (the contact's damping is chosen for it) and the
        // friction. 0 < rel < 7 % bounds that coupling, not a tuning.
        assert!(
            rel > 0.0 && rel < 0.07,
            "ball speed {} vs {}",
            sb.ball_speed_mps,
            sa.ball_speed_mps
        );
        // The impulse has no duration; the volumetric contact has its contact time and peak
        // force, which follow the contact's design point (docs/components/contact.md: 0.467 ms
        // and 14.03 kN on the free 204 g head at 45 m/s) scaled to this candidate's normal
        // approach speed v_n: with V ≈ π R δ² the energy balance gives δ_max ∝ v_n^(2/3), so
        // F ∝ m*^(2/3) v_n^(4/3) and t ∝ m*^(1/3) v_n^(-1/3) (m* the reduced mass).
        assert!(sa.contact_time_s.is_none() && sa.peak_force_n.is_none());
        let (t_c, f_peak) = (sb.contact_time_s.unwrap(), sb.peak_force_n.unwrap());
        let v_n = sb.clubhead_speed_mps
            * dot(
                unit(sb.club_path_deg, sb.attack_angle_deg),
                unit(sb.face_angle_deg, sb.dynamic_loft_deg),
            );
        let t_ratio = t_c / (4.67e-4 * (45.0 / v_n).cbrt());
        let f_ratio = f_peak / (1.403e4 * (v_n / 45.0).powf(4.0 / 3.0));
        // Upper bounds: a head held on the shaft is heavier at the face than the free head, at
        // most infinitely heavy, which raises m* from 37.5 g to the ball's 45.9 g (+22 %): the
        // time by up to 7 % and the force by up to 15 %. Lower bounds, and 5 % on top of each:
        // the cap volume's departure from π R δ² (its factor 1 − δ/3R changes by 5 % between
        // 4 and 6.8 mm of compression) and the damping's speed dependence between these
        // 20-41 m/s and 45 m/s. Measured on the 16 candidates: time 0.97-1.01, force 1.03-1.09.
        assert!(
            (0.95..1.12).contains(&t_ratio),
            "contact {t_c} s at v_n {v_n} m/s"
        );
        assert!(
            (0.95..1.20).contains(&f_ratio),
            "peak {f_peak} N at v_n {v_n} m/s"
        );
    }
    assert!(compared >= 2, "only {compared} candidates struck the ball");
}

/// The unit vector of azimuth `az` (deg, positive to the right, −y) and elevation `el` (deg).
fn unit(az: f64, el: f64) -> [f64; 3] {
    let (az, el) = (az.to_radians(), el.to_radians());
    [el.cos() * az.cos(), -el.cos() * az.sin(), el.sin()]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn an_early_arm_closes_the_face_and_breaks_the_sidespin_rule() {
    // A_on_down at its lower bound (0.7 s instead of 0.888 s): the arm's downswing generator
    // turns the face closed by about 85 deg before the ball, a hook far past the 15 deg limit.
    let driver = Driver::new(
        SwingModel::builtin().unwrap(),
        FlightModel::new(AeroModel::Calibrated).unwrap(),
    );
    let file = SwingFile::read(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/models/drive_early_arm.toml"
    )))
    .unwrap();
    let d = drive_file(&driver, &file, 8, ImpactKind::Momentum);
    let hooked = d.candidates.iter().filter(|c| {
        c.broken
            .iter()
            .any(|r| matches!(r, Discard::Sidespin { spin_axis_deg } if *spin_axis_deg < -15.0))
    });
    assert!(hooked.count() > 0, "{:?}", d.candidates);
}

#[test]
fn start_override_names_an_unknown_slot() {
    let (_, model) = compile_file_with(
        &builtin_loader(),
        Path::new(RLC.path),
        &CompileOptions::default(),
    )
    .unwrap();
    let p = model.default_parameters();
    let start = vec![("no_such_state".to_string(), 1.0)];
    match simulate_from(&model, &p, &start, &SimOptions::default()) {
        Err(SimError::Options(OptionsError::UnknownStart { name, .. })) => {
            assert_eq!(name, "no_such_state")
        }
        other => panic!("expected UnknownStart, got {other:?}"),
    }
    // A real slot takes the value: the run starts from it.
    let slot = model.slots().as_slice()[0].clone();
    let opts = SimOptions {
        t_end: 1e-9,
        ..SimOptions::default()
    };
    let res = simulate_from(&model, &p, &[(slot.clone(), 0.25)], &opts).unwrap();
    let j = res.column(&slot).unwrap();
    assert_eq!(res.rows[0][j], 0.25);
}

#[test]
fn table1_rigid_club_strikes_the_ground_in_the_downswing_and_still_has_a_best_shot() {
    // The golfer is calibrated with the flexible club (docs/golf-model.md section 10); with the
    // rigid one the Table-1 downswing comes down onto the turf before the ball (a fat shot), so
    // every candidate after the strike breaks the ground rule in the downswing, by more than
    // five times its 1 mm (measured 8.5 mm at 0.925 s, docs/golf-model.md section 13).
    let d = drive(SwingModel::builtin().unwrap(), 16);
    let top = d.swing.metrics.top_of_backswing_s;
    let lowest = d.swing.metrics.lowest_time_s;
    assert_eq!(d.candidates.len(), 16);
    let mut late = 0;
    for c in d
        .candidates
        .iter()
        .filter(|c| c.impact_time_s > lowest && c.shot.is_some())
    {
        late += 1;
        let ground = c.broken.iter().find_map(|r| match r {
            Discard::GroundContact { depth_m, time_s } => Some((*depth_m, *time_s)),
            _ => None,
        });
        let (depth, time) = ground.unwrap_or_else(|| panic!("no ground contact: {c:?}"));
        assert!(
            time > top && depth > 5.0 * GROUND_TOLERANCE_M,
            "{depth} m at {time} s"
        );
    }
    assert!(late > 0, "no candidate after the lowest point");
    assert!(matches!(d.discarded, Some(Discard::GroundContact { .. })));
    let best = d.winner().unwrap();
    let s = best.shot.as_ref().unwrap();
    for c in d.candidates.iter().filter_map(|c| c.shot.as_ref()) {
        assert!(c.carry_m <= s.carry_m);
    }
    // Momentum impact: the ball leaves at most (1 + e)/(1 + m_ball/m_head) times the face
    // centre's normal speed for a head whose effective mass at the face is at most its mass
    // (204 g), so the smash factor cannot exceed that bound; and it must exceed 1 (e = 0.83 and a
    // head four times heavier than the ball).
    let bound = (1.0 + RESTITUTION) / (1.0 + BALL_MASS_KG / 0.204);
    assert!(
        s.smash_factor > 1.0 && s.smash_factor < bound,
        "{}",
        s.smash_factor
    );
    // The ball is teed inside the window and launched upward.
    assert!((0.0..=0.1016).contains(&best.tee_height_m));
    assert!(s.launch_angle_deg > 0.0 && s.carry_m > 0.0);
}

#[test]
fn table1_flexible_drive_survives_every_rule() {
    // The default drive (docs/golf-model.md, section 13): the golfer, calibrated with the
    // flexible club under the drive's rules (section 10), swings the paper's Table-1 timings,
    // strikes a teed ball and keeps a shot that breaks no rule: its sole rests on the turf at
    // address and never comes back down onto it before the ball, and the face meets the ball
    // near square to the path (measured with this momentum impact: the late candidates legal,
    // the earlier ones slicing past 15 deg while the face is still closing).
    let d = drive(SwingModel::builtin_flexible().unwrap(), 16);
    assert_eq!(d.candidates.len(), 16);
    assert_eq!(d.discarded, None, "{:?}", d.candidates);
    let best = d.winner().unwrap();
    assert!(best.broken.is_empty(), "{best:?}");
    let s = best.shot.as_ref().unwrap();
    assert!(s.spin_axis_deg.abs() <= MAX_SPIN_AXIS_DEG, "{s:?}");
    assert!((0.0..=0.1016).contains(&best.tee_height_m));
    assert!(s.launch_angle_deg > 0.0 && s.carry_m > 0.0);
    // No candidate strikes the ground, and the winner is the longest legal carry.
    for c in &d.candidates {
        assert!(
            !c.broken
                .iter()
                .any(|r| matches!(r, Discard::GroundContact { .. })),
            "{c:?}"
        );
        if c.discarded.is_none() {
            assert!(c.shot.as_ref().unwrap().carry_m <= s.carry_m);
        }
    }
}

#[test]
fn best_carry_converges_in_the_number_of_candidates() {
    // The default drive (flexible club; momentum impact, the same candidates): the longest
    // legal carry is a maximum over the window's candidates, sampled more finely as N grows.
    // N = 16 (the default) is within 0.5 yd of N = 64 (measured 0.06 yd) and N = 4 within 1 yd
    // (measured 0.26 yd; docs/golf-model.md, "The drive").
    let model = SwingModel::builtin_flexible().unwrap();
    let driver = Driver::new(model, FlightModel::new(AeroModel::Calibrated).unwrap());
    let file = table1().unwrap();
    let carry = |n| {
        let d = drive_file(&driver, &file, n, ImpactKind::Momentum);
        assert_eq!(d.discarded, None, "N = {n}");
        d.winner().unwrap().shot.as_ref().unwrap().carry_m / 0.9144
    };
    let (c4, c16, c64) = (carry(4), carry(16), carry(64));
    assert!((c64 - c16).abs() < 0.5, "{c16} vs {c64}");
    assert!((c64 - c4).abs() < 1.0, "{c4} vs {c64}");
}

#[test]
fn cli_json_has_the_keys_with_units() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args([
            "drive",
            "--club",
            "models/golf/club_rigid.toml",
            "--candidates",
            "4",
            "--json",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "impact_time_s",
        "clubhead_speed_kmh",
        "ball_speed_kmh",
        "smash_factor",
        "launch_angle_deg",
        "launch_direction_deg",
        "spin_rpm",
        "spin_axis_deg",
        "attack_angle_deg",
        "club_path_deg",
        "dynamic_loft_deg",
        "face_angle_deg",
        "carry_yd",
        "carry_m",
        "lateral_m",
        "tee_height_mm",
        "contact_time_ms",
        "peak_force_n",
    ] {
        assert!(v[key].is_f64(), "key {key}: {}", v[key]);
    }
    assert!(v["discarded"]
        .as_str()
        .unwrap()
        .starts_with("ground_contact"));
    assert_eq!(v["candidates"].as_array().unwrap().len(), 4);
}

#[test]
fn cli_json_of_the_momentum_impact_has_no_contact_time_or_force() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
        .args([
            "drive",
            "--club",
            "models/golf/club_rigid.toml",
            "--impact",
            "momentum",
            "--candidates",
            "2",
            "--json",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["ball_speed_kmh"].is_f64());
    for key in ["contact_time_ms", "peak_force_n"] {
        assert!(v[key].is_null(), "key {key}: {}", v[key]);
    }
}

#[test]
fn cli_rejects_zero_candidates_and_an_unknown_impact_model() {
    for args in [["--candidates", "0"], ["--impact", "springs"]] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_fairway"))
            .arg("drive")
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn flexible_club_impact_model_compiles() {
    // Regression: this compile once took more than 24 GB (the text of the contact's conditions,
    // printed as trees: expr::display). It now takes about 50 MB and 0.6 s.
    let m = ImpactModel::new(Some(Path::new(CLUB_FLEXIBLE))).unwrap();
    let slots: Vec<&str> = m.compiled().slots().iter().map(|(_, s)| s).collect();
    // The golfer's 14 states (6 joints' angles and rates, the joint work W_joints and the
    // turf's W_turf), the beam's 8 joints (3 angles and 3 rates each) and its damping work
    // W_loss, the ball's 13 (quaternion, angular velocity, position, velocity).
    assert_eq!(m.compiled().n_states(), 14 + 48 + 1 + 13, "{slots:?}");
    assert!(slots.contains(&"ball_joint.v_rel_x"));
}

/// The Table-1 swing with `club`, and a ball struck at the swing's lowest point by the impact
/// model of tests/models/drive_impact_impulse.toml (drive_impact.toml plus the contact impulse
/// as states), recorded every microsecond; and the head speed there.
fn strike_from_swing(club: &str) -> (Strike, SimResult, f64) {
    let club = Path::new(club);
    let driver = Driver::new(
        SwingModel::new(None, Some(club)).unwrap(),
        FlightModel::new(AeroModel::Calibrated).unwrap(),
    );
    let model = driver.swing_model();
    let extra = model.params();
    let swing = model
        .simulate(&table1().unwrap(), SWING_T_END, SWING_DT, &extra)
        .unwrap();
    let tc = swing.metrics.lowest_time_s;
    let face = driver.face_at(&swing, tc).unwrap();
    let n = face.normal();
    let centre = std::array::from_fn(|i| face.r[i] + (BALL_RADIUS_M + GAP_M) * n[i]);
    let row = fairway::golf::drive::state::row_at(&swing.result, tc);
    let params = model.overrides(&swing.timings, &extra).unwrap().values();
    let file = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/models/drive_impact_impulse.toml"
    ));
    let impact = ImpactModel::from_file(file, Some(club)).unwrap();
    let (strike, rec) = impact
        .strike_recorded(
            (model.compiled(), &params),
            (&swing.result.names, &row),
            tc,
            centre,
            1e-6,
        )
        .unwrap();
    (strike, rec, norm(face.v))
}

/// Checks the physics of a recorded strike: momentum against the contact impulse, the force
/// at the end, contact time and peak force.
fn check_strike(strike: &Strike, rec: &SimResult, head_speed: f64) {
    let last = |n: &str| rec.final_value(n).unwrap();
    let f_peak = rec
        .series("contact.F_n")
        .unwrap()
        .into_iter()
        .fold(0.0, f64::max);
    let t_run = rec.times[rec.times.len() - 1] - rec.times[0];
    let speed = norm(strike.velocity);
    let p = BALL_MASS_KG * speed;
    for (i, axis) in ["x", "y", "z"].iter().enumerate() {
        // The ball starts at rest: its momentum is the contact impulse plus gravity's
        // (9.80665 m/s² over the run, 2.5e-4 N s against 3 N s). 1e-6 of the momentum bounds
        // the integration error of two states integrated together at rtol 1e-7.
        let gravity = if i == 2 {
            -9.80665 * BALL_MASS_KG * t_run
        } else {
            0.0
        };
        let (m_v, j) = (
            BALL_MASS_KG * strike.velocity[i],
            last(&format!("J_{axis}")),
        );
        assert!(
            (m_v - j - gravity).abs() < 1e-6 * p,
            "axis {axis}: m v = {m_v} N s, contact impulse {j} N s"
        );
        // Equal and opposite on the face at every record: the component writes both loads
        // from one force (round-off only).
        let on_ball = rec.series(&format!("contact.frame_b.f_{axis}")).unwrap();
        let on_face = rec.series(&format!("contact.frame_a.f_{axis}")).unwrap();
        for (b, a) in on_ball.iter().zip(&on_face) {
            assert!((a + b).abs() <= 1e-9 * f_peak, "{a} vs {b}");
        }
    }
    // Released: zero force and a gap at the end.
    assert_eq!(last("contact.F_n"), 0.0);
    assert!(last("contact.delta") <= 0.0);
    // The physical range of a driver impact (docs/components/contact.md, "Parameters"), as the
    // rigid-head test of tests/contact.rs checks at 45 m/s (contact 0.4-0.5 ms, peak force
    // 10-15 kN); the swings' heads are slower at their lowest points (42-44 m/s) and meet the
    // ball off the face normal, which lengthens and softens the contact (measured: 0.48-0.51 ms,
    // 10.4-12.9 kN), hence the wider band.
    let contact = strike.contact_time_s();
    eprintln!(
        "head {head_speed:.2} m/s, ball {speed:.2} m/s, contact {:.3} ms, peak {:.2} kN, {} steps",
        contact * 1e3,
        f_peak / 1e3,
        strike.steps
    );
    assert!((3.5e-4..=6e-4).contains(&contact), "contact {contact} s");
    assert!((5e3..=1.6e4).contains(&f_peak), "peak {f_peak} N");
    // The ball leaves faster than the head, slower than (1 + e) times it.
    let smash = speed / head_speed;
    assert!(smash > 1.0 && smash < 1.0 + RESTITUTION, "smash {smash}");
}

#[test]
fn flexible_club_strike_from_the_swing_releases_the_ball_and_conserves_momentum() {
    // The flexible Table-1 swing keeps the head too high for a teed ball, so the drive has no
    // candidate; the strike API is called directly at the swing's lowest point.
    let (strike, rec, v_head) = strike_from_swing(CLUB_FLEXIBLE);
    check_strike(&strike, &rec, v_head);
}

#[test]
fn rigid_club_strike_from_the_swing_releases_the_ball_and_conserves_momentum() {
    let (strike, rec, v_head) = strike_from_swing(CLUB_RIGID);
    check_strike(&strike, &rec, v_head);
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
