//! The `Frame` connector: a coordinate system attached to a component, with its kinematics as
//! potentials and the force and torque acting through it as flows.
//!
//! Everything is resolved in **world** coordinates except the rotation matrix itself (which maps
//! world to frame coordinates). Why world: each component equation then mixes vectors of one
//! coordinate system only, so joints, offsets and bodies need no frame-to-frame transformations
//! of forces, and connection sets (which add flows component-wise) add vectors that are
//! expressed in the same basis. See docs/components/multibody.md.

use crate::model::ConnectorDef;

/// Potentials of a `Frame`, with their units, in declaration order.
pub const FRAME_POTENTIALS: [(&str, &str); 7] = [
    ("r", "m"),
    ("v", "m/s"),
    ("a", "m/s^2"),
    ("w", "1/s"),
    ("al", "1/s^2"),
    ("g", "m/s^2"),
    ("R", "1"),
];

/// The `Frame` connector type.
///
/// Potentials: `r_x..r_z` (m) origin position, `v_*` (m/s) origin velocity, `a_*` (m/s^2) origin
/// acceleration, `w_*` (1/s) angular velocity, `al_*` (1/s^2) angular acceleration, `g_*`
/// (m/s^2) the gravity vector (carried from the `World` so that bodies need no gravity
/// parameter), all world coordinates; `R_11..R_33` (1) the rotation matrix, `v_frame = R
/// v_world`. Flows: `f_*` (N) force and `t_*` (N m) torque about the origin, both world
/// coordinates, acting ON the component that owns the connector.
pub fn frame() -> ConnectorDef {
    let mut c = ConnectorDef::new(
        "Frame",
        "Multibody frame: world-resolved kinematics (potentials) and force/torque into the component (flows)",
    );
    for (name, unit) in FRAME_POTENTIALS {
        if name == "R" {
            for i in 1..=3 {
                for j in 1..=3 {
                    c = c.potential(&format!("R_{i}{j}"), unit);
                }
            }
        } else {
            for a in ["x", "y", "z"] {
                c = c.potential(&format!("{name}_{a}"), unit);
            }
        }
    }
    for (name, unit) in [("f", "N"), ("t", "N*m")] {
        for a in ["x", "y", "z"] {
            c = c.flow(&format!("{name}_{a}"), unit);
        }
    }
    c
}
