//! Stage 3, causalization: the blocks in BLT order, solving what is explicit and keeping the
//! rest for the integrator.
//!
//! A scalar block linear in its unknown with a parameter-only coefficient is solved and its
//! solution substituted into later blocks; an algebraic loop is torn (`loops`). With
//! `solve_explicit` off every block stays a residual.
//!
//! Consumes [`Aliased`] (its arena grows) and [`Blocks`]; produces [`Causal`]: the solutions,
//! the residuals and algebraic unknowns left, all flat-indexed, and the block reports.

use std::collections::HashMap;

use super::alias::Aliased;
use super::classify::{named_equation, unknown_name, Blocks};
use super::ids::{FlatVarId, Unknown};
use super::loops::{explicit_solution, tear_block};
use super::report::BlockReport;
use super::ReduceOptions;
use crate::expr::{ExprId, Symbol};

/// The output of causalization (flat-indexed).
pub(super) struct Causal {
    /// Solved unknowns (`Unknown::symbol`) → value in states, kept unknowns, parameters, time.
    pub solution: HashMap<Symbol, ExprId>,
    /// Residuals left for the integrator.
    pub kept_eqs: Vec<ExprId>,
    /// Algebraic unknowns left for the integrator (tearing variables and unsolved unknowns), in
    /// the order the blocks gave them.
    pub kept_algebraic: Vec<FlatVarId>,
    /// One report per block.
    pub blocks: Vec<BlockReport>,
    /// Tearing variables of the loops.
    pub torn: usize,
    /// Largest block.
    pub largest_block: usize,
    /// Per block in solve order: its equations (positions in `Aliased::residuals`) and its
    /// unknowns (for the source table that explains run-time faults).
    pub order: Vec<(Vec<usize>, Vec<Symbol>)>,
}

/// Walks `blocks` in order over the residuals of `a`.
pub(super) fn causalize(a: &mut Aliased, blocks: &Blocks, opts: ReduceOptions) -> Causal {
    let mut c = Causal {
        solution: HashMap::new(),
        kept_eqs: Vec::new(),
        kept_algebraic: Vec::new(),
        blocks: Vec::with_capacity(blocks.0.len()),
        torn: 0,
        largest_block: 0,
        order: Vec::with_capacity(blocks.0.len()),
    };
    for b in &blocks.0 {
        // Each equation as written (aliases replaced) and with the earlier blocks' solutions
        // substituted. Solvability is decided on the former, which stays small, and the results
        // are substituted afterwards: deciding on the substituted form would walk ever larger
        // expressions and make the reduction quadratic in model size.
        let orig_res: Vec<ExprId> = b.eqs.iter().map(|e| a.residuals[e.index()].expr).collect();
        let arena = &mut a.flat.arena;
        let block_res: Vec<ExprId> = orig_res
            .iter()
            .map(|&r| arena.substitute(r, &mut |s| c.solution.get(&s).copied()))
            .collect();
        let unknowns: Vec<Symbol> = b.unknowns.iter().map(|u| u.symbol()).collect();
        let mut solved = false;
        let mut torn: Vec<Symbol> = unknowns.clone();
        if opts.solve_explicit && b.is_scalar() {
            if let Some(value) = explicit_solution(arena, orig_res[0], unknowns[0], &c.solution) {
                c.solution.insert(unknowns[0], value);
                solved = true;
                torn.clear();
            }
        } else if opts.solve_explicit {
            // An algebraic loop: tear it, solve what follows from the tearing variables, keep
            // the leftover equations as residuals in the tearing variables only.
            let t = tear_block(arena, &orig_res, &unknowns, &mut c.solution);
            solved = t.residuals.is_empty();
            c.kept_eqs.extend(t.residuals);
            torn = t.tearing_vars;
            c.kept_algebraic.extend(algebraic(&torn));
            c.torn += torn.len();
        }
        let torn_loop = opts.solve_explicit && !b.is_scalar();
        if !solved && !torn_loop {
            c.kept_eqs.extend(&block_res);
            c.kept_algebraic.extend(algebraic(&unknowns));
        }
        let pretty = |s: &Symbol| Unknown::of(*s).map_or_else(String::new, |u| unknown_name(a, u));
        c.blocks.push(BlockReport {
            equations: b
                .eqs
                .iter()
                .map(|&e| named_equation(a, e).describe)
                .collect(),
            unknowns: unknowns.iter().map(pretty).collect(),
            solved,
            tearing: torn.iter().map(pretty).collect(),
        });
        c.largest_block = c.largest_block.max(b.eqs.len());
        c.order
            .push((b.eqs.iter().map(|e| e.index()).collect(), unknowns));
    }
    c
}

/// The variables (not derivatives) among `unknowns`: a derivative left unsolved is the state's
/// own slot, not an algebraic unknown.
fn algebraic(unknowns: &[Symbol]) -> impl Iterator<Item = FlatVarId> + '_ {
    unknowns.iter().filter_map(|&s| match Unknown::of(s)? {
        Unknown::Var(v) => Some(v),
        Unknown::Der(_) => None,
    })
}
