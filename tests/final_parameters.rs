//! `final` parameters at run time: the compiled golfer's parameter table marks its derived
//! parameters not settable, `ParamSet` refuses them by id and by name while what they are derived
//! from can be set (and they follow it), and a swing file cannot drive a golfer that declares one
//! of the swing's own parameters final. (The flatten-time error for a modification of a final
//! parameter is a case of tests/model_errors.rs; the CLI's exit code 2 for `--set` is there too.)

mod common;

use std::path::Path;

use common::{compile, repo_path};
use fairway::golf::swing::{self, SwingError, SwingModel};
use fairway::sim::ParamSetError;

const GOLFER: &str = "models/golf/golfer.toml";

#[test]
fn param_set_refuses_a_final_parameter_and_says_which() {
    let (_, model) = compile(GOLFER);
    for name in [
        "split.T_h",
        "split.T_v",
        "P_on_down",
        "TS_on_down",
        "L_arm",
        "q0_wrist",
    ] {
        let id = model.param_id(name).expect(name);
        assert!(!model.params()[id].settable, "{name} is final in {GOLFER}");
        let mut set = model.param_set();
        let e = set.set(id, 5.0).expect_err(name);
        assert_eq!(
            e,
            ParamSetError::Final {
                model: "Golfer".into(),
                name: name.into()
            }
        );
        assert!(
            e.to_string().contains(&format!("`{name}`")) && e.to_string().contains("final"),
            "{e}"
        );
        let by_name = set.set_by_name(name, 5.0).expect_err(name);
        assert_eq!(by_name, e);
        assert_eq!(set.get(id), None, "a refused value is not kept");
    }
}

#[test]
fn what_a_final_parameter_is_derived_from_can_be_set_and_it_follows() {
    let (_, model) = compile(GOLFER);
    let id = |name: &str| model.param_id(name).expect(name);
    for free in ["split.T_s", "split.r", "T_s", "r", "H", "P_off_back"] {
        assert!(model.params()[id(free)].settable, "{free} is not final");
    }
    let mut set = model.param_set();
    set.set_by_name("T_s", 120.0).expect("T_s is free");
    set.set_by_name("r", 0.75).expect("r is free");
    set.set_by_name("P_off_back", 0.7)
        .expect("P_off_back is free");
    let p = set.values();
    let t_h = p[id("split.T_h").index()];
    let t_v = p[id("split.T_v").index()];
    let tau_deact = p[id("tau_deact").index()];
    // [McNally2018] eqs. 2-3 and the tau_deact rule of §2.3, recomputed from what was set.
    assert!((t_h - (120.0_f64.powi(2) / (1.0 + 0.75_f64.powi(2))).sqrt()).abs() < 1e-12);
    assert!((t_v - 0.75 * t_h).abs() < 1e-12);
    assert!((p[id("P_on_down").index()] - (0.7 + tau_deact)).abs() < 1e-12);
}

#[test]
fn a_swing_file_cannot_set_a_parameter_the_golfer_declares_final() {
    // The golfer with `h_p`, which every swing file sets (Table 1), declared final.
    let text = std::fs::read_to_string(repo_path(GOLFER)).expect("golfer.toml");
    let uses = format!(
        "uses = [{:?}, {:?}]",
        repo_path("models/library/actuators.toml"),
        repo_path("models/golf/club_rigid.toml")
    );
    let decl = r#"h_p = { unit = "1", value = 0.496,"#;
    assert_eq!(text.matches(decl).count(), 1, "h_p's declaration moved");
    let text = text
        .replace(
            r#"uses = ["../library/actuators.toml", "club_rigid.toml"]"#,
            &uses,
        )
        .replace(decl, r#"h_p = { unit = "1", value = 0.496, final = true,"#);
    let dir = tempfile::tempdir().expect("temporary directory");
    let golfer = dir.path().join("golfer_final_h_p.toml");
    std::fs::write(&golfer, text).expect("write the golfer");

    let model = SwingModel::new(Some(golfer.as_path()), None::<&Path>).expect("compiles");
    let e = model
        .simulate(
            &swing::table1().expect("table 1"),
            1.1,
            1e-3,
            &model.params(),
        )
        .expect_err("h_p is final");
    assert!(
        matches!(&e, SwingError::Timing { name, source: ParamSetError::Final { .. } } if name == "h_p"),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("swing file") && msg.contains("`h_p`") && msg.contains("final"),
        "{msg}"
    );
}
