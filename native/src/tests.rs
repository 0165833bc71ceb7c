//! The generated code against the same arithmetic written in Rust, on values that exercise
//! rounding (no fused multiply-add), NaN comparisons and signed zeros.

use super::*;

extern "C" fn sin(x: f64) -> f64 {
    x.sin()
}

extern "C" fn atan2(a: f64, b: f64) -> f64 {
    a.atan2(b)
}

extern "C" fn powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}

/// Slots: 0 = 0.1 (constant), 1 = y[0], 2 = yp[1], 3 = p[0], 4 = t, temporaries from 5.
fn library() -> Library {
    let ops = [
        Op::MulAdd(1, 2, 0),    // 5 = y0*yp1 + 0.1
        Op::Call1(sin, 5),      // 6 = sin(5)
        Op::Call2(atan2, 6, 3), // 7 = atan2(6, p0)
        Op::CallPowI(powi, 7, -3),
        Op::Lt(1, 3),             // 9 = y0 < p0
        Op::Select(9, 8, 4),      // 10
        Op::SelectMode(1, 10, 0), // 11
        Op::MulDiff(1, 2, 3),     // 5 reused: y0 * (yp1 - p0)
        Op::Sqrt(5),              // 12
        Op::Neg(0),               // 13
        Op::Cube(2),              // 14
        Op::DivSub(1, 2, 3),      // 15
    ];
    let dests = [5, 6, 7, 8, 9, 10, 11, 5, 12, 13, 14, 15];
    let desc = TapeDesc {
        consts: &[0.1],
        inputs: &[
            (1, Source::Y(0)),
            (2, Source::Yp(1)),
            (3, Source::P(0)),
            (4, Source::Time),
        ],
        ops: &ops,
        dests: &dests,
        results: &[11, 5, 12, 13, 14, 15, 0, 2],
    };
    Library::compile(&[desc]).expect("compiles")
}

fn reference(y0: f64, yp1: f64, p0: f64, t: f64, mode: bool) -> [f64; 8] {
    let s5 = y0 * yp1 + 0.1;
    let s8 = s5.sin().atan2(p0).powi(-3);
    let s10 = if f64::from(u8::from(y0 < p0)) != 0.0 {
        s8
    } else {
        t
    };
    let s11 = if mode { s10 } else { 0.1 };
    let d = y0 * (yp1 - p0);
    [
        s11,
        d,
        d.sqrt(),
        -0.1,
        yp1 * yp1 * yp1,
        y0 / yp1 - p0,
        0.1,
        yp1,
    ]
}

/// The bits of `x`, with every NaN made the same: IEEE-754 leaves the sign and payload of a NaN
/// computed from two NaNs to the implementation (x86 returns the first operand's), and which
/// operand comes first is each compiler's register choice.
fn same_bits(x: f64) -> u64 {
    if x.is_nan() {
        f64::NAN.to_bits()
    } else {
        x.to_bits()
    }
}

#[test]
fn matches_rust_bit_for_bit() {
    let lib = library();
    let values = [
        0.3,
        -1.7,
        1e-300,
        f64::NAN,
        -0.0,
        0.1 + 0.2,
        7.0,
        f64::INFINITY,
    ];
    let mut regs = vec![f64::NAN; 16];
    for &a in &values {
        for &b in &values {
            for &c in &values {
                for mode in [false, true] {
                    let y = [a];
                    let yp = [9.0, b];
                    let p = [c];
                    let modes = [true, mode];
                    let at = Inputs {
                        y: &y,
                        yp: &yp,
                        p: &p,
                        t: 0.25,
                        modes: &modes,
                    };
                    lib.run(0, &mut regs, &at);
                    let want = reference(a, b, c, 0.25, mode);
                    let got = [11, 5, 12, 13, 14, 15, 0, 2].map(|s| regs[s]);
                    assert_eq!(got.map(same_bits), want.map(same_bits), "{a} {b} {c}");
                }
            }
        }
    }
}

#[test]
#[should_panic(expected = "shorter than it reads")]
fn short_slices_panic_instead_of_reading_past_them() {
    let lib = library();
    let mut regs = vec![0.0; 16];
    let at = Inputs {
        y: &[1.0],
        yp: &[1.0],
        p: &[1.0],
        t: 0.0,
        modes: &[true, false],
    };
    lib.run(0, &mut regs, &at);
}

#[test]
fn reading_an_unwritten_temporary_is_an_error() {
    let desc = TapeDesc {
        consts: &[],
        inputs: &[],
        ops: &[Op::Neg(3)],
        dests: &[4],
        results: &[4],
    };
    assert!(matches!(
        Library::compile(&[desc]),
        Err(NativeError::Invalid(_))
    ));
}

/// A tape with nothing in it (the combines need no tape).
const EMPTY: TapeDesc<'static> = TapeDesc {
    consts: &[],
    inputs: &[],
    ops: &[],
    dests: &[],
    results: &[],
};

#[test]
fn combine_is_one_multiply_and_one_add_per_term() {
    let terms = [(0, Some(1)), (2, None), (1, Some(2))];
    let positions = [4, 0, 2];
    let lib = Library::compile_with(
        &[EMPTY],
        &[Combine {
            terms: &terms,
            positions: &positions,
        }],
    )
    .expect("compiles");
    let regs = [0.1, 0.2 + 1e-17, -3.7];
    for cj in [0.0, 1.0, 1.0 / 3.0, -2.5e6] {
        let mut out = [f64::NAN; 5];
        lib.combine(0, &regs, cj, &mut out);
        let want = [
            regs[2],
            f64::NAN,
            regs[1] + cj * regs[2],
            f64::NAN,
            regs[0] + cj * regs[1],
        ];
        assert_eq!(out.map(same_bits), want.map(same_bits), "cj = {cj}");
    }
}

#[test]
#[should_panic(expected = "shorter than it reads")]
fn combine_checks_its_slices() {
    let lib = Library::compile_with(
        &[EMPTY],
        &[Combine {
            terms: &[(0, Some(1))],
            positions: &[3],
        }],
    )
    .expect("compiles");
    lib.combine(0, &[1.0, 2.0], 1.0, &mut [0.0; 3]);
}
