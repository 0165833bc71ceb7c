//! The optimization layer on analytic objectives: reproducibility of the seeded global pass (in
//! this thread, after other fits, in another thread), the keep-the-better rule, failed
//! evaluations, panics, input errors, and every algorithm pair reaching a known minimum.

use super::*;

/// A multimodal objective (Rastrigin in 3 dimensions, shifted so the minimum 0 is at
/// (0.5, -0.3, 0.2)): the global pass's random choices change its path, so agreement to the bit
/// means the same random numbers.
fn rastrigin(x: &[f64]) -> f64 {
    let centre = [0.5, -0.3, 0.2];
    x.iter()
        .zip(centre)
        .map(|(xi, c)| {
            let d = xi - c;
            d * d - 10.0 * (std::f64::consts::TAU * d).cos() + 10.0
        })
        .sum()
}

fn bounds3() -> Vec<Bound> {
    vec![Bound::new(-2.0, 2.0); 3]
}

fn settings(global: u32, local: u32, seed: u64) -> Settings {
    let mut s = Settings::default();
    s.global.budget = Budget::evals(global);
    s.local.budget = Budget {
        max_evals: local,
        xtol_rel: 1e-10,
        ftol_rel: 0.0,
    };
    s.seed = seed;
    s
}

/// Every point the global pass evaluated, in order.
fn global_trace(seed: u64) -> (Fit, Vec<Vec<f64>>) {
    let mut trace = Vec::new();
    let fit = fit_observed(
        rastrigin,
        &[1.5, 1.5, 1.5],
        &bounds3(),
        &settings(400, 200, seed),
        |e| {
            if e.pass == Pass::Global {
                trace.push(e.x.to_vec());
            }
        },
    )
    .unwrap();
    (fit, trace)
}

#[test]
fn same_seed_same_fit_in_this_thread_after_other_fits_and_in_another_thread() {
    let (a, trace_a) = global_trace(7);
    // Another seed in between: fit must reseed, not rely on the generator's state.
    let (other, trace_other) = global_trace(8);
    let (b, trace_b) = global_trace(7);
    assert_eq!(
        a,
        Fit {
            seconds: a.seconds,
            ..b.clone()
        }
    );
    assert_eq!(trace_a, trace_b);
    assert_ne!(trace_a, trace_other, "the seed changes the global pass");
    assert_ne!(a.x, other.x);
    // NLopt's generator is thread-local (THREADLOCAL = __thread in its build): a fit in a new
    // thread, whose generator was never seeded, agrees exactly too.
    let (c, trace_c) = std::thread::spawn(|| global_trace(7)).join().unwrap();
    assert_eq!(
        a,
        Fit {
            seconds: a.seconds,
            ..c
        }
    );
    assert_eq!(trace_a, trace_c);
    // Two threads at once do not disturb each other.
    let handles: Vec<_> = (0..2)
        .map(|_| std::thread::spawn(|| global_trace(7).1))
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), trace_a);
    }
}

#[test]
fn counts_and_reports_of_a_fit() {
    let f = fit(
        rastrigin,
        &[1.5, 1.5, 1.5],
        &bounds3(),
        &settings(400, 200, 1),
    )
    .unwrap();
    assert_eq!(f.global.evaluations, 400);
    assert_eq!(f.global.stop, StopReason::MaxEvalsReached);
    assert_eq!(
        f.evaluations,
        1 + f.global.evaluations + f.local.evaluations
    );
    assert_eq!(f.failures, 0);
    assert_eq!(f.start_value, rastrigin(&[1.5, 1.5, 1.5]));
    assert!(f.value <= f.global.value && f.global.value <= f.start_value);
    assert_eq!(f.value, rastrigin(&f.x));
    // A minimum of the polish: each offset from the centre near a whole number (Rastrigin's
    // local minima; the quadratic bowl shifts them slightly inwards).
    for (xi, c) in f.x.iter().zip([0.5, -0.3, 0.2]) {
        let d = xi - c;
        assert!((d - d.round()).abs() < 0.01, "{f:?}");
    }
    assert!(f.value < f.start_value);
}

#[test]
fn skipped_passes_keep_the_start() {
    let f = fit(rastrigin, &[1.5, 1.5, 1.5], &bounds3(), &settings(0, 0, 1)).unwrap();
    assert_eq!(f.x, [1.5, 1.5, 1.5]);
    assert_eq!(
        (f.global.stop, f.local.stop),
        (StopReason::Skipped, StopReason::Skipped)
    );
    assert_eq!(f.evaluations, 1);
    assert_eq!(f.value, f.start_value);
}

/// DIRECT-L never looks at the start; from the optimum, a short DIRECT-L pass ends worse and
/// is discarded, and the local pass cannot improve either.
#[test]
fn a_worse_global_result_does_not_replace_the_start() {
    let centre = [0.5, -0.3, 0.2];
    let mut s = settings(30, 50, 1);
    s.global.algorithm = GlobalAlgorithm::DirectL;
    let f = fit(rastrigin, &centre, &bounds3(), &s).unwrap();
    assert_eq!(f.start_value, 0.0);
    assert_eq!(f.global.value, 0.0);
    assert_eq!(f.x, centre);
    assert_eq!(f.value, 0.0);
}

#[test]
fn every_algorithm_pair_finds_a_smooth_minimum() {
    let bowl = |x: &[f64]| (x[0] - 0.3).powi(2) + 2.0 * (x[1] + 0.4).powi(2);
    let b = [Bound::new(-1.0, 1.0), Bound::new(-1.0, 1.0)];
    for g in GlobalAlgorithm::ALL {
        for l in LocalAlgorithm::ALL {
            let mut s = settings(200, 400, 3);
            s.global.algorithm = g;
            s.local.algorithm = l;
            let f = fit(bowl, &[0.9, 0.9], &b, &s).unwrap();
            assert!(f.value < 1e-8, "{g:?} + {l:?}: {f:?}");
            assert!((f.x[0] - 0.3).abs() < 1e-3 && (f.x[1] + 0.4).abs() < 1e-3);
        }
    }
}

#[test]
fn a_fixed_coordinate_stays_fixed() {
    let bowl = |x: &[f64]| (x[0] - 0.3).powi(2) + (x[1] - 0.1).powi(2);
    let b = [Bound::new(-1.0, 1.0), Bound::new(0.5, 0.5)];
    let f = fit(bowl, &[0.0, 0.5], &b, &settings(100, 100, 1)).unwrap();
    assert_eq!(f.x[1], 0.5);
    assert!((f.x[0] - 0.3).abs() < 1e-4);
}

#[test]
fn failed_evaluations_get_the_failure_value_and_are_counted() {
    // Undefined (NaN) left of x = -0.5: the minimum at 0.3 is still found.
    let f = fit(
        |x: &[f64]| {
            if x[0] < -0.5 {
                f64::NAN
            } else {
                (x[0] - 0.3).powi(2)
            }
        },
        &[0.9],
        &[Bound::new(-1.0, 1.0)],
        &settings(100, 100, 1),
    )
    .unwrap();
    assert!(f.failures > 0, "CRS2 samples the whole box");
    assert!((f.x[0] - 0.3).abs() < 1e-4);
    let mut seen = Vec::new();
    fit_observed(
        |_: &[f64]| f64::INFINITY,
        &[0.0],
        &[Bound::new(-1.0, 1.0)],
        &settings(0, 5, 1),
        |e| seen.push((e.value, e.failed)),
    )
    .unwrap();
    assert!(!seen.is_empty());
    assert!(seen.iter().all(|&s| s == (FAILURE_VALUE, true)));
}

#[test]
fn a_panicking_objective_is_an_error_not_an_abort() {
    let mut calls = 0;
    let e = fit(
        |x: &[f64]| {
            calls += 1;
            if calls == 10 {
                panic!("model blew up at {x:?}");
            }
            x[0] * x[0]
        },
        &[0.5],
        &[Bound::new(-1.0, 1.0)],
        &settings(100, 100, 1),
    )
    .unwrap_err();
    match e {
        OptimizeError::Panicked { pass, message } => {
            assert_eq!(pass, Pass::Global);
            assert!(message.contains("model blew up"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    // Nothing is evaluated after the panic.
    assert_eq!(calls, 10);
}

#[test]
fn bad_input_is_named() {
    let s = settings(10, 10, 1);
    let b = [Bound::new(0.0, 1.0), Bound::new(0.0, 1.0)];
    let f = |x: &[f64]| x[0];
    assert!(matches!(
        fit(f, &[0.5, 2.0], &b, &s),
        Err(OptimizeError::StartOutsideBounds { index: 1, value, .. }) if value == 2.0
    ));
    assert!(matches!(
        fit(f, &[0.5], &b, &s),
        Err(OptimizeError::Dimension {
            start: 1,
            bounds: 2
        })
    ));
    assert!(matches!(
        fit(
            f,
            &[0.5, 0.5],
            &[Bound::new(0.0, 1.0), Bound::new(1.0, 0.0)],
            &s
        ),
        Err(OptimizeError::BadBound { index: 1, .. })
    ));
    let mut bad = s;
    bad.local.step_fraction = 0.0;
    assert!(matches!(
        fit(f, &[0.5, 0.5], &b, &bad),
        Err(OptimizeError::BadSetting {
            name: "local.step_fraction",
            ..
        })
    ));
}

/// An observer that breaks after 30 evaluations stops the fit there: the best point so far is
/// kept, the pass it happened in and the later one say `Interrupted`, and NLopt's remaining
/// calls do not reach the objective.
#[test]
fn an_observer_that_breaks_stops_the_fit_with_the_best_point_so_far() {
    let mut calls = 0;
    let mut best = f64::INFINITY;
    let f = fit_controlled(
        |x: &[f64]| {
            calls += 1;
            rastrigin(x)
        },
        &[1.5, 1.5, 1.5],
        &bounds3(),
        &settings(400, 200, 3),
        |e| {
            best = best.min(e.value);
            if e.index + 1 >= 30 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    )
    .unwrap();
    assert_eq!(calls, 30);
    assert_eq!(f.evaluations, 30);
    assert!(f.interrupted());
    assert_eq!(f.global.stop, StopReason::Interrupted);
    assert_eq!(f.local.stop, StopReason::Interrupted);
    assert_eq!(f.local.evaluations, 0);
    assert_eq!(f.value, best);
    assert_eq!(rastrigin(&f.x), best);
    // Breaking at the start's evaluation runs no pass at all.
    let f = fit_controlled(
        rastrigin,
        &[1.5, 1.5, 1.5],
        &bounds3(),
        &settings(400, 200, 3),
        |_| ControlFlow::Break(()),
    )
    .unwrap();
    assert_eq!((f.evaluations, f.global.evaluations), (1, 0));
    assert_eq!(f.x, vec![1.5, 1.5, 1.5]);
    assert!(f.interrupted());
}
