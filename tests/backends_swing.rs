//! A Table-1 swing of the golfer (rigid club) gives the same trajectory, to the last bit, with
//! the native backend and with the interpreter: same step sequence, same recorded values, same
//! events. Its own test binary, because `SwingModel` compiles with the process-wide default
//! backend, which this test sets.

use fairway::eval::{set_default_backend, Backend};
use fairway::golf::swing::{table1, SwingModel};

fn swing(backend: Backend) -> fairway::golf::swing::Swing {
    set_default_backend(backend);
    let model = SwingModel::builtin().expect("the golfer compiles");
    let compiled = model.compiled();
    // Native code from the first step on (not only once the background compile is done).
    for ready in [
        Some(compiled.dae().wait_for_native()),
        compiled.ode().map(|o| o.wait_for_native()),
    ]
    .into_iter()
    .flatten()
    {
        assert_eq!(ready, backend);
    }
    let file = table1().expect("the built-in swing file reads");
    model
        .simulate(&file, 1.1, 1e-3, &model.params())
        .expect("the swing runs")
}

#[test]
fn table1_swing_is_the_same_with_both_backends() {
    let native = swing(Backend::Native);
    let interp = swing(Backend::Interpreter);
    set_default_backend(Backend::Native);
    let (n, i) = (&native.result, &interp.result);
    assert_eq!(n.stats.steps, i.stats.steps, "steps");
    assert_eq!(n.stats.jacobian_evals, i.stats.jacobian_evals, "Jacobians");
    assert_eq!(n.names, i.names);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&n.times), bits(&i.times), "recorded times");
    assert_eq!(n.rows.len(), i.rows.len());
    for (k, (a, b)) in n.rows.iter().zip(&i.rows).enumerate() {
        assert_eq!(bits(a), bits(b), "row {k} (t = {})", n.times[k]);
    }
    assert_eq!(n.events.len(), i.events.len(), "events");
    assert_eq!(
        native.metrics.peak_speed_mps.to_bits(),
        interp.metrics.peak_speed_mps.to_bits()
    );
}
