//! The instruction set and its interpreter.
//!
//! A [`Tape`] runs in four stages over one flat register file (`&mut [f64]`), laid out as
//! `[constants | inputs | temporaries]`:
//!
//! 1. constants were copied into their slots once, when the workspace was made;
//! 2. the prologue ([`Tape::load`]) copies the inputs the tape actually uses from a [`Point`];
//! 3. the body ([`Tape::run`]) executes instructions in order; instruction `k` writes register
//!    `dests[k]`, chosen by liveness in [`Tape::compact`] so registers of dead temporaries are
//!    reused and the register file stays small enough for the fast caches;
//! 4. the caller reads results from [`Tape::results`] slots.
//!
//! Nothing here allocates. The compiler only emits operands that name constants, inputs or
//! earlier temporaries, so the indexing in the loop never fails; its bounds checks remain (the
//! crate forbids `unsafe`) but are always-taken branches. Superinstructions (see `compile`) cut
//! the dispatch count, which is what the interpreter's cost is made of.

use crate::expr::UnaryOp;

use super::spec::{Point, TapeSize};

/// Index of a register.
pub(crate) type Slot = u32;

/// One instruction; the destination is implicit (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Instr {
    /// `a + b`
    Add(Slot, Slot),
    /// `a - b`
    Sub(Slot, Slot),
    /// `a * b`
    Mul(Slot, Slot),
    /// `a / b`
    Div(Slot, Slot),
    /// `a * b + c` (two roundings, exactly like the unfused pair)
    MulAdd(Slot, Slot, Slot),
    /// `a * b - c`
    MulSub(Slot, Slot, Slot),
    /// `c - a * b`
    NegMulAdd(Slot, Slot, Slot),
    /// `a + b / c`
    AddDiv(Slot, Slot, Slot),
    /// `a - b / c`
    SubDiv(Slot, Slot, Slot),
    /// `a / b - c`
    DivSub(Slot, Slot, Slot),
    /// `a * (b - c)`
    MulDiff(Slot, Slot, Slot),
    /// `-a`
    Neg(Slot),
    /// `a * a`
    Square(Slot),
    /// `a * a * a`
    Cube(Slot),
    /// `a^n` for a small integer `n`
    PowI(Slot, i32),
    /// `a^b` in general (same rules as [`crate::expr::arena::pow`])
    Pow(Slot, Slot),
    /// `sin a`
    Sin(Slot),
    /// `cos a`
    Cos(Slot),
    /// `sqrt a`
    Sqrt(Slot),
    /// `exp a`
    Exp(Slot),
    /// `|a|`
    Abs(Slot),
    /// any other function of one argument
    Call(UnaryOp, Slot),
    /// `atan2(a, b)`
    Atan2(Slot, Slot),
    /// `min(a, b)`
    Min(Slot, Slot),
    /// `max(a, b)`
    Max(Slot, Slot),
    /// `1.0` if `a < b` else `0.0`
    Lt(Slot, Slot),
    /// `1.0` if `a <= b` else `0.0`
    Le(Slot, Slot),
    /// `then` if condition slot `c` is non-zero, else `otherwise`: `Select(c, then, otherwise)`
    Select(Slot, Slot, Slot),
    /// `then` if `modes[k]`, else `otherwise`: `SelectMode(k, then, otherwise)`
    SelectMode(u32, Slot, Slot),
}

impl Instr {
    /// The register operands (up to three; a mode index or an exponent is not one).
    fn operands(&self) -> [Option<Slot>; 3] {
        let mut c = *self;
        let [a, b, d] = c.operands_mut();
        [a.copied(), b.copied(), d.copied()]
    }

    /// The register operands, mutably.
    fn operands_mut(&mut self) -> [Option<&mut Slot>; 3] {
        use Instr::*;
        match self {
            Add(a, b)
            | Sub(a, b)
            | Mul(a, b)
            | Div(a, b)
            | Pow(a, b)
            | Atan2(a, b)
            | Min(a, b)
            | Max(a, b)
            | Lt(a, b)
            | Le(a, b) => [Some(a), Some(b), None],
            MulAdd(a, b, c)
            | MulSub(a, b, c)
            | NegMulAdd(a, b, c)
            | AddDiv(a, b, c)
            | SubDiv(a, b, c)
            | DivSub(a, b, c)
            | MulDiff(a, b, c)
            | Select(a, b, c) => [Some(a), Some(b), Some(c)],
            Neg(a)
            | Square(a)
            | Cube(a)
            | PowI(a, _)
            | Sin(a)
            | Cos(a)
            | Sqrt(a)
            | Exp(a)
            | Abs(a)
            | Call(_, a) => [Some(a), None, None],
            SelectMode(_, t, o) => [Some(t), Some(o), None],
        }
    }
}

/// `len` consecutive inputs `src[start..start + len]` copied to slots `slot..slot + len`.
///
/// Inputs get slots in symbol order, so a tape that reads all of `y` loads it with one copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Run {
    /// First destination slot.
    pub slot: Slot,
    /// First source index.
    pub start: u32,
    /// Number of values.
    pub len: u32,
}

/// Appends input `src[index]` → `slot`, extending the last run when both are consecutive.
pub(crate) fn push_load(runs: &mut Vec<Run>, slot: Slot, index: u32) {
    if let Some(r) = runs.last_mut() {
        if r.slot + r.len == slot && r.start + r.len == index {
            r.len += 1;
            return;
        }
    }
    runs.push(Run {
        slot,
        start: index,
        len: 1,
    });
}

/// Copies each run of `src` into `regs`.
#[inline]
fn copy_runs(runs: &[Run], src: &[f64], regs: &mut [f64]) {
    for r in runs {
        let (s, i, n) = (r.slot as usize, r.start as usize, r.len as usize);
        regs[s..s + n].copy_from_slice(&src[i..i + n]);
    }
}

/// A compiled straight-line program.
#[derive(Clone, Debug, Default)]
pub(crate) struct Tape {
    /// Constant values, stored in slots `0..consts.len()`.
    pub consts: Vec<f64>,
    /// Runs copied from `y`.
    pub load_y: Vec<Run>,
    /// Runs copied from `yp`.
    pub load_yp: Vec<Run>,
    /// Runs copied from `p`.
    pub load_p: Vec<Run>,
    /// Slot of `t`, if used.
    pub load_t: Option<Slot>,
    /// The body.
    pub instrs: Vec<Instr>,
    /// First temporary slot. While compiling, instruction `k` writes `first_temp + k`; after
    /// [`Tape::compact`] it writes `dests[k]`.
    pub first_temp: u32,
    /// Destination slot of each instruction (empty until [`Tape::compact`]).
    pub dests: Vec<Slot>,
    /// Registers in use after [`Tape::compact`] (0 before).
    pub n_regs: u32,
    /// Slot holding each requested result.
    pub results: Vec<Slot>,
    /// Largest mode index read plus one (0 if none), checked against `Point::modes`.
    pub n_modes_read: usize,
}

impl Tape {
    /// Total registers.
    pub fn n_slots(&self) -> usize {
        if self.dests.len() == self.instrs.len() && !self.instrs.is_empty() {
            return self.n_regs as usize;
        }
        self.first_temp as usize + self.instrs.len()
    }

    /// A register file with the constants in place.
    pub fn new_regs(&self) -> Vec<f64> {
        let mut regs = vec![0.0; self.n_slots()];
        regs[..self.consts.len()].copy_from_slice(&self.consts);
        regs
    }

    /// Sizes for [`TapeStats`](super::spec::TapeStats).
    pub fn size(&self) -> TapeSize {
        TapeSize {
            instructions: self.instrs.len(),
            slots: self.n_slots(),
            loads: [&self.load_y, &self.load_yp, &self.load_p]
                .iter()
                .flat_map(|runs| runs.iter())
                .map(|r| r.len as usize)
                .sum::<usize>()
                + usize::from(self.load_t.is_some()),
        }
    }

    /// Prologue: copies the used inputs into their slots.
    ///
    /// # Panics
    /// If a slice of `at` is shorter than the layout the tape was compiled for.
    #[inline]
    pub fn load(&self, regs: &mut [f64], at: &Point) {
        copy_runs(&self.load_y, at.y, regs);
        copy_runs(&self.load_yp, at.yp, regs);
        copy_runs(&self.load_p, at.p, regs);
        if let Some(s) = self.load_t {
            regs[s as usize] = at.t;
        }
    }

    /// Panics unless `modes` covers every event condition the tape reads (a programming error,
    /// reported the same way by both backends).
    #[inline]
    pub fn check_modes(&self, modes: &[bool]) {
        assert!(
            modes.len() >= self.n_modes_read,
            "Point::modes has {} entries but the system has {} event conditions",
            modes.len(),
            self.n_modes_read
        );
    }

    /// Body: executes every instruction.
    ///
    /// # Panics
    /// If `modes` is shorter than the number of event conditions the tape reads.
    #[inline]
    pub fn run(&self, regs: &mut [f64], modes: &[bool]) {
        self.check_modes(modes);
        debug_assert_eq!(self.dests.len(), self.instrs.len(), "tape not compacted");
        for (ins, &dest) in self.instrs.iter().zip(&self.dests) {
            let r = |s: Slot| regs[s as usize];
            let v = match *ins {
                Instr::Add(a, b) => r(a) + r(b),
                Instr::Sub(a, b) => r(a) - r(b),
                Instr::Mul(a, b) => r(a) * r(b),
                Instr::Div(a, b) => r(a) / r(b),
                Instr::MulAdd(a, b, c) => r(a) * r(b) + r(c),
                Instr::MulSub(a, b, c) => r(a) * r(b) - r(c),
                Instr::NegMulAdd(a, b, c) => r(c) - r(a) * r(b),
                Instr::AddDiv(a, b, c) => r(a) + r(b) / r(c),
                Instr::SubDiv(a, b, c) => r(a) - r(b) / r(c),
                Instr::DivSub(a, b, c) => r(a) / r(b) - r(c),
                Instr::MulDiff(a, b, c) => r(a) * (r(b) - r(c)),
                Instr::Neg(a) => -r(a),
                Instr::Square(a) => {
                    let x = r(a);
                    x * x
                }
                Instr::Cube(a) => {
                    let x = r(a);
                    x * x * x
                }
                Instr::PowI(a, n) => r(a).powi(n),
                Instr::Pow(a, b) => crate::expr::arena::pow(r(a), r(b)),
                Instr::Sin(a) => r(a).sin(),
                Instr::Cos(a) => r(a).cos(),
                Instr::Sqrt(a) => r(a).sqrt(),
                Instr::Exp(a) => r(a).exp(),
                Instr::Abs(a) => r(a).abs(),
                Instr::Call(op, a) => op.apply(r(a)),
                Instr::Atan2(a, b) => r(a).atan2(r(b)),
                Instr::Min(a, b) => r(a).min(r(b)),
                Instr::Max(a, b) => r(a).max(r(b)),
                Instr::Lt(a, b) => f64::from(u8::from(r(a) < r(b))),
                Instr::Le(a, b) => f64::from(u8::from(r(a) <= r(b))),
                // Both branches were computed (cheap, and a NaN in the untaken one is simply
                // not picked); only the choice depends on the condition.
                Instr::Select(c, t, o) => {
                    if r(c) != 0.0 {
                        r(t)
                    } else {
                        r(o)
                    }
                }
                Instr::SelectMode(m, t, o) => {
                    if modes[m as usize] {
                        r(t)
                    } else {
                        r(o)
                    }
                }
            };
            regs[dest as usize] = v;
        }
    }

    /// Gives temporaries registers by liveness: a temporary's register is reused once its last
    /// reader has run, so the register file holds the constants, the inputs and only the values
    /// alive at one time (the Jacobian tape of the golfer: 13,857 -> a few hundred slots), which
    /// keeps it in the fast caches. Results stay in their registers to the end. Run once, at the
    /// end of compilation.
    pub fn compact(&mut self) {
        let base = self.first_temp;
        let n = self.instrs.len();
        const NEVER: usize = usize::MAX;
        // Last instruction reading each temporary (`n` for "never read": free at once).
        let mut last = vec![n; n];
        for (j, ins) in self.instrs.iter().enumerate() {
            for s in ins.operands().into_iter().flatten() {
                if s >= base {
                    last[(s - base) as usize] = j;
                }
            }
        }
        for &r in &self.results {
            if r >= base {
                last[(r - base) as usize] = NEVER;
            }
        }
        let mut frees_at: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (t, &l) in last.iter().enumerate() {
            if l < n {
                frees_at[l].push(t);
            }
        }
        let mut map = vec![0 as Slot; n];
        let mut free: Vec<Slot> = Vec::new();
        let mut next = base;
        for j in 0..n {
            for s in self.instrs[j].operands_mut().into_iter().flatten() {
                if *s >= base {
                    *s = map[(*s - base) as usize];
                }
            }
            // Operands read for the last time here free their registers; the result may take
            // one of them (an instruction reads all operands before it writes).
            for &t in &frees_at[j] {
                free.push(map[t]);
            }
            let d = free.pop().unwrap_or_else(|| {
                let s = next;
                next += 1;
                s
            });
            map[j] = d;
            if last[j] == n {
                free.push(d);
            }
        }
        for r in &mut self.results {
            if *r >= base {
                *r = map[(*r - base) as usize];
            }
        }
        self.dests = map;
        self.n_regs = next;
    }

    /// Epilogue: copies result `i` to `out[i]`.
    #[inline]
    pub fn store(&self, regs: &[f64], out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.results.len(),
            "output buffer has the wrong length"
        );
        for (o, &s) in out.iter_mut().zip(&self.results) {
            *o = regs[s as usize];
        }
    }
}
