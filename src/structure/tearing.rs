//! Tearing of an algebraic loop (a BLT block of more than one equation).
//!
//! Given the block's equations, its unknowns and, for each equation, the unknowns it could be
//! solved for explicitly, tearing picks a few *tearing variables* so that every other unknown
//! follows from one equation, in order, once the tearing variables are known; the equations left
//! over become the residuals the integrator (or a Newton solver) sees. Fewer tearing variables
//! means a smaller residual system.
//!
//! The heuristic is the one of Elmqvist & Otter (1994, "Methods for tearing systems of
//! equations in object-oriented modeling", Proc. ESM'94, pp. 326-332) in the simple greedy form
//! described by Cellier & Kofman ("Continuous System Simulation", Springer 2006, section 7.4):
//! repeatedly assign any equation left with exactly one unknown it can be solved for; when none
//! is left, tear the unknown that occurs in the most unassigned equations. This is not optimal
//! (minimum tearing is NP-hard) but linear-ish and good on the loops component models produce.
//! Like the rest of `structure`, it never sees an expression: solvability comes in as a
//! predicate.

use super::{EqIdx, VarIdx};

/// The decisions of tearing one block.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Tearing {
    /// `(equation, unknown)` pairs in solve order: each equation gives its unknown explicitly
    /// from the tearing variables and the unknowns assigned before it.
    pub assignments: Vec<(EqIdx, VarIdx)>,
    /// The unknowns left to an iterative solver.
    pub tearing_vars: Vec<VarIdx>,
    /// The equations left as residuals (as many as tearing variables).
    pub residuals: Vec<EqIdx>,
}

/// Tears one block. `eqs[i]` contains the unknowns `vars_of[i]` (only the block's own unknowns
/// matter; others are ignored); `solvable(eq, var)` says whether `eq` can be solved explicitly for
/// `var`. Equations and unknowns must be equally many.
pub fn tear(
    eqs: &[EqIdx],
    vars: &[VarIdx],
    vars_of: &[Vec<VarIdx>],
    solvable: &dyn Fn(EqIdx, VarIdx) -> bool,
) -> Tearing {
    tear_preferring(eqs, vars, vars_of, solvable, solvable)
}

/// Tears one block with two grades of solvability: `preferred(eq, var)` pairs are safe to
/// solve (for example a non-zero constant coefficient), `solvable(eq, var)` pairs may also be
/// solved but only when nothing preferred is left (a parameter coefficient, which is zero for
/// some parameter values). Every preferred pair must also be solvable.
///
/// An unknown with no preferred equation is torn before anything else: solving for it through
/// a merely solvable pair would divide by something that may vanish, and if no pair exists it
/// must be torn anyway. In a multibody tree these are the joint accelerations, which then give
/// every frame's acceleration and, through the bodies, every force, so the residuals are the
/// joints' axial torque balances.
pub fn tear_preferring(
    eqs: &[EqIdx],
    vars: &[VarIdx],
    vars_of: &[Vec<VarIdx>],
    preferred: &dyn Fn(EqIdx, VarIdx) -> bool,
    solvable: &dyn Fn(EqIdx, VarIdx) -> bool,
) -> Tearing {
    let n = eqs.len();
    debug_assert_eq!(n, vars.len());
    debug_assert_eq!(n, vars_of.len());
    // Local numbering: block unknown k, block equation i.
    let index: std::collections::HashMap<VarIdx, usize> =
        vars.iter().enumerate().map(|(k, &v)| (v, k)).collect();
    let local = |v: VarIdx| index.get(&v).copied();
    let incidence: Vec<Vec<usize>> = vars_of
        .iter()
        .map(|vs| {
            let mut l: Vec<usize> = vs.iter().filter_map(|&v| local(v)).collect();
            l.sort_unstable();
            l.dedup();
            l
        })
        .collect();
    let mut occurs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, vs) in incidence.iter().enumerate() {
        for &k in vs {
            occurs[k].push(i);
        }
    }
    let mut known = vec![false; n];
    let mut assigned = vec![false; n];
    let mut remaining: Vec<usize> = incidence.iter().map(Vec::len).collect();
    let mut out = Tearing::default();
    let mut n_known = 0;
    // Work list of equations that might have become assignable.
    let mut queue: Vec<usize> = (0..n).collect();

    let mark_known =
        |k: usize, known: &mut Vec<bool>, remaining: &mut Vec<usize>, queue: &mut Vec<usize>| {
            known[k] = true;
            for &i in &occurs[k] {
                remaining[i] -= 1;
                if remaining[i] == 1 {
                    queue.push(i);
                }
            }
        };
    // The one unknown of equation `i` not known yet, if `i` is unassigned with one left.
    let single = |i: usize, known: &[bool], assigned: &[bool], remaining: &[usize]| {
        if assigned[i] || remaining[i] != 1 {
            return None;
        }
        incidence[i].iter().copied().find(|&k| !known[k])
    };

    for k in 0..n {
        if !occurs[k].iter().any(|&i| preferred(eqs[i], vars[k])) {
            out.tearing_vars.push(vars[k]);
            mark_known(k, &mut known, &mut remaining, &mut queue);
            n_known += 1;
        }
    }
    while n_known < n {
        // Preferred assignments as long as there are any.
        while let Some(i) = queue.pop() {
            let Some(k) = single(i, &known, &assigned, &remaining) else {
                continue;
            };
            if !preferred(eqs[i], vars[k]) {
                continue;
            }
            assigned[i] = true;
            out.assignments.push((eqs[i], vars[k]));
            mark_known(k, &mut known, &mut remaining, &mut queue);
            n_known += 1;
        }
        if n_known == n {
            break;
        }
        // Then one merely solvable assignment, if any (lowest equation first: deterministic).
        let fallback = (0..n).find_map(|i| {
            let k = single(i, &known, &assigned, &remaining)?;
            solvable(eqs[i], vars[k]).then_some((i, k))
        });
        if let Some((i, k)) = fallback {
            assigned[i] = true;
            out.assignments.push((eqs[i], vars[k]));
            mark_known(k, &mut known, &mut remaining, &mut queue);
            n_known += 1;
        } else {
            // Tear the unknown occurring in the most unassigned equations (ties: lowest index,
            // so the result is deterministic).
            let pick = (0..n).filter(|&k| !known[k]).max_by_key(|&k| {
                let count = occurs[k].iter().filter(|&&i| !assigned[i]).count();
                (count, std::cmp::Reverse(k))
            });
            let Some(k) = pick else { break };
            out.tearing_vars.push(vars[k]);
            mark_known(k, &mut known, &mut remaining, &mut queue);
            n_known += 1;
        }
        // Retry every equation left with one unknown (some were skipped as not preferred).
        queue.extend((0..n).filter(|&i| !assigned[i] && remaining[i] == 1));
    }
    out.residuals = (0..n).filter(|&i| !assigned[i]).map(|i| eqs[i]).collect();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(i: u32) -> EqIdx {
        EqIdx(i)
    }
    fn v(i: u32) -> VarIdx {
        VarIdx(i)
    }

    #[test]
    fn a_linear_chain_closed_into_a_loop_needs_one_tearing_variable() {
        // x1 = f(x3), x2 = f(x1), x3 = f(x2): a 3-cycle, each solvable for its own unknown.
        let eqs = [e(0), e(1), e(2)];
        let vars = [v(0), v(1), v(2)];
        let inc = vec![vec![v(0), v(2)], vec![v(1), v(0)], vec![v(2), v(1)]];
        let t = tear(&eqs, &vars, &inc, &|_, _| true);
        assert_eq!(t.tearing_vars.len(), 1);
        assert_eq!(t.residuals.len(), 1);
        assert_eq!(t.assignments.len(), 2);
    }

    #[test]
    fn assignments_only_use_known_unknowns() {
        // A dense-ish 4x4 block.
        let eqs = [e(0), e(1), e(2), e(3)];
        let vars = [v(0), v(1), v(2), v(3)];
        let inc = vec![
            vec![v(0), v(1), v(3)],
            vec![v(1), v(2)],
            vec![v(2), v(3), v(0)],
            vec![v(3), v(1)],
        ];
        let t = tear(&eqs, &vars, &inc, &|_, _| true);
        let mut known: Vec<VarIdx> = t.tearing_vars.clone();
        for &(eq, var) in &t.assignments {
            let others: Vec<VarIdx> = inc[eq.index()]
                .iter()
                .copied()
                .filter(|&w| w != var)
                .collect();
            assert!(
                others.iter().all(|w| known.contains(w)),
                "{eq:?} solved for {var:?} before its inputs"
            );
            known.push(var);
        }
        assert_eq!(t.tearing_vars.len(), t.residuals.len());
        assert_eq!(t.assignments.len() + t.tearing_vars.len(), 4);
    }

    #[test]
    fn unsolvable_pairs_are_never_assigned() {
        // Two equations in two unknowns, neither solvable for anything: both torn, both residual.
        let eqs = [e(0), e(1)];
        let vars = [v(0), v(1)];
        let inc = vec![vec![v(0), v(1)], vec![v(0), v(1)]];
        let t = tear(&eqs, &vars, &inc, &|_, _| false);
        assert!(t.assignments.is_empty());
        assert_eq!(t.tearing_vars.len(), 2);
        assert_eq!(t.residuals.len(), 2);
    }

    #[test]
    fn unknowns_no_equation_gives_are_torn_first() {
        // e0: x1 = f(x0); e1: x2 = f(x1); e2: 0 = g(x0, x1, x2). No equation can give x0 (think
        // of a joint acceleration whose coefficient depends on the state); x1 occurs in three
        // equations, x0 in two, so the plain count would tear x1 first and then x0 as well.
        let eqs = [e(0), e(1), e(2)];
        let vars = [v(0), v(1), v(2)];
        let inc = vec![vec![v(0), v(1)], vec![v(1), v(2)], vec![v(0), v(1), v(2)]];
        let solvable =
            |eq: EqIdx, var: VarIdx| matches!((eq.index(), var.index()), (0, 1) | (1, 2));
        let t = tear(&eqs, &vars, &inc, &solvable);
        assert_eq!(t.tearing_vars, vec![v(0)]);
        assert_eq!(t.assignments, vec![(e(0), v(1)), (e(1), v(2))]);
        assert_eq!(t.residuals, vec![e(2)]);
    }

    #[test]
    fn long_loops_tear_once() {
        // A 10_000-long cycle: one tearing variable, the rest assigned, in linear time.
        let n = 10_000u32;
        let eqs: Vec<EqIdx> = (0..n).map(e).collect();
        let vars: Vec<VarIdx> = (0..n).map(v).collect();
        let inc: Vec<Vec<VarIdx>> = (0..n).map(|i| vec![v(i), v((i + n - 1) % n)]).collect();
        let t = tear(&eqs, &vars, &inc, &|_, _| true);
        assert_eq!(t.tearing_vars.len(), 1);
        assert_eq!(t.assignments.len(), (n - 1) as usize);
    }
}
