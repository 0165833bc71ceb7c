//! One whole Table-1 drive per iteration (golf::drive, what `fairway drive` pays after
//! compiling): the swing from address, every candidate's impact and every candidate's flight,
//! with the default 16 candidates. Three configurations: the rigid club with the volumetric
//! impact (the golfer, club and ball simulated through each contact) and with the momentum
//! impact, and the flexible club with the volumetric impact (the default drive: 16 candidates,
//! every one struck and flown, all discarded by the rules, docs/golf-model.md section 13).
//! Before timing, one drive of each prints the share of each phase (docs/performance.md
//! records them). The models are compiled outside the timing loop.
//!
//! Group `impact`: one volumetric strike from each club's Table-1 swing at its lowest point,
//! through
//! `ImpactModel::strike` after the swing has been simulated once outside the loop.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::golf::drive::volumetric::GAP_M;
use fairway::golf::drive::{
    state, DriveOptions, Driver, ImpactKind, ImpactModel, BALL_RADIUS_M, SWING_DT, SWING_T_END,
};
use fairway::golf::swing::{table1, SwingModel, CLUB_FLEXIBLE, CLUB_RIGID};
use fairway::golf::{AeroModel, FlightModel};

fn driver(club: &str) -> Driver {
    let club = Path::new(club);
    Driver::new(
        SwingModel::new(None, Some(club)).expect("the golfer compiles"),
        FlightModel::new(AeroModel::Calibrated).expect("the flight model compiles"),
    )
    .with_volumetric_club(Some(club))
}

fn drive(c: &mut Criterion) {
    let file = table1().expect("the built-in swing file reads");
    let rigid = driver(CLUB_RIGID);
    let flexible = driver(CLUB_FLEXIBLE);
    let cases = [
        ("rigid_volumetric", &rigid, ImpactKind::Volumetric),
        ("rigid_momentum", &rigid, ImpactKind::Momentum),
        ("flexible_volumetric", &flexible, ImpactKind::Volumetric),
    ];
    let opts = |impact| DriveOptions {
        impact,
        ..DriveOptions::default()
    };
    for (name, d, impact) in cases {
        let r = d
            .drive(&file, &d.swing_model().params(), &opts(impact))
            .expect("the drive runs");
        let p = r.phases;
        let total = p.swing_s + p.impacts_s + p.flights_s;
        eprintln!(
            "drive/{name}: {} candidates; swing {:.1} ms ({:.0} %), impacts {:.1} ms ({:.0} %), \
             flights {:.1} ms ({:.0} %)",
            r.candidates.len(),
            p.swing_s * 1e3,
            100.0 * p.swing_s / total,
            p.impacts_s * 1e3,
            100.0 * p.impacts_s / total,
            p.flights_s * 1e3,
            100.0 * p.flights_s / total
        );
    }
    let mut g = c.benchmark_group("drive");
    g.sample_size(10);
    for (name, d, impact) in cases {
        let o = opts(impact);
        g.bench_function(format!("table1_{name}"), |b| {
            b.iter(|| {
                black_box(
                    d.drive(&file, &d.swing_model().params(), &o)
                        .expect("the drive runs"),
                )
            })
        });
    }
    g.finish();
}

fn impact(c: &mut Criterion) {
    let file = table1().expect("the built-in swing file reads");
    let mut g = c.benchmark_group("impact");
    g.sample_size(10);
    for (name, club) in [("rigid", CLUB_RIGID), ("flexible", CLUB_FLEXIBLE)] {
        let d = driver(club);
        let model = d.swing_model();
        let extra = model.params();
        let swing = model
            .simulate(&file, SWING_T_END, SWING_DT, &extra)
            .expect("the swing runs");
        let tc = swing.metrics.lowest_time_s;
        let face = d.face_at(&swing, tc).expect("the face is recorded");
        let n = face.normal();
        let centre = std::array::from_fn(|i| face.r[i] + (BALL_RADIUS_M + GAP_M) * n[i]);
        let row = state::row_at(&swing.result, tc);
        let params = model
            .overrides(&swing.timings, &extra)
            .expect("the timings apply")
            .values();
        let impact = ImpactModel::new(Some(Path::new(club))).expect("the impact model compiles");
        let strike = || {
            impact
                .strike(
                    (model.compiled(), &params),
                    (&swing.result.names, &row),
                    tc,
                    centre,
                )
                .expect("the strike runs")
        };
        let s = strike();
        eprintln!(
            "impact/{name}: {} IDA steps, contact {:.3} ms",
            s.steps,
            s.contact_time_s() * 1e3
        );
        g.bench_function(format!("lowest_point_{name}"), |b| {
            b.iter(|| black_box(strike()))
        });
    }
    g.finish();
}

criterion_group!(benches, drive, impact);
criterion_main!(benches);
