//! Reaction limits as constraint rows (space::reaction_rows): the rows'
//! values against the wrenches of robot::reactions at the same (u, x)
//! computed from the state (qd = q' sd, qdd = q' sdd + q'' sd^2), the stated
//! error bound of the polygonal approximation of a norm bound, and bad input.
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector3;
use pathdyn_core::path::JointPath;
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::reactions::{
    joint_wrenches, radial_basis, reaction_coefficients, BearingLoads, ReactionWorkspace,
};
use pathdyn_core::space::reaction_rows::{limits_from_bounds, reaction_rows, ReactionLimit, DEFAULT_SIDES};
use pathdyn_core::space::rows::RowError;
use pathdyn_core::space::{ConstraintSet, Limit, Side};

/// Rows and wrenches are the same sums in another order.
const REL: f64 = 1e-11;

fn setup(points: usize) -> (pathdyn_core::robot::Chain, pathdyn_core::path::JointSamples) {
    let chain = VerticalArm::default().chain();
    let s = [0.0, 0.4, 1.0];
    let q = vec![vec![0.0, 0.3, 0.6], vec![0.8, 0.9, -0.2], vec![1.5, 0.2, 1.1]];
    let path = JointPath::new(&s, &q).unwrap();
    (chain, path.sample(points).unwrap())
}

#[test]
fn rows_evaluate_to_the_limited_wrench_functions() {
    let (chain, samples) = setup(25);
    let n = chain.dof();
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    let mut cs = ConstraintSet::new(samples.s.clone());
    let limits = [
        ReactionLimit::Component { joint: 2, component: 4, lo: -50.0, hi: 60.0 },
        ReactionLimit::AxialForce { joint: 1, max: 300.0 },
        ReactionLimit::RadialForce { joint: 1, max: 400.0 },
        ReactionLimit::BendingMoment { joint: 0, max: 90.0 },
    ];
    let info = reaction_rows(&mut cs, &chain, &rc, &limits, 8).unwrap();
    assert_eq!(info.len(), 1 + 1 + 8 + 8);
    assert_eq!(cs.m(), info.len());
    assert!(cs.tags.iter().all(|t| t.limit == Limit::JointReaction));
    assert_eq!(cs.tags[0].joint, Some(2));
    assert_eq!(cs.tags[2].joint, Some(1));
    assert_eq!(cs.tags[17].joint, Some(0));
    assert_eq!(cs.tags[0].limit_name(Side::Upper), "joint_reaction_max");
    let mut ws = ReactionWorkspace::new(&chain);
    let mut w = vec![[0.0; 6]; n];
    let mut worst = 0.0f64;
    for (i, (u, x)) in [(0.0, 0.0), (3.0, 1.5), (-4.0, 0.7), (1.0, 6.0)].into_iter().cycle().take(25).enumerate() {
        let (dq, ddq) = (samples.dq.row(i), samples.ddq.row(i));
        let sd = f64::sqrt(x);
        let qd: Vec<f64> = dq.iter().map(|d| d * sd).collect();
        let qdd: Vec<f64> = (0..n).map(|k| dq[k] * u / 2.0 + ddq[k] * x).collect();
        joint_wrenches(&chain, &mut ws, samples.q.row(i), &qd, &qdd, &mut w);
        let rows = cs.rows(i);
        let scale = w.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
        // component row: the component itself
        let e0 = (rows.value(0, u, x) - w[2][4]).abs();
        // axial: the axis (y) force of joint 1
        let e1 = (rows.value(1, u, x) - w[1][1]).abs();
        assert_eq!((rows.lo[0], rows.hi[0], rows.lo[1], rows.hi[1]), (-50.0, 60.0, -300.0, 300.0));
        // norm rows: the largest |row| is within cos(pi/16) of the true norm, never above
        let radial = BearingLoads::of(&chain.joints[1].axis, &w[1]).radial_norm();
        let bending = BearingLoads::of(&chain.joints[0].axis, &w[0]).bending_norm();
        let top = |r: std::ops::Range<usize>| r.map(|k| rows.value(k, u, x).abs()).fold(0.0, f64::max);
        let (tr, tb) = (top(2..10), top(10..18));
        let c = (std::f64::consts::PI / 16.0).cos();
        assert!(tr <= radial * (1.0 + REL) + REL * scale && tr >= c * radial - REL * scale, "{tr} vs {radial}");
        assert!(tb <= bending * (1.0 + REL) + REL * scale && tb >= c * bending - REL * scale, "{tb} vs {bending}");
        assert!((rows.hi[2] - 400.0 * c).abs() < 1e-12 && (rows.hi[10] - 90.0 * c).abs() < 1e-12);
        worst = worst.max(e0.max(e1) / scale);
        assert!(worst < REL, "point {i}: rows off by {e0:.3e} / {e1:.3e}");
    }
    eprintln!("row values vs wrenches: worst relative error {worst:.3e}");
}

/// Whether the 2D point p (radial coordinates in the basis of radial_basis)
/// is admitted by the rows `info` of one norm limit (K rows starting at `first`).
fn admitted(cs: &ConstraintSet, first: usize, k: usize, weights: &[[f64; 6]], off: usize, p: (f64, f64)) -> bool {
    let axis = Vector3::y();
    let (e1, e2) = radial_basis(&axis);
    let v = e1 * p.0 + e2 * p.1;
    let rows = cs.rows(0);
    (0..k).all(|r| {
        let wt = &weights[first + r];
        let val: f64 = (0..3).map(|c| wt[off + c] * v[c]).sum();
        rows.lo[first + r] <= val && val <= rows.hi[first + r]
    })
}

#[test]
fn polygon_lies_between_the_stated_discs() {
    let (chain, samples) = setup(3);
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    let f = 250.0;
    for k in [2usize, 3, 5, 8, DEFAULT_SIDES, 40] {
        let mut cs = ConstraintSet::new(samples.s.clone());
        let info = reaction_rows(
            &mut cs,
            &chain,
            &rc,
            &[ReactionLimit::RadialForce { joint: 1, max: f }, ReactionLimit::BendingMoment { joint: 1, max: f }],
            k,
        )
        .unwrap();
        assert_eq!(info.len(), 2 * k);
        let weights: Vec<[f64; 6]> = info.iter().map(|r| r.weights).collect();
        let inner = f * (std::f64::consts::PI / (2.0 * k as f64)).cos();
        for (first, off) in [(0, 0), (k, 3)] {
            for a in 0..3600 {
                let th = a as f64 * std::f64::consts::TAU / 3600.0;
                let at = |r: f64| (r * th.cos(), r * th.sin());
                // the disc of radius F cos(pi/2K) is admitted,
                assert!(admitted(&cs, first, k, &weights, off, at(inner * (1.0 - 1e-12))), "K={k} inner at {th}");
                // nothing beyond F is,
                assert!(!admitted(&cs, first, k, &weights, off, at(f * (1.0 + 1e-12))), "K={k} outer at {th}");
            }
            // and the bound is tight: the 2K vertices, at angles (2m+1) pi / 2K, reach F.
            for m in 0..2 * k {
                let th = (2 * m + 1) as f64 * std::f64::consts::PI / (2 * k) as f64;
                let r = f * (1.0 - 1e-12);
                assert!(admitted(&cs, first, k, &weights, off, (r * th.cos(), r * th.sin())), "K={k} vertex {m}");
            }
            // and points just beyond the inner disc are cut off somewhere (it is no larger).
            let cut = (0..3600).any(|a| {
                let th = a as f64 * std::f64::consts::TAU / 3600.0;
                let r = inner * (1.0 + 1e-6);
                !admitted(&cs, first, k, &weights, off, (r * th.cos(), r * th.sin()))
            });
            assert!(cut, "K={k}: the inscribed radius should be F cos(pi/2K)");
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let (chain, samples) = setup(4);
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    let mut cs = ConstraintSet::new(samples.s.clone());
    let ok = [ReactionLimit::RadialForce { joint: 0, max: 1.0 }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &ok, 1), Err(RowError::Param { .. })));
    let bad_joint = [ReactionLimit::AxialForce { joint: 3, max: 1.0 }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &bad_joint, 8), Err(RowError::Param { .. })));
    let neg = [ReactionLimit::BendingMoment { joint: 1, max: -1.0 }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &neg, 8), Err(RowError::Bounds { joint: 1, .. })));
    let nan = [ReactionLimit::RadialForce { joint: 1, max: f64::NAN }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &nan, 8), Err(RowError::Bounds { .. })));
    let comp = [ReactionLimit::Component { joint: 1, component: 6, lo: 0.0, hi: 1.0 }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &comp, 8), Err(RowError::Param { .. })));
    let swapped = [ReactionLimit::Component { joint: 1, component: 0, lo: 2.0, hi: 1.0 }];
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &swapped, 8), Err(RowError::Bounds { .. })));
    let mut other = ConstraintSet::new(vec![0.0, 1.0]);
    assert!(matches!(reaction_rows(&mut other, &chain, &rc, &ok, 8), Err(RowError::Shape { .. })));
    assert_eq!(cs.m(), 0, "a failed call must not add rows");
    // infinite bounds are allowed and never bind
    let inf = [ReactionLimit::RadialForce { joint: 1, max: f64::INFINITY }];
    reaction_rows(&mut cs, &chain, &rc, &inf, 4).unwrap();
    assert!(cs.hi.iter().all(|h| *h == f64::INFINITY));
}

#[test]
fn per_joint_bounds_become_limits_without_the_infinite_ones() {
    let inf = f64::INFINITY;
    let l = limits_from_bounds(&[300.0, inf, 200.0], &[inf, 800.0, inf], &[inf, inf, 40.0]);
    assert_eq!(
        l,
        vec![
            ReactionLimit::RadialForce { joint: 0, max: 300.0 },
            ReactionLimit::AxialForce { joint: 1, max: 800.0 },
            ReactionLimit::RadialForce { joint: 2, max: 200.0 },
            ReactionLimit::BendingMoment { joint: 2, max: 40.0 },
        ]
    );
    assert!(limits_from_bounds(&[inf; 3], &[inf; 3], &[inf; 3]).is_empty());
    // a NaN is kept so that reaction_rows reports it
    let (chain, samples) = setup(3);
    let rc = reaction_coefficients(&chain, &samples).unwrap();
    let mut cs = ConstraintSet::new(samples.s.clone());
    let l = limits_from_bounds(&[f64::NAN], &[], &[]);
    assert!(matches!(reaction_rows(&mut cs, &chain, &rc, &l, 8), Err(RowError::Bounds { joint: 0, .. })));
}
