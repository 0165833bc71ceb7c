//! Joints: the only multibody components with states. A tree therefore reaches the integrator
//! in joint coordinates: each joint's angle `q` and rate `qd` are states, its acceleration `qdd`
//! is the unknown the structural pipeline tears the dynamics on, and every frame's position,
//! velocity and acceleration follows algebraically from them.

use super::bodies::{force_balance, pass_through};
use super::vec3::{
    add, cross, dot, eq3, eq33, mat, mat_mat, mat_t_vec, rotation_to_child, scale, vec,
    vec_parameter, vec_variable, with_equations,
};
use crate::model::ComponentDef;

/// A revolute (hinge) joint: frame_b rotates relative to frame_a by the angle `q` about the axis
/// `n` (frame_a coordinates), right-handed.
///
/// Connectors: `frame_a`, `frame_b` (Frame); `axis` (Flange): `axis.phi = q`, and the torque
/// `axis.tau` that enters through the flange drives frame_b about the axis, with its reaction on
/// frame_a (the flange's 1-D support is frame_a; an open flange is a free joint).
/// Parameters: `n_x, n_y, n_z` (1), default (0, 0, 1), normalised internally (derived `u_*`).
/// Variables: `q` (rad) angle and `qd` (1/s) rate, the states (start values are the initial
/// conditions); `qdd` (1/s^2) acceleration; `tau` (N m) drive torque about the axis;
/// `nw_*` (1) the axis in world coordinates.
/// Equations: `R_b = T(q) R_a` with `T` the transposed Rodrigues matrix,
/// `w_b = w_a + nw qd`, `al_b = al_a + nw qdd + (w_a x nw) qd` (d/dt of `nw = R_a^T u` is
/// `w_a x nw`), equal origin motion; `f_a + f_b = 0`, `t_a + t_b = 0`, and the axial torque
/// balance of the frame_b side `t_b . nw + tau = 0` (as Modelica.Mechanics.MultiBody.Joints.
/// Revolute, MSL 4.0: `tau = -frame_b.t * e`).
pub fn revolute() -> ComponentDef {
    let mut d = ComponentDef::new(
        "Revolute",
        "Revolute joint with a rotational flange on its axis",
    )
    .connector("frame_a", "Frame")
    .connector("frame_b", "Frame")
    .connector("axis", "Flange");
    d = vec_parameter(
        d,
        "n",
        "1",
        ["0", "0", "1"],
        "rotation axis, frame_a coordinates",
    );
    let norm = "sqrt(n_x^2 + n_y^2 + n_z^2)";
    for a in ["x", "y", "z"] {
        d = d.parameter(
            &format!("u_{a}"),
            "1",
            &format!("n_{a}/{norm}"),
            "derived: unit axis",
        );
    }
    d = d
        .variable("q", "rad", Some("0 rad"), "joint angle (state)")
        .variable("qd", "1/s", Some("0 /s"), "joint rate (state)")
        .variable("qdd", "1/s^2", None, "joint acceleration")
        .variable(
            "tau",
            "N*m",
            None,
            "drive torque about the axis, from the flange",
        );
    d = vec_variable(d, "nw", "1", "joint axis, world coordinates");
    let (nw, wa) = (vec("nw"), vec("frame_a.w"));
    let mut eqs = vec![
        "der(q) = qd".to_string(),
        "der(qd) = qdd".to_string(),
        "axis.phi = q".to_string(),
        "tau = axis.tau".to_string(),
    ];
    eqs.extend(eq3(&nw, &mat_t_vec(&mat("frame_a.R"), &vec("u"))));
    let t = rotation_to_child(&vec("u"), "q");
    eqs.extend(eq33(&mat("frame_b.R"), &mat_mat(&t, &mat("frame_a.R"))));
    eqs.extend(pass_through(
        "frame_a",
        "frame_b",
        &["r", "v", "a", "g"],
        false,
    ));
    eqs.extend(eq3(&vec("frame_b.w"), &add(&wa, &scale("qd", &nw))));
    let al = add(&scale("qdd", &nw), &scale("qd", &cross(&wa, &nw)));
    eqs.extend(eq3(&vec("frame_b.al"), &add(&vec("frame_a.al"), &al)));
    eqs.extend(force_balance("frame_a", "frame_b"));
    let (ta, tb) = (vec("frame_a.t"), vec("frame_b.t"));
    eqs.extend((0..3).map(|i| format!("{} + {} = 0", ta[i], tb[i])));
    eqs.push(format!("{} + tau = 0", dot(&tb, &nw)));
    with_equations(d, eqs)
}

/// A universal (Cardan) joint: a revolute about `n_a` (frame_a coordinates) followed by one
/// about `n_b` (coordinates of the frame after the first rotation), as two `Revolute`s in series.
///
/// Connectors: `frame_a`, `frame_b` (Frame); `axis_a`, `axis_b` (Flange) of the two revolutes.
/// Parameters: `n_a_*` (1), default (1, 0, 0); `n_b_*` (1), default (0, 1, 0).
/// Sub-components `rev_a`, `rev_b` (Revolute): the states are `rev_a.q, rev_a.qd, rev_b.q,
/// rev_b.qd` (set start values with dotted names, `"rev_a.q"`).
pub fn universal() -> ComponentDef {
    let mut d = ComponentDef::new("Universal", "Universal joint: two revolutes in series")
        .connector("frame_a", "Frame")
        .connector("frame_b", "Frame")
        .connector("axis_a", "Flange")
        .connector("axis_b", "Flange");
    d = vec_parameter(
        d,
        "n_a",
        "1",
        ["1", "0", "0"],
        "first axis, frame_a coordinates",
    );
    d = vec_parameter(
        d,
        "n_b",
        "1",
        ["0", "1", "0"],
        "second axis, intermediate frame coordinates",
    );
    d.component(
        "rev_a",
        "Revolute",
        &[("n_x", "n_a_x"), ("n_y", "n_a_y"), ("n_z", "n_a_z")],
    )
    .component(
        "rev_b",
        "Revolute",
        &[("n_x", "n_b_x"), ("n_y", "n_b_y"), ("n_z", "n_b_z")],
    )
    .connect(&["frame_a", "rev_a.frame_a"])
    .connect(&["rev_a.frame_b", "rev_b.frame_a"])
    .connect(&["rev_b.frame_b", "frame_b"])
    .connect(&["axis_a", "rev_a.axis"])
    .connect(&["axis_b", "rev_b.axis"])
}
