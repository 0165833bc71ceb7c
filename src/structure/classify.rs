//! Classification of a flat system: index ≤ 1 (with its BLT order), higher index, or singular.
//!
//! Order of the tests, cheapest and most common first:
//! 1. match equations to the highest derivatives (states known); perfect ⇒ index ≤ 1, and the
//!    BLT order is computed right away because the engine needs it next;
//! 2. otherwise match in the merged graph (each derivative chain one unknown); not perfect ⇒
//!    structurally singular, diagnosed there so the report names unknowns, not derivative orders;
//! 3. otherwise the system is higher index, and Pantelides says what to differentiate.

use super::pantelides::{self, merged_graph};
use super::{
    blt, diagnose, maximum_matching, Block, DerivativeChain, Diagnosis, EqIdx, Incidence, Matching,
    StructureError, VarIdx,
};

/// What kind of system the flattener produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum IndexVerdict {
    /// perfect matching on highest derivatives: index <= 1 (ODE if no algebraic)
    IndexOne {
        /// Each equation paired with the highest derivative or algebraic variable it determines.
        matching: Matching,
        /// Solve order of the equations (dependencies first).
        blocks: Vec<Block>,
    },
    /// balanced but structurally higher index: these equations need differentiation (counts)
    HigherIndex {
        /// `(equation, times)` for every original equation with `times > 0`, ascending.
        differentiate: Vec<(EqIdx, u32)>,
        /// The original columns occurring in those equations (ascending): the variables of the
        /// high-index subsystem, among which index reduction must choose dummy derivatives.
        involved_vars: Vec<VarIdx>,
    },
    /// not balanced / structurally singular
    Singular(Diagnosis),
}

/// `var_derivative_of[v] = Some(w)`: column v is der(w). Unknowns: highest derivatives of
/// states, and algebraic variables (columns with no derivative column). States (x with der(x)
/// present) are known.
///
/// # Panics
/// If `var_derivative_of` is malformed (wrong length, a column differentiated twice, a cycle):
/// the map is built by the flattener, so that is a bug there. Use [`try_classify`] to get the
/// error instead.
pub fn classify(g: &Incidence, var_derivative_of: &[Option<VarIdx>]) -> IndexVerdict {
    match try_classify(g, var_derivative_of) {
        Ok(v) => v,
        Err(e) => panic!("classify: invalid derivative map: {e}"),
    }
}

/// [`classify`] that reports a malformed derivative map as an error instead of panicking.
///
/// # Errors
/// [`StructureError::DerivativeMapLength`], [`StructureError::DerivativeOutOfRange`],
/// [`StructureError::DuplicateDerivative`], [`StructureError::DerivativeCycle`].
pub fn try_classify(
    g: &Incidence,
    var_derivative_of: &[Option<VarIdx>],
) -> Result<IndexVerdict, StructureError> {
    if var_derivative_of.len() != g.n_vars() {
        return Err(StructureError::DerivativeMapLength {
            expected: g.n_vars(),
            found: var_derivative_of.len(),
        });
    }
    let chain = DerivativeChain::new(var_derivative_of)?;
    let unknown = chain.unknown_mask();

    let matching = maximum_matching(g, &unknown);
    if matching.is_perfect(&unknown) {
        let blocks = blt(g, &matching, &unknown);
        return Ok(IndexVerdict::IndexOne { matching, blocks });
    }

    let merged = merged_graph(g, &chain);
    let merged_matching = maximum_matching(&merged, &unknown);
    if !merged_matching.is_perfect(&unknown) {
        return Ok(IndexVerdict::Singular(diagnose(
            &merged,
            &merged_matching,
            &unknown,
        )));
    }

    // Generous cap, far above any physical model (mechanics is index 3): n·(k+1) + 1 with k the
    // highest derivative order present. It only guards against looping on a bug.
    let max_order = (0..g.n_vars() as u32)
        .map(|v| chain.order(VarIdx(v)))
        .max()
        .unwrap_or(0) as usize;
    let max_passes = g.n_eqs().saturating_mul(max_order + 1).saturating_add(1);
    match pantelides::run(g, chain, max_passes) {
        Ok(r) => {
            let differentiate: Vec<(EqIdx, u32)> = g
                .eqs()
                .zip(r.eq_differentiations.iter().copied())
                .filter(|&(_, k)| k > 0)
                .collect();
            let mut involved = vec![false; g.n_vars()];
            for &(e, _) in &differentiate {
                g.vars_of(e).iter().for_each(|v| involved[v.index()] = true);
            }
            let involved_vars = (0..g.n_vars() as u32)
                .filter(|&v| involved[v as usize])
                .map(VarIdx)
                .collect();
            Ok(IndexVerdict::HigherIndex {
                differentiate,
                involved_vars,
            })
        }
        // Unreachable after the merged-graph check (Pryce 2001); if it ever happens, report
        // what the index-1 matching could not pair rather than fail.
        Err(_) => Ok(IndexVerdict::Singular(diagnose(g, &matching, &unknown))),
    }
}
