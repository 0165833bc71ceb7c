//! A generated RC ladder of N segments (shared by tests/linear_solvers.rs and
//! benches/compile.rs), built from `models/library/electrical.toml` components:
//!
//! ```text
//! source.p ─ r1 ─┬─ r2 ─┬─ … ─ rN ─┐
//!                c1     c2         cN        (every c_k.n, source.n and ground.p joined)
//! ```
//!
//! Each segment adds a resistor and a capacitor, 2 pins × 2 variables and 3 + 1 equations per
//! component (OnePort plus its law), so the flat model grows linearly: about 16 N unknowns before
//! alias elimination, N states after; its Jacobian is tridiagonal. [`ladder_exact`] is its exact
//! modal solution.
#![allow(dead_code)]

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Segment resistance, Ω, and capacitance, F: τ = RC = 1 µs per segment.
pub const R: f64 = 1.0;
pub const C: f64 = 1e-6;
/// Source voltage, V.
pub const V: f64 = 1.0;

/// The model file of an N-segment RC ladder. Its path is inside `models/reference/` so that
/// `uses` finds the electrical library next to the real reference models.
pub fn ladder_toml(n: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "uses = [\"../library/electrical.toml\"]");
    let _ = writeln!(s, "model = \"RcLadder\"\n");
    let _ = writeln!(s, "[component.RcLadder]");
    let _ = writeln!(s, "description = \"{n}-segment RC ladder (generated)\"");
    let _ = writeln!(
        s,
        "components.source = {{ type = \"ConstantVoltage\", parameters = {{ V = \"{V} V\" }} }}"
    );
    let _ = writeln!(s, "components.ground = {{ type = \"Ground\" }}");
    for k in 1..=n {
        let _ = writeln!(
            s,
            "components.r{k} = {{ type = \"Resistor\", parameters = {{ R = \"{R} ohm\" }} }}"
        );
        let _ = writeln!(
            s,
            "components.c{k} = {{ type = \"Capacitor\", parameters = {{ C = \"{C} F\" }}, start = {{ v = \"0 V\" }} }}"
        );
    }
    let _ = writeln!(s, "connections = [");
    let _ = writeln!(s, "  [\"source.p\", \"r1.p\"],");
    for k in 1..=n {
        if k < n {
            let _ = writeln!(s, "  [\"r{k}.n\", \"c{k}.p\", \"r{}.p\"],", k + 1);
        } else {
            let _ = writeln!(s, "  [\"r{k}.n\", \"c{k}.p\"],");
        }
    }
    let grounded: Vec<String> = (1..=n).map(|k| format!("\"c{k}.n\"")).collect();
    let _ = writeln!(
        s,
        "  [\"source.n\", \"ground.p\", {}],\n]",
        grounded.join(", ")
    );
    s
}

pub fn ladder_path(n: usize) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("models/reference/rc_ladder_{n}.toml"))
}

/// Capacitor voltage `v_j(t)` of the N-segment ladder charged from zero by a step of `V`.
///
/// With `e_j = V − v_j` and `τ = RC`, Kirchhoff's current law gives
/// `τ e_j' = e_{j−1} − 2 e_j + e_{j+1}` with `e_0 = 0` (the source) and `e_{N+1} = e_N` (no
/// current beyond the last capacitor). Its eigenvectors are `sin(θ_k j)` with
/// `θ_k = (2k − 1)π / (2N + 1)`, `k = 1..N` (the end condition `sin(θ(N+1)) = sin(θN)`), and
/// eigenvalues `−λ_k / τ`, `λ_k = 4 sin²(θ_k / 2)`; projecting `e(0) = V` onto them (they are
/// orthogonal) gives the coefficients.
pub fn ladder_exact(n: usize, j: usize, t: f64) -> f64 {
    let tau = R * C;
    let mut e = 0.0;
    for k in 1..=n {
        let theta = (2 * k - 1) as f64 * PI / (2 * n + 1) as f64;
        let (mut num, mut den) = (0.0, 0.0);
        for i in 1..=n {
            let s = (theta * i as f64).sin();
            num += s;
            den += s * s;
        }
        let lambda = 4.0 * (theta / 2.0).sin().powi(2);
        e += V * num / den * (theta * j as f64).sin() * (-lambda * t / tau).exp();
    }
    V - e
}
