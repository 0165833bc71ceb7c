//! Tests of the compiled evaluator against the arena's reference interpreter and against finite
//! differences.

use super::*;
use crate::expr::{BinaryOp, CmpOp, ExprArena, ExprId, IfKind, Symbol, UnaryOp};

/// Deterministic xorshift64* generator, so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        (bits >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(lo, hi)).collect()
    }
}

/// Owned inputs for one evaluation point.
struct Inputs {
    t: f64,
    y: Vec<f64>,
    yp: Vec<f64>,
    p: Vec<f64>,
    modes: Vec<bool>,
}

impl Inputs {
    fn point(&self) -> Point<'_> {
        Point {
            t: self.t,
            y: &self.y,
            yp: &self.yp,
            p: &self.p,
            modes: &self.modes,
        }
    }

    fn value(&self, s: Symbol) -> f64 {
        match s {
            Symbol::Time => self.t,
            Symbol::Var(i) => self.y[i as usize],
            Symbol::Der(i) => self.yp[i as usize],
            Symbol::Param(k) => self.p[k as usize],
            Symbol::Disc(_) => f64::NAN,
        }
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1.0)
}

/// A three-unknown DAE touching every instruction kind: fused products, integer and real powers,
/// every function, min/max, a `noevent` switch, an event switch, time and parameters.
/// Domains are kept valid for y in [-1, 1], p in [0.5, 2].
fn rich_dae(a: &mut ExprArena) -> DaeSpec {
    let (x0, x1, x2) = (a.var(0), a.var(1), a.var(2));
    let (d0, d1, d2) = (a.der(0), a.der(1), a.der(2));
    let (k, c) = (a.param(0), a.param(1));
    let t = a.time();
    let one = a.constant(1.0);
    let three = a.constant(3.0);
    let half_pi = a.constant(1.5);
    let sin0 = a.unary(UnaryOp::Sin, x0);
    let k_sin = a.mul(k, sin0);
    let x1_cubed = a.pow(x1, three);
    let c_cube = a.mul(c, x1_cubed);
    let f0 = a.sub(k_sin, c_cube); // fused NegMulAdd / MulSub candidates
    let r0 = a.sub(d0, f0);
    // r1 = d1*x2 - (exp(x0*t) + sqrt(x1^2 + 1) + tanh(x2) + atan2(x1, k) + |x0|^1.5 + log(k))
    let x0t = a.mul(x0, t);
    let e = a.unary(UnaryOp::Exp, x0t);
    let x1sq = a.mul(x1, x1);
    let x1sq1 = a.add(x1sq, one);
    let sq = a.unary(UnaryOp::Sqrt, x1sq1);
    let th = a.unary(UnaryOp::Tanh, x2);
    let at = a.binary(BinaryOp::Atan2, x1, k);
    let ab = a.unary(UnaryOp::Abs, x0);
    let pw = a.pow(ab, half_pi);
    let lg = a.unary(UnaryOp::Ln, k);
    let s1 = a.sum([e, sq, th, at, pw, lg]);
    let d1x2 = a.mul(d1, x2);
    let r1 = a.sub(d1x2, s1);
    // r2 = d2 + min(x0, x1)*max(x1, x2) + cos(x2)/k + noevent(x0 < x1 ? x0 : x1^2)
    //      + event(x2 > 0.25 ? x2 : -x2)
    let mn = a.binary(BinaryOp::Min, x0, x1);
    let mx = a.binary(BinaryOp::Max, x1, x2);
    let mm = a.mul(mn, mx);
    let cs = a.unary(UnaryOp::Cos, x2);
    let csk = a.div(cs, k);
    let ne = a.if_then_else(IfKind::NoEvent, CmpOp::Lt, x0, x1, x0, x1sq);
    let quarter = a.constant(0.25);
    let nx2 = a.neg(x2);
    let ev = a.if_then_else(IfKind::Event, CmpOp::Gt, x2, quarter, x2, nx2);
    let r2 = a.sum([d2, mm, csk, ne, ev]);
    let root = a.sub(x0, x1);
    let out0 = a.mul(ev, k);
    DaeSpec {
        n_y: 3,
        n_p: 2,
        residuals: vec![r0, r1, r2],
        roots: vec![root],
        outputs: vec![out0, x2],
    }
}

fn random_inputs(rng: &mut Rng, n_y: usize, n_p: usize) -> Inputs {
    Inputs {
        t: rng.range(0.0, 2.0),
        y: rng.vec(n_y, -1.0, 1.0),
        yp: rng.vec(n_y, -1.0, 1.0),
        p: rng.vec(n_p, 0.5, 2.0),
        modes: Vec::new(),
    }
}

/// Sets `modes` to the directly evaluated conditions, so held evaluation equals the reference.
fn sync_modes(dae: &CompiledDae, ws: &mut Workspace, inp: &mut Inputs) {
    let mut m = vec![false; dae.n_crossings()];
    inp.modes = vec![false; dae.n_crossings()];
    dae.conditions(ws, &inp.point(), &mut m);
    inp.modes = m;
}

#[test]
fn residual_roots_and_outputs_equal_the_reference_interpreter() {
    let mut a = ExprArena::new();
    let spec = rich_dae(&mut a);
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    assert_eq!(dae.n_crossings(), 1);
    assert_eq!((dae.n_user_roots(), dae.n_roots()), (1, 2));
    let mut ws = dae.workspace();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut out = vec![0.0; 3];
    let mut roots = vec![0.0; 2];
    let mut outs = vec![0.0; 2];
    for _ in 0..200 {
        let mut inp = random_inputs(&mut rng, 3, 2);
        sync_modes(&dae, &mut ws, &mut inp);
        dae.residual(&mut ws, &inp.point(), &mut out);
        dae.roots(&mut ws, &inp.point(), &mut roots);
        dae.outputs(&mut ws, &inp.point(), &mut outs);
        for (i, &r) in spec.residuals.iter().enumerate() {
            let want = a.eval(r, &mut |s| inp.value(s));
            // Same operations in the same order: agreement to the last bit is expected; the
            // tolerance only allows libm differences between `powi` call sites.
            assert!(
                close(out[i], want, 1e-14),
                "residual {i}: {} vs {want}",
                out[i]
            );
        }
        let root0 = a.eval(spec.roots[0], &mut |s| inp.value(s));
        assert!(close(roots[0], root0, 1e-15));
        // The crossing function of `x2 > 0.25` is `x2 - 0.25`.
        assert!(close(roots[1], inp.y[2] - 0.25, 1e-15));
        for (i, &o) in spec.outputs.iter().enumerate() {
            let want = a.eval(o, &mut |s| inp.value(s));
            assert!(close(outs[i], want, 1e-14), "output {i}");
        }
    }
}

/// `(F(y + h e_j) - F(y - h e_j)) / 2h + cj (F(yp + h e_j) - F(yp - h e_j)) / 2h`, column `j`.
fn fd_column(dae: &CompiledDae, ws: &mut Workspace, inp: &Inputs, j: usize, cj: f64) -> Vec<f64> {
    let n = dae.n_y();
    let mut col = vec![0.0; n];
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    for (which, scale) in [(0, 1.0), (1, cj)] {
        let base = if which == 0 { inp.y[j] } else { inp.yp[j] };
        // Step ~ cbrt(eps) balances truncation (h^2) against rounding (eps/h) for central FD.
        let h = 6e-6 * base.abs().max(1.0);
        for (sign, f) in [(1.0, &mut fp), (-1.0, &mut fm)] {
            let mut q = Inputs {
                t: inp.t,
                y: inp.y.clone(),
                yp: inp.yp.clone(),
                p: inp.p.clone(),
                modes: inp.modes.clone(),
            };
            if which == 0 {
                q.y[j] += sign * h;
            } else {
                q.yp[j] += sign * h;
            }
            dae.residual(ws, &q.point(), f);
        }
        for i in 0..n {
            col[i] += scale * (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    col
}

#[test]
fn jacobian_matches_central_finite_differences() {
    let mut a = ExprArena::new();
    let spec = rich_dae(&mut a);
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    let mut ws = dae.workspace();
    let mut rng = Rng(42);
    let n = 3;
    let mut dense = vec![0.0; n * n];
    let mut values = vec![0.0; dae.jacobian_pattern().len()];
    for _ in 0..100 {
        let mut inp = random_inputs(&mut rng, 3, 2);
        sync_modes(&dae, &mut ws, &mut inp);
        let cj = rng.range(0.1, 100.0);
        dae.jacobian_dense(&mut ws, &inp.point(), cj, &mut dense);
        dae.jacobian(&mut ws, &inp.point(), cj, &mut values);
        for (&(r, c), &v) in dae.jacobian_pattern().iter().zip(&values) {
            assert_eq!(v, dense[c as usize * n + r as usize]);
        }
        for j in 0..n {
            let fd = fd_column(&dae, &mut ws, &inp, j, cj);
            for i in 0..n {
                let got = dense[j * n + i];
                assert!(close(got, fd[i], 1e-6), "J[{i},{j}] = {got}, fd {}", fd[i]);
            }
        }
    }
}

#[test]
fn pattern_is_exactly_the_structural_nonzeros_in_column_major_order() {
    // r0 = der(x0) - x1, r1 = x0 * x2, r2 = der(x2) + p0 (no dependence on any unknown but x2').
    let mut a = ExprArena::new();
    let (x0, x1, x2, d0, d2, p0) = (a.var(0), a.var(1), a.var(2), a.der(0), a.der(2), a.param(0));
    let r0 = a.sub(d0, x1);
    let r1 = a.mul(x0, x2);
    let r2 = a.add(d2, p0);
    let spec = DaeSpec {
        n_y: 3,
        n_p: 1,
        residuals: vec![r0, r1, r2],
        roots: vec![],
        outputs: vec![],
    };
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    // (0,0): cj from der(x0); (1,0): x2; (0,1): -1; (1,2): x0; (2,2): cj.
    assert_eq!(
        dae.jacobian_pattern(),
        &[(0, 0), (1, 0), (0, 1), (1, 2), (2, 2)]
    );
    let mut ws = dae.workspace();
    let inp = Inputs {
        t: 0.0,
        y: vec![2.0, 3.0, 5.0],
        yp: vec![0.0; 3],
        p: vec![7.0],
        modes: vec![],
    };
    let mut v = vec![0.0; 5];
    dae.jacobian(&mut ws, &inp.point(), 10.0, &mut v);
    assert_eq!(v, vec![10.0, 5.0, -1.0, 2.0, 10.0]);
    assert_eq!(dae.stats().jacobian_nonzeros, 5);
}

/// `r = der(x) - (if x > 1 then 2 x else 3 x)` with an event switch.
fn switched(a: &mut ExprArena, kind: IfKind) -> (DaeSpec, ExprId) {
    let x = a.var(0);
    let d = a.der(0);
    let one = a.constant(1.0);
    let two = a.constant(2.0);
    let three = a.constant(3.0);
    let tx = a.mul(two, x);
    let hx = a.mul(three, x);
    let sw = a.if_then_else(kind, CmpOp::Gt, x, one, tx, hx);
    let r = a.sub(d, sw);
    let spec = DaeSpec {
        n_y: 1,
        n_p: 0,
        residuals: vec![r],
        roots: vec![],
        outputs: vec![sw],
    };
    (spec, sw)
}

#[test]
fn held_modes_choose_event_branches_and_crossing_is_lhs_minus_rhs() {
    let mut a = ExprArena::new();
    let (spec, _) = switched(&mut a, IfKind::Event);
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    assert_eq!(
        (dae.n_crossings(), dae.n_roots(), dae.n_user_roots()),
        (1, 1, 0)
    );
    let mut ws = dae.workspace();
    let (y, yp) = ([0.5], [0.0]);
    let (mut r, mut out, mut g, mut c) = ([0.0], [0.0], [0.0], [true]);
    for (mode, want, slope) in [(true, -1.0, 2.0), (false, -1.5, 3.0)] {
        let at = Point {
            t: 0.0,
            y: &y,
            yp: &yp,
            p: &[],
            modes: &[mode],
        };
        dae.residual(&mut ws, &at, &mut r);
        assert_eq!(r[0], want, "mode {mode}");
        dae.outputs(&mut ws, &at, &mut out);
        assert_eq!(out[0], -want);
        // The Jacobian follows the held branch too: d/dx of -(2x) or -(3x), plus cj.
        let mut j = [0.0];
        dae.jacobian(&mut ws, &at, 4.0, &mut j);
        assert_eq!(j[0], 4.0 - slope);
        // Roots and conditions ignore the modes.
        dae.roots(&mut ws, &at, &mut g);
        assert_eq!(g[0], 0.5 - 1.0);
        dae.conditions(&mut ws, &at, &mut c);
        assert!(!c[0]);
    }
}

#[test]
fn noevent_switch_is_decided_by_the_comparison() {
    let mut a = ExprArena::new();
    let (spec, _) = switched(&mut a, IfKind::NoEvent);
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    assert_eq!(dae.n_crossings(), 0);
    let mut ws = dae.workspace();
    let mut r = [0.0];
    for (x, want) in [(0.5, -1.5), (2.0, -4.0)] {
        let at = Point {
            t: 0.0,
            y: &[x],
            yp: &[0.0],
            p: &[],
            modes: &[],
        };
        dae.residual(&mut ws, &at, &mut r);
        assert_eq!(r[0], want);
    }
}

#[test]
fn untaken_branch_nan_does_not_leak() {
    // if x >= 0 then sqrt(x) else 0, at x = -4: the sqrt is NaN but not chosen.
    let mut a = ExprArena::new();
    let x = a.var(0);
    let zero = a.constant(0.0);
    let sq = a.unary(UnaryOp::Sqrt, x);
    for kind in [IfKind::Event, IfKind::NoEvent] {
        let e = a.if_then_else(kind, CmpOp::Ge, x, zero, sq, zero);
        let spec = DaeSpec {
            n_y: 1,
            n_p: 0,
            residuals: vec![e],
            roots: vec![],
            outputs: vec![],
        };
        let dae = CompiledDae::compile(&mut a, &spec).unwrap();
        let mut ws = dae.workspace();
        let modes = vec![false; dae.n_crossings()];
        let at = Point {
            t: 0.0,
            y: &[-4.0],
            yp: &[0.0],
            p: &[],
            modes: &modes,
        };
        let mut r = [f64::NAN];
        dae.residual(&mut ws, &at, &mut r);
        assert_eq!(r[0], 0.0, "{kind:?}");
    }
}

#[test]
fn identical_conditions_share_one_mode() {
    let mut a = ExprArena::new();
    let (x, y) = (a.var(0), a.var(1));
    let zero = a.constant(0.0);
    let two = a.constant(2.0);
    let sx = a.unary(UnaryOp::Sin, x);
    let e0 = a.if_then_else(IfKind::Event, CmpOp::Lt, x, zero, sx, y);
    let e1 = a.if_then_else(IfKind::Event, CmpOp::Lt, x, zero, two, y);
    // A different comparison of the same sides is a different condition.
    let e2 = a.if_then_else(IfKind::Event, CmpOp::Le, x, zero, two, y);
    let spec = DaeSpec {
        n_y: 2,
        n_p: 0,
        residuals: vec![e0, a.add(e1, e2)],
        roots: vec![],
        outputs: vec![],
    };
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    assert_eq!(dae.n_crossings(), 2);
    let mut ws = dae.workspace();
    let mut c = [false; 2];
    let at = Point {
        t: 0.0,
        y: &[0.0, 1.0],
        yp: &[0.0, 0.0],
        p: &[],
        modes: &[false, false],
    };
    dae.conditions(&mut ws, &at, &mut c);
    // Mode 0 is `x < 0` (first used), mode 1 is `x <= 0`.
    assert_eq!(c, [false, true]);
    let mut r = [0.0; 2];
    dae.residual(&mut ws, &at, &mut r);
    assert_eq!(r, [1.0, 2.0]);
    let at = Point {
        modes: &[true, false],
        ..at
    };
    dae.residual(&mut ws, &at, &mut r);
    assert_eq!(r, [0.0, 3.0]);
}

#[test]
fn workspace_reuse_is_deterministic_across_calls_and_parameter_vectors() {
    let mut a = ExprArena::new();
    let spec = rich_dae(&mut a);
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    let mut ws = dae.workspace();
    let mut fresh = dae.workspace();
    let mut rng = Rng(7);
    let mut inp = random_inputs(&mut rng, 3, 2);
    sync_modes(&dae, &mut ws, &mut inp);
    let p1 = inp.p.clone();
    let p2 = vec![1.9, 0.6];
    let eval = |ws: &mut Workspace, inp: &Inputs| {
        let mut r = vec![0.0; 3];
        let mut j = vec![0.0; 9];
        dae.residual(ws, &inp.point(), &mut r);
        dae.jacobian_dense(ws, &inp.point(), 3.0, &mut j);
        (r, j)
    };
    let first = eval(&mut ws, &inp);
    inp.p = p2;
    let second = eval(&mut ws, &inp);
    for (i, &r) in spec.residuals.iter().enumerate() {
        assert!(close(second.0[i], a.eval(r, &mut |s| inp.value(s)), 1e-14));
    }
    assert_ne!(first.0, second.0);
    inp.p = p1;
    assert_eq!(eval(&mut ws, &inp), first);
    assert_eq!(eval(&mut fresh, &inp), first);
    // A clone of the system evaluates identically with its own workspace.
    let copy = dae.clone();
    let mut r = vec![0.0; 3];
    copy.residual(&mut copy.workspace(), &inp.point(), &mut r);
    assert_eq!(r, first.0);
}

#[test]
fn product_feeding_a_sum_is_one_fused_instruction() {
    let mut a = ExprArena::new();
    let (x, p, y) = (a.var(0), a.param(0), a.var(1));
    let m = a.mul(p, x);
    let r0 = a.add(m, y);
    let spec = DaeSpec {
        n_y: 2,
        n_p: 1,
        residuals: vec![r0, y],
        roots: vec![],
        outputs: vec![],
    };
    let dae = CompiledDae::compile(&mut a, &spec).unwrap();
    let st = dae.stats();
    assert_eq!(st.residual.instructions, 1);
    assert_eq!(st.residual.loads, 3);
    let mut r = [0.0; 2];
    let at = Point {
        t: 0.0,
        y: &[2.0, 1.0],
        yp: &[0.0; 2],
        p: &[3.0],
        modes: &[],
    };
    dae.residual(&mut dae.workspace(), &at, &mut r);
    assert_eq!(r, [7.0, 1.0]);
}

#[test]
fn layout_violations_are_reported_with_their_location() {
    let mut a = ExprArena::new();
    let (x0, x5, p3, d0) = (a.var(0), a.var(5), a.param(3), a.der(0));
    let dae = |residuals, roots, outputs| DaeSpec {
        n_y: 1,
        n_p: 1,
        residuals,
        roots,
        outputs,
    };
    let err = CompiledDae::compile(&mut a, &dae(vec![x0], vec![x5], vec![])).unwrap_err();
    assert_eq!(
        err,
        EvalError::VariableOutOfRange {
            location: Location::Root(0),
            index: 5,
            n_y: 1
        }
    );
    let err = CompiledDae::compile(&mut a, &dae(vec![x0], vec![], vec![x0, p3])).unwrap_err();
    assert!(matches!(
        err,
        EvalError::ParameterOutOfRange {
            location: Location::Output(1),
            index: 3,
            ..
        }
    ));
    let err = CompiledDae::compile(&mut a, &dae(vec![x0, x0], vec![], vec![])).unwrap_err();
    assert_eq!(
        err,
        EvalError::NotSquare {
            equations: 2,
            unknowns: 1
        }
    );
    let ode = OdeSpec {
        n_y: 1,
        n_p: 0,
        rhs: vec![a.add(x0, d0)],
        roots: vec![],
        outputs: vec![],
    };
    let err = CompiledOde::compile(&mut a, &ode).unwrap_err();
    assert_eq!(
        err,
        EvalError::DerivativeInOde {
            location: Location::Rhs(0),
            index: 0
        }
    );
    assert!(err.to_string().contains("right-hand side 0"));
}

#[test]
fn ode_rhs_jacobian_and_rates_in_outputs() {
    // Damped pendulum with a parameterised drive: x' = v, v' = -g sin x - c v + a sin(t).
    let mut a = ExprArena::new();
    let (x, v, g, c, amp, t) = (
        a.var(0),
        a.var(1),
        a.param(0),
        a.param(1),
        a.param(2),
        a.time(),
    );
    let sx = a.unary(UnaryOp::Sin, x);
    let gs = a.mul(g, sx);
    let cv = a.mul(c, v);
    let st = a.unary(UnaryOp::Sin, t);
    let drive = a.mul(amp, st);
    let ngs = a.neg(gs);
    let ncv = a.neg(cv);
    let f1 = a.sum([ngs, ncv, drive]);
    let dv = a.der(1);
    let dv2 = a.mul(dv, dv);
    let spec = OdeSpec {
        n_y: 2,
        n_p: 3,
        rhs: vec![v, f1],
        roots: vec![x],
        outputs: vec![dv2],
    };
    let ode = CompiledOde::compile(&mut a, &spec).unwrap();
    assert_eq!(ode.jacobian_pattern(), &[(1, 0), (0, 1), (1, 1)]);
    let mut ws = ode.workspace();
    let mut rng = Rng(3);
    for _ in 0..50 {
        let inp = Inputs {
            t: rng.range(0.0, 10.0),
            y: rng.vec(2, -3.0, 3.0),
            yp: Vec::new(),
            p: rng.vec(3, 0.1, 10.0),
            modes: vec![],
        };
        let (th, om, (gg, cc, aa)) = (inp.y[0], inp.y[1], (inp.p[0], inp.p[1], inp.p[2]));
        let acc = -gg * th.sin() - cc * om + aa * inp.t.sin();
        let mut f = [0.0; 2];
        ode.rhs(&mut ws, &inp.point(), &mut f);
        assert_eq!(f[0], om);
        assert!(close(f[1], acc, 1e-14));
        let mut o = [0.0];
        ode.outputs(&mut ws, &inp.point(), &mut o);
        assert!(close(o[0], acc * acc, 1e-14));
        let mut jd = [0.0; 4];
        ode.jacobian_dense(&mut ws, &inp.point(), &mut jd);
        // Column-major [[0, 1], [-g cos x, -c]].
        let want = [0.0, -gg * th.cos(), 1.0, -cc];
        for k in 0..4 {
            assert!(close(jd[k], want[k], 1e-14), "entry {k}");
        }
    }
}

#[test]
fn every_superinstruction_is_one_instruction_and_exact() {
    type Build = fn(&mut ExprArena, ExprId, ExprId, ExprId) -> ExprId;
    let forms: [(&str, Build); 9] = [
        ("a*b + c", |a, x, y, z| {
            let m = a.mul(x, y);
            a.add(m, z)
        }),
        ("c + a*b", |a, x, y, z| {
            let m = a.mul(x, y);
            a.add(z, m)
        }),
        ("a*b - c", |a, x, y, z| {
            let m = a.mul(x, y);
            a.sub(m, z)
        }),
        ("c - a*b", |a, x, y, z| {
            let m = a.mul(x, y);
            a.sub(z, m)
        }),
        ("c + a/b", |a, x, y, z| {
            let d = a.div(x, y);
            a.add(z, d)
        }),
        ("c - a/b", |a, x, y, z| {
            let d = a.div(x, y);
            a.sub(z, d)
        }),
        ("a/b - c", |a, x, y, z| {
            let d = a.div(x, y);
            a.sub(d, z)
        }),
        ("a*(b - c)", |a, x, y, z| {
            let d = a.sub(y, z);
            a.mul(x, d)
        }),
        ("a^3", |a, x, _, _| {
            let three = a.constant(3.0);
            a.pow(x, three)
        }),
    ];
    let mut rng = Rng(11);
    for (name, build) in forms {
        let mut a = ExprArena::new();
        let (x, y, z) = (a.var(0), a.var(1), a.var(2));
        let e = build(&mut a, x, y, z);
        let spec = DaeSpec {
            n_y: 3,
            n_p: 0,
            residuals: vec![e, y, z],
            roots: vec![],
            outputs: vec![],
        };
        let dae = CompiledDae::compile(&mut a, &spec).unwrap();
        assert_eq!(dae.stats().residual.instructions, 1, "{name}");
        let mut ws = dae.workspace();
        for _ in 0..100 {
            let inp = random_inputs(&mut rng, 3, 0);
            let mut r = [0.0; 3];
            dae.residual(&mut ws, &inp.point(), &mut r);
            let want = a.eval(e, &mut |s| inp.value(s));
            assert_eq!(r[0].to_bits(), want.to_bits(), "{name}");
        }
    }
}
