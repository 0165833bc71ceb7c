//! The model as the user wrote it, kept beside the compiled evaluators to explain a run-time
//! fault in the user's names: every equation (its text and location) in BLT order, grouped by
//! block with the unknowns each block determines, every parameter value and start value.
//!
//! The evaluators work on the integrator's layout, where solutions have been substituted into
//! each other, so a non-finite residual slot does not say which equation divided by zero. This
//! table does: given the value of every flat variable at the failing point (the recorded
//! outputs) it finds the first block whose inputs are finite but whose equations or unknowns are
//! not, and inside it the operation that produced the first non-finite value (a division by
//! zero, the square root of a negative number, ...). Nothing here runs in a hot path: the table
//! is built once by the layout stage and read only after a failure.
//!
//! Its expressions are **flat-indexed** (`Var(i)` is [`FlatVarId`] `i`), in an arena of their
//! own that holds nothing else, so they cannot reach the evaluator.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::ops::Range;

use super::error::NamedEq;
use super::ids::SlotId;
use crate::expr::diff::partials;
use crate::expr::display::to_text;
use crate::expr::{BinaryOp, ExprArena, ExprId, Node, Symbol, UnaryOp};
use crate::model::Location;

/// A variable, parameter or subexpression with its value at the failing point.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedValue {
    /// Its name (or text).
    pub name: String,
    /// Its value.
    pub value: f64,
}

impl fmt::Display for NamedValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}", self.name, Number(self.value))
    }
}

/// A value as a message shows it: plain in `[1e-5, 1e16)`, else in exponent form (Rust's
/// shortest round-trip digits either way).
struct Number(f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// What went wrong in one operation whose operands were finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Problem {
    /// `a / 0` (or `0^b` with `b < 0`).
    DivisionByZero,
    /// `sqrt(x)` with `x < 0`.
    SqrtOfNegative,
    /// `log(x)` with `x <= 0`.
    LogOfNonPositive,
    /// `asin(x)` or `acos(x)` with `|x| > 1`.
    OutsideUnitInterval,
    /// `a^b` with `a < 0` and `b` not an integer.
    FractionalPowerOfNegative,
    /// The result is too large for a floating-point number (`10^400`, `exp(1000)`).
    Overflow,
    /// The partial derivative of the equation is not finite although the equation is (`sqrt`
    /// at zero): the Jacobian the integrator needs does not exist there.
    InfiniteDerivative,
    /// Not finite for another reason.
    NotFinite,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::DivisionByZero => "division by zero",
            Self::SqrtOfNegative => "square root of a negative number",
            Self::LogOfNonPositive => "logarithm of a number that is not positive",
            Self::OutsideUnitInterval => "argument outside [-1, 1]",
            Self::FractionalPowerOfNegative => "fractional power of a negative number",
            Self::Overflow => "overflow (the result exceeds the largest floating-point number)",
            Self::InfiniteDerivative => "derivative not finite",
            Self::NotFinite => "value not finite",
        })
    }
}

/// The operation where a non-finite value first appeared.
#[derive(Clone, Debug, PartialEq)]
pub struct FailedOperation {
    /// The operation as model text (`k*v/z`, `sqrt(x - 2)`).
    pub text: String,
    /// What went wrong.
    pub problem: Problem,
    /// Its operands (as text) with their values.
    pub operands: Vec<NamedValue>,
}

impl fmt::Display for FailedOperation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.problem == Problem::InfiniteDerivative {
            write!(
                f,
                "the derivative with respect to `{}` is not finite",
                self.text
            )?;
        } else {
            write!(f, "{} in `{}`", self.problem, self.text)?;
        }
        if !self.operands.is_empty() {
            let ops: Vec<String> = self
                .operands
                .iter()
                .map(|o| format!("`{}` = {}", o.name, Number(o.value)))
                .collect();
            write!(f, " ({})", ops.join(", "))?;
        }
        Ok(())
    }
}

/// The equations (or the parameter value, or the start value) where a run-time fault arose.
#[derive(Clone, Debug)]
pub struct Culprit {
    /// The equations of the block, as written, with their locations.
    pub equations: Vec<NamedEq>,
    /// The operation that produced the first non-finite value, when one did.
    pub operation: Option<FailedOperation>,
    /// The unknowns the block determines, with their values.
    pub unknowns: Vec<NamedValue>,
    /// The other variables and parameters in the equations, with their values (all finite).
    pub inputs: Vec<NamedValue>,
}

impl fmt::Display for Culprit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, e) in self.equations.iter().enumerate() {
            let sep = if k == 0 { "" } else { "\n  " };
            write!(f, "{sep}{}: {}", e.loc, e.describe)?;
        }
        if let Some(op) = &self.operation {
            write!(f, "\n  {op}")?;
        }
        let list = |v: &[NamedValue]| {
            v.iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        };
        if !self.unknowns.is_empty() {
            write!(f, "\n  result: {}", list(&self.unknowns))?;
        }
        if !self.inputs.is_empty() {
            write!(f, "\n  values: {}", list(&self.inputs))?;
        }
        Ok(())
    }
}

/// The values of the flat model's symbols at one point.
#[derive(Clone, Copy, Debug)]
pub struct FlatPoint<'a> {
    /// Time, s.
    pub t: f64,
    /// Every flat variable, shape `[n_vars]` (the recorded outputs).
    pub vars: &'a [f64],
    /// The derivative of every slot, shape `[n_y]` (`y'` for IDA, the right-hand side for
    /// CVODE).
    pub rates: &'a [f64],
    /// Parameters, shape `[n_p]`.
    pub p: &'a [f64],
}

/// An equation of the model: `lhs - rhs` in the table's arena, its text and location.
#[derive(Clone, Debug)]
struct SourceEq {
    residual: ExprId,
    named: NamedEq,
}

/// A BLT block: a range of [`SourceTable::equations`] and the unknowns it determines
/// (`Var(rep)` or `Der(rep)` of alias representatives).
#[derive(Clone, Debug)]
struct SourceBlock {
    eqs: Range<usize>,
    unknowns: Vec<Symbol>,
}

/// A named value written in the model file: a parameter's value or a slot's start value.
#[derive(Clone, Debug)]
struct SourceValue {
    name: String,
    value: ExprId,
    loc: Location,
}

/// See the module docs.
#[derive(Clone, Debug, Default)]
pub struct SourceTable {
    arena: ExprArena,
    var_names: Vec<String>,
    param_names: Vec<String>,
    /// Names of the discrete values (`Disc(j)`): the discrete variables, then the `pre()` slots.
    disc_names: Vec<String>,
    /// Per flat variable: its representative and sign (`v = sign · rep`).
    rep: Vec<(u32, f64)>,
    /// Per flat variable: its slot when it is a representative state (where `der` is read).
    state_slot: Vec<Option<SlotId>>,
    equations: Vec<SourceEq>,
    blocks: Vec<SourceBlock>,
    params: Vec<SourceValue>,
    starts: Vec<SourceValue>,
}

/// An equation as the layout stage hands it over: `lhs`, `rhs` as written, and its name.
pub(super) type InputEq = (ExprId, ExprId, NamedEq);

/// What the layout stage hands over to build the table (flat-indexed, in the reduction's arena).
pub(super) struct SourceInput<'a> {
    pub arena: &'a ExprArena,
    pub var_names: Vec<String>,
    pub param_names: Vec<String>,
    /// Names of the discrete values (`Disc(j)`): the discrete variables, then the `pre()` slots.
    pub disc_names: Vec<String>,
    pub rep: Vec<(u32, f64)>,
    pub state_slot: Vec<Option<SlotId>>,
    /// Per block in BLT order: its equations and unknowns.
    pub blocks: Vec<(Vec<InputEq>, Vec<Symbol>)>,
    /// Per parameter: name, value expression, location.
    pub params: Vec<(String, ExprId, Location)>,
    /// Per slot: name, start expression, location.
    pub starts: Vec<(String, ExprId, Location)>,
}

impl SourceTable {
    /// Copies what `input` names out of the reduction's arena into a table of its own.
    pub(super) fn new(input: SourceInput<'_>) -> Self {
        let mut roots = Vec::new();
        for (eqs, _) in &input.blocks {
            roots.extend(eqs.iter().flat_map(|(l, r, _)| [*l, *r]));
        }
        roots.extend(input.params.iter().map(|p| p.1));
        roots.extend(input.starts.iter().map(|s| s.1));
        let (mut arena, map) = extract(input.arena, &roots);
        let mut equations = Vec::new();
        let mut blocks = Vec::with_capacity(input.blocks.len());
        for (eqs, unknowns) in input.blocks {
            let start = equations.len();
            for (lhs, rhs, named) in eqs {
                equations.push(SourceEq {
                    residual: arena.sub(map[&lhs], map[&rhs]),
                    named,
                });
            }
            blocks.push(SourceBlock {
                eqs: start..equations.len(),
                unknowns,
            });
        }
        let value = |(name, e, loc): (String, ExprId, Location)| SourceValue {
            name,
            value: map[&e],
            loc,
        };
        Self {
            arena,
            var_names: input.var_names,
            param_names: input.param_names,
            disc_names: input.disc_names,
            rep: input.rep,
            state_slot: input.state_slot,
            equations,
            blocks,
            params: input.params.into_iter().map(value).collect(),
            starts: input.starts.into_iter().map(value).collect(),
        }
    }

    /// The text of a flat-indexed symbol.
    fn name(&self, s: Symbol) -> String {
        match s {
            Symbol::Var(i) => self.var_names[i as usize].clone(),
            Symbol::Der(i) => format!("der({})", self.var_names[i as usize]),
            Symbol::Param(k) => self.param_names[k as usize].clone(),
            Symbol::Disc(j) => self.disc_names[j as usize].clone(),
            Symbol::Time => "time".into(),
        }
    }

    fn text(&self, e: ExprId) -> String {
        to_text(&self.arena, e, &|s| self.name(s))
    }

    /// A symbol's value at `at` (NaN for a derivative of a variable that is not a state).
    fn value(&self, at: &FlatPoint<'_>, s: Symbol) -> f64 {
        match s {
            Symbol::Var(i) => at.vars.get(i as usize).copied().unwrap_or(f64::NAN),
            Symbol::Der(i) => {
                let (r, sign) = self.rep[i as usize];
                self.state_slot[r as usize]
                    .and_then(|slot| at.rates.get(slot.index()))
                    .map_or(f64::NAN, |d| sign * d)
            }
            Symbol::Param(k) => at.p.get(k as usize).copied().unwrap_or(f64::NAN),
            // The evaluators' parameter vector holds the discrete values after the parameters.
            Symbol::Disc(j) => {
                at.p.get(self.param_names.len() + j as usize)
                    .copied()
                    .unwrap_or(f64::NAN)
            }
            Symbol::Time => at.t,
        }
    }

    /// The unknown a symbol stands for: `Var`/`Der` of its representative.
    fn unknown(&self, s: Symbol) -> Symbol {
        match s {
            Symbol::Var(i) => Symbol::Var(self.rep[i as usize].0),
            Symbol::Der(i) => Symbol::Der(self.rep[i as usize].0),
            other => other,
        }
    }

    /// The first block (in solve order) whose inputs are finite at `at` but whose equations or
    /// unknowns are not: where the non-finite value arose.
    pub fn diagnose_equations(&self, at: &FlatPoint<'_>) -> Option<Culprit> {
        self.blocks.iter().find_map(|b| {
            let (unknowns, inputs) = self.block_values(b, at)?;
            let operation = self.equations[b.eqs.clone()]
                .iter()
                .find_map(|eq| self.origin(eq.residual, &|s| self.value(at, s)));
            let bad_unknown = unknowns.iter().any(|u| !u.value.is_finite());
            (operation.is_some() || bad_unknown).then(|| Culprit {
                equations: self.named(b),
                operation,
                unknowns,
                inputs,
            })
        })
    }

    /// The first block (in solve order) with finite inputs and unknowns whose equations have a
    /// partial derivative that is not finite at `at` (the Jacobian entry that failed).
    pub fn diagnose_jacobian(&self, at: &FlatPoint<'_>) -> Option<Culprit> {
        let mut arena = self.arena.clone();
        self.blocks.iter().find_map(|b| {
            let (unknowns, inputs) = self.block_values(b, at)?;
            if unknowns.iter().any(|u| !u.value.is_finite()) {
                return None;
            }
            for eq in &self.equations[b.eqs.clone()] {
                for (wrt, d) in partials(&mut arena, eq.residual) {
                    if matches!(wrt, Symbol::Param(_) | Symbol::Time) {
                        continue;
                    }
                    if arena.eval(d, &mut |s| self.value(at, s)).is_finite() {
                        continue;
                    }
                    let operation = FailedOperation {
                        text: self.name(wrt),
                        problem: Problem::InfiniteDerivative,
                        operands: vec![NamedValue {
                            name: self.name(wrt),
                            value: self.value(at, wrt),
                        }],
                    };
                    return Some(Culprit {
                        equations: vec![eq.named.clone()],
                        operation: Some(operation),
                        unknowns,
                        inputs,
                    });
                }
            }
            None
        })
    }

    /// The residual of every equation at `at` (`lhs - rhs`), largest magnitude first
    /// (non-finite ones before all others): what a failed consistent initialisation left
    /// unsatisfied.
    pub fn residuals(&self, at: &FlatPoint<'_>) -> Vec<(NamedEq, f64)> {
        let mut out: Vec<(NamedEq, f64)> = self
            .equations
            .iter()
            .map(|eq| {
                let r = self.arena.eval(eq.residual, &mut |s| self.value(at, s));
                (eq.named.clone(), r)
            })
            .collect();
        let key = |r: f64| {
            if r.is_finite() {
                r.abs()
            } else {
                f64::INFINITY
            }
        };
        out.sort_by(|a, b| key(b.1).total_cmp(&key(a.1)));
        out
    }

    /// The parameter whose value is not finite although every parameter it uses is.
    pub fn diagnose_parameters(&self, p: &[f64]) -> Option<Culprit> {
        let at = FlatPoint {
            t: f64::NAN,
            vars: &[],
            rates: &[],
            p,
        };
        self.params
            .iter()
            .enumerate()
            .filter(|(k, _)| !p[*k].is_finite())
            .find_map(|(k, sv)| {
                let own = NamedValue {
                    name: sv.name.clone(),
                    value: p[k],
                };
                self.value_culprit(sv, &at, own)
            })
    }

    /// The start value of slot `slot`, whose value is not finite, explained.
    pub fn diagnose_start(&self, slot: SlotId, p: &[f64], value: f64) -> Option<Culprit> {
        let sv = self.starts.get(slot.index())?;
        let at = FlatPoint {
            t: f64::NAN,
            vars: &[],
            rates: &[],
            p,
        };
        let own = NamedValue {
            name: format!("start of {}", sv.name),
            value,
        };
        self.value_culprit(sv, &at, own)
    }

    /// A parameter or start value that is not finite: its expression, the failed operation and
    /// the parameters it uses (`None` when one of those is itself not finite).
    fn value_culprit(
        &self,
        sv: &SourceValue,
        at: &FlatPoint<'_>,
        own: NamedValue,
    ) -> Option<Culprit> {
        let inputs = self.symbol_values(&self.arena.symbols(sv.value), at);
        if inputs.iter().any(|v| !v.value.is_finite()) {
            return None;
        }
        Some(Culprit {
            equations: vec![NamedEq {
                describe: format!("`{} = {}`", sv.name, self.text(sv.value)),
                loc: sv.loc.clone(),
            }],
            operation: self.origin(sv.value, &|s| self.value(at, s)),
            unknowns: vec![own],
            inputs,
        })
    }

    /// Flat variables that are not finite at `at` (when no block explains the fault: the
    /// integrator itself produced them).
    pub fn non_finite_variables(&self, at: &FlatPoint<'_>) -> Vec<NamedValue> {
        self.var_names
            .iter()
            .zip(at.vars)
            .filter(|(_, v)| !v.is_finite())
            .map(|(n, &v)| NamedValue {
                name: n.clone(),
                value: v,
            })
            .collect()
    }

    /// The unknowns and inputs of block `b` at `at`, or `None` when an input is not finite (the
    /// fault arose upstream).
    fn block_values(
        &self,
        b: &SourceBlock,
        at: &FlatPoint<'_>,
    ) -> Option<(Vec<NamedValue>, Vec<NamedValue>)> {
        let own: HashSet<Symbol> = b.unknowns.iter().copied().collect();
        let mut seen = HashSet::new();
        let mut inputs = Vec::new();
        for eq in &self.equations[b.eqs.clone()] {
            for s in self.arena.symbols(eq.residual) {
                if !own.contains(&self.unknown(s)) && seen.insert(s) {
                    inputs.push(s);
                }
            }
        }
        let inputs = self.symbol_values(&inputs, at);
        if inputs.iter().any(|v| !v.value.is_finite()) {
            return None;
        }
        Some((self.symbol_values(&b.unknowns, at), inputs))
    }

    fn symbol_values(&self, symbols: &[Symbol], at: &FlatPoint<'_>) -> Vec<NamedValue> {
        symbols
            .iter()
            .map(|&s| NamedValue {
                name: self.name(s),
                value: self.value(at, s),
            })
            .collect()
    }

    fn named(&self, b: &SourceBlock) -> Vec<NamedEq> {
        self.equations[b.eqs.clone()]
            .iter()
            .map(|e| e.named.clone())
            .collect()
    }

    /// The innermost operation of `e` whose value is not finite although its operands are.
    fn origin(&self, e: ExprId, value: &dyn Fn(Symbol) -> f64) -> Option<FailedOperation> {
        let (order, vals) = self.arena.eval_all(&[e], &mut |s| value(s));
        for n in order {
            let node = self.arena.node(n);
            let v = vals[&n];
            let operands: Vec<ExprId> = match node {
                Node::Sym(_) => continue,
                Node::If {
                    cmp,
                    lhs,
                    rhs,
                    then,
                    otherwise,
                    ..
                } => {
                    let taken = if cmp.apply(vals[&lhs], vals[&rhs]) {
                        then
                    } else {
                        otherwise
                    };
                    vec![lhs, rhs, taken]
                }
                other => other.children().collect(),
            };
            if v.is_finite() || operands.iter().any(|c| !vals[c].is_finite()) {
                continue;
            }
            let problem = problem(node, &|c| vals[&c]);
            let operands = match node {
                Node::If { .. } => Vec::new(),
                _ => operands
                    .iter()
                    .filter(|&&c| self.arena.as_const(c).is_none())
                    .map(|&c| NamedValue {
                        name: self.text(c),
                        value: vals[&c],
                    })
                    .collect(),
            };
            return Some(FailedOperation {
                text: self.text(n),
                problem,
                operands,
            });
        }
        None
    }
}

/// Why `node`, with finite operands, is not finite.
fn problem(node: Node, val: &dyn Fn(ExprId) -> f64) -> Problem {
    match node {
        Node::Binary(BinaryOp::Div, _, b) if val(b) == 0.0 => Problem::DivisionByZero,
        Node::Binary(BinaryOp::Pow, a, b) => {
            let (a, b) = (val(a), val(b));
            if a == 0.0 && b < 0.0 {
                Problem::DivisionByZero
            } else if a < 0.0 && b.fract() != 0.0 {
                Problem::FractionalPowerOfNegative
            } else {
                Problem::Overflow
            }
        }
        Node::Unary(UnaryOp::Sqrt, x) if val(x) < 0.0 => Problem::SqrtOfNegative,
        Node::Unary(UnaryOp::Ln, x) if val(x) <= 0.0 => Problem::LogOfNonPositive,
        Node::Unary(UnaryOp::Asin | UnaryOp::Acos, x) if val(x).abs() > 1.0 => {
            Problem::OutsideUnitInterval
        }
        Node::Const(_) => Problem::NotFinite,
        Node::Binary(..) | Node::Unary(..) => Problem::Overflow,
        Node::Sym(_) | Node::If { .. } => Problem::NotFinite,
    }
}

/// Copies the expressions `roots` of `src` (and what they reach) into a new arena, returning
/// the map from old to new ids. The nodes are rebuilt by the arena's constructors, children
/// first, so the copy is as folded as the original.
fn extract(src: &ExprArena, roots: &[ExprId]) -> (ExprArena, HashMap<ExprId, ExprId>) {
    let mut dst = ExprArena::new();
    let mut map: HashMap<ExprId, ExprId> = HashMap::new();
    for n in src.reachable(roots) {
        let new = match src.node(n) {
            Node::Const(bits) => dst.constant(f64::from_bits(bits)),
            Node::Sym(s) => dst.symbol(s),
            Node::Unary(op, x) => dst.unary(op, map[&x]),
            Node::Binary(op, a, b) => dst.binary(op, map[&a], map[&b]),
            Node::If {
                kind,
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => dst.if_then_else(kind, cmp, map[&lhs], map[&rhs], map[&then], map[&otherwise]),
        };
        map.insert(n, new);
    }
    (dst, map)
}
