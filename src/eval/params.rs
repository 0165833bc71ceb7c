//! Expressions of parameters only (derived parameter values, start values), compiled once and
//! evaluated per simulation without the reference interpreter's allocations.
//!
//! Derived parameters depend on other parameters, and a caller may override any of them, so the
//! values are computed in dependency *levels*: level 0 uses no parameter, level L only parameters
//! of lower levels. Each level is one tape over `p`; after it runs, overrides of that level are
//! applied, so a derived parameter always sees the final values of what it uses.

use super::compile::{compile, Ifs};
use super::spec::{EvalError, Point};
use super::tape::Tape;
use crate::expr::{ExprArena, ExprId, Symbol};

/// Compiled parameter values (by level) and start values.
#[derive(Clone, Debug)]
pub struct ParamPrograms {
    /// Per level: the parameter indices it computes and the tape computing them from `p`.
    levels: Vec<(Vec<usize>, Tape)>,
    /// Start values of the integrator unknowns, from the final `p`.
    starts: Tape,
    n_p: usize,
}

impl ParamPrograms {
    /// Compiles parameter value expressions `values` (`values[k]` of parameter `k`, using other
    /// parameters only; no cycles: the flattener rejected them) and start expressions `starts`.
    pub fn compile(
        arena: &ExprArena,
        values: &[ExprId],
        starts: &[ExprId],
    ) -> Result<Self, EvalError> {
        let n_p = values.len();
        let deps: Vec<Vec<usize>> = values
            .iter()
            .map(|&e| {
                arena
                    .symbols(e)
                    .into_iter()
                    .filter_map(|s| match s {
                        Symbol::Param(j) => Some(j as usize),
                        _ => None,
                    })
                    .collect()
            })
            .collect();
        // Level = 1 + the highest level of a dependency (iterate to the fixed point; the depth
        // is small and cycles were rejected when flattening, bounded by n_p passes anyway).
        let mut level = vec![0usize; n_p];
        for _ in 0..n_p {
            let mut changed = false;
            for k in 0..n_p {
                let l = deps[k].iter().map(|&j| level[j] + 1).max().unwrap_or(0);
                if l > level[k] {
                    level[k] = l;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let depth = level.iter().copied().max().map_or(0, |m| m + 1);
        let mut levels = Vec::with_capacity(depth);
        for l in 0..depth {
            let ks: Vec<usize> = (0..n_p).filter(|&k| level[k] == l).collect();
            let exprs: Vec<ExprId> = ks.iter().map(|&k| values[k]).collect();
            levels.push((ks, compile(arena, &exprs, Ifs::Direct)?));
        }
        Ok(Self {
            levels,
            starts: compile(arena, starts, Ifs::Direct)?,
            n_p,
        })
    }

    /// The parameter vector: defaults, with `overrides[k]` (when `Some`) replacing parameter
    /// `k`'s value and every parameter derived from an overridden one recomputed. `overrides`
    /// has one entry per parameter (or is empty: the defaults).
    pub fn parameters(&self, overrides: &[Option<f64>]) -> Vec<f64> {
        let mut p = vec![0.0; self.n_p];
        let mut out = Vec::new();
        for (ks, tape) in &self.levels {
            out.resize(ks.len(), 0.0);
            let mut regs = tape.new_regs();
            let at = Point {
                t: 0.0,
                y: &[],
                yp: &[],
                p: &p,
                modes: &[],
            };
            tape.load(&mut regs, &at);
            tape.run(&mut regs, &[]);
            tape.store(&regs, &mut out);
            for (&k, &v) in ks.iter().zip(&out) {
                p[k] = overrides.get(k).copied().flatten().unwrap_or(v);
            }
        }
        p
    }

    /// Start values of the integrator unknowns for parameters `p`.
    pub fn starts(&self, p: &[f64]) -> Vec<f64> {
        let mut regs = self.starts.new_regs();
        let at = Point {
            t: 0.0,
            y: &[],
            yp: &[],
            p,
            modes: &[],
        };
        self.starts.load(&mut regs, &at);
        self.starts.run(&mut regs, &[]);
        let mut out = vec![0.0; self.starts.results.len()];
        self.starts.store(&regs, &mut out);
        out
    }
}
