//! Applied loads: a force and a torque given as input variables, world coordinates.

use super::vec3::{eq3, scale, vec, vec_variable, with_equations};
use crate::model::ComponentDef;

/// A force and a torque applied to frame_b, world coordinates, given by the enclosing model
/// (equations for `F_*` and `T_*`).
///
/// Connector `frame_b` (Frame). Variables (inputs): `F_*` (N) force applied at frame_b's origin,
/// `T_*` (N m) torque. Equations: `frame_b.f = -F`, `frame_b.t = -T` (flows are positive into
/// this component, which delivers the load to whatever frame_b is connected to).
pub fn world_force() -> ComponentDef {
    let d = ComponentDef::new(
        "WorldForce",
        "Force and torque on a frame, world coordinates",
    )
    .connector("frame_b", "Frame");
    let d = vec_variable(d, "F", "N", "INPUT: applied force, world coordinates");
    let d = vec_variable(d, "T", "N*m", "INPUT: applied torque, world coordinates");
    let mut eqs = eq3(&vec("frame_b.f"), &scale("-1", &vec("F")));
    eqs.extend(eq3(&vec("frame_b.t"), &scale("-1", &vec("T"))));
    with_equations(d, eqs)
}
