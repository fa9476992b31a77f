//! Not-a-knot cubic splines and joint paths against scipy's CubicSpline
//! (reference data written by scripts/gen_spline_reference.py).

use pathdyn_core::path::{CubicSpline, JointPath, PathError};
use pathdyn_core::JointSeries;
use serde_json::Value;

/// Agreement with scipy, relative to the largest magnitude of the compared
/// quantity in the data set (scipy solves the same system with LAPACK's
/// banded LU and evaluates the same polynomials, so only rounding differs).
const SCIPY_REL: f64 = 1e-12;

fn reference() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/spline/cubic_spline.json"))
        .expect("reference data");
    serde_json::from_str(&text).expect("valid JSON")
}

/// The data stores floats as decimal strings: Rust's parser rounds them
/// exactly (serde_json's default float parser may miss by an ulp, which at
/// x ~ 1000 moves y'' by ~1e-12).
fn exact(v: &Value) -> f64 {
    v.as_str().expect("float as string").parse().expect("float")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(exact).collect()
}

#[test]
fn spline_equals_scipy_not_a_knot() {
    let data = reference();
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 8);
    let mut sizes = Vec::new();
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let (x, y, xe) = (floats(&case["x"]), floats(&case["y"]), floats(&case["xe"]));
        sizes.push(x.len());
        let spline = CubicSpline::new(&x, &y).unwrap();
        for (key, k) in [("value", 0), ("d1", 1), ("d2", 2)] {
            let want = floats(&case[key]);
            let scale = want.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            let mut hint = 0;
            for (i, &xi) in xe.iter().enumerate() {
                let cold = spline.eval(xi);
                let warm = spline.eval_hinted(xi, &mut hint);
                assert_eq!(cold, warm, "{name}: hint changed the result at x = {xi}");
                let got = [cold.0, cold.1, cold.2][k];
                let err = (got - want[i]).abs();
                assert!(
                    err <= SCIPY_REL * scale,
                    "{name}: {key} at x = {xi}: {got} vs scipy {} (err {err:e}, scale {scale})",
                    want[i]
                );
            }
        }
    }
    for n in [2, 3, 4, 10, 50] {
        assert!(sizes.contains(&n), "reference lacks a {n}-knot case");
    }
}

#[test]
fn spline_interpolates_and_special_cases_hold() {
    // Interpolation at knots, independent of scipy.
    let x = [0.0, 0.4, 1.0, 1.1, 2.5, 3.0];
    let y = [1.0, -1.0, 0.5, 0.7, 2.0, -0.3];
    let sp = CubicSpline::new(&x, &y).unwrap();
    for (xi, yi) in x.iter().zip(y) {
        assert!((sp.value(*xi) - yi).abs() < 1e-14);
    }
    // Not-a-knot: the third derivative is continuous at x_1 and x_{n-2}, so
    // the cubic of the first piece also gives the second piece's values.
    let d3 = |a: f64, b: f64| (sp.eval(b).2 - sp.eval(a).2) / (b - a);
    assert!((d3(0.0, 0.39) - d3(0.41, 0.99)).abs() < 1e-9 * d3(0.0, 0.39).abs().max(1.0));
    assert!((d3(1.11, 2.49) - d3(2.51, 3.0)).abs() < 1e-9 * d3(2.51, 3.0).abs().max(1.0));
    // Two points: a straight line, also outside.
    let line = CubicSpline::new(&[1.0, 3.0], &[2.0, 6.0]).unwrap();
    for xi in [-1.0, 1.0, 2.2, 3.0, 5.0] {
        let (v, d1, d2) = line.eval(xi);
        assert!((v - 2.0 * xi).abs() < 1e-14 && (d1 - 2.0).abs() < 1e-14 && d2.abs() < 1e-14);
    }
    // Three points: the parabola through them.
    let par = |t: f64| 0.7 * t * t - 1.3 * t + 0.2;
    let xs = [-0.5, 0.1, 2.0];
    let sp3 = CubicSpline::new(&xs, &xs.map(par)).unwrap();
    for xi in [-1.0, 0.0, 0.7, 2.5] {
        let (v, d1, d2) = sp3.eval(xi);
        assert!((v - par(xi)).abs() < 1e-13 && (d1 - (1.4 * xi - 1.3)).abs() < 1e-13 && (d2 - 1.4).abs() < 1e-13);
    }
}

#[test]
fn spline_errors() {
    assert!(matches!(CubicSpline::new(&[1.0], &[1.0]), Err(PathError::TooFewPoints { got: 1, .. })));
    assert!(matches!(CubicSpline::new(&[], &[]), Err(PathError::TooFewPoints { got: 0, .. })));
    assert!(matches!(CubicSpline::new(&[0.0, 1.0, 1.0], &[0.0; 3]), Err(PathError::NotIncreasing { index: 2, .. })));
    assert!(matches!(CubicSpline::new(&[0.0, 2.0, 1.0], &[0.0; 3]), Err(PathError::NotIncreasing { .. })));
    assert!(matches!(CubicSpline::new(&[0.0, f64::NAN], &[0.0; 2]), Err(PathError::NonFinite { index: 1, .. })));
    assert!(matches!(
        CubicSpline::new(&[0.0, 1.0], &[0.0, f64::INFINITY]),
        Err(PathError::NonFinite { field: "y", index: 1 })
    ));
    assert!(matches!(
        CubicSpline::new(&[0.0, 1.0, 2.0], &[0.0; 2]),
        Err(PathError::LengthMismatch { expected: 3, got: 2, .. })
    ));
    let msg = CubicSpline::new(&[0.0, 0.0], &[0.0; 2]).unwrap_err().to_string();
    assert!(msg.contains("strictly increasing"), "{msg}");
    // Evaluating at NaN gives NaN, not a panic.
    let sp = CubicSpline::new(&[0.0, 1.0, 2.0, 3.0], &[0.0, 1.0, 0.0, 1.0]).unwrap();
    assert!(sp.eval(f64::NAN).0.is_nan());
}

#[test]
fn joint_path_equals_one_spline_per_joint() {
    let s = [0.0, 0.3, 0.5, 1.2, 1.6, 2.0];
    let q: Vec<Vec<f64>> = s.iter().map(|&t: &f64| vec![t.sin(), 0.5 * t * t, (2.0 * t).cos() - t]).collect();
    let path = JointPath::new(&s, &q).unwrap();
    let flat: Vec<f64> = q.iter().flatten().copied().collect();
    let same = JointPath::from_series(&s, &JointSeries::from_flat(3, flat)).unwrap();
    assert_eq!(path, same);
    assert_eq!(path.dof(), 3);
    assert_eq!(path.s_range(), (0.0, 2.0));
    let per_joint: Vec<CubicSpline> =
        (0..3).map(|j| CubicSpline::new(&s, &q.iter().map(|r| r[j]).collect::<Vec<_>>()).unwrap()).collect();
    let (mut a, mut b, mut c) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    let samples = path.sample(101).unwrap();
    assert_eq!(samples.s.len(), 101);
    assert_eq!((samples.s[0], samples.s[100]), (0.0, 2.0));
    for (i, &si) in samples.s.iter().enumerate() {
        path.eval(si, &mut a, &mut b, &mut c);
        for j in 0..3 {
            let (v, d1, d2) = per_joint[j].eval(si);
            assert_eq!((a[j], b[j], c[j]), (v, d1, d2));
            assert_eq!(samples.q.row(i)[j], v);
            assert_eq!(samples.dq.row(i)[j], d1);
            assert_eq!(samples.ddq.row(i)[j], d2);
        }
    }
    // Derivatives against central differences of the values.
    let h = 1e-5;
    for si in [0.1, 0.77, 1.9] {
        let (mut qp, mut qm, mut d, mut dd, mut tmp) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        path.eval(si + h, &mut qp, &mut tmp, &mut dd);
        path.eval(si - h, &mut qm, &mut tmp, &mut dd);
        path.eval(si, &mut a, &mut d, &mut dd);
        for j in 0..3 {
            assert!(((qp[j] - qm[j]) / (2.0 * h) - d[j]).abs() < 1e-8);
            assert!(((qp[j] - 2.0 * a[j] + qm[j]) / (h * h) - dd[j]).abs() < 1e-4);
        }
    }
}

#[test]
fn joint_path_errors() {
    let s = [0.0, 1.0, 2.0];
    assert!(matches!(JointPath::new(&s, &[vec![0.0], vec![1.0]]), Err(PathError::LengthMismatch { .. })));
    assert!(matches!(
        JointPath::new(&s, &[vec![0.0, 1.0], vec![1.0], vec![2.0, 0.0]]),
        Err(PathError::LengthMismatch { field: "q row", .. })
    ));
    assert!(matches!(JointPath::new(&s, &[vec![], vec![], vec![]]), Err(PathError::NoJoints)));
    assert!(matches!(
        JointPath::new(&s, &[vec![0.0, 1.0], vec![1.0, f64::NAN], vec![2.0, 0.0]]),
        Err(PathError::NonFinite { field: "q", index: 3 })
    ));
    assert!(matches!(
        JointPath::new(&[0.0, 1.0, 0.5], &[vec![0.0], vec![1.0], vec![2.0]]),
        Err(PathError::NotIncreasing { field: "s", index: 2, .. })
    ));
    assert!(matches!(JointPath::new(&[0.0], &[vec![0.0]]), Err(PathError::TooFewPoints { .. })));
    let p = JointPath::new(&s, &[vec![0.0], vec![1.0], vec![0.0]]).unwrap();
    assert!(matches!(p.sample(1), Err(PathError::TooFewPoints { got: 1, .. })));
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// Knots with gaps spanning a decade, and values (wider spreads make the
    /// pieces' power-form terms cancel, so checks at 1e-12 would measure rounding).
    fn data() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
        (4usize..30).prop_flat_map(|n| {
            (proptest::collection::vec(-1.0f64..0.0, n - 1), proptest::collection::vec(-10.0f64..10.0, n)).prop_map(
                |(log_gaps, y)| {
                    let mut x = vec![-1.0];
                    for g in log_gaps {
                        let last = x[x.len() - 1];
                        x.push(last + 10f64.powf(g));
                    }
                    (x, y)
                },
            )
        })
    }

    proptest! {
        /// The defining conditions, checked on the polynomial pieces from both
        /// sides of each knot: interpolation, C2 at every inner knot, and a
        /// continuous third derivative at x_1 and x_{n-2} (not-a-knot).
        #[test]
        fn spline_meets_its_definition((x, y) in data()) {
            let sp = CubicSpline::new(&x, &y).unwrap();
            let n = x.len();
            let ymax = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            // Third derivative of piece i (constant on it), from two interior points.
            let d3 = |i: usize| {
                let mid = 0.5 * (x[i] + x[i + 1]);
                let h = 0.25 * (x[i + 1] - x[i]);
                (sp.eval(mid + h).2 - sp.eval(mid - h).2) / (2.0 * h)
            };
            for i in 0..n {
                prop_assert!((sp.value(x[i]) - y[i]).abs() <= 1e-12 * ymax);
            }
            let hmin = x.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
            for i in 1..n - 1 {
                // Piece i-1 continued to x_i (exact Taylor expansion of the cubic from a
                // point just left of x_i) must meet piece i there.
                let left = |k: usize| {
                    let (a, b) = (x[i - 1], x[i]);
                    let (v, d1, d2) = sp.eval(b - 1e-3 * (b - a));
                    let e = 1e-3 * (b - a);
                    let c3 = d3(i - 1);
                    [v + d1 * e + 0.5 * d2 * e * e + c3 * e * e * e / 6.0, d1 + d2 * e + 0.5 * c3 * e * e, d2 + c3 * e][k]
                };
                let (v, d1, d2) = sp.eval(x[i]);
                let scale = ymax / hmin.powi(2);
                prop_assert!((left(0) - v).abs() <= 1e-9 * ymax, "value jump at knot {}", i);
                prop_assert!((left(1) - d1).abs() <= 1e-9 * ymax / hmin, "slope jump at knot {}", i);
                prop_assert!((left(2) - d2).abs() <= 1e-8 * scale, "y'' jump at knot {}", i);
            }
            let s3 = ymax / hmin.powi(3);
            prop_assert!((d3(0) - d3(1)).abs() <= 1e-7 * s3, "not-a-knot at x_1: {} vs {}", d3(0), d3(1));
            prop_assert!((d3(n - 3) - d3(n - 2)).abs() <= 1e-7 * s3, "not-a-knot at x_(n-2)");
        }
    }
}
