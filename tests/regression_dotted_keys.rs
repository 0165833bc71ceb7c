//! Regression (found while documenting the format): `parameters = { inner.G = "3 1/s" }` with an
//! unquoted dotted key failed with serde's "invalid type: string \"G\", expected a borrowed
//! string". TOML reads such a key as a nested table; the loader now flattens it into the dotted
//! name, so it means the same as the quoted `"inner.G"`.

use std::path::Path;

use fairway::format::Loader;
use fairway::pipeline::compile_file;
use fairway::sim::{simulate, OutputTimes, SimOptions};

#[test]
fn an_unquoted_dotted_key_reaches_the_deeper_parameter() {
    let (_, model) = compile_file(
        &Loader::new(),
        Path::new("tests/models/dotted_modification.toml"),
        None,
    )
    .expect("compile");
    let k = model.param_id("mid.inner.G").expect("parameter");
    assert_eq!(model.default_parameters()[k.index()], 3.0);
    let opts = SimOptions {
        t_end: 1.0,
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::Interval(0.5),
        ..SimOptions::default()
    };
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let x = r.final_value("mid.inner.x").expect("x");
    // x' = -3 x from 1: exp(-3) to the integrator tolerance.
    assert!((x - (-3.0f64).exp()).abs() < 1e-8, "{x}");
}
