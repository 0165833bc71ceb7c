//! The world frame, rigid offsets between frames, and the rigid body.
//!
//! Conventions (docs/components/multibody.md): vectors are world-resolved, `R` maps world to
//! frame coordinates, flows are the force and torque the rest of the system applies ON the
//! component at the frame origin.

use super::vec3::{
    add, cross, dot, eq3, eq33, mat, mat_mat, mat_t_vec, mat_vec, rotation_to_child, scale, sub,
    vec, vec_parameter, vec_variable, with_equations, zero, M3,
};
use crate::model::ComponentDef;

/// Equations `b.X = a.X` for the listed vector potentials and, if `rotation`, for `R`.
pub(super) fn pass_through(a: &str, b: &str, vectors: &[&str], rotation: bool) -> Vec<String> {
    let mut eqs = Vec::new();
    for v in vectors {
        eqs.extend(eq3(&vec(&format!("{b}.{v}")), &vec(&format!("{a}.{v}"))));
    }
    if rotation {
        eqs.extend(eq33(&mat(&format!("{b}.R")), &mat(&format!("{a}.R"))));
    }
    eqs
}

/// `f_a + f_b = 0` (and the same for torques when `torques`): a massless element passes its
/// load on.
pub(super) fn force_balance(a: &str, b: &str) -> Vec<String> {
    let (fa, fb) = (vec(&format!("{a}.f")), vec(&format!("{b}.f")));
    (0..3)
        .map(|i| format!("{} + {} = 0", fa[i], fb[i]))
        .collect()
}

/// The inertial frame.
///
/// Connector `frame_b` (Frame): r = 0, R = I, v = w = a = al = 0, g = the gravity parameter.
/// Parameters `g_x, g_y, g_z` (m/s^2), default (0, 0, -9.80665): z is up and the magnitude is
/// standard gravity (3rd CGPM, 1901). Gravity travels to every frame through the connector's
/// `g` potentials, so it is set once here.
pub fn world() -> ComponentDef {
    let d = ComponentDef::new("World", "Inertial frame with uniform gravity")
        .connector("frame_b", "Frame");
    let d = vec_parameter(
        d,
        "g",
        "m/s^2",
        ["0 m/s^2", "0 m/s^2", "-9.80665 m/s^2"],
        "gravity acceleration, world coordinates (standard gravity, 3rd CGPM 1901; z up)",
    );
    let mut eqs = Vec::new();
    for v in ["r", "v", "a", "w", "al"] {
        eqs.extend(eq3(&vec(&format!("frame_b.{v}")), &zero()));
    }
    eqs.extend(eq3(&vec("frame_b.g"), &vec("g")));
    let identity: M3 =
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| (if i == j { "1" } else { "0" }).to_string()));
    eqs.extend(eq33(&mat("frame_b.R"), &identity));
    with_equations(d, eqs)
}

/// A rigid, massless offset: frame_b is frame_a moved by `r` (frame_a coordinates).
///
/// Connectors `frame_a`, `frame_b` (Frame). Parameters `r_x, r_y, r_z` (m), default 0.
/// Variables `d_x, d_y, d_z` (m): the offset in world coordinates, `d = R_a^T r`.
/// Equations (rigid-body kinematics, e.g. Shabana, "Dynamics of Multibody Systems", 4th ed.,
/// section 2.6): `r_b = r_a + d`, `v_b = v_a + w x d`, `a_b = a_a + al x d + w x (w x d)`, equal
/// orientation and angular motion; `f_a + f_b = 0`, `t_a + t_b + d x f_b = 0` (moments about
/// frame_a's origin).
pub fn fixed_translation() -> ComponentDef {
    let d = ComponentDef::new(
        "FixedTranslation",
        "Rigid massless offset between two frames",
    )
    .connector("frame_a", "Frame")
    .connector("frame_b", "Frame");
    let d = vec_parameter(
        d,
        "r",
        "m",
        ["0 m", "0 m", "0 m"],
        "offset of frame_b, frame_a coordinates",
    );
    let d = vec_variable(
        d,
        "d",
        "m",
        "offset of frame_b from frame_a, world coordinates",
    );
    let (dv, w, al) = (vec("d"), vec("frame_a.w"), vec("frame_a.al"));
    let mut eqs = eq3(&dv, &mat_t_vec(&mat("frame_a.R"), &vec("r")));
    eqs.extend(eq3(&vec("frame_b.r"), &add(&vec("frame_a.r"), &dv)));
    eqs.extend(eq3(
        &vec("frame_b.v"),
        &add(&vec("frame_a.v"), &cross(&w, &dv)),
    ));
    let acc = add(&cross(&al, &dv), &cross(&w, &cross(&w, &dv)));
    eqs.extend(eq3(&vec("frame_b.a"), &add(&vec("frame_a.a"), &acc)));
    eqs.extend(pass_through("frame_a", "frame_b", &["w", "al", "g"], true));
    eqs.extend(force_balance("frame_a", "frame_b"));
    let moment = cross(&dv, &vec("frame_b.f"));
    let (ta, tb) = (vec("frame_a.t"), vec("frame_b.t"));
    eqs.extend((0..3).map(|i| format!("{} + {} + {} = 0", ta[i], tb[i], moment[i])));
    with_equations(d, eqs)
}

/// A constant rotation: frame_b is frame_a rotated by `angle` about the axis `n` (frame_a
/// coordinates), right-handed.
///
/// Connectors `frame_a`, `frame_b` (Frame). Parameters `n_x, n_y, n_z` (1), default (0, 0, 1),
/// normalised internally; `angle` (rad), default 0. Derived parameters (do not set): `u_*` the
/// unit axis and `T_11..T_33`, the frame_a-to-frame_b coordinate transform
/// `T = cos(angle) I - sin(angle) [u]x + (1 - cos(angle)) u u^T` (transposed Rodrigues formula).
/// Equations: `R_b = T R_a`, everything else equal; `f_a + f_b = 0`, `t_a + t_b = 0`.
pub fn fixed_rotation() -> ComponentDef {
    let d = ComponentDef::new("FixedRotation", "Constant rotation between two frames")
        .connector("frame_a", "Frame")
        .connector("frame_b", "Frame")
        .parameter("angle", "rad", "0 rad", "rotation angle of frame_b about n");
    let mut d = vec_parameter(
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
    let t = rotation_to_child(&vec("u"), "angle");
    for (i, row) in t.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            d = d.parameter(
                &format!("T_{}{}", i + 1, j + 1),
                "1",
                value,
                "derived: frame_a-to-frame_b coordinate transform",
            );
        }
    }
    let mut eqs = eq33(&mat("frame_b.R"), &mat_mat(&mat("T"), &mat("frame_a.R")));
    eqs.extend(pass_through(
        "frame_a",
        "frame_b",
        &["r", "v", "a", "w", "al", "g"],
        false,
    ));
    eqs.extend(force_balance("frame_a", "frame_b"));
    let (ta, tb) = (vec("frame_a.t"), vec("frame_b.t"));
    eqs.extend((0..3).map(|i| format!("{} + {} = 0", ta[i], tb[i])));
    with_equations(d, eqs)
}

/// The inertia tensor about the centre of mass in body coordinates, as parameter names
/// (symmetric: `I_21` is `I_12`).
fn inertia() -> M3 {
    let n = |s: &str| s.to_string();
    [
        [n("I_11"), n("I_12"), n("I_13")],
        [n("I_12"), n("I_22"), n("I_23")],
        [n("I_13"), n("I_23"), n("I_33")],
    ]
}

/// A rigid body with its frame `frame_a` at a body-fixed point.
///
/// Connector `frame_a` (Frame). Parameters: `m` (kg, default 1), `r_cm_x..z` (m, default 0)
/// the centre of mass in frame_a coordinates, `I_11, I_22, I_33, I_12, I_13, I_23` (kg m^2) the
/// symmetric inertia tensor about the centre of mass in frame_a coordinates (defaults 1e-3 on the
/// diagonal, 0 off it: a small, non-singular tensor, Modelica's default).
/// Variables: `c_*` (m) CoM offset in world coordinates; `wb_*` (1/s), `alb_*` (1/s^2) angular
/// velocity and acceleration in body coordinates; `tb_*` (N m) the Euler torque about the CoM
/// in body coordinates; `K` (J) kinetic and `U` (J) potential energy (zero at the world origin).
/// Equations (Newton-Euler, e.g. Shabana, "Dynamics of Multibody Systems", 4th ed., section
/// 3.6): `f = m (a + al x c + w x (w x c) - g)`, `tb = I alb + wb x (I wb)`,
/// `t = R^T tb + c x f` (moment about frame_a's origin: the body's equation about the CoM plus
/// the moment of `f`, which acts at the origin, about the CoM reversed).
pub fn body() -> ComponentDef {
    let mut d = ComponentDef::new("Body", "Rigid body: mass, centre of mass, inertia tensor")
        .connector("frame_a", "Frame")
        .parameter("m", "kg", "1 kg", "mass");
    d = vec_parameter(
        d,
        "r_cm",
        "m",
        ["0 m", "0 m", "0 m"],
        "centre of mass, frame_a coordinates",
    );
    for (name, value) in [
        ("I_11", "1e-3"),
        ("I_22", "1e-3"),
        ("I_33", "1e-3"),
        ("I_12", "0"),
        ("I_13", "0"),
        ("I_23", "0"),
    ] {
        d = d.parameter(
            name,
            "kg*m^2",
            value,
            "inertia tensor about the CoM, frame_a coordinates",
        );
    }
    d = vec_variable(d, "c", "m", "centre of mass offset, world coordinates");
    d = vec_variable(d, "wb", "1/s", "angular velocity, body coordinates");
    d = vec_variable(d, "alb", "1/s^2", "angular acceleration, body coordinates");
    d = vec_variable(
        d,
        "tb",
        "N*m",
        "Euler torque about the CoM, body coordinates",
    );
    d = d.variable("K", "J", None, "kinetic energy").variable(
        "U",
        "J",
        None,
        "potential energy in the gravity field, zero at r = 0",
    );
    let (r, c, w, al) = (
        mat("frame_a.R"),
        vec("c"),
        vec("frame_a.w"),
        vec("frame_a.al"),
    );
    let (wb, alb, i) = (vec("wb"), vec("alb"), inertia());
    let mut eqs = eq3(&c, &mat_t_vec(&r, &vec("r_cm")));
    let a_cm = add(
        &vec("frame_a.a"),
        &add(&cross(&al, &c), &cross(&w, &cross(&w, &c))),
    );
    eqs.extend(eq3(
        &vec("frame_a.f"),
        &scale("m", &sub(&a_cm, &vec("frame_a.g"))),
    ));
    eqs.extend(eq3(&wb, &mat_vec(&r, &w)));
    eqs.extend(eq3(&alb, &mat_vec(&r, &al)));
    eqs.extend(eq3(
        &vec("tb"),
        &add(&mat_vec(&i, &alb), &cross(&wb, &mat_vec(&i, &wb))),
    ));
    eqs.extend(eq3(
        &vec("frame_a.t"),
        &add(&mat_t_vec(&r, &vec("tb")), &cross(&c, &vec("frame_a.f"))),
    ));
    let v_cm = add(&vec("frame_a.v"), &cross(&w, &c));
    eqs.push(format!(
        "K = 0.5*m*({}) + 0.5*({})",
        dot(&v_cm, &v_cm),
        dot(&wb, &mat_vec(&i, &wb))
    ));
    eqs.push(format!(
        "U = -m*({})",
        dot(&vec("frame_a.g"), &add(&vec("frame_a.r"), &c))
    ));
    with_equations(d, eqs)
}
