//! One whole Table-1 drive per iteration (golf::drive, what `fairway drive` pays after
//! compiling): the swing from address, every candidate's impact and every candidate's flight,
//! with the default 16 candidates. Three configurations: the rigid club with the volumetric
//! impact (the golfer, club and ball simulated through each contact) and with the momentum
//! impact, and the flexible club with the volumetric impact (the default drive: 16 candidates,
//! every one struck and flown, all discarded by the rules, docs/golf-model.md section 13).
//! Before timing, one drive of each prints the share of each phase (docs/performance.md
//! records them). The models are compiled outside the timing loop.
//!
//! The drives run on both backends in the same run (native machine code and the tape
//! interpreter, the process default set before compiling each driver and before its first,
//! untimed drive, which compiles the impact model). The golfer's machine code is waited for
//! before timing; the flight and impact models' (compiled in the background too) is ready
//! before the timing starts (the flight model's is small; the impact model's is made during the
//! untimed drive and criterion's warm-up).
//!
//! Group `impact`: one volumetric strike from each club's Table-1 swing at its lowest point,
//! through `ImpactModel::strike` after the swing has been simulated once outside the loop.
//!
//! Group `integrator`: what creating the impact's and the flight's integrators costs, against
//! re-initialising one (`sim::Session`) and against a whole flight.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use fairway::eval::{set_default_backend, Backend};
use fairway::golf::drive::volumetric::GAP_M;
use fairway::golf::drive::{
    state, DriveOptions, Driver, ImpactKind, ImpactModel, BALL_RADIUS_M, SWING_DT, SWING_T_END,
};
use fairway::golf::launch::{Air, Launch};
use fairway::golf::swing::{table1, SwingModel, CLUB_FLEXIBLE, CLUB_RIGID};
use fairway::golf::{AeroModel, FlightModel};
use fairway::sim::adapter::{Adapter, Inputs};
use fairway::sim::LinearSolverChoice;
use fairway_solver::{
    Atol, Cvode, CvodeOptions, Ida, IdaOptions, Method, NonlinearSolver, Tolerances,
};

const BACKENDS: [(&str, Backend); 2] = [
    ("native", Backend::Native),
    ("interpreter", Backend::Interpreter),
];

fn driver(club: &str, backend: Backend) -> Driver {
    set_default_backend(backend);
    let club = Path::new(club);
    let d = Driver::new(
        SwingModel::new(None, Some(club)).expect("the golfer compiles"),
        FlightModel::new(AeroModel::Calibrated).expect("the flight model compiles"),
    )
    .with_volumetric_club(Some(club));
    let golfer = d.swing_model().compiled();
    assert_eq!(golfer.dae().wait_for_native(), backend);
    if let Some(ode) = golfer.ode() {
        assert_eq!(ode.wait_for_native(), backend);
    }
    set_default_backend(Backend::Native);
    d
}

fn drive(c: &mut Criterion) {
    let file = table1().expect("the built-in swing file reads");
    let mut cases = Vec::new();
    for (backend_name, backend) in BACKENDS {
        let rigid = std::rc::Rc::new(driver(CLUB_RIGID, backend));
        let flexible = std::rc::Rc::new(driver(CLUB_FLEXIBLE, backend));
        cases.extend([
            (
                format!("rigid_volumetric/{backend_name}"),
                rigid.clone(),
                ImpactKind::Volumetric,
                backend,
            ),
            (
                format!("rigid_momentum/{backend_name}"),
                rigid,
                ImpactKind::Momentum,
                backend,
            ),
            (
                format!("flexible_volumetric/{backend_name}"),
                flexible,
                ImpactKind::Volumetric,
                backend,
            ),
        ]);
    }
    let opts = |impact| DriveOptions {
        impact,
        ..DriveOptions::default()
    };
    for (name, d, impact, backend) in &cases {
        let (d, impact) = (&**d, *impact);
        // The impact model is compiled on the first strike, with the default backend.
        set_default_backend(*backend);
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
    set_default_backend(Backend::Native);
    for (name, d, impact, _) in &cases {
        let (d, o) = (&**d, opts(*impact));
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
        let d = driver(club, Backend::Native);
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

/// What creating an integrator costs (context, vectors, linear solver and matrix, integrator
/// memory, tolerances, Jacobian and root-finding set-up, then freeing it all), built exactly as
/// `sim::simulate` builds it for the impact model (IDA, `auto` linear solver) and the flight
/// model (CVODE Adams with the fixed-point corrector): the cost a run pays before its first
/// step, to set against a whole strike (group `impact`) and a whole flight (`fly` here); and
/// what re-initialising one for the next run costs instead (`reinit_*`, what `sim::Session`
/// does), and a flight on a session (`fly_session`).
fn integrator(c: &mut Criterion) {
    let mut g = c.benchmark_group("integrator");
    for (name, club) in [("rigid", CLUB_RIGID), ("flexible", CLUB_FLEXIBLE)] {
        let impact = ImpactModel::new(Some(Path::new(club))).expect("the impact model compiles");
        let model = impact.compiled();
        let p = model.evaluator_parameters(&model.default_parameters());
        let y0 = model.start_values(&model.default_parameters());
        let yp0 = vec![0.0; y0.len()];
        let dae = model.dae();
        let opts = IdaOptions {
            tol: Tolerances {
                rtol: 1e-7,
                atol: Atol::Scalar(1e-10),
            },
            linear_solver: LinearSolverChoice::Auto.resolve(dae.n_y(), dae.jacobian_pattern()),
            max_num_steps: Some(100_000),
            init_step: Some(1e-7),
            stop_time: Some(1e-3),
            root_directions: Some(vec![0; dae.n_roots()]),
            ..IdaOptions::default()
        };
        let diff: Vec<bool> = (0..y0.len()).map(|i| i < model.n_states()).collect();
        eprintln!(
            "integrator/create_impact_{name}: {} unknowns, {} roots, {:?}",
            y0.len(),
            dae.n_roots(),
            opts.linear_solver
        );
        g.bench_function(format!("create_impact_{name}"), |b| {
            b.iter(|| {
                let sys = Adapter::at_start(dae, &p, 0.0, &y0, &yp0);
                let mut ida = Ida::new(sys, 0.0, &y0, &yp0, &opts).expect("IDA is created");
                ida.set_differential(&diff).expect("the marks are set");
                black_box(ida)
            })
        });
        // What a `sim::Session` pays instead from its second run on: fresh inputs for the
        // adapter, the re-initialisation with every option, the differential marks.
        let sys = Adapter::at_start(dae, &p, 0.0, &y0, &yp0);
        let mut ida = Ida::new(sys, 0.0, &y0, &yp0, &opts).expect("IDA is created");
        g.bench_function(format!("reinit_impact_{name}"), |b| {
            b.iter(|| {
                ida.system_mut().inputs = Inputs::at_start(dae, &p, 0.0, &y0, &yp0);
                ida.reinit_with(0.0, &y0, &yp0, &opts)
                    .expect("IDA is re-initialised");
                ida.set_differential(&diff).expect("the marks are set");
            })
        });
    }
    let d = driver(CLUB_RIGID, Backend::Native);
    let flight = d.flight_model();
    let model = flight.compiled();
    let ode = model.ode().expect("the flight model is an ODE");
    let p = model.evaluator_parameters(&model.default_parameters());
    let y0 = model.start_values(&model.default_parameters());
    let mut opts = CvodeOptions::from_ida(
        Method::Adams,
        IdaOptions {
            tol: Tolerances {
                rtol: 1e-9,
                atol: Atol::Scalar(1e-9),
            },
            max_num_steps: Some(100_000),
            stop_time: Some(30.0),
            root_directions: Some(vec![0; ode.n_roots()]),
            ..IdaOptions::default()
        },
    );
    opts.nonlinear_solver = NonlinearSolver::FixedPoint { acceleration: 0 };
    g.bench_function("create_flight", |b| {
        b.iter(|| {
            let sys = Adapter::at_start(ode, &p, 0.0, &y0, &[]);
            black_box(Cvode::new(sys, 0.0, &y0, &opts).expect("CVODE is created"))
        })
    });
    let sys = Adapter::at_start(ode, &p, 0.0, &y0, &[]);
    let mut cv = Cvode::new(sys, 0.0, &y0, &opts).expect("CVODE is created");
    g.bench_function("reinit_flight", |b| {
        b.iter(|| {
            cv.system_mut().inputs = Inputs::at_start(ode, &p, 0.0, &y0, &[]);
            cv.reinit_with(0.0, &y0, &opts)
                .expect("CVODE is re-initialised");
        })
    });
    // A whole flight on an integrator of its own (FlightModel::fly) and on a session's.
    let launch = Launch::from_monitor(67.0, 14f64.to_radians(), 0.0, 260.0, 0.0);
    let air = Air::default();
    g.bench_function("fly", |b| {
        b.iter(|| black_box(flight.fly(&launch, &air).expect("the ball flies")))
    });
    let mut session = flight.session();
    g.bench_function("fly_session", |b| {
        b.iter(|| black_box(session.fly(&launch, &air).expect("the ball flies")))
    });
    g.finish();
}

criterion_group!(benches, drive, impact, integrator);
criterion_main!(benches);
