//! Components defined in Rust (not in a model file) go through the same pipeline: an RC
//! discharge assembled from Rust-defined resistor, capacitor and ground against its analytic
//! solution v(t) = v0 exp(-t / (R C)).

use fairway::flatten::flatten;
use fairway::model::{ComponentDef, ConnectorDef, Library, Location};
use fairway::reduce::{reduce, ReduceOptions};
use fairway::sim::{simulate, CompiledModel, OutputTimes, SimOptions};

fn library() -> Library {
    let mut lib = Library::default();
    lib.add_connector(
        ConnectorDef::new("Pin", "electrical pin")
            .potential("v", "V")
            .flow("i", "A"),
    );
    let one_port = |name: &str, desc: &str| {
        ComponentDef::new(name, desc)
            .connector("p", "Pin")
            .connector("n", "Pin")
            .variable("v", "V", None, "voltage drop")
            .variable("i", "A", None, "current p -> n")
            .equation("v = p.v - n.v")
            .equation("0 = p.i + n.i")
            .equation("i = p.i")
    };
    lib.add_component(
        one_port("Resistor", "Ohm's law")
            .parameter("R", "ohm", "1 ohm", "resistance")
            .equation("v = R*i"),
    );
    lib.add_component(
        one_port("Capacitor", "ideal capacitor")
            .parameter("C", "F", "1 F", "capacitance")
            .equation("i = C*der(v)"),
    );
    lib.add_component(
        ComponentDef::new("Ground", "reference")
            .connector("p", "Pin")
            .equation("p.v = 0"),
    );
    lib.add_component(
        ComponentDef::new("RC", "capacitor discharging through a resistor")
            .component("r", "Resistor", &[("R", "2 kohm")])
            .component("c", "Capacitor", &[("C", "50 uF")])
            .start("c", "v", "5 V")
            .component("gnd", "Ground", &[])
            .connect(&["r.p", "c.p"])
            .connect(&["r.n", "c.n", "gnd.p"]),
    );
    lib
}

#[test]
fn rust_defined_rc_discharge_matches_the_exponential() {
    let lib = library();
    let flat = flatten(&lib, "RC", &Location::builtin("test")).expect("flatten");
    let model = CompiledModel::compile(reduce(flat, ReduceOptions::default()).expect("reduce"))
        .expect("compile");
    let opts = SimOptions {
        t_end: 0.5,
        rtol: 1e-10,
        atol: 1e-12,
        output: OutputTimes::Interval(0.01),
        ..SimOptions::default()
    };
    let r = simulate(&model, &model.default_parameters(), &opts).expect("simulate");
    let tau = 2e3 * 50e-6; // R C = 0.1 s
    let v = r.series("c.v").expect("c.v recorded");
    for (t, v) in r.times.iter().zip(v) {
        let exact = 5.0 * (-t / tau).exp();
        // rtol 1e-10 on a smooth decay: global error stays well below 1e-7 V.
        assert!((v - exact).abs() < 1e-7, "t = {t}: {v} vs {exact}");
    }
}
