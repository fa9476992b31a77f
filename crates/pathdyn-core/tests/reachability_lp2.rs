//! The two-variable LP solver against brute-force vertex enumeration on
//! thousands of random LPs, degenerate ones included (duplicate and scaled
//! rows, zero-width strips, zero rows, objectives parallel to an edge).

mod support;

use pathdyn_core::solve::lp2::{maximise, minimise, Constraint, HalfPlane, Outcome};
use support::rng::SplitMix64 as Rng;

/// Tolerance of the reference: a vertex computed by Cramer's rule satisfies
/// its own two lines to rounding; 1e-9 relative is far above that and far
/// below the distances random data produces.
const REF_TOL: f64 = 1e-9;

/// All constraints as lines `a . p <= b`.
fn lines(planes: &[HalfPlane], lower: [f64; 2], upper: [f64; 2], r: f64) -> Vec<([f64; 2], f64)> {
    let mut l: Vec<([f64; 2], f64)> = planes.iter().map(|h| (h.a, h.b)).collect();
    for j in 0..2 {
        let mut e = [0.0; 2];
        e[j] = 1.0;
        l.push((e, upper[j].min(r)));
        l.push(([-e[0], -e[1]], -lower[j].max(-r)));
    }
    l
}

fn feasible(l: &[([f64; 2], f64)], p: [f64; 2]) -> bool {
    l.iter().all(|(a, b)| {
        if *b == f64::NEG_INFINITY {
            return false;
        }
        let v = a[0] * p[0] + a[1] * p[1];
        v - b <= REF_TOL * (1.0 + (a[0] * p[0]).abs() + (a[1] * p[1]).abs() + b.abs())
    })
}

/// Best objective over feasible vertices of the arrangement inside the box
/// of half-width r, or None if there is none (infeasible).
fn brute(c: [f64; 2], l: &[([f64; 2], f64)]) -> Option<(f64, [f64; 2])> {
    let mut best: Option<(f64, [f64; 2])> = None;
    for i in 0..l.len() {
        for j in i + 1..l.len() {
            let (a, b) = (l[i].0, l[j].0);
            let det = a[0] * b[1] - a[1] * b[0];
            if det.abs() < 1e-12 * (a[0].abs() + a[1].abs()) * (b[0].abs() + b[1].abs()) {
                continue;
            }
            let p = [(l[i].1 * b[1] - a[1] * l[j].1) / det, (a[0] * l[j].1 - l[i].1 * b[0]) / det];
            if !feasible(l, p) {
                continue;
            }
            let v = c[0] * p[0] + c[1] * p[1];
            if best.is_none_or(|(bv, _)| v > bv) {
                best = Some((v, p));
            }
        }
    }
    best
}

enum Ref {
    Optimal(f64),
    Unbounded,
    Infeasible,
}

/// Reference answer: bounded LPs give the same optimum in boxes of 1e4 and
/// 1e5 (every genuine vertex of the test data lies well inside 1e3); an
/// optimum that grows with the box is unbounded.
fn reference(c: [f64; 2], planes: &[HalfPlane], lower: [f64; 2], upper: [f64; 2]) -> Ref {
    let a = brute(c, &lines(planes, lower, upper, 1e4));
    let b = brute(c, &lines(planes, lower, upper, 1e5));
    match (a, b) {
        (None, _) | (_, None) => Ref::Infeasible,
        (Some((va, _)), Some((vb, _))) => {
            if (vb - va).abs() > 1e-6 * (1.0 + va.abs()) {
                Ref::Unbounded
            } else {
                Ref::Optimal(va)
            }
        }
    }
}

/// Genuine vertices all inside 1e3 (else the reference's boxes would cut them).
fn vertices_small(planes: &[HalfPlane], lower: [f64; 2], upper: [f64; 2]) -> bool {
    let l = lines(planes, lower, upper, f64::INFINITY);
    for i in 0..l.len() {
        for j in i + 1..l.len() {
            if !(l[i].1.is_finite() && l[j].1.is_finite()) {
                continue;
            }
            let (a, b) = (l[i].0, l[j].0);
            let det = a[0] * b[1] - a[1] * b[0];
            if det == 0.0 {
                continue;
            }
            let p = [(l[i].1 * b[1] - a[1] * l[j].1) / det, (a[0] * l[j].1 - l[i].1 * b[0]) / det];
            if p[0].abs().max(p[1].abs()) > 1e3 {
                return false;
            }
        }
    }
    true
}

/// Objective, half-planes, lower and upper box bounds, warm-start indices.
type Lp = ([f64; 2], Vec<HalfPlane>, [f64; 2], [f64; 2], Vec<usize>);

fn random_lp(rng: &mut Rng) -> Lp {
    let n = rng.below(12);
    let mut planes: Vec<HalfPlane> = Vec::new();
    for _ in 0..n {
        let kind = rng.below(10);
        let fresh = |rng: &mut Rng| HalfPlane {
            a: [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
            b: rng.uniform(-0.5, 1.5),
        };
        let h = match (kind, planes.last().copied()) {
            // scaled duplicate of the previous row
            (0, Some(p)) => {
                let k = rng.uniform(0.1, 5.0);
                HalfPlane { a: [p.a[0] * k, p.a[1] * k], b: p.b * k }
            }
            // the opposite side: a strip, sometimes of zero width
            (1, Some(p)) => {
                let w = if rng.below(2) == 0 { 0.0 } else { rng.uniform(-0.3, 1.0) };
                HalfPlane { a: [-p.a[0], -p.a[1]], b: -p.b + w }
            }
            // zero row, mostly harmless
            (2, _) => HalfPlane { a: [0.0, 0.0], b: rng.uniform(-0.1, 1.0) },
            // axis-parallel row
            (3, _) => {
                let j = rng.below(2);
                let mut a = [0.0; 2];
                a[j] = if rng.below(2) == 0 { 1.0 } else { -1.0 };
                HalfPlane { a, b: rng.uniform(-1.0, 1.0) }
            }
            // never binding
            (4, _) if rng.below(3) == 0 => HalfPlane { a: [rng.uniform(-1.0, 1.0), 1.0], b: f64::INFINITY },
            _ => fresh(rng),
        };
        planes.push(h);
    }
    let mut lower = [f64::NEG_INFINITY; 2];
    let mut upper = [f64::INFINITY; 2];
    for j in 0..2 {
        if rng.below(3) > 0 {
            lower[j] = rng.uniform(-2.0, 0.5);
        }
        if rng.below(3) > 0 {
            upper[j] = rng.uniform(-0.5, 2.0);
        }
    }
    let c = match rng.below(6) {
        0 => [0.0, 1.0],
        1 => [0.0, -1.0],
        2 if !planes.is_empty() => {
            let h = planes[rng.below(planes.len())];
            h.a
        }
        _ => [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
    };
    let mut first = Vec::new();
    for _ in 0..rng.below(3) {
        first.push(rng.below(n + 1));
    }
    (c, planes, lower, upper, first)
}

#[test]
fn random_lps_match_vertex_enumeration() {
    let mut rng = Rng(20260101);
    let (mut opt, mut unb, mut inf, mut skipped) = (0, 0, 0, 0);
    for case in 0..6000 {
        let (c, planes, lower, upper, first) = random_lp(&mut rng);
        if !vertices_small(&planes, lower, upper) {
            skipped += 1;
            continue;
        }
        let got = maximise(c, &planes, lower, upper, &first);
        let all = lines(&planes, lower, upper, f64::INFINITY);
        match (reference(c, &planes, lower, upper), got) {
            (Ref::Optimal(v), Outcome::Optimal { p, active }) => {
                opt += 1;
                let gv = c[0] * p[0] + c[1] * p[1];
                assert!((gv - v).abs() <= 1e-9 * (1.0 + v.abs()), "case {case}: value {gv} vs {v}");
                assert!(feasible(&all, p), "case {case}: {p:?} infeasible");
                for a in active.iter().flatten() {
                    let (ai, bi) = match *a {
                        Constraint::Plane(k) => (planes[k].a, planes[k].b),
                        Constraint::Lower(j) => (if j == 0 { [-1.0, 0.0] } else { [0.0, -1.0] }, -lower[j]),
                        Constraint::Upper(j) => (if j == 0 { [1.0, 0.0] } else { [0.0, 1.0] }, upper[j]),
                    };
                    let r = ai[0] * p[0] + ai[1] * p[1] - bi;
                    assert!(r.abs() <= 1e-9 * (1.0 + bi.abs()), "case {case}: active {a:?} not tight ({r})");
                }
            }
            (Ref::Unbounded, Outcome::Unbounded) => unb += 1,
            (Ref::Infeasible, Outcome::Infeasible { conflict }) => {
                inf += 1;
                // The conflict set alone must be infeasible.
                let sub: Vec<HalfPlane> = conflict
                    .iter()
                    .flatten()
                    .filter_map(|c| match *c {
                        Constraint::Plane(k) => Some(planes[k]),
                        _ => None,
                    })
                    .collect();
                let mut lo = [f64::NEG_INFINITY; 2];
                let mut hi = [f64::INFINITY; 2];
                for c in conflict.iter().flatten() {
                    match *c {
                        Constraint::Lower(j) => lo[j] = lower[j],
                        Constraint::Upper(j) => hi[j] = upper[j],
                        _ => {}
                    }
                }
                assert!(
                    brute([0.0, 0.0], &lines(&sub, lo, hi, 1e5)).is_none(),
                    "case {case}: conflict {conflict:?} is feasible by itself"
                );
            }
            (r, g) => {
                let r = match r {
                    Ref::Optimal(v) => format!("optimal {v}"),
                    Ref::Unbounded => "unbounded".into(),
                    Ref::Infeasible => "infeasible".into(),
                };
                panic!("case {case}: reference {r}, solver {g:?}\nc {c:?} planes {planes:?} box {lower:?} {upper:?}");
            }
        }
    }
    eprintln!("optimal {opt}, unbounded {unb}, infeasible {inf}, skipped {skipped}");
    // The generator must exercise all three outcomes in earnest.
    assert!(opt > 1500 && unb > 300 && inf > 300, "{opt} {unb} {inf}");
    assert!(skipped < 600);
}

#[test]
fn minimise_is_maximise_of_the_negated_objective() {
    let mut rng = Rng(7);
    for _ in 0..500 {
        let (c, planes, lower, upper, first) = random_lp(&mut rng);
        let a = minimise(c, &planes, lower, upper, &first);
        let b = maximise([-c[0], -c[1]], &planes, lower, upper, &first);
        assert_eq!(a, b);
    }
}

#[test]
fn warm_start_does_not_change_the_optimum() {
    let mut rng = Rng(99);
    for case in 0..2000 {
        let (c, planes, lower, upper, _) = random_lp(&mut rng);
        let cold = maximise(c, &planes, lower, upper, &[]);
        let n = planes.len();
        let first = [rng.below(n + 1), rng.below(n + 1)];
        let warm = maximise(c, &planes, lower, upper, &first);
        match (cold, warm) {
            (Outcome::Optimal { p: p1, .. }, Outcome::Optimal { p: p2, .. }) => {
                let (v1, v2) = (c[0] * p1[0] + c[1] * p1[1], c[0] * p2[0] + c[1] * p2[1]);
                assert!((v1 - v2).abs() <= 1e-9 * (1.0 + v1.abs()), "case {case}");
            }
            (Outcome::Unbounded, Outcome::Unbounded) | (Outcome::Infeasible { .. }, Outcome::Infeasible { .. }) => {}
            (a, b) => panic!("case {case}: {a:?} vs {b:?}"),
        }
    }
}
