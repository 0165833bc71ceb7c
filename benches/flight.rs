//! One ball flight per iteration: the paper's launch (241 km/h, 20.5 deg, 1620 rpm backspin,
//! ISA air) flown to landing by [`FlightModel::fly`], for each aero model. The model is compiled
//! once, outside the timing loop (compile once, fly many), so this is what a drive simulation or
//! the calibration fit pays per flight. The issue asks for well under 1 ms.
//!
//! Baseline: the same Smits & Smith (1994) equations hand-written in Rust and integrated with
//! classical fixed-step RK4 (dt = 1 ms, landing by linear interpolation), no allocation, no
//! event machinery -- the floor for "one flight" with a plain integrator. Its carry is printed
//! next to the engine's so the two can be seen to agree (to about 1e-4 relative at this step).

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::golf::flight::{AeroModel, Air, FlightModel, Launch};

const G: f64 = 9.80665;

fn paper_launch() -> Launch {
    Launch::from_monitor(
        241.0 / 3.6,
        20.5f64.to_radians(),
        0.0,
        1620.0 * PI / 30.0,
        0.0,
    )
}

/// Smits & Smith flight in the x-z plane (backspin only), RK4 with step `dt`; returns the carry.
fn handwritten_smits_smith(launch: &Launch, dt: f64) -> f64 {
    let t = 288.15;
    let rho = 101_325.0 / (287.05287 * t);
    let mu = 1.716e-5 * (t / 273.15f64).powf(1.5) * (273.15 + 110.4) / (t + 110.4);
    let (m, d) = (0.04593, 0.04267);
    let r = d / 2.0;
    let k = 0.5 * rho * PI * r * r / m;
    let k_decay = 0.0004 / 0.44704;
    // State: x, z, vx, vz, w (backspin rate, rad/s, about -y).
    let f = |s: [f64; 5]| -> [f64; 5] {
        let v = s[2].hypot(s[3]);
        let spin_ratio = r * s[4] / v;
        let re = rho * v * d / mu;
        let cd = 0.24 + 0.18 * spin_ratio + 0.06 * (PI * (re - 9e4) / 2e5).sin();
        let cl = 0.54 * spin_ratio.powf(0.4);
        // Lift along (w x u)/|w| for w = -w y: (-vz, vx) in the x-z plane.
        [
            s[2],
            s[3],
            -k * cd * v * s[2] - k * cl * v * s[3],
            -k * cd * v * s[3] + k * cl * v * s[2] - G,
            -k_decay * v * s[4],
        ]
    };
    let mut s = [
        0.0,
        0.0,
        launch.velocity[0],
        launch.velocity[2],
        -launch.spin[1],
    ];
    loop {
        let add = |a: [f64; 5], b: [f64; 5], h: f64| std::array::from_fn(|i| a[i] + h * b[i]);
        let k1 = f(s);
        let k2 = f(add(s, k1, dt / 2.0));
        let k3 = f(add(s, k2, dt / 2.0));
        let k4 = f(add(s, k3, dt));
        let n: [f64; 5] =
            std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if n[1] < 0.0 {
            return s[0] + s[1] / (s[1] - n[1]) * (n[0] - s[0]);
        }
        s = n;
    }
}

fn bench(c: &mut Criterion) {
    let launch = paper_launch();
    let air = Air::default();
    let mut group = c.benchmark_group("flight");
    for aero in AeroModel::ALL {
        let model = FlightModel::new(aero).expect("flight model compiles");
        let r = model.fly(&launch, &air).expect("lands");
        eprintln!(
            "{}: carry {:.3} m ({:.1} yd)",
            aero.name(),
            r.carry_m,
            r.carry_yd()
        );
        group.bench_function(format!("fly/{}", aero.name()), |b| {
            b.iter(|| model.fly(black_box(&launch), black_box(&air)))
        });
    }
    eprintln!(
        "handwritten RK4 smits-smith: carry {:.3} m",
        handwritten_smits_smith(&launch, 1e-3)
    );
    group.bench_function("handwritten_rk4/smits-smith", |b| {
        b.iter(|| handwritten_smits_smith(black_box(&launch), 1e-3))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
