//! 1-D rotational mechanics, after Modelica.Mechanics.Rotational (MSL 4.0): the `Flange`
//! connector and the elements a joint drive needs.
//!
//! Sign convention (docs/conventions.md): `tau` is the torque INTO the component through the
//! flange, so a source that applies `T` to what it is connected to has `flange.tau = -T`.
//! Two-flange elements follow MSL's `PartialCompliant`: `phi_rel = flange_b.phi - flange_a.phi`,
//! `tau = flange_b.tau = -flange_a.tau`.
//!
//! On a multibody joint's `axis` flange the 1-D world is the joint's own: angles are the joint
//! angle and every reaction torque (a `Fixed`, a source) acts on the joint's frame_a. The engine
//! has no index reduction, so a flange angle that is constrained algebraically (`Fixed`) must
//! not be differentiated: `Damper`/`SpringDamper` need states on both sides (joint axes or
//! inertias); to damp a joint against its support use `JointSpringDamper` (one flange).

use crate::model::{ComponentDef, ConnectorDef, Library};

/// The `Flange` connector: potential `phi` (rad) absolute angle, flow `tau` (N m) cut torque
/// into the component.
pub fn flange() -> ConnectorDef {
    ConnectorDef::new(
        "Flange",
        "1-D rotational flange: absolute angle and the cut torque into the component",
    )
    .potential("phi", "rad")
    .flow("tau", "N*m")
}

/// A flange held at the angle `phi0` (rad, default 0); its torque is whatever holds it.
pub fn fixed() -> ComponentDef {
    ComponentDef::new("Fixed", "Flange fixed at a constant angle (the support)")
        .connector("flange", "Flange")
        .parameter("phi0", "rad", "0 rad", "angle of the flange")
        .equation("flange.phi = phi0")
}

/// A torque source with an input variable: applies `tau` (N m) to the connected flange
/// (`flange.tau = -tau`); the enclosing model gives `tau` an equation.
pub fn torque() -> ComponentDef {
    ComponentDef::new("Torque", "Torque source driven by the input variable tau")
        .connector("flange", "Flange")
        .variable(
            "tau",
            "N*m",
            None,
            "INPUT: torque applied to the connected flange",
        )
        .equation("flange.tau = -tau")
}

/// A constant torque source: applies the parameter `tau_constant` (N m, default 0).
pub fn constant_torque() -> ComponentDef {
    ComponentDef::new("ConstantTorque", "Constant torque source")
        .connector("flange", "Flange")
        .parameter(
            "tau_constant",
            "N*m",
            "0 N*m",
            "torque applied to the connected flange",
        )
        .variable("tau", "N*m", None, "applied torque")
        .equation("tau = tau_constant")
        .equation("flange.tau = -tau")
}

/// A rotor with inertia `J` (kg m^2, default 1) between two rigidly joined flanges. States `phi`
/// (rad) and `w` (1/s): `J der(w) = flange_a.tau + flange_b.tau`.
pub fn inertia() -> ComponentDef {
    ComponentDef::new("Inertia", "1-D rotor")
        .connector("flange_a", "Flange")
        .connector("flange_b", "Flange")
        .parameter("J", "kg*m^2", "1 kg*m^2", "moment of inertia")
        .variable("phi", "rad", Some("0 rad"), "angle (state)")
        .variable("w", "1/s", Some("0 /s"), "angular velocity (state)")
        .equation("phi = flange_a.phi")
        .equation("phi = flange_b.phi")
        .equation("der(phi) = w")
        .equation("J*der(w) = flange_a.tau + flange_b.tau")
}

/// The declarations of a two-flange compliant element.
fn compliant(name: &str, description: &str) -> ComponentDef {
    ComponentDef::new(name, description)
        .connector("flange_a", "Flange")
        .connector("flange_b", "Flange")
        .variable("phi_rel", "rad", None, "flange_b.phi - flange_a.phi")
        .variable(
            "tau",
            "N*m",
            None,
            "torque through the element, from flange_a to flange_b",
        )
        .equation("phi_rel = flange_b.phi - flange_a.phi")
        .equation("tau = flange_b.tau")
        .equation("flange_a.tau = -tau")
}

/// Linear torsion spring: `tau = c (phi_rel - phi_rel0)`. Parameters `c` (N m/rad, default 1),
/// `phi_rel0` (rad, default 0).
pub fn spring() -> ComponentDef {
    compliant("Spring", "Linear torsion spring")
        .parameter("c", "N*m", "1 N*m", "stiffness, N m/rad")
        .parameter("phi_rel0", "rad", "0 rad", "unstretched angle")
        .equation("tau = c*(phi_rel - phi_rel0)")
}

/// Linear damper: `tau = d der(phi_rel)`. Parameter `d` (N m s/rad, default 1).
pub fn damper() -> ComponentDef {
    compliant("Damper", "Linear rotational damper")
        .parameter("d", "N*m*s", "1 N*m*s", "damping, N m s/rad")
        .equation("tau = d*der(phi_rel)")
}

/// Spring and damper in parallel: `tau = c (phi_rel - phi_rel0) + d der(phi_rel)`.
pub fn spring_damper() -> ComponentDef {
    compliant(
        "SpringDamper",
        "Linear torsion spring and damper in parallel",
    )
    .parameter("c", "N*m", "1 N*m", "stiffness, N m/rad")
    .parameter("d", "N*m*s", "1 N*m*s", "damping, N m s/rad")
    .parameter("phi_rel0", "rad", "0 rad", "unstretched angle")
    .equation("tau = c*(phi_rel - phi_rel0) + d*der(phi_rel)")
}

/// Spring and damper between a joint's axis flange and the joint's support (frame_a):
/// applies `tau = -(c (phi - phi0) + d der(phi))` to the flange, with `phi = flange.phi` the joint
/// angle. One flange, so the joint's own angle is the only one differentiated. Parameters `c`
/// (N m/rad, default 0), `d` (N m s/rad, default 0), `phi0` (rad, default 0).
pub fn joint_spring_damper() -> ComponentDef {
    ComponentDef::new(
        "JointSpringDamper",
        "Spring-damper from a joint axis to its support",
    )
    .connector("flange", "Flange")
    .parameter("c", "N*m", "0 N*m", "stiffness, N m/rad")
    .parameter("d", "N*m*s", "0 N*m*s", "damping, N m s/rad")
    .parameter("phi0", "rad", "0 rad", "unstretched angle")
    .variable("tau", "N*m", None, "torque applied to the flange")
    .equation("tau = -(c*(flange.phi - phi0) + d*der(flange.phi))")
    .equation("flange.tau = -tau")
}

/// Registers the rotational connector and components in `lib`.
pub fn register(lib: &mut Library) {
    lib.add_connector(flange());
    for def in [
        fixed(),
        torque(),
        constant_torque(),
        inertia(),
        spring(),
        damper(),
        spring_damper(),
        joint_spring_damper(),
    ] {
        lib.add_component(def);
    }
}
