//! `PolygonBuilder` on coherent paths: coefficients are
//! smooth functions of s, so neighbouring points have nearly the same line
//! order, with zero crossings of alpha (rows that turn x-only), of the
//! speed (velocity rows with beta = 0), sign changes of slopes (order
//! changes), exact duplicates and multiples of rows (slope ties), and
//! stretches where an x bound clashes with x >= 0 (empty polygons).
//!
//! Compared against, independently: the seed's cut evaluation (`cuts::polygon_by_cuts`, eq. 16)
//! to 1e-9, a brute-force MVC by bisection on a plain per-row feasibility
//! test, and every vertex checked against every row.

mod support;

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag, Rows};
use pathdyn_core::space::cuts::{polygon_by_cuts, simplify};
use pathdyn_core::space::mobility::{max_velocity_curve, MobilitySpace};
use pathdyn_core::space::polygon::{Polygon, PolygonBuilder, PolygonError};
use support::polygon::same_polygon;
use support::rng::SplitMix64 as Rng;

const INF: f64 = f64::INFINITY;

/// A smooth function of s: `amp sin(w s + phi) + off`.
#[derive(Clone, Copy)]
struct Wave {
    amp: f64,
    w: f64,
    phi: f64,
    off: f64,
}

impl Wave {
    fn new(rng: &mut Rng, amp: f64, off: f64) -> Self {
        Wave { amp: rng.uniform(0.3, 1.0) * amp, w: rng.uniform(0.5, 9.0), phi: rng.uniform(0.0, 6.3), off }
    }
    fn at(&self, s: f64) -> f64 {
        self.amp * (self.w * s + self.phi).sin() + self.off
    }
}

/// A coherent random constraint set on `n` points: torque-like strips,
/// speed rows, acceleration rows sharing the speed's zero crossings, and
/// optionally ties and a clashing x bound.
fn coherent_set(rng: &mut Rng, n: usize, ties: bool, clash: bool) -> ConstraintSet {
    let s: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s);
    let joints = 2 + rng.below(6);
    let tag = |limit| RowTag { joint: None, limit };
    let mut torque: Vec<[Wave; 3]> = Vec::new();
    for _ in 0..joints {
        let off = rng.uniform(-1.0, 1.0);
        let a = Wave::new(rng, 2.0, off);
        let off = rng.uniform(-1.0, 1.0);
        let b = Wave::new(rng, 2.0, off);
        let g = Wave::new(rng, 1.0, 0.0);
        let t = 1.2 + rng.uniform(0.0, 2.0);
        torque.push([a, b, g]);
        cs.push_row(tag(Limit::Torque), |i| {
            let x = i as f64 / (n - 1) as f64;
            (0.5 * a.at(x), b.at(x), g.at(x), -t, t)
        });
    }
    for _ in 0..joints {
        let off = rng.uniform(-0.5, 0.5);
        let d = Wave::new(rng, 2.0, off);
        let dd = Wave::new(rng, 3.0, 0.0);
        let (v, acc) = (rng.uniform(0.5, 2.5), rng.uniform(2.0, 15.0));
        let d2 = d;
        cs.push_row(tag(Limit::Velocity), |i| {
            let x = i as f64 / (n - 1) as f64;
            // Exact zeros of the speed on a stretch: beta = 0 rows.
            let q = if d2.at(x).abs() < 0.05 { 0.0 } else { d2.at(x) };
            (0.0, q * q, 0.0, -INF, v * v)
        });
        cs.push_row(tag(Limit::Acceleration), |i| {
            let x = i as f64 / (n - 1) as f64;
            // alpha = 0 where the speed is 0: the row bounds x alone.
            let q = if d.at(x).abs() < 0.05 { 0.0 } else { d.at(x) };
            (0.5 * q, dd.at(x), 0.0, -acc, acc)
        });
    }
    if ties {
        // An exact duplicate, an exact multiple (same slope, same strip),
        // and a parallel strip (same slope, other offset) of torque rows.
        let [a, b, g] = torque[0];
        cs.push_row(tag(Limit::User("dup".into())), |i| {
            let x = i as f64 / (n - 1) as f64;
            (0.5 * a.at(x), b.at(x), g.at(x), -1.2, 1.2)
        });
        let [a, b, g] = torque[1];
        cs.push_row(tag(Limit::User("twice".into())), |i| {
            let x = i as f64 / (n - 1) as f64;
            (2.0 * (0.5 * a.at(x)), 2.0 * b.at(x), 2.0 * g.at(x), -2.4, 2.4)
        });
        cs.push_row(tag(Limit::User("parallel".into())), |i| {
            let x = i as f64 / (n - 1) as f64;
            (0.5 * a.at(x), b.at(x), g.at(x) + 0.3, -1.0, 1.5)
        });
    }
    if clash {
        // x <= h(s) with h < 0 on a stretch: no admissible point there.
        let h = Wave::new(rng, 2.0, 0.8);
        cs.push_row(tag(Limit::User("cap".into())), |i| {
            let x = i as f64 / (n - 1) as f64;
            (0.0, 1.0, 0.0, -INF, h.at(x))
        });
    }
    cs
}

fn satisfies(r: &Rows<'_>, u: f64, x: f64, slack: f64) -> bool {
    x >= -slack
        && (0..r.len()).all(|k| {
            let v = r.value(k, u, x);
            v <= r.hi[k] + slack * (1.0 + v.abs()) && v >= r.lo[k] - slack * (1.0 + v.abs())
        })
}

/// Brute force: is some u admissible at x (no slack)?
fn feasible_at(r: &Rows<'_>, x: f64) -> bool {
    let (mut lo, mut hi) = (-INF, INF);
    for k in 0..r.len() {
        let rest = r.beta[k] * x + r.gamma[k];
        if r.alpha[k] == 0.0 {
            if rest > r.hi[k] || rest < r.lo[k] {
                return false;
            }
            continue;
        }
        let (p, q) = ((r.lo[k] - rest) / r.alpha[k], (r.hi[k] - rest) / r.alpha[k]);
        lo = lo.max(p.min(q));
        hi = hi.min(p.max(q));
    }
    x >= 0.0 && lo <= hi
}

/// Largest feasible x by bisection from a feasible `x_low`.
fn mvc_by_bisection(r: &Rows<'_>, x_low: f64) -> f64 {
    let mut hi = x_low + 1.0;
    while feasible_at(r, hi) {
        hi = 2.0 * hi + 1.0;
    }
    let mut lo = x_low;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if feasible_at(r, mid) {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// Build every point of `cs` in the order `order` with one builder (warm
/// starts across the sequence) and check each against the independent
/// references. Returns (points compared with cuts, empty).
fn check_set(cs: &ConstraintSet, order: &[usize], case: usize) -> (usize, usize) {
    let mut builder = PolygonBuilder::new();
    let mut p = Polygon::default();
    let (mut compared, mut empty) = (0, 0);
    for &i in order {
        let r = cs.rows(i);
        let got = builder.build(&r, &mut p);
        // The MVC alone (no polygon) is the polygon's top.
        assert_eq!(builder.max_x(&r), got, "case {case} point {i}: max_x differs from build");
        match got {
            Ok(xmax) => {
                for v in &p.vertices {
                    assert!(satisfies(&r, v[0], v[1], 1e-9), "case {case} point {i}: vertex {v:?} violates a row");
                }
                if xmax.is_infinite() || p.unbounded {
                    continue;
                }
                let by_cuts = polygon_by_cuts(&r).expect("cuts find the polygon");
                same_polygon(&simplify(p.vertices.clone()), &by_cuts)
                    .unwrap_or_else(|e| panic!("case {case} point {i}: {e}"));
                let x_low = p.vertices.iter().map(|v| v[1]).fold(INF, f64::min);
                let xb = mvc_by_bisection(&r, x_low);
                assert!((xb - xmax).abs() <= 1e-8 * (1.0 + xmax), "case {case} point {i}: bisection {xb} vs {xmax}");
                compared += 1;
            }
            Err(PolygonError::Empty(_)) => {
                // No x on a fine grid of [0, 10] is feasible either.
                assert!((0..=1000).all(|j| !feasible_at(&r, j as f64 * 0.01)), "case {case} point {i}: feasible x");
                empty += 1;
            }
            Err(e) => panic!("case {case} point {i}: {e:?}"),
        }
    }
    (compared, empty)
}

#[test]
fn polygons_equal_cuts_and_a_bisection_mvc_on_coherent_paths() {
    let mut rng = Rng(2026);
    let (mut compared, mut empty, mut points) = (0, 0, 0);
    for case in 0..24 {
        let cs = coherent_set(&mut rng, 300, case % 2 == 0, case % 6 == 5);
        let order: Vec<usize> = (0..cs.points()).collect();
        let (c, e) = check_set(&cs, &order, case);
        compared += c;
        empty += e;
        points += cs.points();
    }
    eprintln!("compared {compared}, empty {empty} of {points} points");
    assert!(compared > 4000 && empty > 20, "compared {compared}, empty {empty}");
}

#[test]
fn results_do_not_depend_on_the_order_of_points() {
    // The same sets in reversed and in shuffled order (no coherence between
    // neighbours): the builder's reused buffers carry nothing over.
    let mut rng = Rng(77);
    for case in 0..8 {
        let cs = coherent_set(&mut rng, 200, true, case % 4 == 3);
        let mut order: Vec<usize> = (0..cs.points()).rev().collect();
        check_set(&cs, &order, case);
        for k in (1..order.len()).rev() {
            order.swap(k, rng.below(k + 1));
        }
        check_set(&cs, &order, 100 + case);
    }
}

#[test]
fn mvc_and_space_agree_with_per_point_builds() {
    let mut rng = Rng(5150);
    for case in 0..6 {
        let cs = coherent_set(&mut rng, 500, case % 2 == 0, false);
        let mut b = PolygonBuilder::new();
        let mut mvc = Vec::new();
        let res = max_velocity_curve(&cs, &mut b, &mut mvc);
        let space = MobilitySpace::build(&cs);
        let mut reference = PolygonBuilder::new();
        let mut q = Polygon::default();
        let want: Result<Vec<f64>, usize> =
            (0..cs.points()).map(|i| reference.build(&cs.rows(i), &mut q).map_err(|_| i)).collect();
        match want {
            Ok(xs) => {
                res.unwrap();
                assert_eq!(mvc, xs, "case {case}");
                let space = space.unwrap();
                assert_eq!(space.x_max, xs, "case {case}");
                for i in 0..cs.points() {
                    reference.build(&cs.rows(i), &mut q).unwrap();
                    assert_eq!(space.polygons[i], q, "case {case} point {i}");
                }
            }
            Err(i) => {
                // Both name the first empty point.
                let e = res.unwrap_err().to_string();
                assert!(e.contains(&format!("grid point {i})")), "case {case}: {e}");
                assert_eq!(space.unwrap_err().to_string(), e);
            }
        }
    }
}
