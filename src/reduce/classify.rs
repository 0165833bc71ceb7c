//! Stage 2, classification: the incidence graph of the aliased system goes to `structure`, which
//! returns BLT blocks, or the reason there are none (structurally singular, index above 1); the
//! reasons become [`ReduceError`]s in the user's names, with locations.
//!
//! Consumes [`Aliased`] (read only); produces [`Blocks`]: the blocks in solve order, each with
//! its equations (positions in `Aliased::residuals`) and its unknowns as flat [`Unknown`]s.

use std::collections::HashMap;

use super::alias::Aliased;
use super::error::{NamedEq, NamedVar, ReduceError};
use super::ids::{FlatVarId, Unknown};
use crate::structure::{try_classify, EqIdx, Incidence, IndexVerdict, VarIdx};

/// One BLT block.
pub(super) struct Block {
    /// Its equations: positions in `Aliased::residuals`.
    pub eqs: Vec<EqIdx>,
    /// The unknowns it determines.
    pub unknowns: Vec<Unknown>,
}

impl Block {
    /// One equation for one unknown.
    pub fn is_scalar(&self) -> bool {
        self.eqs.len() == 1
    }
}

/// The output of classification: an index-1 system's blocks in solve order.
pub(super) struct Blocks(pub Vec<Block>);

/// Columns of the incidence graph: one per representative variable, plus one per state
/// derivative.
struct Columns {
    /// Unknown → its column.
    col: HashMap<Unknown, VarIdx>,
    /// Column → the unknown it stands for.
    unknown: Vec<Unknown>,
    /// Column → `Some(w)` if it is der(w)'s column.
    derivative_of: Vec<Option<VarIdx>>,
}

impl Columns {
    fn new(a: &Aliased) -> Self {
        let mut c = Columns {
            col: HashMap::new(),
            unknown: Vec::new(),
            derivative_of: Vec::new(),
        };
        for &v in &a.reps {
            c.push(Unknown::Var(v), None);
        }
        for v in a.states() {
            let of = c.col[&Unknown::Var(v)];
            c.push(Unknown::Der(v), Some(of));
        }
        c
    }

    fn push(&mut self, u: Unknown, derivative_of: Option<VarIdx>) {
        self.col.insert(u, VarIdx(self.unknown.len() as u32));
        self.unknown.push(u);
        self.derivative_of.push(derivative_of);
    }
}

/// Builds the incidence graph of `a` and classifies it.
pub(super) fn classify(a: &Aliased) -> Result<Blocks, ReduceError> {
    let cols = Columns::new(a);
    let mut g = Incidence::new(cols.unknown.len());
    for r in &a.residuals {
        let vars: Vec<VarIdx> = a
            .flat
            .arena
            .symbols(r.expr)
            .into_iter()
            .filter_map(|s| cols.col.get(&Unknown::of(s)?).copied())
            .collect();
        g.add_equation(vars);
    }
    let verdict = try_classify(&g, &cols.derivative_of)
        .map_err(|source| ReduceError::InvalidGraph { source })?;
    let named_var = |col: VarIdx| named_unknown(a, cols.unknown[col.index()]);
    let named_eq = |e: EqIdx| named_equation(a, e);
    match verdict {
        IndexVerdict::IndexOne { blocks, .. } => Ok(Blocks(
            blocks
                .into_iter()
                .map(|b| Block {
                    unknowns: b.vars.iter().map(|c| cols.unknown[c.index()]).collect(),
                    eqs: b.eqs,
                })
                .collect(),
        )),
        IndexVerdict::Singular(d) => {
            // The diagnosis is made on whole variables (a state and its derivative are one
            // unknown), so name them without der().
            let mut under: Vec<NamedVar> = d
                .underdetermined_vars
                .iter()
                .map(|&c| named_unknown(a, Unknown::Var(cols.unknown[c.index()].variable())))
                .collect();
            under.sort_by(|a, b| a.name.cmp(&b.name));
            // Report each variable once, by its own name (not der(x) and x).
            under.dedup_by(|a, b| a.name == b.name);
            Err(ReduceError::Singular {
                model: a.flat.name.clone(),
                n_equations: a.residuals.len(),
                n_unknowns: a.reps.len(),
                underdetermined: under,
                overdetermined: d.overdetermined_eqs.iter().map(|&e| named_eq(e)).collect(),
            })
        }
        IndexVerdict::HigherIndex {
            differentiate,
            involved_vars,
        } => Err(ReduceError::HigherIndex {
            model: a.flat.name.clone(),
            equations: differentiate
                .iter()
                .map(|&(e, k)| (named_eq(e), k))
                .collect(),
            variables: involved_vars.iter().map(|&c| named_var(c)).collect(),
        }),
    }
}

/// An unknown in the user's words: `x` or `der(x)`, with where `x` is declared.
fn named_unknown(a: &Aliased, u: Unknown) -> NamedVar {
    let var = &a.flat.vars[u.variable().index()];
    NamedVar {
        name: unknown_name(a, u),
        loc: var.loc.clone(),
    }
}

/// `x` or `der(x)`.
pub(super) fn unknown_name(a: &Aliased, u: Unknown) -> String {
    match u {
        Unknown::Var(v) => var_name(a, v).to_string(),
        Unknown::Der(v) => format!("der({})", var_name(a, v)),
    }
}

fn var_name(a: &Aliased, v: FlatVarId) -> &str {
    &a.flat.vars[v.index()].name
}

/// An equation of the aliased system as the user wrote it, with its location.
pub(super) fn named_equation(a: &Aliased, e: EqIdx) -> NamedEq {
    let eq = &a.flat.equations[a.residuals[e.index()].equation];
    NamedEq {
        describe: eq.describe(),
        loc: eq.loc.clone(),
    }
}
