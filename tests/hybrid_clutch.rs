//! Stick and release written the natural way, with a discrete mode: two inertias joined by a
//! Coulomb clutch (`tests/models/clutch.toml`) that locks when the slip speed reaches zero and
//! releases when the torque it must carry exceeds its static limit, driven by `T0 sin(omega t)`
//! on `J1` against a viscous load on `J2`, so that it slips six times and sticks again five times in 3 s.
//!
//! The reference is an independent piecewise solution written here: each phase has a closed
//! form (locked: one linear first-order ODE with sinusoidal forcing; slipping: `w1` integrates
//! the forcing, `w2` relaxes exponentially to `tau_k/d`), and each switch time is the first
//! sign change of the phase's switching function after the phase starts, bracketed on a
//! 1e-4 s grid and bisected to round-off. The engine runs at rtol 1e-10 / atol 1e-12: the
//! speeds are of order 1, so their global error is about 1e-9, and every switching function
//! crosses with a slope above 1 per s, so the event times are good to about 1e-9 s; the check
//! is 1e-8 s (and 1e-7 on the speeds at the end).

mod common;

use fairway::sim::{simulate, OutputTimes};

/// The parameters of `tests/models/clutch.toml`.
struct Clutch {
    j1: f64,
    j2: f64,
    d: f64,
    t0: f64,
    omega: f64,
    tau_s: f64,
    tau_k: f64,
}

const CLUTCH: Clutch = Clutch {
    j1: 1.0,
    j2: 1.0,
    d: 1.0,
    t0: 10.0,
    omega: 2.0 * std::f64::consts::PI,
    tau_s: 4.0,
    tau_k: 3.0,
};

/// The state at a switch: time, speeds of J1 and J2.
#[derive(Clone, Copy, Debug)]
struct Switch {
    t: f64,
    w1: f64,
    w2: f64,
}

impl Clutch {
    fn torque(&self, t: f64) -> f64 {
        self.t0 * (self.omega * t).sin()
    }

    /// Locked from `a` (w1 = w2 = w): `w' = (T - d w)/(J1 + J2)`.
    fn locked(&self, a: Switch, t: f64) -> f64 {
        let jt = self.j1 + self.j2;
        let (k, b, om) = (self.d / jt, self.t0 / jt, self.omega);
        let den = k * k + om * om;
        let (ca, cb) = (b * k / den, -b * om / den);
        let wp = |t: f64| ca * (om * t).sin() + cb * (om * t).cos();
        wp(t) + (a.w1 - wp(a.t)) * (-k * (t - a.t)).exp()
    }

    /// The torque the locked clutch carries.
    fn locked_torque(&self, a: Switch, t: f64) -> f64 {
        let w = self.locked(a, t);
        self.j2 * (self.torque(t) - self.d * w) / (self.j1 + self.j2) + self.d * w
    }

    /// Slipping from `a` with slip sign `s`: `(w1, w2)`.
    fn slipping(&self, a: Switch, s: f64, t: f64) -> (f64, f64) {
        let om = self.omega;
        let w1 = a.w1
            - self.t0 / (self.j1 * om) * ((om * t).cos() - (om * a.t).cos())
            - self.tau_k * s * (t - a.t) / self.j1;
        let w_inf = s * self.tau_k / self.d;
        let w2 = w_inf + (a.w2 - w_inf) * (-(self.d / self.j2) * (t - a.t)).exp();
        (w1, w2)
    }
}

/// The first `t` in `(from, to]` where `f` changes sign (from its sign just after `from`).
fn first_sign_change(f: impl Fn(f64) -> f64, from: f64, to: f64) -> Option<f64> {
    let h = 1e-4;
    let mut lo = from + 1e-9;
    let s0 = f(lo).signum();
    while lo < to {
        let hi = (lo + h).min(to);
        if f(hi).signum() != s0 {
            let (mut a, mut b) = (lo, hi);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if f(m).signum() == s0 {
                    a = m;
                } else {
                    b = m;
                }
            }
            return Some(b);
        }
        lo = hi;
    }
    None
}

/// The piecewise solution on `[0, t_end]`: the switches (release, lock, release, ...) and the
/// speeds at `t_end`.
fn reference(c: &Clutch, t_end: f64) -> (Vec<Switch>, (f64, f64)) {
    let mut switches = Vec::new();
    let mut at = Switch {
        t: 0.0,
        w1: 0.0,
        w2: 0.0,
    };
    loop {
        // Locked until |tau| exceeds the static limit.
        let release = first_sign_change(|t| c.locked_torque(at, t).abs() - c.tau_s, at.t, t_end);
        let Some(tr) = release else {
            let w = c.locked(at, t_end);
            return (switches, (w, w));
        };
        let s = c.locked_torque(at, tr).signum();
        let w = c.locked(at, tr);
        at = Switch {
            t: tr,
            w1: w,
            w2: w,
        };
        switches.push(at);
        // Slipping until the slip speed reaches zero.
        let lock = first_sign_change(
            |t| {
                let (w1, w2) = c.slipping(at, s, t);
                s * (w1 - w2)
            },
            at.t,
            t_end,
        );
        let Some(tl) = lock else {
            return (switches, c.slipping(at, s, t_end));
        };
        let (w1, w2) = c.slipping(at, s, tl);
        // Locking conserves the angular momentum; at the lock w1 = w2 up to the bisection.
        let w = (c.j1 * w1 + c.j2 * w2) / (c.j1 + c.j2);
        at = Switch {
            t: tl,
            w1: w,
            w2: w,
        };
        switches.push(at);
    }
}

#[test]
fn the_clutch_sticks_and_slips_with_one_event_per_switch_matching_the_piecewise_solution() {
    let (_, model) = common::compile("tests/models/clutch.toml");
    // The mode `locked` is discrete: its `if`s need no root function; the two continuous
    // relations of the `when` conditions have one each.
    assert_eq!(model.ode().expect("an ODE").n_crossing_roots(), 2);
    let t_end = 3.0;
    let opts = common::options(t_end, 1e-10, 1e-12, OutputTimes::Interval(0.01));
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulates");
    let (switches, (w1_end, w2_end)) = reference(&CLUTCH, t_end);
    assert_eq!(switches.len(), 11, "six releases, five locks: {switches:?}");
    let names: Vec<&str> = r.events.iter().map(|e| e.name.as_str()).collect();
    let want: Vec<&str> = (0..switches.len())
        .map(|k| if k % 2 == 0 { "release" } else { "lock" })
        .collect();
    assert_eq!(names, want, "each switch is exactly one event");
    for (e, s) in r.events.iter().zip(&switches) {
        assert!(
            (e.t - s.t).abs() < 1e-8,
            "{} at {} s, reference {} s",
            e.name,
            e.t,
            s.t
        );
    }
    let w1 = r.final_value("w1").expect("w1");
    let w2 = r.final_value("w2").expect("w2");
    assert!((w1 - w1_end).abs() < 1e-7, "w1 = {w1}, reference {w1_end}");
    assert!((w2 - w2_end).abs() < 1e-7, "w2 = {w2}, reference {w2_end}");
    // The discrete variables are recorded: it ends slipping backwards.
    assert_eq!(r.final_value("locked"), Some(0.0));
    assert_eq!(r.final_value("dir"), Some(-1.0));
}
