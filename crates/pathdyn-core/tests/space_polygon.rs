//! The exact polygon (envelopes) against the seed's cut evaluation (eq. 16),
//! row by row checks of vertices, inside and outside points, the maximum
//! velocity curve against bisection, and the u-interval against the
//! polygon's horizontal cut.

mod support;

use pathdyn_core::space::constraints::{Rows, Side};
use pathdyn_core::space::cuts::{cut, polygon_by_cuts, simplify};
use pathdyn_core::space::polygon::{u_interval, EdgeTag, Polygon, PolygonBuilder, PolygonError};
use support::polygon::{same_polygon, tol};
use support::rng::SplitMix64 as Rng;

#[derive(Clone, Debug, Default)]
struct Set {
    a: Vec<f64>,
    b: Vec<f64>,
    g: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}
impl Set {
    fn rows(&self) -> Rows<'_> {
        Rows { alpha: &self.a, beta: &self.b, gamma: &self.g, lo: &self.lo, hi: &self.hi }
    }
    fn push(&mut self, r: [f64; 5]) {
        self.a.push(r[0]);
        self.b.push(r[1]);
        self.g.push(r[2]);
        self.lo.push(r[3]);
        self.hi.push(r[4]);
    }
}

/// Random strips; `anchored` ones all contain a common point.
fn random_set(rng: &mut Rng, anchored: bool) -> Set {
    let mut s = Set::default();
    let m = 1 + (rng.next_u64() % 8) as usize;
    let (us, xs) = (rng.uniform(-1.0, 1.0), rng.uniform(0.05, 2.0));
    for _ in 0..m {
        let mut a = if rng.chance(0.2) { 0.0 } else { rng.uniform(-2.0, 2.0) };
        let mut b = if rng.chance(0.1) { 0.0 } else { rng.uniform(-2.0, 2.0) };
        let g = rng.uniform(-1.0, 1.0);
        if !s.a.is_empty() && rng.chance(0.25) {
            // Parallel to (or a duplicate of) an earlier strip.
            let k = (rng.next_u64() % s.a.len() as u64) as usize;
            if rng.chance(0.4) {
                s.push([s.a[k], s.b[k], s.g[k], s.lo[k], s.hi[k]]);
                continue;
            }
            let f = if rng.chance(0.5) { 1.0 } else { rng.uniform(-3.0, 3.0) };
            a = s.a[k] * f;
            b = s.b[k] * f;
        }
        let v = if anchored { a * us + b * xs + g } else { rng.uniform(-2.0, 2.0) };
        let lo = if rng.chance(0.1) { f64::NEG_INFINITY } else { v - rng.uniform(0.0, 2.0) };
        let hi = if rng.chance(0.1) { f64::INFINITY } else { v + rng.uniform(0.0, 2.0) };
        s.push([a, b, g, lo, hi]);
    }
    if rng.chance(0.7) {
        s.push([0.0, 1.0, 0.0, f64::NEG_INFINITY, rng.uniform(0.0, 3.0).max(if anchored { xs } else { 0.0 })]);
    }
    s
}

fn satisfies(s: &Set, u: f64, x: f64, slack: f64) -> bool {
    x >= -slack
        && (0..s.a.len()).all(|k| {
            let v = s.a[k] * u + s.b[k] * x + s.g[k];
            v <= s.hi[k] + slack * (1.0 + v.abs()) && v >= s.lo[k] - slack * (1.0 + v.abs())
        })
}

/// Brute force: is some u admissible at x (no slack)?
fn feasible_at(s: &Set, x: f64) -> bool {
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..s.a.len() {
        let rest = s.b[k] * x + s.g[k];
        if s.a[k] == 0.0 {
            if rest > s.hi[k] || rest < s.lo[k] {
                return false;
            }
            continue;
        }
        let (p, q) = ((s.lo[k] - rest) / s.a[k], (s.hi[k] - rest) / s.a[k]);
        lo = lo.max(p.min(q));
        hi = hi.min(p.max(q));
    }
    x >= 0.0 && lo <= hi
}

fn with_box(s: &Set, b: f64) -> Set {
    let mut t = s.clone();
    t.push([1.0, 0.0, 0.0, -b, b]);
    t
}

#[test]
fn envelopes_agree_with_cuts_on_random_strips() {
    let mut rng = Rng(12345);
    let mut b = PolygonBuilder::new();
    let mut poly = Polygon::default();
    let (mut compared, mut empty, mut unbounded_u) = (0, 0, 0);
    for case in 0..20000 {
        let s = random_set(&mut rng, case % 4 != 0);
        let res = b.build(&s.rows(), &mut poly);
        match res {
            Ok(xmax) => {
                assert_eq!(poly.vertices.len(), poly.edges.len());
                if xmax.is_infinite() {
                    continue; // unbounded in x: the box height is the builder's choice
                }
                let check = if poly.unbounded {
                    // The clipped sides as rows of their own.
                    unbounded_u += 1;
                    let mut t = s.clone();
                    if poly.vertices.iter().any(|v| v[0] == b.u_box) {
                        t.push([1.0, 0.0, 0.0, f64::NEG_INFINITY, b.u_box]);
                    }
                    if poly.vertices.iter().any(|v| v[0] == -b.u_box) {
                        t.push([1.0, 0.0, 0.0, -b.u_box, f64::INFINITY]);
                    }
                    t
                } else {
                    s.clone()
                };
                let by_cuts = polygon_by_cuts(&check.rows()).expect("cuts find the polygon the envelopes found");
                same_polygon(&simplify(poly.vertices.clone()), &by_cuts)
                    .unwrap_or_else(|e| panic!("case {case}: {e}\n{s:?}"));
                compared += 1;
            }
            Err(PolygonError::Empty(_)) => {
                empty += 1;
                // No cut finds a point either (with the box, in case u is free).
                assert!(
                    polygon_by_cuts(&with_box(&s, b.u_box).rows()).is_none(),
                    "case {case}: cuts found a point\n{s:?}"
                );
            }
            Err(e) => panic!("case {case}: {e:?}"),
        }
    }
    assert!(compared > 10000 && empty > 1000 && unbounded_u > 60, "{compared} {empty} {unbounded_u}");
}

#[test]
fn vertices_inside_points_and_outside_points() {
    let mut rng = Rng(777);
    let mut b = PolygonBuilder::new();
    let mut poly = Polygon::default();
    let mut outside_checked = 0;
    for case in 0..3000 {
        let s = random_set(&mut rng, true);
        let Ok(xmax) = b.build(&s.rows(), &mut poly) else { panic!("anchored strips are never empty: {s:?}") };
        assert!(
            xmax.is_infinite()
                || (poly.vertices.iter().map(|v| v[1]).fold(f64::MIN, f64::max) - xmax).abs() <= tol(xmax)
        );
        for v in &poly.vertices {
            assert!(satisfies(&s, v[0], v[1], 1e-9), "case {case}: vertex {v:?} violates a row\n{s:?}");
        }
        let n = poly.vertices.len();
        for _ in 0..10 {
            let w: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 1.0)).collect();
            let tw: f64 = w.iter().sum();
            let (mut u, mut x) = (0.0, 0.0);
            for (k, v) in poly.vertices.iter().enumerate() {
                u += w[k] / tw * v[0];
                x += w[k] / tw * v[1];
            }
            assert!(satisfies(&s, u, x, 1e-9), "case {case}: inner point violates a row");
        }
        if n < 3 {
            continue;
        }
        for k in 0..n {
            let (p, q) = (poly.vertices[k], poly.vertices[(k + 1) % n]);
            let d = [q[0] - p[0], q[1] - p[1]];
            let len = d[0].hypot(d[1]);
            if len < 1e-6 {
                continue;
            }
            let out = [d[1] / len, -d[0] / len];
            let eps = 1e-6;
            let (u, x) = (0.5 * (p[0] + q[0]) + eps * out[0], 0.5 * (p[1] + q[1]) + eps * out[1]);
            // The tagged side itself is violated there.
            let violated = match poly.edges[k] {
                EdgeTag::XMin => x < 0.0,
                EdgeTag::Row { row, side } => {
                    let v = s.a[row] * u + s.b[row] * x + s.g[row];
                    match side {
                        Side::Upper => v > s.hi[row],
                        Side::Lower => v < s.lo[row],
                    }
                }
                EdgeTag::Clip => u.abs() > b.u_box || x > b.x_box,
            };
            assert!(violated, "case {case}: outside edge {k} ({:?}) nothing is violated\n{s:?}", poly.edges[k]);
            assert!(poly.edges[k] == EdgeTag::Clip || !satisfies(&s, u, x, 0.0));
            outside_checked += 1;
        }
    }
    assert!(outside_checked > 5000);
}

#[test]
fn clashing_rows_alone_are_empty() {
    let mut rng = Rng(4242);
    let mut b = PolygonBuilder::new();
    let mut poly = Polygon::default();
    let mut seen = 0;
    for _ in 0..4000 {
        let s = random_set(&mut rng, false);
        if let Err(PolygonError::Empty(e)) = b.build(&s.rows(), &mut poly) {
            // Keep only the named sides of the named rows: still empty.
            let mut t = s.clone();
            for k in 0..t.a.len() {
                if !e.clash.contains(&EdgeTag::Row { row: k, side: Side::Upper }) {
                    t.hi[k] = f64::INFINITY;
                }
                if !e.clash.contains(&EdgeTag::Row { row: k, side: Side::Lower }) {
                    t.lo[k] = f64::NEG_INFINITY;
                }
            }
            assert!(b.build(&t.rows(), &mut poly).is_err(), "clash {:?} alone is feasible\n{s:?}", e.clash);
            seen += 1;
        }
    }
    assert!(seen > 300);
}

#[test]
fn max_x_equals_bisection_and_u_interval_equals_horizontal_cut() {
    let mut rng = Rng(99);
    let mut b = PolygonBuilder::new();
    let mut poly = Polygon::default();
    let mut done = 0;
    for case in 0..3000 {
        let s = random_set(&mut rng, true);
        let xm = b.max_x(&s.rows()).unwrap();
        let xb = b.build(&s.rows(), &mut poly).unwrap();
        assert_eq!(xm, xb);
        if xm.is_infinite() || poly.unbounded {
            continue;
        }
        // Bisection with the seed's cut test alone: feasible at the anchor
        // region's lowest vertex, infeasible far above.
        let r = s.rows();
        let x_low = poly.vertices[0][1];
        assert!(cut(&r, x_low).is_some());
        let mut hi = x_low + 1.0;
        while feasible_at(&s, hi) {
            hi = 2.0 * hi + 1.0;
        }
        let mut lo = x_low;
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if feasible_at(&s, mid) {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!((lo - xm).abs() <= 1e-8 * (1.0 + xm), "case {case}: bisection {lo} vs {xm}");
        // Horizontal cuts of the polygon.
        let n = poly.vertices.len();
        for _ in 0..5 {
            let x = rng.uniform(x_low, xm);
            let mut us = Vec::new();
            for k in 0..n {
                let (p, q) = (poly.vertices[k], poly.vertices[(k + 1) % n]);
                if (p[1] - x) * (q[1] - x) <= 0.0 && p[1] != q[1] {
                    us.push(p[0] + (x - p[1]) / (q[1] - p[1]) * (q[0] - p[0]));
                }
            }
            if us.len() < 2 {
                continue;
            }
            let (pl, ph) = us.iter().fold((f64::MAX, f64::MIN), |(a, c), &u| (a.min(u), c.max(u)));
            let iv = u_interval(&r, x);
            assert!((iv.lo - pl).abs() <= 1e-8 * (1.0 + pl.abs()), "case {case}: lo {} vs {pl}", iv.lo);
            assert!((iv.hi - ph).abs() <= 1e-8 * (1.0 + ph.abs()), "case {case}: hi {} vs {ph}", iv.hi);
            // The named rows are tight there.
            for (u, by) in [(iv.lo, iv.lo_by), (iv.hi, iv.hi_by)] {
                let Some(EdgeTag::Row { row, side }) = by else { panic!("bounded side without a row") };
                let v = s.a[row] * u + s.b[row] * x + s.g[row];
                let bound = if side == Side::Upper { s.hi[row] } else { s.lo[row] };
                assert!((v - bound).abs() <= tol(bound));
            }
            done += 1;
        }
    }
    assert!(done > 2000);
}

fn set(rows: &[[f64; 5]]) -> Set {
    let mut s = Set::default();
    for r in rows {
        s.push(*r);
    }
    s
}

const INF: f64 = f64::INFINITY;

#[test]
fn degenerate_polygons() {
    let mut b = PolygonBuilder::new();
    let mut p = Polygon::default();
    // x pinned at 1 by an x-only row: a segment u in [-1, 2].
    let s = set(&[[1.0, 0.0, 0.0, -1.0, 2.0], [0.0, 1.0, 0.0, 1.0, 1.0]]);
    assert_eq!(b.build(&s.rows(), &mut p).unwrap(), 1.0);
    assert_eq!(p.vertices, vec![[-1.0, 1.0], [2.0, 1.0]]);
    assert_eq!(p.edges.len(), 2);
    // Two strips meeting at one point (the apex of the MVC): u + x <= 1,
    // u - x >= -1 and x >= 1 via an x-only row: the point (0, 1).
    let s = set(&[[1.0, 1.0, 0.0, -INF, 1.0], [1.0, -1.0, 0.0, -1.0, INF], [0.0, 1.0, 0.0, 1.0, INF]]);
    assert_eq!(b.build(&s.rows(), &mut p).unwrap(), 1.0);
    assert_eq!(p.vertices.len(), 1);
    assert!((p.vertices[0][0]).abs() < 1e-15 && (p.vertices[0][1] - 1.0).abs() < 1e-15);
    // Without the x row: a triangle with its apex at the MVC.
    let s = set(&[[1.0, 1.0, 0.0, -INF, 1.0], [1.0, -1.0, 0.0, -1.0, INF]]);
    assert_eq!(b.build(&s.rows(), &mut p).unwrap(), 1.0);
    assert_eq!(p.vertices, vec![[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    assert_eq!(p.edges[0], EdgeTag::XMin);
    assert_eq!(p.edges[1], EdgeTag::Row { row: 0, side: Side::Upper });
    assert_eq!(p.edges[2], EdgeTag::Row { row: 1, side: Side::Lower });
    // Duplicate rows: the first one names the edge.
    let s = set(&[[1.0, 1.0, 0.0, -INF, 1.0], [1.0, 1.0, 0.0, -INF, 1.0], [1.0, -1.0, 0.0, -1.0, INF]]);
    b.build(&s.rows(), &mut p).unwrap();
    assert_eq!(p.edges[1], EdgeTag::Row { row: 0, side: Side::Upper });
    // Every alpha = 0: unbounded in u, bounded part is the box.
    let s = set(&[[0.0, 2.0, 0.0, -INF, 4.0]]);
    assert_eq!(b.build(&s.rows(), &mut p).unwrap(), 2.0);
    assert!(p.unbounded);
    assert_eq!(p.vertices, vec![[-b.u_box, 0.0], [b.u_box, 0.0], [b.u_box, 2.0], [-b.u_box, 2.0]]);
    assert_eq!(p.edges, vec![EdgeTag::XMin, EdgeTag::Clip, EdgeTag::Row { row: 0, side: Side::Upper }, EdgeTag::Clip]);
    // One strip: unbounded in x; the MVC is infinite.
    let s = set(&[[1.0, 1.0, 0.0, -1.0, 1.0]]);
    assert_eq!(b.max_x(&s.rows()).unwrap(), INF);
    // Crossing strips, empty: x <= 1 from one row, x >= 2 from another.
    let s = set(&[[0.0, 1.0, 0.0, -INF, 1.0], [0.0, -1.0, 0.0, -INF, -2.0]]);
    match b.build(&s.rows(), &mut p) {
        Err(PolygonError::Empty(e)) => {
            assert!(e.clash.contains(&EdgeTag::Row { row: 0, side: Side::Upper }));
            assert!(e.clash.contains(&EdgeTag::Row { row: 1, side: Side::Upper }));
        }
        r => panic!("{r:?}"),
    }
    // NaN is an error, not a panic.
    let s = set(&[[f64::NAN, 1.0, 0.0, -1.0, 1.0]]);
    assert!(matches!(b.build(&s.rows(), &mut p), Err(PolygonError::NotFinite { row: 0 })));
}

/// A row in x only whose bound is infinite on the wrong side (x >= +inf or
/// x <= -inf) admits nothing: the polygon is empty and names that side, as
/// for a line's wrong-side bound. (It used to pass with x_lo = x_hi = +inf
/// and vertices (NaN, inf).) `u_interval`, which tests each x directly,
/// agrees that no x is admissible.
#[test]
fn x_rows_with_a_wrong_side_infinite_bound_are_empty() {
    use pathdyn_core::space::constraints::ConstraintSet;
    use pathdyn_core::space::SweepKernel;
    let mut b = PolygonBuilder::new();
    let mut p = Polygon::default();
    let line = [1.0, 0.5, 0.0, -3.0, 3.0];
    // (beta, lo, hi, the side that must be named)
    let cases = [
        (1.1, INF, INF, Side::Lower),
        (1.1, -INF, -INF, Side::Upper),
        (-0.7, INF, INF, Side::Lower),
        (-0.7, -INF, -INF, Side::Upper),
        (2.0, 1e308, INF, Side::Lower), // (lo - gamma) / beta overflows: x >= inf
    ];
    for (beta, lo, hi, side) in cases {
        let gamma = if lo == 1e308 { -1e308 } else { 0.0 };
        for rows in [vec![[0.0, beta, gamma, lo, hi]], vec![line, [0.0, beta, gamma, lo, hi]]] {
            let s = set(&rows);
            let k = rows.len() - 1;
            let want = EdgeTag::Row { row: k, side };
            match b.build(&s.rows(), &mut p) {
                Err(PolygonError::Empty(e)) => assert_eq!(e.clash, vec![want], "{rows:?}"),
                other => panic!("{rows:?}: {other:?} {p:?}"),
            }
            assert!(b.max_x(&s.rows()).is_err(), "{rows:?}");
            for x in [0.0, 1.0, 1e300] {
                assert!(!u_interval(&s.rows(), x).is_feasible(), "{rows:?} at x = {x}");
            }
            // The whole-set sweeps name the same point and side on every kernel.
            let mut cs = ConstraintSet::new(vec![0.0, 1.0]);
            for (j, r) in rows.iter().enumerate() {
                let tag = pathdyn_core::space::RowTag { joint: Some(j), limit: pathdyn_core::space::Limit::Torque };
                let r = *r;
                cs.push_row(tag, move |_| (r[0], r[1], r[2], r[3], r[4]));
            }
            for kernel in SweepKernel::available() {
                b.limit_sweep_kernel(kernel);
                let (mut polys, mut xs) = (vec![Polygon::default(); 2], vec![0.0; 2]);
                match b.build_set(&cs, &mut polys, &mut xs) {
                    Err((0, PolygonError::Empty(e))) => assert_eq!(e.clash, vec![want], "{kernel:?} {rows:?}"),
                    other => panic!("{kernel:?} {rows:?}: {other:?}"),
                }
            }
            b.limit_sweep_kernel(SweepKernel::Avx512);
        }
    }
}
