//! The whole-set sweeps (`PolygonBuilder::build_set`, `max_x_set`, and
//! through them `MobilitySpace::build` and `max_velocity_curve`) against the
//! row-by-row builder (`build`, `max_x` at each point), whose polygons the
//! other space tests check against the seed's cuts and a bisection.
//!
//! They must agree bit for bit, errors included (the same first point, the
//! same error), on sets built to reach every branch of the sweep: rows whose
//! kind changes from point to point (alpha exactly 0, alpha below
//! `X_ONLY_REL` of beta, beta = 0 with gamma inside or outside its bounds),
//! infinite bounds on either side and on the wrong side, NaN and infinite
//! coefficients, duplicate and parallel rows, no x bound at all, row counts
//! that are and are not multiples of the vector widths, point counts that
//! are and are not multiples of the AVX-512 kernel's blocks of eight, more
//! than 64 rows (where that kernel hands over to AVX2, and the AVX2 kernel
//! to the row-by-row prune), sets large enough
//! to be split across threads (and the same on one thread), and every kernel
//! the CPU has (AVX-512, AVX2, portable).

mod support;

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use pathdyn_core::space::mobility::{max_velocity_curve, MobilitySpace};
use pathdyn_core::space::polygon::{Polygon, PolygonBuilder, PolygonError, X_ONLY_REL};
use pathdyn_core::space::SweepKernel;
use support::rng::SplitMix64 as Rng;

const INF: f64 = f64::INFINITY;

/// How often the unusual rows appear in a set.
#[derive(Clone, Copy)]
struct Mix {
    /// Rows that make a point fail (NaN, wrong-side infinity, clashes).
    bad: f64,
    /// Rows that change kind (x only, beta = 0, tiny alpha).
    odd: f64,
    /// Rows in x only at every point (speed limits).
    x_rows: bool,
    /// Rows whose strip leaves out rest (u = x = 0).
    shift: f64,
}

fn row(rng: &mut Rng, x_row: bool, mix: Mix) -> (f64, f64, f64, f64, f64) {
    let mut a = rng.uniform(-2.0, 2.0);
    let mut b = rng.uniform(-2.0, 2.0);
    let mut c = rng.uniform(-1.0, 1.0);
    let w = rng.uniform(0.2, 3.0);
    // Rest (u = x = 0) inside the strip, but for a few rows pushed out of
    // it (their polygons start above x = 0, or are empty).
    let mut lo = c - w * rng.uniform(0.1, 1.0);
    let mut hi = c + w * rng.uniform(0.1, 1.0);
    if rng.chance(mix.shift) {
        c += if rng.chance(0.5) { 1.2 * w } else { -1.2 * w };
    }
    if x_row {
        // A speed limit: 0 <= b x <= v^2, b >= 0, sometimes b = 0.
        a = 0.0;
        b = b.abs();
        c = 0.0;
        lo = -INF;
        hi = rng.uniform(0.5, 4.0);
        if rng.chance(mix.odd) {
            b = 0.0;
        }
    } else if rng.chance(mix.odd) {
        match rng.below(4) {
            0 => a = 0.0,
            1 => a = 0.5 * X_ONLY_REL * b,
            2 => {
                a = 0.0;
                b = 0.0;
                // Inside or (sometimes) outside its bounds.
                c = if rng.chance(0.995) { 0.5 * (lo + hi) } else { hi + 1.0 };
            }
            _ => b = 0.0,
        }
    }
    match rng.below(6) {
        0 => lo = -INF,
        1 => hi = INF,
        2 if !x_row => {
            lo = -INF;
            hi = INF;
        }
        _ => {}
    }
    if rng.chance(mix.bad) {
        match rng.below(5) {
            0 => a = f64::NAN,
            1 => c = INF,
            2 => hi = -INF,
            3 => lo = f64::NAN,
            _ => lo = INF,
        }
    }
    (a, b, c, lo, hi)
}

fn random_set(rng: &mut Rng, n: usize, m: usize, mix: Mix) -> ConstraintSet {
    let s: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut cs = ConstraintSet::new(s);
    let x_rows: Vec<bool> = (0..m).map(|_| mix.x_rows && rng.chance(0.3)).collect();
    // All rows of all points, drawn point by point; some rows copy an
    // earlier row of the same point exactly (ties) or shift it (parallel).
    let mut table = vec![(0.0, 0.0, 0.0, 0.0, 0.0); n * m];
    for i in 0..n {
        for k in 0..m {
            table[i * m + k] = if k > 0 && rng.chance(0.08) {
                let (a, b, c, lo, hi) = table[i * m + rng.below(k)];
                if rng.chance(0.5) {
                    (a, b, c, lo, hi)
                } else {
                    (a, b, c, lo - 0.25, hi + 0.1)
                }
            } else {
                row(rng, x_rows[k], mix)
            };
        }
    }
    for k in 0..m {
        let limit = if x_rows[k] { Limit::Velocity } else { Limit::Torque };
        cs.push_row(RowTag { joint: Some(k), limit }, |i| table[i * m + k]);
    }
    cs
}

/// The row-by-row reference: every point's polygon and MVC up to the first
/// error, and that error.
fn reference(cs: &ConstraintSet) -> (Vec<Polygon>, Vec<f64>, Option<(usize, PolygonError)>) {
    let mut b = PolygonBuilder::new();
    let (mut polys, mut xs) = (Vec::new(), Vec::new());
    for i in 0..cs.points() {
        let mut p = Polygon::default();
        match b.build(&cs.rows(i), &mut p) {
            Ok(x) => {
                assert_eq!(b.max_x(&cs.rows(i)), Ok(x), "point {i}: max_x differs from build");
                polys.push(p);
                xs.push(x);
            }
            Err(e) => {
                assert_eq!(b.max_x(&cs.rows(i)), Err(e.clone()), "point {i}: max_x error differs");
                return (polys, xs, Some((i, e)));
            }
        }
    }
    (polys, xs, None)
}

/// Compare one set's sweeps with the reference, under each kernel and both
/// with rayon's pool and on one thread; returns whether the set failed.
fn check(cs: &ConstraintSet, case: &str) -> (bool, usize) {
    let (want_p, want_x, want_err) = reference(cs);
    let n = cs.points();
    for kernel in SweepKernel::available() {
        for single in [false, true] {
            let mut b = PolygonBuilder::new();
            b.limit_sweep_kernel(kernel);
            let what =
                format!("{case} ({:?} kernel, {})", b.sweep_kernel(cs.m()), if single { "one thread" } else { "pool" });
            let mut polys = vec![Polygon::default(); n];
            let mut xs = vec![f64::NAN; n];
            let mut mvc = vec![f64::NAN; n];
            b.parallel_sweep(!single);
            // The pool splits every set, however small.
            b.parallel_sweep_above(0);
            let (got, got_mvc) = (b.build_set(cs, &mut polys, &mut xs), b.max_x_set(cs, &mut mvc));
            match &want_err {
                None => {
                    assert_eq!(got, Ok(()), "{what}");
                    assert_eq!(got_mvc, Ok(()), "{what}");
                    for i in 0..n {
                        assert_eq!(polys[i], want_p[i], "{what}: polygon {i}");
                        assert_eq!(xs[i].to_bits(), want_x[i].to_bits(), "{what}: x_max {i}");
                        assert_eq!(mvc[i].to_bits(), want_x[i].to_bits(), "{what}: mvc {i}");
                    }
                }
                Some((i0, e)) => {
                    assert_eq!(got, Err((*i0, e.clone())), "{what}");
                    assert_eq!(got_mvc, Err((*i0, e.clone())), "{what}");
                    for i in 0..*i0 {
                        assert_eq!(polys[i], want_p[i], "{what}: polygon {i} before the error");
                        assert_eq!(mvc[i].to_bits(), want_x[i].to_bits(), "{what}: mvc {i} before the error");
                    }
                }
            }
        }
    }
    (want_err.is_some(), want_p.len())
}

#[test]
fn sweeps_equal_the_row_by_row_builder_bit_for_bit() {
    let mut rng = Rng(4242);
    let (mut failed, mut points, mut compared, mut sets) = (0, 0, 0, 0);
    for case in 0..400 {
        let m = match case % 5 {
            0 => rng.below(9), // no rows at all for some
            1 => 4 * (1 + rng.below(6)),
            2 => 9 + rng.below(30),
            3 => 60 + rng.below(12), // more than 64 for some
            _ => 21,
        };
        // Mostly short sets; every twentieth (21 rows, no failing rows) large
        // enough to be split across threads.
        let big = case % 20 == 0;
        let m = if big { 21 } else { m };
        let mix = Mix {
            bad: if case % 6 == 3 && !big { 0.002 } else { 0.0 },
            odd: if case % 2 == 0 && !big { 0.1 } else { 0.0 },
            x_rows: case % 4 != 3,
            shift: if case % 7 < 2 && !big { 0.005 } else { 0.0 },
        };
        let n = if big { 65536 / m + 50 + rng.below(200) } else { 1 + rng.below(60) };
        let cs = random_set(&mut rng, n, m, mix);
        let (f, c) = check(&cs, &format!("case {case} (N = {n}, m = {m})"));
        failed += f as usize;
        compared += c;
        points += n;
        sets += 1;
    }
    eprintln!("{sets} sets, {points} points, {compared} polygons compared, {failed} sets with a failing point");
    // Both outcomes are exercised, most polygons are compared.
    assert!(failed >= 20 && failed <= sets - 100, "{failed} of {sets} sets fail");
    assert!(compared * 2 > points, "{compared} of {points} polygons compared");
}

/// Lines whose values overflow to +inf at both ends of the x range (huge
/// intercepts and slopes over a range far from 0): the row-by-row prune
/// keeps the first of them, a choice a running minimum started at +inf
/// cannot make (the AVX-512 kernel hands such points to the row-by-row
/// builder). Points without them sit beside them in the same blocks.
#[test]
fn lines_at_infinity_at_both_ends_of_the_x_range_are_kept_as_the_row_by_row_builder_keeps_them() {
    let n = 21; // two blocks of eight points and a part of one
    let huge = |i: usize| i % 3 != 1;
    let mut cs = ConstraintSet::new((0..n).map(|i| i as f64).collect());
    let tag = |k| RowTag { joint: Some(k), limit: Limit::Torque };
    // u <= 1.7e308 + 5e11 x twice (or an ordinary line), u >= -1, and
    // 1e297 <= x <= 2e297.
    for k in 0..2 {
        cs.push_row(tag(k), |i| {
            if huge(i) {
                (1.0, -5e11, 0.0, -INF, 1.7e308)
            } else {
                (1.0, -1.0 - k as f64, 0.0, -INF, 5.0)
            }
        });
    }
    cs.push_row(tag(2), |_| (1.0, 0.0, 0.0, -1.0, INF));
    cs.push_row(tag(3), |_| (0.0, 1.0, 0.0, 1e297, 2e297));
    let (failed, compared) = check(&cs, "lines at +inf");
    assert!(!failed && compared == n);
}

#[test]
fn mobility_space_and_mvc_report_the_first_failing_point_of_a_split_set() {
    // A set large enough to be split across threads, whose only failing
    // points lie in the second half: the error names the first of them,
    // whichever thread met it first.
    let mut rng = Rng(99);
    let n = 4000;
    // Rest (u = 0, x = 0) satisfies every row: no point fails on its own.
    let mut cs = ConstraintSet::new((0..n).map(|i| i as f64).collect());
    for k in 0..21 {
        let x_row = k % 3 == 1;
        let rows: Vec<_> = (0..n)
            .map(|_| {
                let c = rng.uniform(-1.0, 1.0);
                let (lo, hi) = (c - rng.uniform(0.2, 1.0), c + rng.uniform(0.2, 1.0));
                let a = if x_row { 0.0 } else { rng.uniform(-2.0, 2.0) };
                (a, rng.uniform(-2.0, 2.0), c, lo, hi)
            })
            .collect();
        cs.push_row(RowTag { joint: Some(k), limit: Limit::Torque }, |i| rows[i]);
    }
    assert!(MobilitySpace::build(&cs).is_ok());
    for i in [3700, 2200, 3999] {
        // hi = -inf on a row in u: nothing satisfies its upper side.
        cs.hi[i * 21 + 3] = -INF;
        if cs.alpha[i * 21 + 3] == 0.0 {
            cs.alpha[i * 21 + 3] = 1.0;
        }
    }
    let e = MobilitySpace::build(&cs).unwrap_err().to_string();
    assert!(e.contains("grid point 2200)"), "{e}");
    let mut mvc = Vec::new();
    let e2 = max_velocity_curve(&cs, &mut PolygonBuilder::new(), &mut mvc).unwrap_err().to_string();
    assert_eq!(e2, e);
    assert!(mvc.is_empty(), "no half-written MVC on error");
    let mut b = PolygonBuilder::new();
    b.parallel_sweep(false);
    let e1 = MobilitySpace::build_with(&cs, &mut b).unwrap_err().to_string();
    assert_eq!(e1, e);
    check(&cs, "split set");
}
