//! String-building helpers for vector equations.
//!
//! The equation language has scalars only, so a 3-vector is three variables with the suffixes
//! `_x`, `_y`, `_z` (`frame_a.r_x`) and a 3x3 matrix nine with `_11` .. `_33` (`frame_a.R_12` is
//! row 1, column 2). These helpers build the *text* of the scalar expressions, so a component
//! reads like its vector equations (`cross(&w, &d)`, `mat_t_vec(&r, &n)`) instead of 27
//! hand-written products. Every operand is parenthesised, so any expression text may be passed
//! in; the parser's hash-consing arena shares repeated subexpressions, so the repetition in the
//! generated text costs nothing at run time.

use crate::model::ComponentDef;

/// A 3-vector of expression texts `[x, y, z]`.
pub type V3 = [String; 3];
/// A 3x3 matrix of expression texts, `m[i][j]` is row `i + 1`, column `j + 1`.
pub type M3 = [[String; 3]; 3];

/// Suffixes of vector components.
const AXES: [&str; 3] = ["x", "y", "z"];

/// The vector variable `name_x, name_y, name_z`.
pub fn vec(name: &str) -> V3 {
    AXES.map(|a| format!("{name}_{a}"))
}

/// The matrix variable `name_11` .. `name_33`.
pub fn mat(name: &str) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| format!("{name}_{}{}", i + 1, j + 1)))
}

/// A vector of constant texts (`consts(["0", "0", "1"])`).
pub fn consts(v: [&str; 3]) -> V3 {
    v.map(str::to_string)
}

/// The zero vector.
pub fn zero() -> V3 {
    consts(["0", "0", "0"])
}

/// `a . b`.
pub fn dot(a: &V3, b: &V3) -> String {
    format!(
        "({})*({}) + ({})*({}) + ({})*({})",
        a[0], b[0], a[1], b[1], a[2], b[2]
    )
}

/// `a x b`.
pub fn cross(a: &V3, b: &V3) -> V3 {
    [
        format!("({})*({}) - ({})*({})", a[1], b[2], a[2], b[1]),
        format!("({})*({}) - ({})*({})", a[2], b[0], a[0], b[2]),
        format!("({})*({}) - ({})*({})", a[0], b[1], a[1], b[0]),
    ]
}

/// `a + b`.
pub fn add(a: &V3, b: &V3) -> V3 {
    [0, 1, 2].map(|i| format!("({}) + ({})", a[i], b[i]))
}

/// `a - b`.
pub fn sub(a: &V3, b: &V3) -> V3 {
    [0, 1, 2].map(|i| format!("({}) - ({})", a[i], b[i]))
}

/// `s a` for a scalar expression `s`.
pub fn scale(s: &str, a: &V3) -> V3 {
    [0, 1, 2].map(|i| format!("({s})*({})", a[i]))
}

/// `m v`.
pub fn mat_vec(m: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| {
        format!(
            "({})*({}) + ({})*({}) + ({})*({})",
            m[i][0], v[0], m[i][1], v[1], m[i][2], v[2]
        )
    })
}

/// `m^T v`.
pub fn mat_t_vec(m: &M3, v: &V3) -> V3 {
    mat_vec(&transpose(m), v)
}

/// `m^T`.
pub fn transpose(m: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i].clone()))
}

/// `a b`.
pub fn mat_mat(a: &M3, b: &M3) -> M3 {
    [0, 1, 2].map(|i| {
        [0, 1, 2].map(|j| {
            format!(
                "({})*({}) + ({})*({}) + ({})*({})",
                a[i][0], b[0][j], a[i][1], b[1][j], a[i][2], b[2][j]
            )
        })
    })
}

/// The skew-symmetric cross-product matrix `[v]x`, with `[v]x u = v x u`.
pub fn skew(v: &V3) -> M3 {
    let z = || "0".to_string();
    let neg = |s: &String| format!("-({s})");
    [
        [z(), neg(&v[2]), v[1].clone()],
        [v[2].clone(), z(), neg(&v[0])],
        [neg(&v[1]), v[0].clone(), z()],
    ]
}

/// The matrix that maps a vector's coordinates in a parent frame to its coordinates in a child
/// frame rotated by `angle` about the unit axis `u` (parent coordinates):
/// `T = cos(angle) I - sin(angle) [u]x + (1 - cos(angle)) u u^T`, the transpose of Rodrigues'
/// rotation matrix (the child's basis vectors are the parent's rotated by `angle` about `u`, so
/// coordinates transform with the inverse rotation).
pub fn rotation_to_child(u: &V3, angle: &str) -> M3 {
    let s = skew(u);
    [0, 1, 2].map(|i| {
        [0, 1, 2].map(|j| {
            let outer = format!("(1 - cos({angle}))*({})*({})", u[i], u[j]);
            if i == j {
                format!("cos({angle}) + {outer}")
            } else {
                format!("-(sin({angle}))*({}) + {outer}", s[i][j])
            }
        })
    })
}

/// The three equations `lhs_i = rhs_i`.
pub fn eq3(lhs: &V3, rhs: &V3) -> Vec<String> {
    (0..3).map(|i| format!("{} = {}", lhs[i], rhs[i])).collect()
}

/// The nine equations `lhs_ij = rhs_ij`.
pub fn eq33(lhs: &M3, rhs: &M3) -> Vec<String> {
    (0..9)
        .map(|k| format!("{} = {}", lhs[k / 3][k % 3], rhs[k / 3][k % 3]))
        .collect()
}

/// Adds every equation of `eqs` to `def`.
pub fn with_equations(
    mut def: ComponentDef,
    eqs: impl IntoIterator<Item = String>,
) -> ComponentDef {
    for e in eqs {
        def = def.equation(&e);
    }
    def
}

/// Adds the vector variable `name_x, name_y, name_z` with unit `unit` to `def`.
pub fn vec_variable(def: ComponentDef, name: &str, unit: &str, description: &str) -> ComponentDef {
    let mut def = def;
    for (a, v) in AXES.iter().zip(vec(name)) {
        def = def.variable(&v, unit, None, &format!("{description} ({a})"));
    }
    def
}

/// Adds the vector parameter `name_x, name_y, name_z` with unit `unit` and default values.
pub fn vec_parameter(
    def: ComponentDef,
    name: &str,
    unit: &str,
    values: [&str; 3],
    description: &str,
) -> ComponentDef {
    let mut def = def;
    for ((a, v), value) in AXES.iter().zip(vec(name)).zip(values) {
        def = def.parameter(&v, unit, value, &format!("{description} ({a})"));
    }
    def
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_suffix_convention() {
        assert_eq!(vec("f.r"), ["f.r_x", "f.r_y", "f.r_z"]);
        assert_eq!(mat("R")[0][1], "R_12");
        assert_eq!(transpose(&mat("R"))[0][1], "R_21");
    }

    #[test]
    fn cross_and_skew_agree_in_text() {
        let (a, b) = (vec("a"), vec("b"));
        assert_eq!(cross(&a, &b)[2], "(a_x)*(b_y) - (a_y)*(b_x)");
        assert_eq!(eq3(&a, &b)[1], "a_y = b_y");
        let s = skew(&a);
        assert_eq!(s[0][1], "-(a_z)");
        assert_eq!(s[2][1], "a_x");
    }
}
