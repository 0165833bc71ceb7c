//! From the flat model to the integrator's residual system: alias elimination, classification,
//! block-by-block explicit solving in BLT order, and renumbering onto the layout.

use std::collections::HashMap;

use super::alias::{find_aliases, substitution, Aliases};
use super::error::{NamedEq, NamedVar, ReduceError};
use super::loops::{explicit_solution, tear_block};
use super::{BlockReport, ReduceOptions, ReducedEvent, ReducedSystem, StructureReport};
use crate::expr::{ExprArena, ExprId, Symbol};
use crate::flatten::FlatModel;
use crate::structure::{try_classify, EqIdx, Incidence, IndexVerdict, VarIdx};

/// Columns of the incidence graph: one per representative variable, plus one per state
/// derivative.
struct Columns {
    /// Flat variable → its column (representatives only).
    var_col: HashMap<u32, VarIdx>,
    /// Flat state → the column of its derivative.
    der_col: HashMap<u32, VarIdx>,
    /// Column → the symbol it stands for.
    symbol: Vec<Symbol>,
    /// Column → `Some(w)` if it is der(w)'s column.
    derivative_of: Vec<Option<VarIdx>>,
}

impl Columns {
    fn new(reps: &[u32], is_state: &[bool]) -> Self {
        let mut c = Columns {
            var_col: HashMap::new(),
            der_col: HashMap::new(),
            symbol: Vec::new(),
            derivative_of: Vec::new(),
        };
        for &v in reps {
            let col = VarIdx(c.symbol.len() as u32);
            c.var_col.insert(v, col);
            c.symbol.push(Symbol::Var(v));
            c.derivative_of.push(None);
        }
        for &v in reps {
            if is_state[v as usize] {
                let col = VarIdx(c.symbol.len() as u32);
                c.der_col.insert(v, col);
                c.symbol.push(Symbol::Der(v));
                c.derivative_of.push(Some(c.var_col[&v]));
            }
        }
        c
    }

    fn of(&self, s: Symbol) -> Option<VarIdx> {
        match s {
            Symbol::Var(v) => self.var_col.get(&v).copied(),
            Symbol::Der(v) => self.der_col.get(&v).copied(),
            _ => None,
        }
    }
}

/// Runs the whole simplification (see the module docs of `reduce`).
pub fn run(mut flat: FlatModel, opts: ReduceOptions) -> Result<ReducedSystem, ReduceError> {
    let n_vars = flat.vars.len();
    let mut report = StructureReport {
        flat_variables: n_vars,
        flat_equations: flat.equations.len(),
        parameters: flat.params.len(),
        ..StructureReport::default()
    };

    // States: variables whose derivative appears anywhere (before aliasing, so an alias set
    // containing a state keeps a state as its representative).
    let mut is_state = vec![false; n_vars];
    for eq in &flat.equations {
        for root in [eq.lhs, eq.rhs] {
            for s in flat.arena.symbols(root) {
                if let Symbol::Der(v) = s {
                    is_state[v as usize] = true;
                }
            }
        }
    }

    // 1. Aliases.
    let (aliases, removed) = find_aliases(&mut flat, &is_state);
    report.aliases = aliases.eliminated();
    let mut residuals: Vec<(usize, ExprId)> = Vec::new(); // (flat equation index, residual)
    {
        let arena = &mut flat.arena;
        let kept: Vec<(usize, ExprId)> = flat
            .equations
            .iter()
            .enumerate()
            .filter(|(k, _)| !removed[*k])
            .map(|(k, eq)| (k, arena.sub(eq.lhs, eq.rhs)))
            .collect();
        for (k, r) in kept {
            let r = alias_substitute(arena, &aliases, r);
            residuals.push((k, r));
        }
    }
    let reps: Vec<u32> = (0..n_vars as u32)
        .filter(|&v| aliases.is_representative(v))
        .collect();
    let mut is_state_rep = vec![false; n_vars];
    for &(_, r) in &residuals {
        for s in flat.arena.symbols(r) {
            if let Symbol::Der(v) = s {
                is_state_rep[v as usize] = true;
            }
        }
    }
    report.equations_after_alias = residuals.len();
    report.states = reps.iter().filter(|&&v| is_state_rep[v as usize]).count();

    // 2. Structure.
    let cols = Columns::new(&reps, &is_state_rep);
    let mut g = Incidence::new(cols.symbol.len());
    for &(_, r) in &residuals {
        let vars: Vec<VarIdx> = flat
            .arena
            .symbols(r)
            .into_iter()
            .filter_map(|s| cols.of(s))
            .collect();
        g.add_equation(vars);
    }
    let named_var = |col: VarIdx| -> NamedVar {
        let (v, der) = match cols.symbol[col.index()] {
            Symbol::Var(v) => (v, false),
            Symbol::Der(v) => (v, true),
            _ => (0, false),
        };
        let var = &flat.vars[v as usize];
        NamedVar {
            name: if der {
                format!("der({})", var.name)
            } else {
                var.name.clone()
            },
            loc: var.loc.clone(),
        }
    };
    let named_eq = |e: EqIdx| -> NamedEq {
        let eq = &flat.equations[residuals[e.index()].0];
        NamedEq {
            describe: eq.describe(),
            loc: eq.loc.clone(),
        }
    };
    let verdict =
        try_classify(&g, &cols.derivative_of).map_err(|e| ReduceError::Internal(e.to_string()))?;
    let blocks = match verdict {
        IndexVerdict::IndexOne { blocks, .. } => blocks,
        IndexVerdict::Singular(d) => {
            let n_unknowns = reps.len();
            // The diagnosis is made on whole variables (a state and its derivative are one
            // unknown), so name them without der().
            let mut under: Vec<NamedVar> = d
                .underdetermined_vars
                .iter()
                .map(|&c| {
                    let mut v = named_var(c);
                    if let Some(base) = v
                        .name
                        .strip_prefix("der(")
                        .and_then(|n| n.strip_suffix(')'))
                    {
                        v.name = base.to_string();
                    }
                    v
                })
                .collect();
            under.sort_by(|a, b| a.name.cmp(&b.name));
            // Report each variable once, by its own name (not der(x) and x).
            under.dedup_by(|a, b| a.name == b.name);
            return Err(ReduceError::Singular {
                model: flat.name.clone(),
                n_equations: residuals.len(),
                n_unknowns,
                underdetermined: under,
                overdetermined: d.overdetermined_eqs.iter().map(|&e| named_eq(e)).collect(),
            });
        }
        IndexVerdict::HigherIndex {
            differentiate,
            involved_vars,
        } => {
            return Err(ReduceError::HigherIndex {
                model: flat.name.clone(),
                equations: differentiate
                    .iter()
                    .map(|&(e, k)| (named_eq(e), k))
                    .collect(),
                variables: involved_vars.iter().map(|&c| named_var(c)).collect(),
            });
        }
    };

    // 3. Block by block: solve what is explicit, keep the rest.
    let names_owned: Vec<String> = flat.vars.iter().map(|v| v.name.clone()).collect();
    let param_names: Vec<String> = flat.params.iter().map(|p| p.name.clone()).collect();
    let mut solution: HashMap<Symbol, ExprId> = HashMap::new();
    let mut kept_eqs: Vec<ExprId> = Vec::new();
    let mut kept_algebraic: Vec<u32> = Vec::new();
    for b in &blocks {
        // Each equation as written (aliases replaced) and with the earlier blocks' solutions
        // substituted. Solvability is decided on the former, which stays small, and the results
        // are substituted afterwards: deciding on the substituted form would walk ever larger
        // expressions and make the reduction quadratic in model size.
        let orig_res: Vec<ExprId> = b.eqs.iter().map(|e| residuals[e.index()].1).collect();
        let mut block_res: Vec<ExprId> = Vec::with_capacity(b.len());
        for &r in &orig_res {
            let r = flat.arena.substitute(r, &mut |s| solution.get(&s).copied());
            block_res.push(r);
        }
        let unknowns: Vec<Symbol> = b.vars.iter().map(|c| cols.symbol[c.index()]).collect();
        let mut solved = false;
        let mut torn: Vec<Symbol> = unknowns.clone();
        if opts.solve_explicit && b.is_scalar() {
            if let Some(value) =
                explicit_solution(&mut flat.arena, orig_res[0], unknowns[0], &solution)
            {
                solution.insert(unknowns[0], value);
                solved = true;
                torn.clear();
            }
        } else if opts.solve_explicit {
            // An algebraic loop: tear it, solve what follows from the tearing variables, keep
            // the leftover equations as residuals in the tearing variables only.
            let t = tear_block(&mut flat.arena, &orig_res, &unknowns, &mut solution);
            solved = t.residuals.is_empty();
            kept_eqs.extend(t.residuals);
            torn = t.tearing_vars;
            for u in &torn {
                if let Symbol::Var(v) = u {
                    kept_algebraic.push(*v);
                }
            }
            report.torn += torn.len();
        }
        let torn_loop = opts.solve_explicit && !b.is_scalar();
        if !solved && !torn_loop {
            kept_eqs.extend(&block_res);
            for u in &unknowns {
                if let Symbol::Var(v) = u {
                    kept_algebraic.push(*v);
                }
            }
        }
        let pretty = |s: &Symbol| match *s {
            Symbol::Der(v) => format!("der({})", names_owned[v as usize]),
            Symbol::Var(v) => names_owned[v as usize].clone(),
            _ => String::new(),
        };
        report.blocks.push(BlockReport {
            equations: b.eqs.iter().map(|&e| named_eq(e).describe).collect(),
            unknowns: unknowns.iter().map(pretty).collect(),
            solved,
            tearing: torn.iter().map(pretty).collect(),
        });
        report.largest_block = report.largest_block.max(b.len());
    }
    report.solved = solution.len();

    // 4. Layout: states, then kept algebraic unknowns.
    let states: Vec<u32> = reps
        .iter()
        .copied()
        .filter(|&v| is_state_rep[v as usize])
        .collect();
    let mut slot: HashMap<u32, u32> = HashMap::new();
    for (i, &v) in states.iter().chain(&kept_algebraic).enumerate() {
        slot.insert(v, i as u32);
    }
    let arena = &mut flat.arena;
    // Flat variables -> layout slots. One table and one memo for every expression relabelled
    // below: they share most of their nodes (solutions substituted into each other), so a fresh
    // walk per expression would make this quadratic in model size.
    let mut layout: HashMap<Symbol, ExprId> = HashMap::with_capacity(2 * slot.len());
    for (&v, &i) in &slot {
        layout.insert(Symbol::Var(v), arena.var(i));
        layout.insert(Symbol::Der(v), arena.der(i));
    }
    let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
    let mut relabel = |arena: &mut ExprArena, e: ExprId| -> ExprId {
        arena.substitute_with_memo(e, &mut |s| layout.get(&s).copied(), &mut memo)
    };

    let mut y_residuals = Vec::new();
    let mut rhs = Vec::new();
    let mut all_explicit = kept_algebraic.is_empty();
    for &x in &states {
        if let Some(&f) = solution.get(&Symbol::Der(x)) {
            let f = relabel(arena, f);
            let d = arena.der(slot[&x]);
            y_residuals.push(arena.sub(d, f));
            rhs.push(f);
        } else {
            all_explicit = false;
        }
    }
    for &r in &kept_eqs {
        y_residuals.push(relabel(arena, r));
    }
    let n_y = states.len() + kept_algebraic.len();
    if y_residuals.len() != n_y {
        return Err(ReduceError::Internal(format!(
            "{} residuals for {} unknowns after causalization",
            y_residuals.len(),
            n_y
        )));
    }

    // Every flat variable as a layout expression.
    let mut var_values = Vec::with_capacity(n_vars);
    for v in 0..n_vars as u32 {
        let (r, sign) = aliases.find(v);
        let base = if let Some(&i) = slot.get(&r) {
            arena.var(i)
        } else if let Some(&e) = solution.get(&Symbol::Var(r)) {
            relabel(arena, e)
        } else {
            return Err(ReduceError::Internal(format!(
                "variable {} has no value",
                names_owned[v as usize]
            )));
        };
        var_values.push(if sign < 0.0 { arena.neg(base) } else { base });
    }

    // Start values of the slots, and warnings for start values that cannot be honoured.
    let mut y_start = Vec::with_capacity(n_y);
    let mut y_names = Vec::with_capacity(n_y);
    for &v in states.iter().chain(&kept_algebraic) {
        y_names.push(names_owned[v as usize].clone());
        y_start.push(start_of_set(arena, &flat.vars, &aliases, v));
    }
    for (v, var) in flat.vars.iter().enumerate() {
        let (r, _) = aliases.find(v as u32);
        if var.fixed == Some(true) && var.start.is_some() && !is_state_rep[r as usize] {
            report.warnings.push(format!(
                "{}: the fixed start value of `{}` is ignored: it is not a state, so its initial value follows from the equations",
                var.loc, var.name
            ));
        }
        if var.fixed == Some(false) && is_state_rep[r as usize] && r == v as u32 {
            report.warnings.push(format!(
                "{}: `{}` is a state with `fixed = false`, but no initial equation can determine it (not supported yet): its start value is used as the initial value",
                var.loc, var.name
            ));
        }
    }

    // Events.
    let mut events = Vec::new();
    for ev in &flat.events {
        let lhs = alias_substitute(arena, &aliases, ev.lhs);
        let lhs = arena.substitute(lhs, &mut |s| solution.get(&s).copied());
        let lhs = relabel(arena, lhs);
        let rhs = alias_substitute(arena, &aliases, ev.rhs);
        let rhs = arena.substitute(rhs, &mut |s| solution.get(&s).copied());
        let rhs = relabel(arena, rhs);
        let mut reinit = Vec::new();
        for &(target, value) in &ev.reinit {
            let (r, sign) = aliases.find(target);
            if !is_state_rep[r as usize] {
                return Err(ReduceError::ReinitNotState {
                    event: ev.name.clone(),
                    var: names_owned[target as usize].clone(),
                    loc: ev.loc.clone(),
                });
            }
            let val = alias_substitute(arena, &aliases, value);
            let val = arena.substitute(val, &mut |s| solution.get(&s).copied());
            let mut val = relabel(arena, val);
            if sign < 0.0 {
                val = arena.neg(val);
            }
            reinit.push((slot[&r] as usize, val));
        }
        events.push(ReducedEvent {
            name: ev.name.clone(),
            cmp: ev.cmp,
            lhs,
            rhs,
            reinit,
            stop: ev.stop,
        });
    }

    report.algebraic = kept_algebraic.len();
    report.residuals = y_residuals.len();
    let ode = all_explicit && rhs.len() == states.len();
    report.verdict = if ode {
        "ODE".into()
    } else {
        "index-1 DAE".into()
    };
    Ok(ReducedSystem {
        name: flat.name.clone(),
        arena: flat.arena,
        y_names,
        n_states: states.len(),
        residuals: y_residuals,
        ode_rhs: ode.then_some(rhs),
        y_start,
        var_names: names_owned,
        var_values,
        param_names,
        param_values: flat.params.iter().map(|p| p.value).collect(),
        param_units: flat
            .params
            .iter()
            .map(|p| (p.unit.clone(), p.dim))
            .collect(),
        events,
        report,
    })
}

/// Replaces aliases by their representatives in `e`.
fn alias_substitute(arena: &mut ExprArena, al: &Aliases, e: ExprId) -> ExprId {
    // The replacement leaves must be created inside the arena, which the substitution borrows;
    // so build the replacement table first for the symbols that occur.
    let mut table: HashMap<Symbol, ExprId> = HashMap::new();
    for s in arena.symbols(e) {
        if let Some(r) = substitution(arena, al, s) {
            table.insert(s, r);
        }
    }
    arena.substitute(e, &mut |s| table.get(&s).copied())
}

/// The start value of an alias set's representative: its own, else the first member's with a
/// fixed start, else any member's, else zero (signs applied).
fn start_of_set(
    arena: &mut ExprArena,
    vars: &[crate::flatten::FlatVar],
    al: &Aliases,
    rep: u32,
) -> ExprId {
    if let Some(s) = vars[rep as usize].start {
        return s;
    }
    let mut best: Option<(bool, u32, f64)> = None;
    for v in 0..vars.len() as u32 {
        let (r, sign) = al.find(v);
        if r != rep || vars[v as usize].start.is_none() {
            continue;
        }
        let fixed = vars[v as usize].fixed == Some(true);
        if best.is_none_or(|(bf, _, _)| fixed && !bf) {
            best = Some((fixed, v, sign));
        }
    }
    match best {
        Some((_, v, sign)) => {
            let s = vars[v as usize]
                .start
                .unwrap_or_else(|| arena.constant(0.0));
            if sign < 0.0 {
                arena.neg(s)
            } else {
                s
            }
        }
        None => arena.constant(0.0),
    }
}
