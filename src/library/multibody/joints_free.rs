//! Joints with a free rotation: `FreeJoint` (6 DOF) and `Spherical` (3 rotational DOF).
//!
//! The relative rotation is a quaternion `Q = (Q_0; Q_1, Q_2, Q_3)` (scalar part first), four
//! states, and the relative angular velocity `w_rel` (frame_b coordinates), three more. Why a
//! quaternion: every three-parameter description of a rotation (Euler or Cardan angles, a
//! rotation vector) has a singular attitude where its kinematic equation divides by zero
//! (Stuelpnagel 1964, "On the parametrization of the three-dimensional rotation group", SIAM
//! Review 6(4)), while the unit quaternions cover the rotations twice without one: the map
//! `Q -> R` below is a polynomial divided by `|Q|^2`, smooth wherever `Q != 0`, and the
//! kinematic equation is linear in `Q`.
//!
//! Equations, in the order the evaluation needs them:
//! 1. kinematics (Shuster 1993, "A survey of attitude representations", J. Astronaut. Sci.
//!    41(4); Diebel 2006, "Representing attitude", section 5), with the relative angular
//!    velocity `wq` in body (frame_b) coordinates: `der(Q) = 1/2 Q (x) (0, wq) + k_Q (1 - |Q|^2) Q`;
//! 2. the relative rotation `T` (frame_a to frame_b coordinates) from the normalised quaternion
//!    `Q/|Q|`, written as the quadratic form divided by `|Q|^2`, so `T` is exactly orthogonal
//!    whatever `|Q|` is;
//! 3. frame_b's rotation, angular velocity and acceleration from frame_a's (`w_rel` is
//!    resolved in world coordinates, see [`free_joint`]; the quaternion is driven by the same
//!    vector in frame_b coordinates, `wq = R_b w_rel`);
//! 4. (FreeJoint only) the translation, also world-resolved;
//! 5. the loads: the joint transmits what its free directions cannot, nothing for a free joint.
//!
//! Norm handling: the exact solution of step 1 keeps `|Q| = 1` (the quaternion product term is
//! orthogonal to `Q`), so `|Q|` drifts by the integration error only. The Baumgarte-style term
//! `k_Q (1 - |Q|^2) Q` pulls it back (linearised, `n = |Q|^2` obeys `der(n) = 2 k_Q (1 - n)`).
//! It is radial, and the product term is homogeneous of degree one in `Q`, so it changes only the
//! length of `Q`, never its direction: `T` (built from `Q/|Q|`) is the same for any `k_Q`.

use super::bodies::{force_balance, pass_through};
use super::vec3::{
    add, eq3, eq33, mat, mat_mat, mat_vec, vec, vec_variable, with_equations, zero, M3, V3,
};
use crate::model::ComponentDef;

/// Names of the quaternion states, scalar part first.
const QUAT: [&str; 4] = ["Q_0", "Q_1", "Q_2", "Q_3"];

/// Default of the norm-stabilisation gain `k_Q` (1/s): the radial relaxation time
/// `1/(2 k_Q)` = 0.5 s. Why 1: the term only has to stop the slow drift of `|Q|` by integration
/// error, which grows over many steps; a large gain would add a fast eigenvalue `-2 k_Q` (a
/// stiff mode the step size must resolve for accuracy of `|Q|`), a tiny one would let the drift
/// accumulate. It never affects the rotation itself.
const K_Q_DEFAULT: &str = "1 /s";

/// `der(Q) = 1/2 Q (x) (0, w) + k_Q (1 - |Q|^2) Q`, expanded (Hamilton product, scalar first).
fn quaternion_kinematics(w: &V3) -> Vec<String> {
    let [q0, q1, q2, q3] = QUAT;
    let [w1, w2, w3] = [&w[0], &w[1], &w[2]];
    let stab = format!("k_Q*(1 - ({q0}^2 + {q1}^2 + {q2}^2 + {q3}^2))");
    vec![
        format!("der({q0}) = -0.5*({q1}*{w1} + {q2}*{w2} + {q3}*{w3}) + {stab}*{q0}"),
        format!("der({q1}) = 0.5*({q0}*{w1} + {q2}*{w3} - {q3}*{w2}) + {stab}*{q1}"),
        format!("der({q2}) = 0.5*({q0}*{w2} + {q3}*{w1} - {q1}*{w3}) + {stab}*{q2}"),
        format!("der({q3}) = 0.5*({q0}*{w3} + {q1}*{w2} - {q2}*{w1}) + {stab}*{q3}"),
    ]
}

/// The frame_a-to-frame_b coordinate transform of the quaternion, `T = A(Q)^T / |Q|^2`, where
/// `A(Q)` is the rotation whose columns are frame_b's axes in frame_a coordinates (Diebel 2006,
/// section 5, whose attitude matrix, like Shuster's, is our `T`). For `Q = (cos(θ/2);
/// sin(θ/2) u)` this is `vec3::rotation_to_child(u, θ)`, the transposed Rodrigues matrix, so the
/// two joint families agree on what a rotation means.
fn quaternion_transform() -> M3 {
    let [q0, q1, q2, q3] = QUAT;
    let n = format!("({q0}^2 + {q1}^2 + {q2}^2 + {q3}^2)");
    let e = |s: String| format!("({s})/{n}");
    [
        [
            e(format!("{q0}^2 + {q1}^2 - {q2}^2 - {q3}^2")),
            e(format!("2*({q1}*{q2} + {q0}*{q3})")),
            e(format!("2*({q1}*{q3} - {q0}*{q2})")),
        ],
        [
            e(format!("2*({q1}*{q2} - {q0}*{q3})")),
            e(format!("{q0}^2 - {q1}^2 + {q2}^2 - {q3}^2")),
            e(format!("2*({q2}*{q3} + {q0}*{q1})")),
        ],
        [
            e(format!("2*({q1}*{q3} + {q0}*{q2})")),
            e(format!("2*({q2}*{q3} - {q0}*{q1})")),
            e(format!("{q0}^2 - {q1}^2 - {q2}^2 + {q3}^2")),
        ],
    ]
}

/// Declarations and equations of the rotational part shared by both joints: the quaternion and
/// relative angular velocity states, `k_Q`, `T`, `wq` and frame_b's `R`, `w` and `al`.
fn rotational_part(d: ComponentDef) -> (ComponentDef, Vec<String>) {
    let mut d = d.parameter(
        "k_Q",
        "1/s",
        K_Q_DEFAULT,
        "quaternion norm stabilisation gain (relaxation time 1/(2 k_Q))",
    );
    for (i, q) in QUAT.iter().enumerate() {
        let start = if i == 0 { "1" } else { "0" };
        d = d.variable(
            q,
            "1",
            Some(start),
            "relative rotation quaternion, scalar part first (state)",
        );
    }
    for a in ["x", "y", "z"] {
        d = d.variable(
            &format!("w_rel_{a}"),
            "1/s",
            Some("0 /s"),
            "w_b - w_a: relative angular velocity, world coordinates (state)",
        );
    }
    d = vec_variable(
        d,
        "z_rel",
        "1/s^2",
        "der(w_rel) = al_b - al_a, world coordinates",
    );
    d = vec_variable(
        d,
        "wq",
        "1/s",
        "relative angular velocity, frame_b coordinates (drives the quaternion)",
    );
    for i in 1..=3 {
        for j in 1..=3 {
            d = d.variable(
                &format!("T_{i}{j}"),
                "1",
                None,
                "relative rotation: frame_a-to-frame_b coordinate transform",
            );
        }
    }
    let (w_rel, wq) = (vec("w_rel"), vec("wq"));
    let mut eqs = quaternion_kinematics(&wq);
    eqs.extend(eq3(&der_vec("w_rel"), &vec("z_rel")));
    eqs.extend(eq33(&mat("T"), &quaternion_transform()));
    let rb = mat("frame_b.R");
    eqs.extend(eq33(&rb, &mat_mat(&mat("T"), &mat("frame_a.R"))));
    eqs.extend(eq3(&wq, &mat_vec(&rb, &w_rel)));
    for (x, rel) in [("w", "w_rel"), ("al", "z_rel")] {
        let (b, a) = (vec(&format!("frame_b.{x}")), vec(&format!("frame_a.{x}")));
        eqs.extend(eq3(&b, &add(&a, &vec(rel))));
    }
    (d, eqs)
}

/// `vec3::vec` for `der(name_x)` etc.: the derivative of a vector variable.
fn der_vec(name: &str) -> V3 {
    vec(name).map(|v| format!("der({v})"))
}

/// A free (6-DOF) joint: frame_b moves freely relative to frame_a. Put it between the `World`
/// and a `Body` to make a free-flying body.
///
/// Connectors: `frame_a`, `frame_b` (Frame).
/// Parameters: `k_Q` (1/s, default 1): quaternion norm stabilisation gain (module docs).
/// Variables (states, whose `start` values are the initial conditions):
/// `r_rel_*` (m) = `r_b - r_a` and `v_rel_*` (m/s) = `der(r_rel)` = `v_b - v_a`, **world
/// coordinates**; `Q_0..Q_3` (1) relative rotation quaternion, scalar first, default (1, 0, 0,
/// 0), start it with `|Q| = 1`; `w_rel_*` (1/s) = `w_b - w_a`, **world coordinates**.
/// Algebraic: `a_rel_*` (m/s^2) = `der(v_rel)`, `z_rel_*` (1/s^2) = `der(w_rel)`; `T_11..T_33`
/// the relative rotation (frame_a to frame_b coordinates, `R_b = T R_a`); `wq_*` (1/s) the
/// relative angular velocity in frame_b coordinates, `R_b w_rel`, which drives the quaternion.
/// Why world coordinates for the velocity states: the time derivative of a world-resolved
/// difference is the difference of the world-resolved derivatives, so `v_b = v_a + v_rel`,
/// `a_b = a_a + a_rel`, `w_b = w_a + w_rel`, `al_b = al_a + z_rel` carry no transport or
/// Coriolis terms and the six accelerations enter with unit coefficients, which the structural
/// pipeline solves outright (resolved in frame_a or frame_b they would enter through `R`, a
/// 3x3 block per vector left to the integrator).
/// Equations: the rotation as in the module docs, the four sums above, `r_b = r_a + r_rel`;
/// no load passes: `f_b = 0`, `t_b = 0`, `f_a + f_b = 0`, `t_a + t_b = 0`. The zero loads at
/// frame_b close the dynamics: the body on frame_b must get the force and torque that the rest
/// of the system applies at that frame, so its Newton-Euler equations give the accelerations.
pub fn free_joint() -> ComponentDef {
    let d = ComponentDef::new(
        "FreeJoint",
        "Free 6-DOF joint: relative translation and quaternion rotation",
    )
    .connector("frame_a", "Frame")
    .connector("frame_b", "Frame");
    let (mut d, mut eqs) = rotational_part(d);
    for (name, unit, start, what) in [
        ("r_rel", "m", "0 m", "r_b - r_a, world coordinates (state)"),
        (
            "v_rel",
            "m/s",
            "0 m/s",
            "der(r_rel) = v_b - v_a, world coordinates (state)",
        ),
    ] {
        for a in ["x", "y", "z"] {
            d = d.variable(&format!("{name}_{a}"), unit, Some(start), what);
        }
    }
    d = vec_variable(
        d,
        "a_rel",
        "m/s^2",
        "der(v_rel) = a_b - a_a, world coordinates",
    );
    eqs.extend(eq3(&der_vec("r_rel"), &vec("v_rel")));
    eqs.extend(eq3(&der_vec("v_rel"), &vec("a_rel")));
    for (x, rel) in [("r", "r_rel"), ("v", "v_rel"), ("a", "a_rel")] {
        let (b, a) = (vec(&format!("frame_b.{x}")), vec(&format!("frame_a.{x}")));
        eqs.extend(eq3(&b, &add(&a, &vec(rel))));
    }
    eqs.extend(pass_through("frame_a", "frame_b", &["g"], false));
    eqs.extend(eq3(&vec("frame_b.f"), &zero()));
    eqs.extend(eq3(&vec("frame_b.t"), &zero()));
    eqs.extend(force_balance("frame_a", "frame_b"));
    eqs.extend(torque_balance());
    with_equations(d, eqs)
}

/// A spherical (ball) joint: frame_b's origin coincides with frame_a's and frame_b rotates
/// freely about it.
///
/// Connectors: `frame_a`, `frame_b` (Frame).
/// Parameters: `k_Q` (1/s, default 1), as for `FreeJoint`.
/// Variables: `Q_0..Q_3` (1), `w_rel_*` (1/s, world coordinates) states, `z_rel_*` (1/s^2),
/// `T_*`, `wq_*`, all as for `FreeJoint`.
/// Equations: the rotation as in the module docs, equal origin motion; the joint passes the
/// force on (`f_a + f_b = 0`) but no torque: `t_b = 0`, `t_a + t_b = 0` (as Modelica.Mechanics.
/// MultiBody.Joints.Spherical, MSL 4.0, with its states in the joint).
pub fn spherical() -> ComponentDef {
    let d = ComponentDef::new(
        "Spherical",
        "Spherical (ball) joint: rotation by a quaternion about a common origin",
    )
    .connector("frame_a", "Frame")
    .connector("frame_b", "Frame");
    let (d, mut eqs) = rotational_part(d);
    eqs.extend(pass_through(
        "frame_a",
        "frame_b",
        &["r", "v", "a", "g"],
        false,
    ));
    eqs.extend(eq3(&vec("frame_b.t"), &zero()));
    eqs.extend(force_balance("frame_a", "frame_b"));
    eqs.extend(torque_balance());
    with_equations(d, eqs)
}

/// `t_a + t_b = 0`: the joint itself is massless.
fn torque_balance() -> Vec<String> {
    let (ta, tb) = (vec("frame_a.t"), vec("frame_b.t"));
    (0..3)
        .map(|i| format!("{} + {} = 0", ta[i], tb[i]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_kinematics_is_hamilton_product_with_body_rate() {
        let eqs = quaternion_kinematics(&vec("w"));
        assert!(eqs[0].starts_with("der(Q_0) = -0.5*(Q_1*w_x + Q_2*w_y + Q_3*w_z)"));
        assert!(eqs[3].starts_with("der(Q_3) = 0.5*(Q_0*w_z + Q_1*w_y - Q_2*w_x)"));
    }

    #[test]
    fn transform_is_divided_by_the_squared_norm() {
        let t = quaternion_transform();
        assert_eq!(
            t[0][1],
            "(2*(Q_1*Q_2 + Q_0*Q_3))/(Q_0^2 + Q_1^2 + Q_2^2 + Q_3^2)"
        );
    }
}
