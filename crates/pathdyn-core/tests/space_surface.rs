//! Ruled-surface geometry (eqs. 17-22) against finite differences of the
//! parameterisation, and the mesh's discrete curvatures against the
//! (corrected) closed forms.

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag, Side};
use pathdyn_core::space::polygon::EdgeTag;
use pathdyn_core::space::surface::{
    angle_defects, fundamental_forms, gamma_derivatives, gamma_series, gauss_curvature, mean_curvature_normal,
    ruled_mesh,
};
use pathdyn_core::space::MobilitySpace;

const INF: f64 = f64::INFINITY;

/// Bbar(s) and its first two derivatives: a known smooth function.
fn bbar(s: f64) -> [f64; 3] {
    [0.5 * s.sin() + 0.3 * s, 0.5 * s.cos() + 0.3, -0.5 * s.sin()]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn scale(a: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// The conoid of Fig. 4 in (s, x, u): rulings through the axis x = 1, u = 0,
/// direction angle gamma = -atan(Bbar) from +x towards +u.
fn r(u: f64, v: f64) -> [f64; 3] {
    let g = -bbar(v)[0].atan();
    [v, 1.0 + u * g.cos(), u * g.sin()]
}

#[test]
fn fundamental_forms_match_finite_differences_of_r() {
    let h = 1e-4;
    let mut max_k: f64 = 0.0;
    for &(u, v) in &[(0.3, 0.2), (-1.2, 1.1), (2.0, 0.7), (0.0, 1.5), (-0.7, 2.4)] {
        let ru = scale(sub(r(u + h, v), r(u - h, v)), 0.5 / h);
        let rv = scale(sub(r(u, v + h), r(u, v - h)), 0.5 / h);
        let ruu = scale(sub(sub(r(u + h, v), scale(r(u, v), 2.0)), scale(r(u - h, v), -1.0)), 1.0 / (h * h));
        let rvv = scale(sub(sub(r(u, v + h), scale(r(u, v), 2.0)), scale(r(u, v - h), -1.0)), 1.0 / (h * h));
        let ruv =
            scale(sub(sub(r(u + h, v + h), r(u + h, v - h)), sub(r(u - h, v + h), r(u - h, v - h))), 0.25 / (h * h));
        let nn = cross(ru, rv);
        let n = scale(nn, 1.0 / dot(nn, nn).sqrt());
        let (e, f, g) = (dot(ru, ru), dot(ru, rv), dot(rv, rv));
        let (l, m, nf) = (dot(n, ruu), dot(n, ruv), dot(n, rvv));
        let b = bbar(v);
        let [_, g1, g2] = gamma_derivatives(b[0], b[1], b[2]);
        let ff = fundamental_forms(g1, g2, u);
        for (name, got, want) in
            [("E", ff.e, e), ("F", ff.f, f), ("G", ff.g, g), ("L", ff.l, l), ("M", ff.m, m), ("N", ff.n, nf)]
        {
            assert!((got - want).abs() < 1e-5, "{name} at ({u},{v}): formula {got} vs differences {want}");
        }
        // The normal is eq. (19)'s.
        let w = (1.0 + (u * g1).powi(2)).sqrt();
        let gam = -b[0].atan();
        let n19 = [u * g1 / w, gam.sin() / w, -gam.cos() / w];
        assert!(sub(n, n19).iter().all(|d| d.abs() < 1e-7));
        let k = (l * nf - m * m) / (e * g - f * f);
        assert!((ff.k_gauss - k).abs() < 1e-5);
        max_k = max_k.max(k.abs());
        // Principal curvatures solve k^2 - 2Hk + K = 0; the seed's k2 = 2H.
        for kk in ff.k {
            assert!((kk * kk - 2.0 * ff.h_mean * kk + ff.k_gauss).abs() < 1e-12);
        }
        assert!((ff.k2_paper - 2.0 * ff.h_mean).abs() < 1e-12);
    }
    // Eq. (21)'s K = 0 does not hold where gamma' != 0.
    assert!(max_k > 0.05, "{max_k}");
}

fn conoid_set(n: usize, s_end: f64) -> ConstraintSet {
    let s: Vec<f64> = (0..n).map(|i| s_end * i as f64 / (n - 1) as f64).collect();
    let mut cs = ConstraintSet::new(s.clone());
    // u + Bbar x <= Bbar: the line u = Bbar (1 - x) through (u, x) = (0, 1).
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |i| {
        let b = bbar(s[i])[0];
        (1.0, b, 0.0, -INF, b)
    });
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Torque }, |_| (1.0, 0.0, 0.0, -10.0, INF));
    cs.push_row(RowTag { joint: None, limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, -INF, 2.0));
    cs
}

#[test]
fn gamma_series_matches_the_analytic_derivatives() {
    let cs = conoid_set(201, 2.0);
    let g = gamma_series(&cs, 0);
    for (i, gi) in g.iter().enumerate() {
        let b = bbar(cs.s[i]);
        let want = gamma_derivatives(b[0], b[1], b[2]);
        let tol = if i == 0 || i == 200 { [1e-14, 1e-3, 2e-2] } else { [1e-14, 1e-4, 1e-4] };
        for c in 0..3 {
            assert!((gi[c] - want[c]).abs() < tol[c], "point {i} comp {c}: {} vs {}", gi[c], want[c]);
        }
    }
    // Row with alpha = 0: not defined (the seed leaves A = 0 out).
    assert!(gamma_series(&cs, 2).iter().all(|g| g[1].is_nan()));
}

/// Vertices of the mesh strictly inside the conoid strip (on a ruling of
/// row 0, off the polygon corners, away from the first and last polygon).
fn conoid_interior(space: &MobilitySpace, v: [f64; 3]) -> bool {
    let s_end = *space.s.last().unwrap();
    v[0] > 1e-9 && v[0] < s_end - 1e-9 && v[1] > 0.05 && v[1] < 1.95 && v[2] > -9.0
}

#[test]
fn mesh_curvature_of_a_conoid_matches_the_corrected_eqs_21() {
    let cs = conoid_set(101, 2.0);
    let space = MobilitySpace::build(&cs).unwrap();
    assert_eq!(space.polygons[0].edges.len(), 4);
    let mesh = ruled_mesh(&space, 99);
    let k_disc = gauss_curvature(&mesh);
    let h_disc = mean_curvature_normal(&mesh);
    let (mut checked, mut max_k) = (0, 0.0f64);
    let (mut worst_k, mut worst_h) = (0.0f64, 0.0f64);
    for (vi, v) in mesh.vertices.iter().enumerate() {
        if !conoid_interior(&space, *v) || v[2] < -9.0 {
            continue;
        }
        // Only vertices on the conoid (u = Bbar (1 - x)).
        let b = bbar(v[0]);
        if (v[2] - b[0] * (1.0 - v[1])).abs() > 1e-9 {
            continue;
        }
        let rho = (v[1] - 1.0) * (1.0 + b[0] * b[0]).sqrt();
        let [gam, g1, g2] = gamma_derivatives(b[0], b[1], b[2]);
        let ff = fundamental_forms(g1, g2, rho);
        let w = (1.0 + (rho * g1).powi(2)).sqrt();
        let n = [rho * g1 / w, gam.sin() / w, -gam.cos() / w];
        let kd = k_disc[vi].expect("interior vertex");
        let hd = dot(h_disc[vi].expect("interior vertex"), n);
        worst_k = worst_k.max((kd - ff.k_gauss).abs());
        worst_h = worst_h.max((hd - ff.h_mean).abs());
        max_k = max_k.max(ff.k_gauss.abs());
        checked += 1;
    }
    eprintln!("conoid: {checked} vertices, worst K error {worst_k:e}, worst H error {worst_h:e}, max K {max_k}");
    assert!(checked > 5000, "{checked}");
    assert!(max_k > 0.05);
    assert!(worst_k < 1e-3 * max_k, "Gauss: worst error {worst_k}, scale {max_k}");
    assert!(worst_h < 1e-3, "mean: worst error {worst_h}");
}

#[test]
fn parallel_rulings_have_exactly_zero_gauss_curvature() {
    // Bbar constant, offset moving: a general cylinder (developable). Every
    // quad between two rulings is planar, so the angle defect at each
    // interior ruling vertex vanishes up to rounding; the planes (u >= -10,
    // x = 0, x <= 2) have zero mean curvature too.
    let n = 61;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
    let mut cs = ConstraintSet::new(s.clone());
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |i| {
        (1.0, 0.7, 0.0, -INF, 1.0 + 0.3 * (3.0 * s[i]).sin())
    });
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Torque }, |_| (1.0, 0.0, 0.0, -10.0, INF));
    cs.push_row(RowTag { joint: None, limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, -INF, 2.0));
    let space = MobilitySpace::build(&cs).unwrap();
    let mesh = ruled_mesh(&space, 8);
    let defects = angle_defects(&mesh);
    let h = mean_curvature_normal(&mesh);
    let corner = |v: [f64; 3]| {
        let p = &space.polygons[(v[0] / 0.05).round() as usize];
        p.vertices.iter().any(|c| (c[0] - v[2]).abs() < 1e-12 && (c[1] - v[1]).abs() < 1e-12)
    };
    let mut checked = 0;
    for (vi, v) in mesh.vertices.iter().enumerate() {
        if let Some(d) = defects[vi] {
            if corner(*v) {
                continue;
            }
            assert!(d.abs() < 1e-12, "defect {d} at {v:?}");
            if v[2] <= -10.0 + 1e-12 || v[1] == 0.0 || v[1] == 2.0 {
                let hv = h[vi].unwrap();
                assert!(hv.iter().all(|c| c.abs() < 1e-9), "plane with H n = {hv:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
    // The conoid, by contrast, is not developable (eq. 21's K = 0 fails).
    let cs = conoid_set(41, 2.0);
    let space = MobilitySpace::build(&cs).unwrap();
    let mesh = ruled_mesh(&space, 8);
    let worst = angle_defects(&mesh).iter().flatten().fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(worst > 1e-5, "{worst}");
}

#[test]
fn mesh_is_closed_where_the_active_edges_change() {
    // A row that becomes active half-way: u <= c(s) - x, c falling from 5 to -1.
    let n = 41;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
    let mut cs = conoid_set(n, 2.0);
    cs.push_row(RowTag { joint: Some(2), limit: Limit::Torque }, |i| (1.0, 1.0, 0.0, -INF, 5.0 - 3.0 * s[i]));
    let space = MobilitySpace::build(&cs).unwrap();
    let counts: Vec<usize> = space.polygons.iter().map(|p| p.edges.len()).collect();
    assert!(counts.contains(&4) && counts.contains(&5), "{counts:?}");
    let mesh = ruled_mesh(&space, 3);
    assert_eq!(mesh.triangles.len(), mesh.tags.len());
    let defects = angle_defects(&mesh);
    for (vi, v) in mesh.vertices.iter().enumerate() {
        let inner = v[0] > 1e-9 && v[0] < 2.0 - 1e-9;
        assert_eq!(defects[vi].is_some(), inner, "vertex {v:?}: the tube must close around it");
    }
    // Every triangle's tag is an edge of one of its two polygons.
    for (t, tag) in mesh.triangles.iter().zip(&mesh.tags) {
        let i = (mesh.vertices[t[0] as usize][0] / 0.05).round() as usize;
        let near = [i.saturating_sub(1), i, (i + 1).min(n - 1)];
        assert!(near.iter().any(|&k| space.polygons[k].edges.contains(tag)), "{tag:?}");
    }
    assert!(mesh.tags.contains(&EdgeTag::Row { row: 3, side: Side::Upper }));
}
