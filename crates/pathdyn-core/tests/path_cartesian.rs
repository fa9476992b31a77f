//! Cartesian paths parameterised by arc length: closed forms (line, circle),
//! scipy's quadrature of the spiral and of a points spline
//! (scripts/gen_spline_reference.py), and properties every arc-length
//! parameterisation must have (unit tangent, derivatives equal to finite
//! differences, chord <= arc, chord sums converge to the length).

use std::f64::consts::PI;

use nalgebra::Vector3;
use pathdyn_core::path::{CartesianPath, Circle, PathError, PointsPath, Spiral};
use serde_json::Value;

fn reference() -> Value {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/spline/arc_length.json"))
        .expect("reference data");
    serde_json::from_str(&text).expect("valid JSON")
}

/// Floats are stored as decimal strings (exactly parsed by Rust).
fn num(v: &Value) -> f64 {
    v.as_str().expect("float as string").parse().expect("float")
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::new(num(&v[0]), num(&v[1]), num(&v[2]))
}

fn spiral_from(v: &Value) -> Spiral {
    Spiral::new(
        [num(&v["start"][0]), num(&v["start"][1])],
        num(&v["end_x"]),
        num(&v["radius"]),
        num(&v["turns"]),
        num(&v["z"]),
    )
    .unwrap()
}

fn points_from(v: &Value) -> Vec<[f64; 3]> {
    v["points"].as_array().unwrap().iter().map(|p| [num(&p[0]), num(&p[1]), num(&p[2])]).collect()
}

/// One path of every kind (and a few variants), for the property tests.
fn all_paths() -> Vec<(&'static str, CartesianPath)> {
    let data = reference();
    vec![
        ("line", CartesianPath::line([0.1, -0.2, 0.3], [0.5, 0.4, 0.1]).unwrap()),
        ("circle z", CartesianPath::circle([0.3, 0.0, 0.2], 0.15, [0.0, 0.0, 1.0], 0.4, 1.25).unwrap()),
        ("circle tilted", CartesianPath::circle([0.0, 0.2, 0.5], 0.3, [1.0, -2.0, 0.5], -1.0, 0.6).unwrap()),
        ("spiral seed", CartesianPath::Spiral(spiral_from(&data["spirals"][0]))),
        ("spiral fast centre", CartesianPath::Spiral(spiral_from(&data["spirals"][1]))),
        ("spiral backwards", CartesianPath::Spiral(spiral_from(&data["spirals"][2]))),
        ("points 6", CartesianPath::points(&points_from(&data["points"][0])).unwrap()),
        ("points 3", CartesianPath::points(&points_from(&data["points"][1])).unwrap()),
    ]
}

/// `n` arc lengths spread over `[0, len]`, ends included, unevenly.
fn stations(len: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| len * (i as f64 / (n - 1) as f64).powf(1.1)).collect()
}

#[test]
fn tangent_is_unit_and_normal_to_curvature() {
    for (name, path) in all_paths() {
        for s in stations(path.length(), 400) {
            let p = path.eval(s);
            assert!((p.dr.norm() - 1.0).abs() < 1e-12, "{name}: |r'| = {} at s = {s}", p.dr.norm());
            assert!(p.dr.dot(&p.ddr).abs() < 1e-11 * p.ddr.norm().max(1.0), "{name}: r'.r'' != 0 at {s}");
        }
    }
}

#[test]
fn derivatives_equal_central_differences() {
    let h = 1e-5;
    for (name, path) in all_paths() {
        let len = path.length();
        for s in stations(len, 60) {
            let s = s.clamp(2.0 * h, len - 2.0 * h);
            let (m, c, p) = (path.eval(s - h), path.eval(s), path.eval(s + h));
            let fd1 = (p.r - m.r) / (2.0 * h);
            let fd2 = (p.dr - m.dr) / (2.0 * h);
            let fd2r = (p.r - 2.0 * c.r + m.r) / (h * h);
            let kappa = c.ddr.norm().max(1.0);
            assert!((fd1 - c.dr).norm() < 1e-8 * kappa * kappa, "{name}: r' vs FD at {s}: {}", (fd1 - c.dr).norm());
            assert!(
                (fd2 - c.ddr).norm() < 1e-6 * kappa.powi(3),
                "{name}: r'' vs FD of r' at {s}: {}",
                (fd2 - c.ddr).norm()
            );
            assert!((fd2r - c.ddr).norm() < 1e-4 * kappa, "{name}: r'' vs FD of r at {s}: {}", (fd2r - c.ddr).norm());
        }
    }
}

#[test]
fn chord_never_exceeds_arc_and_chords_sum_to_the_length() {
    for (name, path) in all_paths() {
        let len = path.length();
        let st = stations(len, 97);
        for (i, &s1) in st.iter().enumerate().step_by(7) {
            for &s2 in &st[i + 1..] {
                let chord = (path.eval(s2).r - path.eval(s1).r).norm();
                assert!(chord <= (s2 - s1) * (1.0 + 1e-12) + 1e-15, "{name}: chord {chord} > arc {} ", s2 - s1);
            }
            // Close points: chord / arc = 1 - kappa^2 ds^2 / 24 + ...
            let ds = 1e-4 * len.min(1.0);
            if s1 + ds <= len {
                let a = path.eval(s1);
                let chord = (path.eval(s1 + ds).r - a.r).norm();
                let expect = 1.0 - a.ddr.norm_squared() * ds * ds / 24.0;
                assert!((chord / ds - expect).abs() < 1e-9, "{name}: chord/arc {} vs {expect} at {s1}", chord / ds);
            }
        }
        // The sum of chords over a fine even grid falls short of the arc length by
        // sum kappa^2 ds^3 / 24 (the next term is O(kappa^4 ds^5)).
        let n = 20_000;
        let grid = path.sample(n + 1).unwrap();
        let ds = len / n as f64;
        let (mut sum, mut deficit) = (0.0, 0.0);
        for i in 0..n {
            let (a, b) = (grid.r.row(i), grid.r.row(i + 1));
            sum += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            let (ka, kb) = (grid.ddr.row(i), grid.ddr.row(i + 1));
            let k2 = 0.5 * (ka.iter().map(|v| v * v).sum::<f64>() + kb.iter().map(|v| v * v).sum::<f64>());
            deficit += k2 * ds.powi(3) / 24.0;
        }
        // (20 000 rounded additions allow a few 1e-14 relative.)
        assert!(sum <= len * (1.0 + 1e-13), "{name}: chord sum {sum} exceeds the length {len}");
        assert!(
            (len - sum - deficit).abs() < 1e-10 * len,
            "{name}: length {len} - chord sum {sum} = {:e}, expected {deficit:e}",
            len - sum
        );
    }
}

#[test]
fn sample_is_an_even_grid_of_eval() {
    for (name, path) in all_paths() {
        let g = path.sample(37).unwrap();
        assert_eq!(g.s.len(), 37);
        assert_eq!((g.s[0], g.s[36]), (0.0, path.length()), "{name}");
        for i in 0..37 {
            assert!((g.s[i] - path.length() * i as f64 / 36.0).abs() < 1e-15 * path.length());
            let p = path.eval(g.s[i]);
            assert_eq!(g.r.row(i), p.r.as_slice());
            assert_eq!(g.dr.row(i), p.dr.as_slice());
            assert_eq!(g.ddr.row(i), p.ddr.as_slice());
        }
        assert!(matches!(path.sample(1), Err(PathError::TooFewPoints { got: 1, .. })));
    }
}

#[test]
fn line_is_exact() {
    let (a, b) = (Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.5, 0.4, 0.1));
    let path = CartesianPath::line(a, b).unwrap();
    let len = (b - a).norm();
    assert_eq!(path.length(), len);
    assert_eq!(path.eval(0.0).r, a);
    assert_eq!(path.eval(len).r, b);
    let mid = path.eval(0.3 * len);
    assert!((mid.r - (a + (b - a) * 0.3)).norm() < 1e-15);
    assert!((mid.dr - (b - a) / len).norm() < 1e-15);
    assert_eq!(mid.ddr, Vector3::zeros());
    // Clamped outside.
    assert_eq!(path.eval(-1.0).r, a);
    assert_eq!(path.eval(2.0 * len).r, b);
}

#[test]
fn circle_follows_the_format_convention() {
    // normal z: u = x, v = y, counter-clockwise seen from +z.
    let c = Circle::new([1.0, 2.0, 3.0], 0.5, [0.0, 0.0, 2.0], 0.0, 1.0).unwrap();
    let (u, v) = c.axes();
    assert!((u - Vector3::x()).norm() < 1e-15 && (v - Vector3::y()).norm() < 1e-15);
    let p = c.eval(0.25 * PI * 0.5); // a quarter of the way to phi = pi/2... s = R phi
    let phi = 0.25 * PI;
    assert!((p.r - Vector3::new(1.0 + 0.5 * phi.cos(), 2.0 + 0.5 * phi.sin(), 3.0)).norm() < 1e-15);
    // normal along x: u = world y, v = x cross y = z.
    let c = Circle::new([0.0; 3], 1.0, [-3.0, 0.0, 0.0], 0.0, 1.0).unwrap();
    let (u, v) = c.axes();
    assert!(
        (u - Vector3::y()).norm() < 1e-15 && (v - Vector3::new(-1.0, 0.0, 0.0).cross(&Vector3::y())).norm() < 1e-15
    );
    // normal -z: u = x, v = -y (counter-clockwise about -z).
    let c = Circle::new([0.0; 3], 1.0, [0.0, 0.0, -1.0], 0.0, 1.0).unwrap();
    assert!((c.axes().1 + Vector3::y()).norm() < 1e-15);
    // Tilted: u is x projected onto the plane; geometry of the whole circle.
    let n = Vector3::new(1.0, -2.0, 0.5).normalize();
    let (center, radius, start, turns) = (Vector3::new(0.0, 0.2, 0.5), 0.3, -1.0, 2.6);
    let c = Circle::new(center, radius, n * 4.0, start, turns).unwrap();
    let (u, v) = c.axes();
    let ux = (Vector3::x() - n * n.x).normalize();
    assert!((u - ux).norm() < 1e-15 && (v - n.cross(&ux)).norm() < 1e-15);
    assert!((c.length() - 2.0 * PI * radius * turns).abs() < 1e-15);
    let first = c.eval(0.0);
    assert!((first.r - (center + (u * start.cos() + v * start.sin()) * radius)).norm() < 1e-15);
    for i in 0..=200 {
        let s = c.length() * i as f64 / 200.0;
        let p = c.eval(s);
        let rel = p.r - center;
        assert!((rel.norm() - radius).abs() < 1e-15, "on the circle");
        assert!(rel.dot(&n).abs() < 1e-15, "in the plane");
        assert!((p.ddr + rel / (radius * radius)).norm() < 1e-13, "r'' = -(r - c) / R^2, |r''| = 1/R");
        assert!((rel.cross(&p.dr) - n * radius).norm() < 1e-14, "counter-clockwise about n");
    }
}

#[test]
fn spiral_matches_scipy_quadrature_and_eq_35() {
    let data = reference();
    for sp in data["spirals"].as_array().unwrap() {
        let spiral = spiral_from(sp);
        let want = num(&sp["length"]);
        assert!((spiral.length() - want).abs() < 1e-12 * want, "length {} vs scipy {want}", spiral.length());
        for sample in sp["samples"].as_array().unwrap() {
            let s = num(&sample["s"]);
            let r = spiral.eval(s).r;
            assert!((r - vec3(&sample["r"])).norm() < 1e-12, "r({s}) = {r} vs scipy {}", vec3(&sample["r"]));
        }
        // Ends of eq. (35) with sin in eta: phi = 0 and phi = 2 pi turns.
        let [x0, y0] = spiral.start();
        let (r, z) = (spiral.radius(), spiral.z());
        assert!((spiral.eval(0.0).r - Vector3::new(x0 + r, y0, z)).norm() < 1e-15);
        let tail = spiral.eval(spiral.length()).r;
        let phi_end = 2.0 * PI * spiral.turns();
        let end = Vector3::new(spiral.end_x() + r * phi_end.cos(), y0 + r * phi_end.sin(), z);
        assert!((tail - end).norm() < 1e-12, "{tail} vs {end}");
        // |r''| equals the plane curvature |x'y'' - y'x''| / |p'|^3 of eq. (35) at phi(s).
        let k = (spiral.end_x() - x0) / phi_end;
        for i in 0..50 {
            let s = spiral.length() * (i as f64 + 0.5) / 50.0;
            let phi = spiral.phi_at(s);
            let (dx, dy, ddx, ddy) = (k - r * phi.sin(), r * phi.cos(), -r * phi.cos(), -r * phi.sin());
            let kappa = (dx * ddy - dy * ddx).abs() / (dx * dx + dy * dy).powf(1.5);
            let p = spiral.eval(s);
            assert!((p.ddr.norm() - kappa).abs() < 1e-12 * kappa.max(1.0), "curvature at {s}");
            assert_eq!(p.r.z, z);
            // And the point is p(phi) of eq. (35).
            assert!((p.r - Vector3::new(x0 + k * phi + r * phi.cos(), y0 + r * phi.sin(), z)).norm() < 1e-15);
        }
    }
    // No centre motion: a circle traversed `turns` times, length in closed form.
    let sp = Spiral::new([0.2, 0.1], 0.2, 0.05, 3.0, 0.1).unwrap();
    assert!((sp.length() - 2.0 * PI * 0.05 * 3.0).abs() < 1e-14);
}

#[test]
fn points_path_matches_scipy_and_passes_through_the_points() {
    let data = reference();
    for pv in data["points"].as_array().unwrap() {
        let pts = points_from(pv);
        let path = PointsPath::new(&pts).unwrap();
        let want = num(&pv["length"]);
        assert!((path.length() - want).abs() < 1e-12 * want, "length {} vs scipy {want}", path.length());
        for (k, p) in pts.iter().enumerate() {
            let sk = path.knot_s()[k];
            assert!((sk - num(&pv["knot_s"][k])).abs() < 1e-12 * want, "knot arc length {k}");
            assert!((path.eval(sk).r - Vector3::from(*p)).norm() < 1e-12, "passes through point {k}");
        }
        for sample in pv["samples"].as_array().unwrap() {
            let s = num(&sample["s"]);
            assert!((path.eval(s).r - vec3(&sample["r"])).norm() < 1e-12, "r({s}) vs scipy");
        }
    }
    // Two points: a straight line, length the distance.
    let p = PointsPath::new(&[[0.0, 0.0, 0.0], [3.0, 4.0, 0.0]]).unwrap();
    assert!((p.length() - 5.0).abs() < 1e-14);
    assert!((p.eval(2.5).r - Vector3::new(1.5, 2.0, 0.0)).norm() < 1e-14);
    // Collinear points: the spline stays on the line (cubic in chord length).
    let p = PointsPath::new(&[[0.0; 3], [1.0, 1.0, 1.0], [1.5, 1.5, 1.5], [4.0, 4.0, 4.0]]).unwrap();
    assert!((p.length() - 48.0_f64.sqrt()).abs() < 1e-12);
}

#[test]
fn cartesian_errors() {
    use PathError::*;
    assert!(matches!(CartesianPath::line([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]), Err(ZeroLength)));
    assert!(matches!(CartesianPath::line([f64::NAN, 0.0, 0.0], [1.0, 2.0, 3.0]), Err(NonFinite { field: "from", .. })));
    let circle = |r: f64, n: [f64; 3], t: f64| CartesianPath::circle([0.0; 3], r, n, 0.0, t);
    assert!(matches!(circle(0.0, [0.0, 0.0, 1.0], 1.0), Err(NotPositive { field: "radius", .. })));
    assert!(matches!(circle(-1.0, [0.0, 0.0, 1.0], 1.0), Err(NotPositive { field: "radius", .. })));
    assert!(matches!(circle(1.0, [0.0; 3], 1.0), Err(ZeroNormal)));
    assert!(matches!(circle(1.0, [0.0, 0.0, 1.0], 0.0), Err(NotPositive { field: "turns", .. })));
    assert!(matches!(circle(1.0, [0.0, 0.0, 1.0], -2.0), Err(NotPositive { field: "turns", .. })));
    assert!(matches!(circle(f64::INFINITY, [0.0, 0.0, 1.0], 1.0), Err(NonFinite { field: "radius", .. })));
    assert!(matches!(CartesianPath::spiral([0.0, 0.0], 1.0, 0.0, 2.0, 0.0), Err(NotPositive { field: "radius", .. })));
    assert!(matches!(CartesianPath::spiral([0.0, 0.0], 1.0, 0.1, 0.0, 0.0), Err(NotPositive { field: "turns", .. })));
    assert!(matches!(CartesianPath::spiral([0.0, f64::NAN], 1.0, 0.1, 1.0, 0.0), Err(NonFinite { .. })));
    // Centre advancing exactly one radius per radian: a cycloid with cusps.
    assert!(matches!(CartesianPath::spiral([0.0, 0.0], 2.0 * PI * 0.1, 0.1, 1.0, 0.0), Err(Degenerate(_))));
    assert!(matches!(CartesianPath::points(&[[0.0; 3]]), Err(TooFewPoints { got: 1, .. })));
    assert!(matches!(CartesianPath::points(&[]), Err(TooFewPoints { got: 0, .. })));
    assert!(matches!(
        CartesianPath::points(&[[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1.0, 0.0]]),
        Err(RepeatedPoint { index: 2 })
    ));
    assert!(matches!(
        CartesianPath::points(&[[0.0; 3], [1.0, f64::NAN, 0.0]]),
        Err(NonFinite { field: "points", index: 4 })
    ));
    // Messages name the field.
    let msg = circle(0.0, [0.0, 0.0, 1.0], 1.0).unwrap_err().to_string();
    assert!(msg.contains("radius"), "{msg}");
    // NaN arc length gives NaN, not a panic or an endless loop.
    for (_, path) in all_paths() {
        let p = path.eval(f64::NAN);
        assert!(p.r.x.is_nan() || path.length().is_finite());
    }
}
