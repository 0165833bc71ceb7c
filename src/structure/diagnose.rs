//! Dulmage–Mendelsohn style diagnosis of a system without a perfect matching.
//!
//! Given a *maximum* matching, the equations reachable from an unmatched equation by alternating
//! paths (equation → any unknown it uses → the equation matched to that unknown → …) form the
//! over-determined part: they constrain their unknowns more than once, and *which* of them is
//! redundant is a modelling choice, so all are reported. Symmetrically, the variables reachable
//! from an unmatched variable (variable → any equation using it → that equation's matched
//! variable → …) form the under-determined part. Dulmage & Mendelsohn (1958), "Coverings of
//! bipartite graphs", Canad. J. Math. 10:517-534. Both parts are independent of which maximum
//! matching was found, so the report is stable under reordering of the model.

use super::incidence::Transposed;
use super::{EqIdx, Incidence, Matching, VarIdx};

/// Where a system fails to be square and structurally nonsingular. All lists are ascending.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Diagnosis {
    /// Equations the maximum matching could not pair with an unknown.
    pub unmatched_eqs: Vec<EqIdx>,
    /// Unknowns no equation was paired with.
    pub unmatched_vars: Vec<VarIdx>,
    /// Equations reachable from unmatched equations by alternating paths (includes them).
    pub overdetermined_eqs: Vec<EqIdx>,
    /// The unknowns those equations contain.
    pub overdetermined_vars: Vec<VarIdx>,
    /// The equations containing the under-determined variables.
    pub underdetermined_eqs: Vec<EqIdx>,
    /// Unknowns reachable from unmatched unknowns by alternating paths (includes them).
    pub underdetermined_vars: Vec<VarIdx>,
}

impl Diagnosis {
    /// True if nothing is wrong (the matching was perfect).
    pub fn is_empty(&self) -> bool {
        self.unmatched_eqs.is_empty() && self.unmatched_vars.is_empty()
    }
}

/// Dulmage–Mendelsohn style diagnosis from a maximum matching: the over-determined part
/// (equations reachable from unmatched equations by alternating paths, and their variables) and
/// the under-determined part (variables reachable from unmatched variables, and their equations).
///
/// `m` should come from [`maximum_matching`](super::maximum_matching) with the same `unknown`
/// mask; with a non-maximum matching the two parts can overlap.
///
/// # Panics
/// If `unknown` or `m` do not have the graph's dimensions.
pub fn diagnose(g: &Incidence, m: &Matching, unknown: &[bool]) -> Diagnosis {
    assert_eq!(unknown.len(), g.n_vars(), "unknown mask length");
    assert_eq!(m.eq_to_var().len(), g.n_eqs(), "matching size (equations)");
    assert_eq!(m.var_to_eq().len(), g.n_vars(), "matching size (variables)");
    let mut d = Diagnosis {
        unmatched_eqs: g.eqs().filter(|&e| m.var_of(e).is_none()).collect(),
        unmatched_vars: (0..g.n_vars() as u32)
            .map(VarIdx)
            .filter(|&v| unknown[v.index()] && m.eq_of(v).is_none())
            .collect(),
        ..Diagnosis::default()
    };

    // Over-determined: BFS equation → unknown → its matched equation.
    let mut eq_seen = vec![false; g.n_eqs()];
    let mut var_seen = vec![false; g.n_vars()];
    let mut queue = d.unmatched_eqs.clone();
    queue.iter().for_each(|e| eq_seen[e.index()] = true);
    let mut head = 0;
    while head < queue.len() {
        let e = queue[head];
        head += 1;
        for &v in g.vars_of(e) {
            if !unknown[v.index()] || var_seen[v.index()] {
                continue;
            }
            var_seen[v.index()] = true;
            if let Some(f) = m.eq_of(v) {
                if !eq_seen[f.index()] {
                    eq_seen[f.index()] = true;
                    queue.push(f);
                }
            }
        }
    }
    d.overdetermined_eqs = collect_eqs(&eq_seen);
    d.overdetermined_vars = collect_vars(&var_seen);

    // Under-determined: BFS variable → equation using it → that equation's matched variable.
    if !d.unmatched_vars.is_empty() {
        let t = Transposed::of(g);
        eq_seen.iter_mut().for_each(|s| *s = false);
        var_seen.iter_mut().for_each(|s| *s = false);
        let mut queue = d.unmatched_vars.clone();
        queue.iter().for_each(|v| var_seen[v.index()] = true);
        let mut head = 0;
        while head < queue.len() {
            let v = queue[head];
            head += 1;
            for &e in t.eqs_of(v) {
                if eq_seen[e.index()] {
                    continue;
                }
                eq_seen[e.index()] = true;
                if let Some(w) = m.var_of(e) {
                    if !var_seen[w.index()] {
                        var_seen[w.index()] = true;
                        queue.push(w);
                    }
                }
            }
        }
        d.underdetermined_eqs = collect_eqs(&eq_seen);
        d.underdetermined_vars = collect_vars(&var_seen);
    }
    d
}

fn collect_eqs(seen: &[bool]) -> Vec<EqIdx> {
    (0..seen.len() as u32)
        .filter(|&i| seen[i as usize])
        .map(EqIdx)
        .collect()
}

fn collect_vars(seen: &[bool]) -> Vec<VarIdx> {
    (0..seen.len() as u32)
        .filter(|&i| seen[i as usize])
        .map(VarIdx)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::maximum_matching;

    fn graph(n_vars: usize, rows: &[&[u32]]) -> Incidence {
        let mut g = Incidence::new(n_vars);
        for r in rows {
            g.add_equation(r.iter().map(|&i| VarIdx(i)));
        }
        g
    }

    fn eqs(ids: &[u32]) -> Vec<EqIdx> {
        ids.iter().map(|&i| EqIdx(i)).collect()
    }

    fn vars(ids: &[u32]) -> Vec<VarIdx> {
        ids.iter().map(|&i| VarIdx(i)).collect()
    }

    #[test]
    fn overdetermined_three_equations_two_unknowns() {
        // e0: a ; e1: a, b ; e2: b. Any two determine a and b; all three are over-determined.
        let g = graph(2, &[&[0], &[0, 1], &[1]]);
        let u = [true, true];
        let d = diagnose(&g, &maximum_matching(&g, &u), &u);
        assert_eq!(d.unmatched_eqs.len(), 1);
        assert!(d.unmatched_vars.is_empty());
        assert_eq!(d.overdetermined_eqs, eqs(&[0, 1, 2]));
        assert_eq!(d.overdetermined_vars, vars(&[0, 1]));
        assert!(d.underdetermined_eqs.is_empty() && d.underdetermined_vars.is_empty());
    }

    #[test]
    fn overdetermination_is_localised() {
        // e0: a ; e1: a (duplicate constraint on a) ; e2: a, b ; e3: c, b.
        // Only e0/e1 and `a` are at fault; b and c are fine (4 eqs, 3 unknowns).
        let g = graph(3, &[&[0], &[0], &[0, 1], &[1, 2]]);
        let u = [true; 3];
        let d = diagnose(&g, &maximum_matching(&g, &u), &u);
        assert_eq!(d.overdetermined_eqs, eqs(&[0, 1]));
        assert_eq!(d.overdetermined_vars, vars(&[0]));
        assert!(d.underdetermined_vars.is_empty());
    }

    #[test]
    fn underdetermined_names_the_free_variables() {
        // e0: a ; e1: b, c ; e2: b, c, d. `a` is fine; {b, c, d} share two equations.
        let g = graph(4, &[&[0], &[1, 2], &[1, 2, 3]]);
        let u = [true; 4];
        let d = diagnose(&g, &maximum_matching(&g, &u), &u);
        assert!(d.unmatched_eqs.is_empty() && d.overdetermined_eqs.is_empty());
        assert_eq!(d.unmatched_vars.len(), 1);
        assert_eq!(d.underdetermined_vars, vars(&[1, 2, 3]));
        assert_eq!(d.underdetermined_eqs, eqs(&[1, 2]));
    }

    #[test]
    fn unused_variable_is_underdetermined_alone() {
        // x' = f(x) plus a declared-but-unused z (column 2); x (column 0) is known.
        let g = graph(3, &[&[0, 1]]);
        let u = [false, true, true];
        let d = diagnose(&g, &maximum_matching(&g, &u), &u);
        assert_eq!(d.unmatched_vars, vars(&[2]));
        assert_eq!(d.underdetermined_vars, vars(&[2]));
        assert!(d.underdetermined_eqs.is_empty());
    }

    #[test]
    fn perfect_system_has_empty_diagnosis() {
        let g = graph(2, &[&[0, 1], &[1]]);
        let u = [true, true];
        let d = diagnose(&g, &maximum_matching(&g, &u), &u);
        assert!(d.is_empty());
        assert_eq!(d, Diagnosis::default());
    }

    mod prop {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// König's theorem as an independent certificate: with Z the alternating-reachable
            /// set from unmatched equations, (equations ∖ Z) ∪ (unknowns ∩ Z) covers every edge
            /// and has exactly |matching| vertices, which proves the matching maximum and the
            /// over-determined sets correct. The two parts must also be disjoint.
            #[test]
            fn koenig_cover_certifies_the_diagnosis(
                rows in proptest::collection::vec(proptest::collection::vec(0u32..6, 0..4), 1..8),
                unknown in proptest::collection::vec(proptest::bool::weighted(0.8), 6),
            ) {
                let mut g = Incidence::new(6);
                for r in rows {
                    g.add_equation(r.into_iter().map(VarIdx));
                }
                let m = maximum_matching(&g, &unknown);
                let d = diagnose(&g, &m, &unknown);
                let cover_eqs: Vec<EqIdx> =
                    g.eqs().filter(|e| !d.overdetermined_eqs.contains(e)).collect();
                prop_assert_eq!(cover_eqs.len() + d.overdetermined_vars.len(), m.size());
                for e in g.eqs() {
                    for &v in g.vars_of(e) {
                        if unknown[v.index()] {
                            prop_assert!(
                                cover_eqs.contains(&e) || d.overdetermined_vars.contains(&v)
                            );
                        }
                    }
                }
                for e in &d.overdetermined_eqs {
                    prop_assert!(!d.underdetermined_eqs.contains(e));
                }
                for v in &d.overdetermined_vars {
                    prop_assert!(!d.underdetermined_vars.contains(v));
                }
            }
        }
    }
}
