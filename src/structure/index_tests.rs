//! Reference problems for [`pantelides`] and [`classify`], with answers known from the
//! literature (cited per test), plus 10⁴-equation runs to catch quadratic or recursive code.

use super::*;

/// Builds a graph from named rows; `der` lists `(v, w)` pairs meaning column `v = der(w)`.
fn system(n_vars: usize, der: &[(u32, u32)], rows: &[&[u32]]) -> (Incidence, Vec<Option<VarIdx>>) {
    let mut g = Incidence::new(n_vars);
    for r in rows {
        g.add_equation(r.iter().map(|&i| VarIdx(i)));
    }
    let mut d = vec![None; n_vars];
    for &(v, w) in der {
        d[v as usize] = Some(VarIdx(w));
    }
    (g, d)
}

fn vars(ids: &[u32]) -> Vec<VarIdx> {
    ids.iter().map(|&i| VarIdx(i)).collect()
}

/// The result's matching must be perfect on the highest-order subsystem and leave every
/// differentiated equation and every non-highest column unmatched.
fn assert_highest_subsystem_perfect(r: &PantelidesResult) {
    let unknown = r.unknown_mask();
    let mut differentiated = vec![false; r.graph.n_eqs()];
    for f in r.eq_derivative_of.iter().flatten() {
        differentiated[f.index()] = true;
    }
    for e in r.graph.eqs() {
        let v = r.matching.var_of(e);
        assert_eq!(v.is_none(), differentiated[e.index()], "{e:?}");
        if let Some(v) = v {
            assert!(unknown[v.index()] && r.graph.vars_of(e).contains(&v));
            assert_eq!(r.matching.eq_of(v), Some(e));
        }
    }
    for (i, &u) in unknown.iter().enumerate() {
        assert_eq!(r.matching.var_to_eq()[i].is_some(), u, "column {i}");
    }
}

/// Planar pendulum, first-order Cartesian form. Columns: 0 x, 1 y, 2 vx, 3 vy, 4 λ,
/// 5 der(x), 6 der(y), 7 der(vx), 8 der(vy).
/// e0: der(x) = vx; e1: der(y) = vy; e2: m der(vx) = −λx; e3: m der(vy) = −λy − mg;
/// e4: x² + y² = L².
fn pendulum() -> (Incidence, Vec<Option<VarIdx>>) {
    system(
        9,
        &[(5, 0), (6, 1), (7, 2), (8, 3)],
        &[&[5, 2], &[6, 3], &[7, 4, 0], &[8, 4, 1], &[0, 1]],
    )
}

#[test]
fn pendulum_first_order_is_index_three() {
    // Known answer from Pryce's signature method (Pryce 2001, "A simple structural analysis
    // method for DAEs", BIT 41(2):364-394, whose counts Pantelides' algorithm reproduces),
    // checked by hand: offsets c = (1, 1, 0, 0, 2) for the rows and d = (x 2, y 2, vx 1, vy 1,
    // λ 0) for the columns satisfy d_j − c_i ≥ σ_ij everywhere, with equality on the transversal
    // e4↔x, e0↔vx, e1↔y, e2↔λ, e3↔vy. So the constraint is differentiated twice and, in
    // first-order form, the two velocity definitions once each (their derivatives tie ẍ to
    // der(vx)); the second-order form below has counts (0, 0, 2).
    let (g, d) = pendulum();
    let r = pantelides(&g, &d, 10).unwrap();
    assert_eq!(r.eq_differentiations, [1, 1, 0, 0, 2]);
    // Two new columns der(der x), der(der y); four new rows e0', e1', e4', e4''.
    assert_eq!((r.graph.n_vars(), r.graph.n_eqs()), (11, 9));
    let ddx = (9..11)
        .find(|&v| r.var_derivative_of[v] == Some(VarIdx(5)))
        .unwrap();
    let ddy = (9..11)
        .find(|&v| r.var_derivative_of[v] == Some(VarIdx(6)))
        .unwrap();
    assert_eq!(&r.var_derivative_of[..9], &d[..]);
    let e4d = r.derivative_eq(EqIdx(4)).unwrap();
    let e4dd = r.derivative_eq(e4d).unwrap();
    assert_eq!(r.graph.vars_of(e4d), &vars(&[0, 1, 5, 6])[..]);
    assert_eq!(
        r.graph.vars_of(e4dd),
        &vars(&[0, 1, 5, 6, ddx as u32, ddy as u32])[..]
    );
    let e0d = r.derivative_eq(EqIdx(0)).unwrap();
    assert_eq!(r.graph.vars_of(e0d), &vars(&[2, 5, 7, ddx as u32])[..]);
    assert_highest_subsystem_perfect(&r);
    // The highest-order subsystem {e2, e3, e0', e1', e4''} in {λ, der vx, der vy, ẍ, ÿ} is one
    // algebraic loop: λ couples everything.
    let unknown = r.unknown_mask();
    let blocks = blt(&r.graph, &r.matching, &unknown);
    assert_eq!(blocks.iter().map(Block::len).collect::<Vec<_>>(), [5]);

    match classify(&g, &d) {
        IndexVerdict::HigherIndex {
            differentiate,
            involved_vars,
        } => {
            assert_eq!(differentiate, [(EqIdx(0), 1), (EqIdx(1), 1), (EqIdx(4), 2)]);
            assert_eq!(involved_vars, vars(&[0, 1, 2, 3, 5, 6]));
        }
        other => panic!("expected higher index, got {other:?}"),
    }
}

#[test]
fn pendulum_second_order_differentiates_only_the_constraint_twice() {
    // Columns: 0 x, 1 y, 2 λ, 3 ẋ, 4 ẏ, 5 ẍ, 6 ÿ. e0: mẍ = −λx; e1: mÿ = −λy − mg; e2: x²+y² = L².
    // Index 3 with offsets c = (0, 0, 2): the constraint is differentiated twice, nothing else
    // (Pryce 2001, Sect. 2, the worked pendulum example).
    let (g, d) = system(
        7,
        &[(3, 0), (4, 1), (5, 3), (6, 4)],
        &[&[5, 2, 0], &[6, 2, 1], &[0, 1]],
    );
    let r = pantelides(&g, &d, 10).unwrap();
    assert_eq!(r.eq_differentiations, [0, 0, 2]);
    assert_eq!((r.graph.n_vars(), r.graph.n_eqs()), (7, 5));
    assert_highest_subsystem_perfect(&r);
    assert_eq!(
        classify(&g, &d),
        IndexVerdict::HigherIndex {
            differentiate: vec![(EqIdx(2), 2)],
            involved_vars: vars(&[0, 1]),
        }
    );
}

#[test]
fn robertson_is_index_one() {
    // Robertson's kinetics as a semi-explicit DAE (Hairer & Wanner, "Solving ODEs II", Sect.
    // IV.1; SUNDIALS idaRoberts_dns): y1' = −.04y1 + 1e4 y2y3, y2' = .04y1 − 1e4 y2y3 − 3e7 y2²,
    // 0 = y1 + y2 + y3 − 1. Columns: 0 y1, 1 y2, 2 y3, 3 y1', 4 y2'.
    let (g, d) = system(
        5,
        &[(3, 0), (4, 1)],
        &[&[3, 0, 1, 2], &[4, 0, 1, 2], &[0, 1, 2]],
    );
    let IndexVerdict::IndexOne { matching, blocks } = classify(&g, &d) else {
        panic!("Robertson must be index 1");
    };
    assert_eq!(matching.var_of(EqIdx(0)), Some(VarIdx(3)));
    assert_eq!(matching.var_of(EqIdx(1)), Some(VarIdx(4)));
    assert_eq!(matching.var_of(EqIdx(2)), Some(VarIdx(2)));
    // y3 from the conservation law first, then the two derivatives (each explicit).
    assert_eq!(blocks.len(), 3);
    assert!(blocks.iter().all(Block::is_scalar));
    assert_eq!(blocks[0].eqs, [EqIdx(2)]);
    let r = pantelides(&g, &d, 10).unwrap();
    assert_eq!(r.eq_differentiations, [0, 0, 0]);
    assert_eq!(r.graph, g);
}

#[test]
fn semi_explicit_index_two_differentiates_constraint_once() {
    // x' = f(x, z), 0 = g(x) with g_x f_z nonsingular: index 2 (Hairer & Wanner II, Sect. VII.1).
    // Columns: 0 x, 1 z, 2 x'.
    let (g, d) = system(3, &[(2, 0)], &[&[2, 0, 1], &[0]]);
    let r = pantelides(&g, &d, 10).unwrap();
    assert_eq!(r.eq_differentiations, [0, 1]);
    assert_eq!(r.eq_derivative_of, [None, None, Some(EqIdx(1))]);
    assert_eq!(r.graph.vars_of(EqIdx(2)), &vars(&[0, 2])[..]);
    // Highest subsystem: x' from the differentiated constraint, z from the ODE.
    assert_eq!(r.matching.var_of(EqIdx(2)), Some(VarIdx(2)));
    assert_eq!(r.matching.var_of(EqIdx(0)), Some(VarIdx(1)));
    assert_highest_subsystem_perfect(&r);
    assert_eq!(
        classify(&g, &d),
        IndexVerdict::HigherIndex {
            differentiate: vec![(EqIdx(1), 1)],
            involved_vars: vars(&[0]),
        }
    );
}

#[test]
fn integrator_chain_with_prescribed_output_has_index_k_plus_one() {
    // x_i' = x_{i+1} (i < k), x_k' = z, 0 = x_1 − u(t). Pryce (2001) offsets, checked by hand
    // (d_j − c_i ≥ σ_ij, equality on the transversal c↔x1, e_i↔x_{i+1}, e_k↔z): the
    // constraint is differentiated k times, e_i k − i times.
    let k = 6u32;
    // Columns: x_i = i−1 (0..k), z = k, x_i' = k + i.
    let n_vars = (2 * k + 1) as usize;
    let der: Vec<(u32, u32)> = (1..=k).map(|i| (k + i, i - 1)).collect();
    let mut rows: Vec<Vec<u32>> = (1..k).map(|i| vec![k + i, i]).collect();
    rows.push(vec![2 * k, k]);
    rows.push(vec![0]);
    let row_refs: Vec<&[u32]> = rows.iter().map(Vec::as_slice).collect();
    let (g, d) = system(n_vars, &der, &row_refs);
    let r = pantelides(&g, &d, 100).unwrap();
    let mut expect: Vec<u32> = (1..=k).map(|i| k - i).collect();
    expect.push(k);
    assert_eq!(r.eq_differentiations, expect);
    assert_highest_subsystem_perfect(&r);
    assert!(matches!(
        pantelides(&g, &d, (k - 1) as usize),
        Err(StructureError::PassLimit { max_passes: 5, .. })
    ));
}

#[test]
fn pass_limit_is_reported() {
    let (g, d) = pendulum();
    assert_eq!(
        pantelides(&g, &d, 1),
        Err(StructureError::PassLimit {
            eq: EqIdx(4),
            max_passes: 1
        })
    );
}

#[test]
fn pendulum_without_constraint_is_underdetermined() {
    let (mut g, d) = pendulum();
    g = {
        let mut h = Incidence::new(g.n_vars());
        for e in g.eqs().take(4) {
            h.add_equation(g.vars_of(e).iter().copied());
        }
        h
    };
    let IndexVerdict::Singular(diag) = classify(&g, &d) else {
        panic!("4 equations for 5 unknowns must be singular");
    };
    assert!(diag.unmatched_eqs.is_empty());
    assert_eq!(diag.unmatched_vars.len(), 1);
    assert!(diag.underdetermined_vars.contains(&VarIdx(4)));
    assert!(matches!(
        pantelides(&g, &d, 10),
        Err(StructureError::Singular {
            n_eqs: 4,
            n_unknowns: 5,
            ..
        })
    ));
}

#[test]
fn balanced_but_singular_system_is_not_sent_to_pantelides() {
    // x' = f(x) twice and an unused algebraic z: 2 equations, 2 unknowns (x', z), but no number
    // of differentiations determines z. Columns: 0 x, 1 x', 2 z.
    let (g, d) = system(3, &[(1, 0)], &[&[1, 0], &[1, 0]]);
    let IndexVerdict::Singular(diag) = classify(&g, &d) else {
        panic!("must be singular");
    };
    assert_eq!(diag.overdetermined_eqs, [EqIdx(0), EqIdx(1)]);
    assert_eq!(diag.overdetermined_vars, vars(&[1]));
    assert_eq!(diag.underdetermined_vars, vars(&[2]));
    let Err(StructureError::Singular { diagnosis, .. }) = pantelides(&g, &d, 10) else {
        panic!("pantelides must refuse");
    };
    assert_eq!(*diagnosis, diag);
}

#[test]
fn malformed_derivative_map_is_an_error() {
    let (g, _) = pendulum();
    assert_eq!(
        try_classify(&g, &[None; 3]),
        Err(StructureError::DerivativeMapLength {
            expected: 9,
            found: 3
        })
    );
    assert!(matches!(
        pantelides(&g, &[None; 3], 5),
        Err(StructureError::DerivativeMapLength { .. })
    ));
}

#[test]
fn ode_chain_of_10k_is_index_one_with_scalar_blocks() {
    // x_i' = x_{i−1} − x_i: an ODE; with states known every block is one explicit equation.
    let n = 10_000u32;
    let mut g = Incidence::new(2 * n as usize);
    let mut d = vec![None; 2 * n as usize];
    for i in 0..n {
        d[(n + i) as usize] = Some(VarIdx(i));
        g.add_equation([VarIdx(n + i), VarIdx(i), VarIdx(i.saturating_sub(1))]);
    }
    let IndexVerdict::IndexOne { blocks, .. } = classify(&g, &d) else {
        panic!("an ODE is index 1");
    };
    assert_eq!(blocks.len(), n as usize);
    assert!(blocks.iter().all(Block::is_scalar));
}

#[test]
fn algebraic_tridiagonal_10k_is_one_loop() {
    let n = 10_000u32;
    let mut g = Incidence::new(n as usize);
    for i in 0..n {
        g.add_equation([
            VarIdx(i.saturating_sub(1)),
            VarIdx(i),
            VarIdx((i + 1).min(n - 1)),
        ]);
    }
    let IndexVerdict::IndexOne { blocks, .. } = classify(&g, &vec![None; n as usize]) else {
        panic!("nonsingular algebraic system is index 1");
    };
    assert_eq!(blocks.len(), 1);
    assert_eq!(blocks[0].len(), n as usize);
}

#[test]
fn coupled_index_two_chain_of_10k_equations() {
    // 5000 states: x_i' = f(x_i, z_i), 0 = g(x_i, x_{i+1}) (last: g(x_{n−1})). Every constraint
    // is differentiated once, no ODE row (index 2 for each pair, as in the small example).
    let n = 5_000u32;
    // Columns: x_i = i, z_i = n + i, x_i' = 2n + i.
    let mut g = Incidence::new(3 * n as usize);
    let mut d = vec![None; 3 * n as usize];
    for i in 0..n {
        d[(2 * n + i) as usize] = Some(VarIdx(i));
        g.add_equation([VarIdx(2 * n + i), VarIdx(i), VarIdx(n + i)]);
    }
    for i in 0..n {
        g.add_equation([VarIdx(i), VarIdx((i + 1).min(n - 1))]);
    }
    let IndexVerdict::HigherIndex { differentiate, .. } = classify(&g, &d) else {
        panic!("index 2 expected");
    };
    assert_eq!(differentiate.len(), n as usize);
    assert!(differentiate
        .iter()
        .enumerate()
        .all(|(i, &(e, k))| e == EqIdx(n + i as u32) && k == 1));
}

mod prop {
    use super::*;
    use proptest::prelude::*;

    /// Random balanced systems: `nb` chains, each of order 0 or 1 (first-order DAEs) or 2, and
    /// `nb` rows of one to three random columns.
    fn balanced() -> impl Strategy<Value = (Incidence, Vec<Option<VarIdx>>)> {
        (1usize..6).prop_flat_map(|nb| {
            (
                proptest::collection::vec(0u32..3, nb),
                proptest::collection::vec(proptest::collection::vec(any::<u32>(), 1..4), nb),
            )
                .prop_map(move |(orders, rows)| {
                    // Columns: base j = j; its derivatives appended in order.
                    let mut der: Vec<Option<VarIdx>> = vec![None; nb];
                    for (j, &k) in orders.iter().enumerate() {
                        let mut prev = j as u32;
                        for _ in 0..k {
                            der.push(Some(VarIdx(prev)));
                            prev = der.len() as u32 - 1;
                        }
                    }
                    let n = der.len() as u32;
                    let mut g = Incidence::new(n as usize);
                    for r in rows {
                        g.add_equation(r.into_iter().map(|c| VarIdx(c % n)));
                    }
                    (g, der)
                })
        })
    }

    proptest! {
        /// Whatever the verdict, it must be self-consistent; after Pantelides, every chain's
        /// highest order equals max over rows of (order of that chain in the row + the row's
        /// differentiation count) -- exactly Pryce's d_j = max_i (σ_ij + c_i) -- and the
        /// highest-order subsystem is perfectly matched.
        #[test]
        fn verdicts_are_consistent((g, der) in balanced()) {
            let chain = DerivativeChain::new(&der).unwrap();
            let unknown = chain.unknown_mask();
            match classify(&g, &der) {
                IndexVerdict::IndexOne { matching, blocks } => {
                    prop_assert!(matching.is_perfect(&unknown));
                    prop_assert_eq!(blocks.iter().map(Block::len).sum::<usize>(), g.n_eqs());
                }
                IndexVerdict::Singular(d) => prop_assert!(!d.is_empty()),
                IndexVerdict::HigherIndex { differentiate, .. } => {
                    prop_assert!(!differentiate.is_empty());
                    let r = pantelides(&g, &der, 100).unwrap();
                    assert_highest_subsystem_perfect(&r);
                    let aug = DerivativeChain::new(&r.var_derivative_of).unwrap();
                    let n0 = g.n_vars() as u32;
                    for j in (0..n0).map(VarIdx).filter(|&v| chain.derivative_of(v).is_none()) {
                        let mut need = 0;
                        for e in g.eqs() {
                            let sigma = g.vars_of(e).iter()
                                .filter(|&&v| chain.base(v) == j)
                                .map(|&v| chain.order(v))
                                .max();
                            if let Some(s) = sigma {
                                need = need.max(s + r.eq_differentiations[e.index()]);
                            }
                        }
                        // Columns are never removed, so a declared derivative no row needs stays.
                        let have = aug.order(aug.highest(j));
                        let declared = chain.order(chain.highest(j));
                        prop_assert_eq!(have, need.max(declared), "chain {:?}", j);
                    }
                    for (e, k) in differentiate {
                        prop_assert_eq!(r.eq_differentiations[e.index()], k);
                    }
                }
            }
        }
    }
}
