//! The machinery shared by [`CompiledDae`](super::CompiledDae) and
//! [`CompiledOde`](super::CompiledOde): six tapes, the Jacobian epilogue, and the workspace.
//!
//! Build order: Jacobian plan (needs the arena mutably) → event conditions over everything
//! evaluated with held modes (main function, outputs, partials, event values) → crossing
//! functions `lhs - rhs` of the continuous conditions → compile the tapes.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use crate::expr::{CmpOp, ExprArena, ExprId};

use super::compile::{compile, Ifs};
use super::events::{reachable, Condition, Conditions, IfSemantics};
use super::jacobian::JacobianPlan;
use super::native::{Backend, NativeCode, NativeInput, DENSE, VALUES};
use super::spec::{EvalError, Point, TapeStats};
use super::tape::{Instr, Slot, Tape};

/// The conditions `e` reads under held semantics, in increasing order.
fn modes_read(arena: &ExprArena, e: ExprId, conditions: &Conditions) -> Vec<u32> {
    let mut ks: Vec<u32> = reachable(arena, &[e], IfSemantics::Held)
        .into_iter()
        .filter_map(|id| {
            let (cmp, lhs, rhs) = arena.node(id).event_comparison()?;
            conditions.mode_of(&Condition { cmp, lhs, rhs })
        })
        .collect();
    ks.sort_unstable();
    ks.dedup();
    ks
}

/// Gives every compiled system a distinct id so a workspace made for another one is caught.
static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// Scratch for evaluating one compiled system: one register file per tape, sized once.
///
/// Make it with `workspace()` on the system it belongs to; using it with another system panics.
/// A workspace is cheap to clone, so each thread of a parallel optimizer can own one.
#[derive(Clone, Debug)]
pub struct Workspace {
    owner: u64,
    main: Vec<f64>,
    jac: Vec<f64>,
    roots: Vec<f64>,
    outputs: Vec<f64>,
    conds: Vec<f64>,
    events: Vec<f64>,
    /// Crossing functions evaluated as the constant 1 (no crossing) while set, shape
    /// `[n_crossing_roots]`: the simulator masks conditions that can change nothing.
    masked: Vec<bool>,
}

/// The expressions a system is compiled from, over one layout.
#[derive(Clone, Copy)]
pub(crate) struct Sources<'a> {
    /// Residuals or right-hand sides.
    pub main: &'a [ExprId],
    /// User root functions.
    pub user_roots: &'a [ExprId],
    /// Recorded outputs.
    pub outputs: &'a [ExprId],
    /// Event values.
    pub events: &'a [ExprId],
}

/// Everything compiled from one spec.
#[derive(Clone, Debug)]
pub(crate) struct System {
    id: u64,
    pub n_y: usize,
    pub n_p: usize,
    main: Tape,
    jac: Tape,
    pattern: Vec<(u32, u32)>,
    /// Slot of `∂F/∂y` per pattern entry.
    jac_y: Vec<Slot>,
    /// Slot of `∂F/∂yp` per pattern entry (empty for an ODE).
    jac_yp: Vec<Slot>,
    /// Position of each pattern entry in the dense column-major matrix: `col * n_y + row`.
    dense_index: Vec<u32>,
    roots: Tape,
    pub n_user_roots: usize,
    outputs: Tape,
    /// Results are `lhs_0, rhs_0, lhs_1, rhs_1, ...`.
    conds: Tape,
    cond_ops: Vec<CmpOp>,
    /// The conditions, for naming them.
    cond_list: Vec<Condition>,
    /// How many conditions are continuous (the first ones; each has a crossing root).
    n_continuous: usize,
    /// Whether the main function, its Jacobian or the outputs read each condition's mode.
    read_by_model: Vec<bool>,
    /// Event values (conditions' truth values and actions' right-hand sides), held modes.
    events: Tape,
    /// The conditions each event value reads, in increasing order.
    event_modes: Vec<Vec<u32>>,
    /// Machine code of the six tapes (function `i` is tape [`TapeId`] `i`), made in the
    /// background; `None` to run the interpreter only.
    native: Option<Arc<NativeCode>>,
}

/// The tapes, numbered as the native library's functions.
#[derive(Clone, Copy)]
enum TapeId {
    Main = 0,
    Jac = 1,
    Roots = 2,
    Outputs = 3,
    Conds = 4,
    Events = 5,
}

impl System {
    /// Compiles an already validated system. `with_der` says whether `∂/∂Der` is part of the
    /// Jacobian (DAE) or not (ODE).
    pub fn build(
        arena: &mut ExprArena,
        n_y: usize,
        n_p: usize,
        src: Sources<'_>,
        with_der: bool,
        backend: Backend,
    ) -> Result<Self, EvalError> {
        let Sources {
            main,
            user_roots,
            outputs,
            events,
        } = src;
        let plan = JacobianPlan::new(arena, main);
        let mut jac_roots = vec![plan.zero];
        jac_roots.extend_from_slice(&plan.dy);
        if with_der {
            jac_roots.extend_from_slice(&plan.dyp);
        }
        let held: Vec<ExprId> = main
            .iter()
            .chain(outputs)
            .chain(&jac_roots)
            .chain(events)
            .copied()
            .collect();
        let conditions = Conditions::collect(arena, &held);

        let mut all_roots = user_roots.to_vec();
        let mut sides = Vec::with_capacity(2 * conditions.len());
        for (k, c) in conditions.list.iter().enumerate() {
            if k < conditions.n_continuous {
                all_roots.push(arena.sub(c.lhs, c.rhs));
            }
            sides.push(c.lhs);
            sides.push(c.rhs);
        }

        let main_tape = compile(arena, main, Ifs::Held(&conditions))?;
        let jac = compile(arena, &jac_roots, Ifs::Held(&conditions))?;
        let outputs = compile(arena, outputs, Ifs::Held(&conditions))?;
        let mut read_by_model = vec![false; conditions.len()];
        for tape in [&main_tape, &jac, &outputs] {
            for ins in &tape.instrs {
                if let Instr::SelectMode(k, _, _) = ins {
                    read_by_model[*k as usize] = true;
                }
            }
        }
        let nnz = plan.pattern.len();
        let jac_y = jac.results[1..1 + nnz].to_vec();
        let jac_yp = if with_der {
            jac.results[1 + nnz..].to_vec()
        } else {
            Vec::new()
        };
        let dense_index = plan
            .pattern
            .iter()
            .map(|&(r, c)| u32::try_from(c as usize * n_y + r as usize))
            .collect::<Result<Vec<u32>, _>>()
            .map_err(|_| EvalError::TooLarge { slots: n_y * n_y })?;
        let sys = Self {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            n_y,
            n_p,
            main: main_tape,
            jac,
            pattern: plan.pattern,
            jac_y,
            jac_yp,
            dense_index,
            roots: compile(arena, &all_roots, Ifs::Direct)?,
            n_user_roots: user_roots.len(),
            outputs,
            conds: compile(arena, &sides, Ifs::Direct)?,
            cond_ops: conditions.list.iter().map(|c| c.cmp).collect(),
            cond_list: conditions.list.clone(),
            n_continuous: conditions.n_continuous,
            read_by_model,
            events: compile(arena, events, Ifs::Held(&conditions))?,
            event_modes: events
                .iter()
                .map(|&e| modes_read(arena, e, &conditions))
                .collect(),
            native: None,
        };
        Ok(sys.with_backend(backend))
    }

    /// This system evaluated by `backend`. The native one starts compiling the tapes to machine
    /// code on a background thread and uses it from the first evaluation after it is ready
    /// (before, and if it fails, the interpreter runs: same bits, so a run does not depend on
    /// when the switch happens, and compiling a model costs no more time than before).
    pub fn with_backend(mut self, backend: Backend) -> Self {
        self.native = match backend {
            Backend::Native => Some(NativeCode::start(self.native_input())),
            Backend::Interpreter => None,
        };
        self
    }

    fn tapes(&self) -> [&Tape; 6] {
        [
            &self.main,
            &self.jac,
            &self.roots,
            &self.outputs,
            &self.conds,
            &self.events,
        ]
    }

    /// What the machine code is made from.
    fn native_input(&self) -> NativeInput {
        let yp = |k: usize| self.jac_yp.get(k).copied();
        NativeInput {
            tapes: self.tapes().map(Tape::clone).to_vec(),
            terms: (0..self.jac_y.len())
                .map(|k| (self.jac_y[k], yp(k)))
                .collect(),
            dense: self.dense_index.clone(),
        }
    }

    /// The backend asked for.
    pub fn backend(&self) -> Backend {
        match self.native {
            Some(_) => Backend::Native,
            None => Backend::Interpreter,
        }
    }

    /// Waits until the machine code is ready (compiling it on this thread if the background
    /// one has not started) and returns the backend that runs from now on.
    pub fn wait_for_native(&self) -> Backend {
        match &self.native {
            Some(code) if code.finish(|| self.native_input()).is_ok() => Backend::Native,
            _ => Backend::Interpreter,
        }
    }

    /// Why the native backend was asked for but the interpreter runs instead (known once the
    /// compilation has finished).
    pub fn fallback(&self) -> Option<&str> {
        self.native.as_ref()?.failure()
    }

    pub fn event_modes(&self, i: usize) -> &[u32] {
        &self.event_modes[i]
    }

    pub fn n_continuous(&self) -> usize {
        self.n_continuous
    }

    pub fn cond_ops(&self) -> &[CmpOp] {
        &self.cond_ops
    }

    pub fn condition(&self, k: usize) -> Condition {
        self.cond_list[k]
    }

    pub fn read_by_model(&self, k: usize) -> bool {
        self.read_by_model[k]
    }

    pub fn n_event_values(&self) -> usize {
        self.events.results.len()
    }

    pub fn event_values(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.check(ws);
        self.eval(TapeId::Events, &mut ws.events, at, out);
    }

    /// Masks (or unmasks) the crossing root of continuous condition `c`.
    pub fn mask(&self, ws: &mut Workspace, c: usize, masked: bool) {
        self.check(ws);
        ws.masked[c] = masked;
    }

    pub fn n_roots(&self) -> usize {
        self.roots.results.len()
    }

    pub fn n_crossings(&self) -> usize {
        self.cond_ops.len()
    }

    pub fn n_outputs(&self) -> usize {
        self.outputs.results.len()
    }

    pub fn pattern(&self) -> &[(u32, u32)] {
        &self.pattern
    }

    pub fn workspace(&self) -> Workspace {
        Workspace {
            owner: self.id,
            main: self.main.new_regs(),
            jac: self.jac.new_regs(),
            roots: self.roots.new_regs(),
            outputs: self.outputs.new_regs(),
            conds: self.conds.new_regs(),
            events: self.events.new_regs(),
            masked: vec![false; self.n_continuous],
        }
    }

    fn check(&self, ws: &Workspace) {
        assert_eq!(
            ws.owner, self.id,
            "workspace belongs to a different compiled system"
        );
    }

    /// Runs tape `id` on `regs` at `at`, leaving its results in their slots: the machine code
    /// if there is some, else the interpreter.
    fn exec(&self, id: TapeId, regs: &mut [f64], at: &Point) {
        let tape = self.tape(id);
        match self.ready() {
            Some(lib) => {
                tape.check_modes(at.modes);
                let inputs = fairway_native::Inputs {
                    y: at.y,
                    yp: at.yp,
                    p: at.p,
                    t: at.t,
                    modes: at.modes,
                };
                lib.run(id as usize, regs, &inputs);
            }
            None => {
                tape.load(regs, at);
                tape.run(regs, at.modes);
            }
        }
    }

    /// The machine code, if it was asked for and is ready.
    #[inline]
    fn ready(&self) -> Option<&fairway_native::Library> {
        self.native.as_ref()?.ready()
    }

    fn tape(&self, id: TapeId) -> &Tape {
        match id {
            TapeId::Main => &self.main,
            TapeId::Jac => &self.jac,
            TapeId::Roots => &self.roots,
            TapeId::Outputs => &self.outputs,
            TapeId::Conds => &self.conds,
            TapeId::Events => &self.events,
        }
    }

    /// Runs tape `id` on `regs` at `at` and stores its results in `out`.
    fn eval(&self, id: TapeId, regs: &mut [f64], at: &Point, out: &mut [f64]) {
        self.exec(id, regs, at);
        self.tape(id).store(regs, out);
    }

    pub fn main(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.check(ws);
        self.eval(TapeId::Main, &mut ws.main, at, out);
    }

    pub fn roots(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.check(ws);
        self.eval(TapeId::Roots, &mut ws.roots, at, out);
        let crossings = &mut out[self.n_user_roots..];
        for (g, &m) in crossings.iter_mut().zip(&ws.masked) {
            if m {
                *g = 1.0;
            }
        }
    }

    pub fn outputs(&self, ws: &mut Workspace, at: &Point, out: &mut [f64]) {
        self.check(ws);
        self.eval(TapeId::Outputs, &mut ws.outputs, at, out);
    }

    pub fn conditions(&self, ws: &mut Workspace, at: &Point, out: &mut [bool]) {
        self.check(ws);
        assert_eq!(out.len(), self.cond_ops.len(), "conditions buffer length");
        let regs = &mut ws.conds;
        self.exec(TapeId::Conds, regs, at);
        let sides = &self.conds.results;
        for (k, (o, op)) in out.iter_mut().zip(&self.cond_ops).enumerate() {
            let (l, r) = (regs[sides[2 * k] as usize], regs[sides[2 * k + 1] as usize]);
            *o = op.apply(l, r);
        }
    }

    /// Values aligned with the pattern: `∂F/∂y + cj·∂F/∂yp` (or `∂f/∂y` for an ODE).
    pub fn jacobian(&self, ws: &mut Workspace, at: &Point, cj: f64, values: &mut [f64]) {
        assert_eq!(values.len(), self.pattern.len(), "jacobian buffer length");
        let regs = self.run_jacobian(ws, at);
        if let Some(lib) = self.ready() {
            lib.combine(VALUES, regs, cj, values);
        } else if self.jac_yp.is_empty() {
            for (v, &a) in values.iter_mut().zip(&self.jac_y) {
                *v = regs[a as usize];
            }
        } else {
            for ((v, &a), &b) in values.iter_mut().zip(&self.jac_y).zip(&self.jac_yp) {
                *v = regs[a as usize] + cj * regs[b as usize];
            }
        }
    }

    /// Dense column-major `n_y × n_y` fill, written straight from the registers.
    pub fn jacobian_dense(&self, ws: &mut Workspace, at: &Point, cj: f64, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.n_y * self.n_y,
            "dense jacobian buffer length"
        );
        let regs = self.run_jacobian(ws, at);
        out.fill(0.0);
        if let Some(lib) = self.ready() {
            lib.combine(DENSE, regs, cj, out);
        } else if self.jac_yp.is_empty() {
            for (&d, &a) in self.dense_index.iter().zip(&self.jac_y) {
                out[d as usize] = regs[a as usize];
            }
        } else {
            let entries = self.dense_index.iter().zip(&self.jac_y).zip(&self.jac_yp);
            for ((&d, &a), &b) in entries {
                out[d as usize] = regs[a as usize] + cj * regs[b as usize];
            }
        }
    }

    /// Runs the Jacobian tape and returns its registers.
    fn run_jacobian<'w>(&self, ws: &'w mut Workspace, at: &Point) -> &'w [f64] {
        self.check(ws);
        let regs = &mut ws.jac;
        self.exec(TapeId::Jac, regs, at);
        regs
    }

    pub fn stats(&self) -> TapeStats {
        TapeStats {
            residual: self.main.size(),
            jacobian: self.jac.size(),
            roots: self.roots.size(),
            outputs: self.outputs.size(),
            conditions: self.conds.size(),
            events: self.events.size(),
            jacobian_nonzeros: self.pattern.len(),
        }
    }
}
