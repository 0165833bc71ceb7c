//! Each discard rule of the drive (docs/golf-model.md §13, "Discard rules") triggered by a swing
//! built to break it for the physical reason the rule names, the way a user could: a golfer
//! parameter overridden (`--set`) or a swing file with other timings. Each test checks that the
//! rule is reported, that the quantity behind it (the ball-centre height, the face centre's
//! depth, its distance from the body's axis, the face's normal speed, the spin axis) is beyond
//! the documented threshold by a wide margin, and, where the current golfer allows it, that a
//! control differing only in that change does not break the rule. Momentum impact and rigid club
//! throughout (the rules do not depend on the impact model, and both are the fast options).

use std::sync::OnceLock;

use fairway::golf::drive::{
    ground, state, window::TEE_MAX_M, Discard, Drive, DriveOptions, Driver, Face, ImpactKind,
    BALL_RADIUS_M, BODY_CLEARANCE_M, GROUND_TOLERANCE_M, MAX_SPIN_AXIS_DEG,
};
use fairway::golf::swing::{SwingFile, SwingModel, TABLE1};
use fairway::golf::{AeroModel, FlightModel};

/// The built-in golfer with the rigid club, compiled once for every test.
fn driver() -> &'static Driver {
    static DRIVER: OnceLock<Driver> = OnceLock::new();
    DRIVER.get_or_init(|| {
        Driver::new(
            SwingModel::builtin().unwrap(),
            FlightModel::new(AeroModel::Calibrated).unwrap(),
        )
    })
}

/// A golfer parameter's default value.
fn default_of(name: &str) -> f64 {
    let p = driver().swing_model().params();
    p.values()[p.id(name).unwrap().index()]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The Table-1 swing file with the variables `changes` given other values (their bounds kept:
/// every changed swing is one the paper's optimizer could have tried), written to a temporary
/// directory and read back as `fairway drive --swing FILE` would.
fn swing_file(changes: &[(&str, f64)]) -> SwingFile {
    let mut text = TABLE1.to_string();
    for (name, value) in changes {
        let start = text
            .find(&format!("\n{name} "))
            .unwrap_or_else(|| panic!("no variable {name}"))
            + 1;
        let end = start + text[start..].find('\n').unwrap();
        let line = &text[start..end];
        let at = line.find("value = ").unwrap() + "value = ".len();
        let close = at + line[at..].find(' ').unwrap();
        let new_line = format!("{}{value}{}", &line[..at], &line[close..]);
        text.replace_range(start..end, &new_line);
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("swing.toml");
    std::fs::write(&path, text).unwrap();
    SwingFile::read(&path).unwrap()
}

/// The drive of `file` with golfer overrides `sets` (as `--set NAME=VALUE`), 16 candidates.
fn drive(file: &SwingFile, sets: &[(&str, f64)]) -> Drive {
    let mut p = driver().swing_model().params();
    for (name, value) in sets {
        p.set_by_name(name, *value).unwrap();
    }
    let opts = DriveOptions {
        impact: ImpactKind::Momentum,
        ..DriveOptions::default()
    };
    driver().drive(file, &p, &opts).unwrap()
}

fn table1() -> SwingFile {
    swing_file(&[])
}

/// The face frame at `t`, from the recorded swing (what the drive strikes the ball with).
fn face_at(d: &Drive, t: f64) -> Face {
    let res = &d.swing.result;
    let row = state::row_at(res, t);
    let c = |name: String| row[res.column(&name).unwrap()];
    let xyz = |p: &str| [c(format!("{p}x")), c(format!("{p}y")), c(format!("{p}z"))];
    Face {
        r: xyz("head_pos.r_"),
        v: xyz("head_vel.v_"),
        w: xyz("club.face.w_"),
        rot: std::array::from_fn(|i| {
            std::array::from_fn(|j| c(format!("face_rot.R_{}{}", i + 1, j + 1)))
        }),
    }
}

/// Times and face-centre heights of the recorded swing from the top of the backswing on.
fn downswing_heights(d: &Drive) -> (Vec<f64>, Vec<f64>) {
    let res = &d.swing.result;
    let k = res
        .times
        .partition_point(|&s| s < d.swing.metrics.top_of_backswing_s);
    let z = d.swing.series("head_pos.r_z").unwrap();
    (res.times[k..].to_vec(), z[k..].to_vec())
}

/// The lowest recorded sample of `z` and its time.
fn lowest(t: &[f64], z: &[f64]) -> (f64, f64) {
    t.iter()
        .zip(z)
        .map(|(&t, &z)| (t, z))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap()
}

fn breaks(c: &fairway::golf::drive::Candidate, rule: fn(&Discard) -> bool) -> bool {
    c.broken.iter().any(rule)
}

#[test]
fn an_upright_golfer_swings_the_head_over_a_teed_ball() {
    // The address pose soles the club by cocking the wrist, but at the bottom of the downswing
    // the swing pulls arm and club out straight from the shoulder, so the head's lowest point
    // follows the shoulders' height and the swing plane, which the spine's forward tilt sets.
    // A golfer standing up straighter (25 deg instead of the built-in golfer's value) swings
    // the head over a teed ball: head_too_high.
    let tilt = 25f64.to_radians();
    assert!(
        tilt < default_of("spine_tilt") - 10f64.to_radians(),
        "the change must be a real one"
    );
    let upright = drive(&table1(), &[("spine_tilt", tilt)]);
    let lowest_m = match upright.discarded {
        Some(Discard::HeadTooHigh { lowest_m }) => lowest_m,
        ref other => panic!("expected head_too_high, got {other:?}"),
    };
    assert!(upright.candidates.is_empty() && upright.best.is_none());
    // The measured quantity: the ball centre placed on the face, z_face + R n_z, from the top on
    // (the same samples and formula as the drive: equal to rounding, 1e-12 m).
    let (t, z) = downswing_heights(&upright);
    let zb: Vec<f64> = t
        .iter()
        .zip(&z)
        .map(|(&s, &h)| h + BALL_RADIUS_M * face_at(&upright, s).normal()[2])
        .collect();
    let (_, measured) = lowest(&t, &zb);
    assert!(
        (measured - lowest_m).abs() < 1e-12,
        "{measured} vs {lowest_m}"
    );
    // Broken by a factor: the ball centre stays more than twice as high as on a 4 in tee
    // (measured 247 mm against 122.9 mm).
    let limit = BALL_RADIUS_M + TEE_MAX_M;
    assert!(
        lowest_m > 2.0 * limit,
        "lowest {lowest_m} m, limit {limit} m"
    );
    // Control: the built-in posture brings the ball centre into the window.
    let control = drive(&table1(), &[]);
    assert!(
        !control.candidates.is_empty(),
        "control: {:?}",
        control.discarded
    );
    assert!(!matches!(
        control.discarded,
        Some(Discard::HeadTooHigh { .. })
    ));
}

/// The deepest penetration of the sole into the turf after it first rose [`ground::LIFT_OFF_M`]
/// clear of it, and its time: what the ground rule reads, taken here from the recorded contact.
fn deepest_strike(d: &Drive) -> (f64, f64) {
    let res = &d.swing.result;
    let delta = d.swing.series(ground::TURF_PENETRATION_VAR).unwrap();
    let lift = delta
        .iter()
        .position(|&x| -x > ground::LIFT_OFF_M)
        .expect("the sole lifts off");
    (lift..delta.len())
        .map(|k| (delta[k], res.times[k]))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
}

#[test]
fn a_golfer_bent_far_over_hits_the_ground_before_the_ball() {
    // Bent further over (65 deg), the same golfer brings the shoulders lower and the swing's
    // straightened arm and club drive the head into the turf at the bottom of the arc, before
    // it rises to a teed ball: a fat shot, ground_contact in the downswing.
    let tilt = 65f64.to_radians();
    assert!(tilt > default_of("spine_tilt") + 10f64.to_radians());
    let bent = drive(&table1(), &[("spine_tilt", tilt)]);
    let (depth, t_strike) = deepest_strike(&bent);
    // The measured quantity: the sole's deepest penetration into the turf after lift-off, in
    // the downswing, beyond five times the rule's 1 mm (the turf stops the head: the
    // penetration is what its stiffness allows against the swing's momentum; measured 10.3 mm).
    assert!(
        depth > 5.0 * GROUND_TOLERANCE_M,
        "deepest {depth} m at {t_strike} s"
    );
    assert!(
        t_strike > bent.swing.metrics.top_of_backswing_s,
        "{t_strike}"
    );
    // Every candidate after that instant (the ball on the rising side of the arc) breaks the
    // rule at that time and depth (the same samples, equal to rounding: 1e-12 m).
    let after: Vec<_> = bent
        .candidates
        .iter()
        .filter(|c| c.impact_time_s > t_strike)
        .collect();
    assert!(!after.is_empty(), "{:?}", bent.candidates);
    for c in after {
        let found = c.broken.iter().find_map(|r| match r {
            Discard::GroundContact { depth_m, time_s } => Some((*depth_m, *time_s)),
            _ => None,
        });
        let (depth_m, time_s) = found.unwrap_or_else(|| panic!("{c:?}"));
        assert_eq!(time_s, t_strike);
        assert!((depth_m - depth).abs() < 1e-12, "{depth_m}");
    }
}

#[test]
fn a_soled_takeaway_rests_on_the_turf_without_counting_as_a_strike() {
    // At address the sole rests on the turf (the golfer's sole_clearance is 0 unless
    // calibrated otherwise); in the takeaway it presses and slides on it until the hands lift
    // the club. That is not the head coming down onto the ground: no candidate may report a
    // strike before the sole first lifts off.
    let d = drive(&table1(), &[("sole_clearance", 0.0)]);
    let delta = d.swing.series(ground::TURF_PENETRATION_VAR).unwrap();
    let t = &d.swing.result.times;
    let lift = delta
        .iter()
        .position(|&x| -x > ground::LIFT_OFF_M)
        .expect("the sole lifts off");
    // The sole is on the turf at address (touching to rounding, 1e-9 m) and pressed into it in
    // the takeaway by the club's weight: measured about 0.9 mm, within the rule's tolerance
    // and more than a tenth of it.
    assert!(delta[0].abs() < 1e-9, "{}", delta[0]);
    let resting = delta[..lift]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        resting > 0.1 * GROUND_TOLERANCE_M,
        "resting depth {resting} m"
    );
    for c in &d.candidates {
        for r in &c.broken {
            if let Discard::GroundContact { time_s, .. } = r {
                assert!(*time_s > t[lift], "{c:?}");
            }
        }
    }
}

/// A club `length` long (butt to sole) with its shaft shortened by as much: golfer overrides
/// (the golfer poses the address from the club's own length, so it is soled either way).
fn club_of_length(length: f64) -> Vec<(&'static str, f64)> {
    let shorter = default_of("club.L_club") - length;
    vec![
        ("club.L_shaft", default_of("club.L_shaft") - shorter),
        ("club.L_club", length),
    ]
}

/// The bent-over golfer with a junior club of the too_close and no_impact tests: spine tilt
/// 85 deg (the torso nearly horizontal), club 0.54 m.
fn bent_over_short_club() -> Vec<(&'static str, f64)> {
    let mut sets = club_of_length(0.54);
    sets.push(("spine_tilt", 85f64.to_radians()));
    sets
}

#[test]
fn a_short_club_bent_over_swings_the_head_at_the_golfers_feet() {
    // A golfer bent far over (85 deg) a junior-length club (0.54 m instead of 45.5 in): the arc
    // hangs under the shoulders and the head passes the ball's window under 0.3 m from the
    // vertical through the hip joints, between the golfer's feet: too_close.
    let short = drive(&table1(), &bent_over_short_club());
    assert!(!short.candidates.is_empty(), "{:?}", short.discarded);
    let mut closest = f64::INFINITY;
    for c in &short.candidates {
        // The measured quantity: the face centre's horizontal distance from the hip axis (the
        // golfer model's origin) at the candidate instant, the same interpolated row the drive
        // strikes from (equal to rounding).
        let r = face_at(&short, c.impact_time_s).r;
        let distance = r[0].hypot(r[1]);
        closest = closest.min(distance);
        let reported = c.broken.iter().find_map(|b| match b {
            Discard::TooClose { distance_m } => Some(*distance_m),
            _ => None,
        });
        match reported {
            Some(d) => assert!((d - distance).abs() < 1e-12, "{d} vs {distance}"),
            None => assert!(distance >= BODY_CLEARANCE_M, "{distance} at {c:?}"),
        }
    }
    // Broken by a wide margin: the closest candidate is within 80 % of the 0.5 m clearance
    // (measured 0.26 m).
    assert!(closest < 0.8 * BODY_CLEARANCE_M, "closest {closest} m");
    // Control: the same golfer with the built-in driver strikes every candidate clear of the
    // body (measured 0.56 m and more, against 0.26 m with the short club: its head strikes the
    // turf at the bottom of the arc and bounces, which the ground rule discards, but it stays
    // outside the clearance).
    let control = drive(&table1(), &[("spine_tilt", 85f64.to_radians())]);
    assert!(!control.candidates.is_empty());
    for c in &control.candidates {
        assert!(
            !breaks(c, |r| matches!(r, Discard::TooClose { .. })),
            "{c:?}"
        );
        let r = face_at(&control, c.impact_time_s).r;
        assert!(r[0].hypot(r[1]) > BODY_CLEARANCE_M, "{c:?}");
    }
}

/// The number in `what` after `key` (a `no_impact` reason's measured speed, m/s).
fn number_after(what: &str, key: &str) -> f64 {
    let rest = &what[what.find(key).unwrap_or_else(|| panic!("{what}")) + key.len()..];
    let end = rest.find([' ', ')']).unwrap();
    rest[..end].parse().unwrap()
}

/// The `no_impact` reason of a candidate, if it broke that rule.
fn no_impact(c: &fairway::golf::drive::Candidate) -> Option<&str> {
    c.broken.iter().find_map(|r| match r {
        Discard::NoImpact { what } => Some(what.as_str()),
        _ => None,
    })
}

#[test]
fn a_face_moving_away_from_the_ball_makes_no_impact() {
    // The bent-over golfer with the junior club (the too_close swing): on the descending side
    // of the arc the face is still turned more than 90 deg open to its path, so the face centre
    // moves away from where a ball touching it would sit and cannot strike it: no_impact.
    let away = drive(&table1(), &bent_over_short_club());
    let mut receding: f64 = 0.0;
    for c in &away.candidates {
        let Some(what) = no_impact(c) else { continue };
        assert!(c.shot.is_none());
        let f = face_at(&away, c.impact_time_s);
        if what.contains("not approaching") {
            // The measured quantity: the face centre's speed along the outward normal, which
            // an impact needs positive; the momentum model's "normal relative speed" is its
            // negative (the ball at rest; equal to rounding, 1e-9 m/s, once the normal is
            // normalised as the model does: the linearly interpolated rotation's rows are short
            // of unit length by up to (w dt)^2/8, about 1e-4).
            let n = f.normal();
            let vn = dot(f.v, n) / dot(n, n).sqrt();
            assert!(vn <= 0.0, "{vn} {c:?}");
            assert!(
                (number_after(what, "speed ") + vn).abs() < 1e-9,
                "{what} vs {vn}"
            );
            receding = receding.min(vn / dot(f.v, f.v).sqrt());
        } else {
            // The other reason: struck, but the ball leaves downward.
            assert!(number_after(what, "downward (") < 0.0, "{what}");
        }
    }
    // By a wide margin: at some candidate the face recedes at more than a tenth of its speed
    // (measured 0.56).
    assert!(receding < -0.1, "{receding} {:?}", away.candidates);
    // Control: at the built-in posture with the driver every candidate's face approaches the
    // ball. (Its first candidate, high on the way down, may still launch the ball slightly
    // downward, the rule's other reason, so the control is on the approach.)
    let control = drive(&table1(), &[]);
    assert!(!control.candidates.is_empty());
    for c in &control.candidates {
        assert!(
            !no_impact(c).is_some_and(|w| w.contains("not approaching")),
            "{c:?}"
        );
        let f = face_at(&control, c.impact_time_s);
        assert!(dot(f.v, f.normal()) > 0.0, "{c:?}");
    }
}

#[test]
fn an_arm_that_never_turns_the_face_back_slices() {
    // The arm's downswing generator (the forearm's rotation that closes the face, A_on_down /
    // A_off_down) switched on only at 1.0 s, after every candidate instant: the face stays
    // open to the path through the window and the ball slices, sidespin.
    let late = drive(&swing_file(&[("A_on_down", 1.0), ("A_off_down", 1.0)]), &[]);
    let shots: Vec<_> = late
        .candidates
        .iter()
        .filter(|c| c.shot.is_some())
        .collect();
    assert!(!shots.is_empty(), "{:?}", late.candidates);
    for c in shots {
        let s = c.shot.as_ref().unwrap();
        // Face open (positive) and the spin axis tilted right by more than 1.5 times the
        // 15 deg limit (measured 34-45 deg).
        assert!(s.face_angle_deg > 0.0, "{s:?}");
        assert!(s.spin_axis_deg > 1.5 * MAX_SPIN_AXIS_DEG, "{s:?}");
        let reported = c.broken.iter().find_map(|r| match r {
            Discard::Sidespin { spin_axis_deg } => Some(*spin_axis_deg),
            _ => None,
        });
        assert_eq!(reported, Some(s.spin_axis_deg));
    }
    // No control swing differing only in the arm's timing is square: with the built-in golfer
    // the face is 17-30 deg open at the window's rising crossing with Table 1's timing, and an
    // early arm turns it closed into a hook (tests/drive.rs, the mirror of this test). What is
    // checked instead is that the rule is reported exactly where the tilt is beyond ±15 deg,
    // over every shot of Table 1's swing and of the arm switched on 90 ms earlier.
    for file in [table1(), swing_file(&[("A_on_down", 0.8)])] {
        for c in &drive(&file, &[]).candidates {
            let Some(s) = &c.shot else { continue };
            let flagged = breaks(c, |r| matches!(r, Discard::Sidespin { .. }));
            assert_eq!(flagged, s.spin_axis_deg.abs() > MAX_SPIN_AXIS_DEG, "{s:?}");
        }
    }
}
