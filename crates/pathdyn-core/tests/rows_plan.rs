//! One-pass row building ([`RowPlan`]) against the one-kind builders called in
//! turn, and both against rows written one by one with
//! `ConstraintSet::push_row` from the formulas of eqs. (13)-(14) (an
//! independent construction of the same flat layout).

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use pathdyn_core::space::rows::{
    acceleration_rows, append_rows, tool_speed_row, torque_rows, user_row, velocity_rows, Friction, RowError, RowPlan,
};
use pathdyn_core::JointSeries;

struct Rng(u64);
impl Rng {
    fn unif(&mut self, a: f64, b: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        a + (b - a) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn series(rng: &mut Rng, np: usize, n: usize, lo: f64, hi: f64) -> JointSeries {
    JointSeries::from_flat(n, (0..np * n).map(|_| rng.unif(lo, hi)).collect())
}

/// Everything a random problem's rows need.
struct Data {
    np: usize,
    n: usize,
    a: JointSeries,
    b: JointSeries,
    c: JointSeries,
    dq: JointSeries,
    ddq: JointSeries,
    tmin: Vec<f64>,
    tmax: Vec<f64>,
    vmin: Vec<f64>,
    vmax: Vec<f64>,
    amin: Vec<f64>,
    amax: Vec<f64>,
    coulomb: Vec<f64>,
    viscous: Vec<f64>,
    dr: Vec<f64>,
    user: [Vec<f64>; 5],
}

fn data(seed: u64, np: usize, n: usize) -> Data {
    let mut rng = Rng(seed);
    let mut dq = series(&mut rng, np, n, -2.0, 2.0);
    // Some joints at rest at some points (Coulomb friction holds there).
    for i in (0..np).step_by(3) {
        dq.row_mut(i)[i % n] = 0.0;
    }
    let tmax: Vec<f64> = (0..n).map(|_| rng.unif(5.0, 50.0)).collect();
    let amax: Vec<f64> = (0..n).map(|_| rng.unif(1.0, 10.0)).collect();
    Data {
        np,
        n,
        a: series(&mut rng, np, n, -3.0, 3.0),
        b: series(&mut rng, np, n, -2.0, 2.0),
        c: series(&mut rng, np, n, -4.0, 4.0),
        ddq: series(&mut rng, np, n, -5.0, 5.0),
        dq,
        tmin: tmax.iter().map(|t| -t * rng.unif(0.5, 1.0)).collect(),
        tmax,
        vmin: (0..n).map(|_| -rng.unif(0.5, 3.0)).collect(),
        vmax: (0..n).map(|_| rng.unif(0.5, 3.0)).collect(),
        amin: amax.iter().map(|a| -a).collect(),
        amax,
        coulomb: (0..n).map(|j| if j % 2 == 0 { rng.unif(0.0, 2.0) } else { 0.0 }).collect(),
        viscous: (0..n).map(|j| if j % 3 == 1 { rng.unif(0.1, 1.0) } else { 0.0 }).collect(),
        dr: (0..np).map(|_| rng.unif(0.0, 2.0)).collect(),
        user: std::array::from_fn(|k| (0..np).map(|_| rng.unif(-1.0, 1.0) + if k == 4 { 2.0 } else { 0.0 }).collect()),
    }
}

fn grid(np: usize) -> Vec<f64> {
    (0..np).map(|i| i as f64 / (np - 1) as f64).collect()
}

/// Every kind through one plan, in the order torque (with friction),
/// velocity, acceleration, tool speed, user.
fn planned(d: &Data, friction: Option<&Friction<'_>>) -> ConstraintSet {
    let mut plan = RowPlan::new(d.np);
    plan.torque(&d.a, &d.b, &d.c, &d.tmin, &d.tmax, friction.map(|_| &d.dq), friction)
        .unwrap()
        .velocity(&d.dq, &d.vmin, &d.vmax)
        .unwrap()
        .acceleration(&d.dq, &d.ddq, &d.amin, &d.amax)
        .unwrap()
        .tool_speed(&d.dr, 1.5)
        .unwrap();
    let u = &d.user;
    plan.user("u", Some(1), &u[0], &u[1], &u[2], &u[3], &u[4]).unwrap();
    plan.build(grid(d.np)).unwrap()
}

/// The same rows by the one-kind functions, one after another.
fn one_by_one(d: &Data, friction: Option<&Friction<'_>>) -> ConstraintSet {
    let mut cs = ConstraintSet::new(grid(d.np));
    torque_rows(&mut cs, &d.a, &d.b, &d.c, &d.tmin, &d.tmax, friction.map(|_| &d.dq), friction).unwrap();
    velocity_rows(&mut cs, &d.dq, &d.vmin, &d.vmax).unwrap();
    acceleration_rows(&mut cs, &d.dq, &d.ddq, &d.amin, &d.amax).unwrap();
    tool_speed_row(&mut cs, &d.dr, 1.5).unwrap();
    let u = &d.user;
    user_row(&mut cs, "u", Some(1), &u[0], &u[1], &u[2], &u[3], &u[4]).unwrap();
    cs
}

/// Bitwise equality of two sets (PartialEq would also accept -0 == +0).
fn assert_identical(x: &ConstraintSet, y: &ConstraintSet) {
    assert_eq!(x.s, y.s);
    assert_eq!(x.tags, y.tags);
    for (name, p, q) in [
        ("alpha", &x.alpha, &y.alpha),
        ("beta", &x.beta, &y.beta),
        ("gamma", &x.gamma, &y.gamma),
        ("lo", &x.lo, &y.lo),
        ("hi", &x.hi, &y.hi),
    ] {
        assert_eq!(p.len(), q.len(), "{name}");
        for (k, (a, b)) in p.iter().zip(q.iter()).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "{name}[{k}]: {a} vs {b}");
        }
    }
}

#[test]
fn one_pass_equals_one_kind_at_a_time_on_random_sets() {
    for (seed, np, n) in [(1, 2, 1), (2, 17, 3), (3, 50, 7), (4, 9, 6)] {
        let d = data(seed, np, n);
        let friction = Friction { coulomb: &d.coulomb, viscous: &d.viscous, chords: 4, x_range: 3.0 };
        let with = planned(&d, Some(&friction));
        assert_identical(&with, &one_by_one(&d, Some(&friction)));
        let without = planned(&d, None);
        assert_identical(&without, &one_by_one(&d, None));
        // Layout: torque rows (1 per joint, 2(K+1) with viscous friction),
        // then n velocity, n acceleration, tool speed, user.
        let viscous = d.viscous.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(with.m(), n + viscous * (2 * 4 + 1) + 2 * n + 2);
        assert_eq!(without.m(), 3 * n + 2);
    }
}

#[test]
fn one_pass_equals_rows_pushed_one_by_one_from_the_formulas() {
    let d = data(7, 40, 5);
    let cs = planned(&d, None);
    let mut r = ConstraintSet::new(grid(d.np));
    let inf = f64::INFINITY;
    for j in 0..d.n {
        r.push_row(RowTag { joint: Some(j), limit: Limit::Torque }, |i| {
            (d.a.row(i)[j] / 2.0, d.b.row(i)[j], d.c.row(i)[j], d.tmin[j], d.tmax[j])
        });
    }
    for j in 0..d.n {
        r.push_row(RowTag { joint: Some(j), limit: Limit::Velocity }, |i| {
            let q = d.dq.row(i)[j];
            let v = if q >= 0.0 { d.vmax[j] } else { -d.vmin[j] };
            (0.0, q * q, 0.0, -inf, v * v)
        });
    }
    for j in 0..d.n {
        r.push_row(RowTag { joint: Some(j), limit: Limit::Acceleration }, |i| {
            (d.dq.row(i)[j] / 2.0, d.ddq.row(i)[j], 0.0, d.amin[j], d.amax[j])
        });
    }
    r.push_row(RowTag { joint: None, limit: Limit::ToolSpeed }, |i| (0.0, d.dr[i] * d.dr[i], 0.0, -inf, 2.25));
    let u = &d.user;
    r.push_row(RowTag { joint: Some(1), limit: Limit::User("u".into()) }, |i| {
        (u[0][i], u[1][i], u[2][i], u[3][i], u[4][i])
    });
    assert_identical(&cs, &r);
}

#[test]
fn appending_a_plan_to_a_filled_set_grows_it_in_place() {
    // A set with rows of its own (from append_rows), then a plan appended,
    // then append_rows again: the same as everything pushed row by row.
    let d = data(11, 23, 4);
    let mut cs = ConstraintSet::new(grid(d.np));
    let tag0 = RowTag { joint: None, limit: Limit::ProcessForce };
    append_rows(&mut cs, vec![tag0.clone(), tag0.clone()], |i, out| {
        out[0] = [1.0, i as f64, 2.0, -3.0, 3.0];
        out[1] = [-1.0, 0.5, i as f64, -4.0, 4.0];
    });
    let mut plan = RowPlan::new(d.np);
    plan.velocity(&d.dq, &d.vmin, &d.vmax).unwrap().acceleration(&d.dq, &d.ddq, &d.amin, &d.amax).unwrap();
    plan.append_to(&mut cs).unwrap();
    append_rows(&mut cs, vec![tag0.clone()], |i, out| out[0] = [0.25, 0.0, -(i as f64), -1.0, 1.0]);

    let mut r = ConstraintSet::new(grid(d.np));
    r.push_row(tag0.clone(), |i| (1.0, i as f64, 2.0, -3.0, 3.0));
    r.push_row(tag0.clone(), |i| (-1.0, 0.5, i as f64, -4.0, 4.0));
    velocity_rows(&mut r, &d.dq, &d.vmin, &d.vmax).unwrap();
    acceleration_rows(&mut r, &d.dq, &d.ddq, &d.amin, &d.amax).unwrap();
    r.push_row(tag0, |i| (0.25, 0.0, -(i as f64), -1.0, 1.0));
    assert_identical(&cs, &r);
    // Row 3 of point 5 is joint 1's velocity row.
    let q = d.dq.row(5)[1];
    assert_eq!(cs.rows(5).beta[3], q * q);
}

#[test]
fn a_plan_checks_each_kind_and_the_grid() {
    let d = data(13, 10, 3);
    let mut plan = RowPlan::new(d.np);
    // Bad velocity bounds are refused when the kind is added.
    assert!(matches!(
        plan.velocity(&d.dq, &[0.5, -1.0, -1.0], &d.vmax),
        Err(RowError::Bounds { what: "velocity", joint: 0, .. })
    ));
    assert!(plan.tags().is_empty());
    plan.acceleration(&d.dq, &d.ddq, &d.amin, &d.amax).unwrap();
    // A series of the wrong length.
    let short = JointSeries::zeros(d.np - 1, 3);
    assert!(matches!(plan.velocity(&short, &d.vmin, &d.vmax), Err(RowError::Shape { .. })));
    // A grid of the wrong size.
    assert!(matches!(plan.build(grid(d.np + 1)), Err(RowError::Shape { what: "grid", .. })));
    let mut plan = RowPlan::new(d.np);
    plan.acceleration(&d.dq, &d.ddq, &d.amin, &d.amax).unwrap();
    let cs = plan.build(grid(d.np)).unwrap();
    assert_eq!(cs.m(), 3);
    assert_eq!(cs.alpha.len(), 3 * d.np);
}
