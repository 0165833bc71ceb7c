//! Sensors: read a frame's kinematics into named variables. Every sensor is massless and
//! transmits nothing (`f = t = 0` at its frame), so adding one never changes the motion.

use super::vec3::{dot, eq3, eq33, mat, mat_vec, vec, vec_variable, with_equations, zero};
use crate::model::ComponentDef;

/// A sensor with one frame `frame_a` that applies no load.
fn sensor(name: &str, description: &str) -> (ComponentDef, Vec<String>) {
    let d = ComponentDef::new(name, description).connector("frame_a", "Frame");
    let mut eqs = eq3(&vec("frame_a.f"), &zero());
    eqs.extend(eq3(&vec("frame_a.t"), &zero()));
    (d, eqs)
}

/// Position of frame_a's origin. Variables `r_x, r_y, r_z` (m), world coordinates.
pub fn absolute_position() -> ComponentDef {
    let (d, mut eqs) = sensor(
        "AbsolutePosition",
        "Position of a frame's origin, world coordinates",
    );
    let d = vec_variable(d, "r", "m", "origin position, world coordinates");
    eqs.extend(eq3(&vec("r"), &vec("frame_a.r")));
    with_equations(d, eqs)
}

/// Velocity of frame_a's origin. Variables `v_x, v_y, v_z` (m/s), world coordinates, and
/// `speed` (m/s), its magnitude.
pub fn absolute_velocity() -> ComponentDef {
    let (d, mut eqs) = sensor(
        "AbsoluteVelocity",
        "Velocity of a frame's origin, world coordinates",
    );
    let d = vec_variable(d, "v", "m/s", "origin velocity, world coordinates").variable(
        "speed",
        "m/s",
        None,
        "magnitude of the velocity",
    );
    eqs.extend(eq3(&vec("v"), &vec("frame_a.v")));
    eqs.push(format!("speed = sqrt({})", dot(&vec("v"), &vec("v"))));
    with_equations(d, eqs)
}

/// Orientation of frame_a. Variables `R_11..R_33` (1): world-to-frame coordinate transform,
/// so row `i` is the frame's `i`-th basis vector in world coordinates.
pub fn absolute_rotation() -> ComponentDef {
    let (mut d, mut eqs) = sensor(
        "AbsoluteRotation",
        "Rotation matrix of a frame (world to frame)",
    );
    for i in 1..=3 {
        for j in 1..=3 {
            d = d.variable(&format!("R_{i}{j}"), "1", None, "rotation matrix entry");
        }
    }
    eqs.extend(eq33(&mat("R"), &mat("frame_a.R")));
    with_equations(d, eqs)
}

/// Angular velocity of frame_a. Variables `w_*` (1/s) in world coordinates and `wb_*` (1/s) in
/// frame_a coordinates (`wb = R w`).
pub fn angular_velocity() -> ComponentDef {
    let (d, mut eqs) = sensor("AngularVelocity", "Angular velocity of a frame");
    let d = vec_variable(d, "w", "1/s", "angular velocity, world coordinates");
    let d = vec_variable(d, "wb", "1/s", "angular velocity, frame coordinates");
    eqs.extend(eq3(&vec("w"), &vec("frame_a.w")));
    eqs.extend(eq3(
        &vec("wb"),
        &mat_vec(&mat("frame_a.R"), &vec("frame_a.w")),
    ));
    with_equations(d, eqs)
}

/// Y-X-Z Euler angles of frame_a relative to the world (the grip-orientation convention of
/// McNally & McPhee 2018, Figure 3).
///
/// Definition: starting from the world axes, rotate by `alpha` about Y, then by `beta` about
/// the *new* X, then by `gamma` about the *newest* Z (intrinsic rotations), so the frame's
/// basis in world coordinates is `Q = Ry(alpha) Rx(beta) Rz(gamma)` and `R = Q^T`. Multiplying
/// out, `Q_13 = sin(alpha) cos(beta)`, `Q_33 = cos(alpha) cos(beta)`, `Q_23 = -sin(beta)`,
/// `Q_21 = cos(beta) sin(gamma)`, `Q_22 = cos(beta) cos(gamma)`, hence (with `Q_ij = R_ji`)
/// `alpha = atan2(R_31, R_33)`, `beta = atan2(-R_32, sqrt(R_12^2 + R_22^2))` in [-pi/2, pi/2],
/// `gamma = atan2(R_12, R_22)`. Singular at `beta = +-pi/2` (the frame's Z axis along the
/// world's Y): there `alpha` and `gamma` are not separately defined and the atan2 values jump.
/// Variables `alpha`, `beta`, `gamma` (rad).
pub fn euler_yxz() -> ComponentDef {
    let (d, mut eqs) = sensor("EulerYXZ", "Y-X-Z (intrinsic) Euler angles of a frame");
    let d = d
        .variable("alpha", "rad", None, "first rotation, about world Y")
        .variable("beta", "rad", None, "second rotation, about the new X")
        .variable("gamma", "rad", None, "third rotation, about the newest Z");
    eqs.push("alpha = atan2(frame_a.R_31, frame_a.R_33)".to_string());
    eqs.push("beta = atan2(-frame_a.R_32, sqrt(frame_a.R_12^2 + frame_a.R_22^2))".to_string());
    eqs.push("gamma = atan2(frame_a.R_12, frame_a.R_22)".to_string());
    with_equations(d, eqs)
}
