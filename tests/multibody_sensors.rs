//! Sensors (models/reference/euler_yxz.toml): the Y-X-Z Euler angles of a frame built by the
//! rotations Y(alpha), X(beta), Z(gamma) in that order are read back exactly, and the rotation
//! matrix is that of Q = Ry Rx Rz (R = Q^T), orthogonal.

mod common;

use common::{compile, options};
use fairway::sim::{simulate, OutputTimes};

fn ry(a: f64) -> [[f64; 3]; 3] {
    [
        [a.cos(), 0.0, a.sin()],
        [0.0, 1.0, 0.0],
        [-a.sin(), 0.0, a.cos()],
    ]
}
fn rx(a: f64) -> [[f64; 3]; 3] {
    [
        [1.0, 0.0, 0.0],
        [0.0, a.cos(), -a.sin()],
        [0.0, a.sin(), a.cos()],
    ]
}
fn rz(a: f64) -> [[f64; 3]; 3] {
    [
        [a.cos(), -a.sin(), 0.0],
        [a.sin(), a.cos(), 0.0],
        [0.0, 0.0, 1.0],
    ]
}
#[allow(clippy::needless_range_loop)] // the textbook triple loop reads best
fn mul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

#[test]
#[allow(clippy::needless_range_loop)] // i, j index two matrices (and names) at once
fn euler_yxz_reads_back_the_rotation_sequence() {
    let (_, model) = compile("models/reference/euler_yxz.toml");
    let r = simulate(
        &model,
        &model.default_parameters(),
        &options(1.0, 1e-8, 1e-10, OutputTimes::Interval(0.5)),
    )
    .expect("simulate");
    let (a, b, g) = (
        35f64.to_radians(),
        (-50f64).to_radians(),
        120f64.to_radians(),
    );
    let v = |n: &str| r.final_value(n).unwrap_or_else(|| panic!("no {n}"));
    // Pure algebra on exact inputs: round-off only.
    for (name, want) in [("euler.alpha", a), ("euler.beta", b), ("euler.gamma", g)] {
        assert!(
            (v(name) - want).abs() < 1e-12,
            "{name} = {}, expected {want}",
            v(name)
        );
    }
    let q = mul(mul(ry(a), rx(b)), rz(g));
    for i in 0..3 {
        for j in 0..3 {
            let got = v(&format!("rot.R_{}{}", i + 1, j + 1));
            assert!(
                (got - q[j][i]).abs() < 1e-12,
                "R_{}{} = {got}, expected {}",
                i + 1,
                j + 1,
                q[j][i]
            );
            let dot: f64 = (0..3)
                .map(|k| {
                    v(&format!("rot.R_{}{}", i + 1, k + 1))
                        * v(&format!("rot.R_{}{}", j + 1, k + 1))
                })
                .sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((dot - want).abs() < 1e-12, "R R^T [{i}{j}] = {dot}");
        }
    }
}
