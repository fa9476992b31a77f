//! The ruled surfaces that bound the mobility space (§3.3, eqs. 17-22) and a
//! triangle mesh of them in `(s, x, u)` space.
//!
//! # The parameterisation (Fig. 4) and what eqs. (18)-(22) get right
//!
//! A bounding line of the polygon at s, row `alpha u + beta x + gamma = T`,
//! is `u = (T - gamma - beta x) / alpha`: in the `(x, u)` plane its direction
//! is `(1, -Bbar) / sqrt(1 + Bbar^2)` with `Bbar = beta / alpha` (eq. 15).
//! Write it as the angle `gamma` from the +x axis towards +u; then
//! `tan gamma = -Bbar`. The seed writes `tan gamma = Bbar` but its eqs. (18)
//! and (20), `gamma' = -Bbar' / (1 + Bbar^2)`, are the derivatives of
//! `gamma = -atan(Bbar)`: we use that (the two readings differ only in the
//! orientation of the u axis, i.e. the sign of N and H).
//!
//! With the ruling direction `e(v) = (0, cos gamma, sin gamma)` in
//! `(s, x, u)` coordinates, a ruled surface is `r(u, v) = c(v) + u e(v)`,
//! `v = s`, `u` the arc length along the line. Then `E = 1`,
//! `F = e . c'`, `G = |c' + u gamma' e_perp|^2`. Eq. (18) (`F = 0`,
//! `G = 1 + (u gamma')^2`) holds exactly when `c' = (1, 0, 0)`: the rulings
//! all meet one axis parallel to s (a right conoid, `c(v) = (v, x0, u0)`),
//! which is what the seed's Fig. 4 draws. The normal is then eq. (19)'s,
//! `n = (u gamma', sin gamma, -cos gamma) / sqrt(1 + (u gamma')^2)`, and
//!
//! - `L = n . r_uu = 0`, `N = n . r_vv = -u gamma'' / sqrt(1 + (u gamma')^2)`
//!   as eq. (20) says, but
//! - `M = n . r_uv = -gamma' / sqrt(1 + (u gamma')^2)`, **not 0** as eq. (20)
//!   prints, so
//! - `K = (LN - M^2) / (EG - F^2) = -gamma'^2 / (1 + (u gamma')^2)^2`,
//!   **not 0** as eq. (21) claims. `K = 0` (a developable surface) only where
//!   `gamma' = 0`, i.e. where the line keeps its direction. In general
//!   `det(c', e, e') = gamma'` for any base curve c, so every ruled surface
//!   of the mobility space is non-developable where Bbar changes with s.
//! - `H = (LG - 2FM + EN) / (2(EG - F^2)) = N / (2G)` is right (F = 0 kills
//!   the M term), and the principal curvatures are the roots of
//!   `k^2 - 2Hk + K = 0`, `k = H +- sqrt(H^2 - K)`; eq. (22)'s `k1 = 0`,
//!   `k2 = 2H` hold only where `gamma' = 0`.
//!
//! [`fundamental_forms`] returns the corrected values and the seed's
//! `k2 = 2H` beside them; tests check both against finite differences of
//! `r(u, v)` and against the discrete curvatures of the mesh.

use super::constraints::ConstraintSet;
use super::mobility::MobilitySpace;
use super::polygon::EdgeTag;

/// The first and second fundamental forms and curvatures of the conoid
/// `r(u, v) = (v, x0 + u cos gamma(v), u0 + u sin gamma(v))` at one `(u, v)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FundamentalForms {
    /// E = r_u . r_u (eq. 18): 1.
    pub e: f64,
    /// F = r_u . r_v (eq. 18): 0.
    pub f: f64,
    /// G = r_v . r_v = 1 + (u gamma')^2 (eq. 18).
    pub g: f64,
    /// L = n . r_uu = 0 (eq. 20).
    pub l: f64,
    /// M = n . r_uv = -gamma' / sqrt(1 + (u gamma')^2) (eq. 20 prints 0).
    pub m: f64,
    /// N = n . r_vv = -u gamma'' / sqrt(1 + (u gamma')^2) (eq. 20).
    pub n: f64,
    /// Gauss curvature (LN - M^2) / (EG - F^2) (eq. 21 claims 0).
    pub k_gauss: f64,
    /// Mean curvature N / (2G) (eq. 21).
    pub h_mean: f64,
    /// Principal curvatures H -+ sqrt(H^2 - K), smaller first.
    pub k: [f64; 2],
    /// The seed's eq. (22) `k2 = 2H = -u gamma'' / (1 + (u gamma')^2)^{3/2}`,
    /// a principal curvature only where gamma' = 0.
    pub k2_paper: f64,
}

/// Eqs. (18)-(22), corrected as described in the module docs, from
/// `gamma'`, `gamma''` and the arc length `u` along the ruling from the axis.
pub fn fundamental_forms(gamma1: f64, gamma2: f64, u: f64) -> FundamentalForms {
    let w = 1.0 + (u * gamma1).powi(2);
    let sw = w.sqrt();
    let (e, f, g) = (1.0, 0.0, w);
    let (l, m, n) = (0.0, -gamma1 / sw, -u * gamma2 / sw);
    let det = e * g - f * f;
    let k_gauss = (l * n - m * m) / det;
    let h_mean = (l * g - 2.0 * f * m + e * n) / (2.0 * det);
    let disc = (h_mean * h_mean - k_gauss).max(0.0).sqrt();
    FundamentalForms {
        e,
        f,
        g,
        l,
        m,
        n,
        k_gauss,
        h_mean,
        k: [h_mean - disc, h_mean + disc],
        k2_paper: -u * gamma2 / w.powf(1.5),
    }
}

/// `gamma = -atan(Bbar)` and its s-derivatives from Bbar and its derivatives
/// (eqs. 18 and 20): `gamma' = -Bbar'/(1+Bbar^2)`,
/// `gamma'' = -((1+Bbar^2) Bbar'' - 2 Bbar Bbar'^2) / (1+Bbar^2)^2`.
pub fn gamma_derivatives(bbar: f64, bbar1: f64, bbar2: f64) -> [f64; 3] {
    let w = 1.0 + bbar * bbar;
    [-bbar.atan(), -bbar1 / w, -(w * bbar2 - 2.0 * bbar * bbar1 * bbar1) / (w * w)]
}

/// `[gamma, gamma', gamma'']` of row `row` at every grid point, from
/// `Bbar = beta / alpha` on the grid: Bbar' and Bbar'' by the derivatives of
/// the quadratic through three neighbouring points (central inside, one-sided
/// at the ends; second order on an even grid, first order for Bbar'' at the
/// ends), then [`gamma_derivatives`]. Where `alpha = 0` at a point or a
/// neighbour, the values are NaN (the seed leaves A = 0 out, §3.3). Fewer
/// than 3 points: all NaN.
pub fn gamma_series(cs: &ConstraintSet, row: usize) -> Vec<[f64; 3]> {
    let n = cs.points();
    let m = cs.m();
    let bbar: Vec<f64> = (0..n)
        .map(|i| {
            let a = cs.alpha[i * m + row];
            if a == 0.0 {
                f64::NAN
            } else {
                cs.beta[i * m + row] / a
            }
        })
        .collect();
    if n < 3 || row >= m {
        return vec![[f64::NAN; 3]; n];
    }
    (0..n)
        .map(|i| {
            let c = i.clamp(1, n - 2);
            let (s0, s1, s2) = (cs.s[c - 1], cs.s[c], cs.s[c + 1]);
            let (f0, f1, f2) = (bbar[c - 1], bbar[c], bbar[c + 1]);
            let t = cs.s[i];
            // Lagrange quadratic derivatives at t.
            let d0 = (s0 - s1) * (s0 - s2);
            let d1 = (s1 - s0) * (s1 - s2);
            let d2 = (s2 - s0) * (s2 - s1);
            let fp =
                f0 * ((t - s1) + (t - s2)) / d0 + f1 * ((t - s0) + (t - s2)) / d1 + f2 * ((t - s0) + (t - s1)) / d2;
            let fpp = 2.0 * (f0 / d0 + f1 / d1 + f2 / d2);
            gamma_derivatives(bbar[i], fp, fpp)
        })
        .collect()
}

/// A triangle mesh of the bounding surfaces, vertices `[s, x, u]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RuledMesh {
    /// Vertex positions `[s, x, u]`.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles (vertex indices), oriented consistently.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: the polygon edge (row and side) whose surface it lies on.
    pub tags: Vec<EdgeTag>,
}

/// The mesh of the surfaces between consecutive polygons. Each polygon edge
/// is cut into `subdiv + 1` pieces (its rulings' interior points become
/// vertices); edges of the same row side in two consecutive polygons are
/// joined by a ladder of triangles (two per piece); where the set of active
/// edges changes, the unmatched chains are stitched by advancing along
/// whichever polygon gives the shorter new diagonal in the `(u, x)` plane
/// (the classic contour tiling), each such triangle tagged with the edge it
/// runs along. No end caps.
pub fn ruled_mesh(space: &MobilitySpace, subdiv: usize) -> RuledMesh {
    let mut mesh = RuledMesh::default();
    let per = subdiv + 1;
    // Ring of each polygon: (first vertex index, length, edge tags).
    let mut rings: Vec<(usize, usize)> = Vec::with_capacity(space.polygons.len());
    for (i, p) in space.polygons.iter().enumerate() {
        let start = mesh.vertices.len();
        let nv = p.vertices.len();
        let s = space.s[i];
        if nv <= 1 {
            for v in &p.vertices {
                mesh.vertices.push([s, v[1], v[0]]);
            }
        } else {
            for k in 0..nv {
                let (a, b) = (p.vertices[k], p.vertices[(k + 1) % nv]);
                for j in 0..per {
                    let t = j as f64 / per as f64;
                    mesh.vertices.push([s, a[1] + t * (b[1] - a[1]), a[0] + t * (b[0] - a[0])]);
                }
            }
        }
        rings.push((start, mesh.vertices.len() - start));
    }
    for i in 0..space.polygons.len().saturating_sub(1) {
        stitch(&mut mesh, space, i, rings[i], rings[i + 1], per);
    }
    mesh
}

fn stitch(mesh: &mut RuledMesh, space: &MobilitySpace, i: usize, ra: (usize, usize), rb: (usize, usize), per: usize) {
    let (pa, pb) = (&space.polygons[i], &space.polygons[i + 1]);
    let (na, nb) = (ra.1, rb.1);
    if na == 0 || nb == 0 {
        return;
    }
    let edge_of = |p: &super::polygon::Polygon, r: usize| -> EdgeTag {
        if p.edges.is_empty() {
            EdgeTag::Clip
        } else {
            p.edges[(r / per).min(p.edges.len() - 1)]
        }
    };
    let unique = |p: &super::polygon::Polygon, t: EdgeTag| p.edges.iter().filter(|&&e| e == t).count() == 1;
    // Matched edges (a-edge, b-edge), in a's order with b's cyclically increasing.
    let mut matches: Vec<(usize, usize)> = Vec::new();
    if pa.vertices.len() > 1 && pb.vertices.len() > 1 {
        for (ea, &t) in pa.edges.iter().enumerate() {
            if t == EdgeTag::Clip || !unique(pa, t) || !unique(pb, t) {
                continue;
            }
            if let Some(eb) = pb.edges.iter().position(|&e| e == t) {
                matches.push((ea, eb));
            }
        }
        if let Some(&(_, b0)) = matches.first() {
            let nbe = pb.edges.len();
            let mut last = None;
            matches.retain(|&(_, eb)| {
                let rot = (eb + nbe - b0) % nbe;
                if last.is_none_or(|l| rot > l) {
                    last = Some(rot);
                    true
                } else {
                    false
                }
            });
        }
    }
    let va = |r: usize| (ra.0 + r % na) as u32;
    let vb = |r: usize| (rb.0 + r % nb) as u32;
    let d2 = |x: u32, y: u32| {
        let (p, q) = (mesh.vertices[x as usize], mesh.vertices[y as usize]);
        (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
    };
    let mut tris: Vec<([u32; 3], EdgeTag)> = Vec::new();
    // Zipper from ring positions (a, b) over ka steps in a and kb in b.
    let zip = |tris: &mut Vec<([u32; 3], EdgeTag)>, mut a: usize, mut b: usize, mut ka: usize, mut kb: usize| {
        while ka > 0 || kb > 0 {
            let adv_a = kb == 0 || (ka > 0 && d2(va(a + 1), vb(b)) <= d2(va(a), vb(b + 1)));
            if adv_a {
                tris.push(([va(a), va(a + 1), vb(b)], edge_of(pa, a % na)));
                a += 1;
                ka -= 1;
            } else {
                tris.push(([va(a), vb(b + 1), vb(b)], edge_of(pb, b % nb)));
                b += 1;
                kb -= 1;
            }
        }
    };
    if matches.is_empty() {
        zip(&mut tris, 0, 0, na, nb);
    } else {
        let nm = matches.len();
        for k in 0..nm {
            let (ea, eb) = matches[k];
            let (a0, b0) = (ea * per, eb * per);
            let t = pa.edges[ea];
            for j in 0..per {
                tris.push(([va(a0 + j), vb(b0 + j + 1), vb(b0 + j)], t));
                tris.push(([va(a0 + j), va(a0 + j + 1), vb(b0 + j + 1)], t));
            }
            let (na_e, nb_e) = matches[(k + 1) % nm];
            let (a1, b1) = (a0 + per, b0 + per);
            let ka = (na_e * per + na - a1 % na) % na;
            let kb = (nb_e * per + nb - b1 % nb) % nb;
            zip(&mut tris, a1, b1, ka, kb);
        }
    }
    for (t, tag) in tris {
        if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
            mesh.triangles.push(t);
            mesh.tags.push(tag);
        }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn crossv(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Vertices whose triangle fan closes (every incident edge has two triangles).
fn interior(mesh: &RuledMesh) -> Vec<bool> {
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * mesh.triangles.len());
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    let mut inside = vec![true; mesh.vertices.len()];
    let mut used = vec![false; mesh.vertices.len()];
    let mut k = 0;
    while k < edges.len() {
        let mut j = k;
        while j < edges.len() && edges[j] == edges[k] {
            j += 1;
        }
        let (a, b) = edges[k];
        used[a as usize] = true;
        used[b as usize] = true;
        if j - k != 2 {
            inside[a as usize] = false;
            inside[b as usize] = false;
        }
        k = j;
    }
    inside.iter().zip(&used).map(|(&i, &u)| i && u).collect()
}

/// Angle defect `2 pi - sum of angles` at each interior vertex (`None` on
/// the boundary): the integral of the Gauss curvature over the vertex's
/// share of the surface.
pub fn angle_defects(mesh: &RuledMesh) -> Vec<Option<f64>> {
    let inside = interior(mesh);
    let mut sum = vec![0.0; mesh.vertices.len()];
    for t in &mesh.triangles {
        for k in 0..3 {
            let p = mesh.vertices[t[k] as usize];
            let a = sub(mesh.vertices[t[(k + 1) % 3] as usize], p);
            let b = sub(mesh.vertices[t[(k + 2) % 3] as usize], p);
            sum[t[k] as usize] += norm(crossv(a, b)).atan2(dot(a, b));
        }
    }
    sum.iter().zip(&inside).map(|(&s, &i)| i.then_some(2.0 * std::f64::consts::PI - s)).collect()
}

/// A third of the area of the triangles around each vertex.
pub fn vertex_areas(mesh: &RuledMesh) -> Vec<f64> {
    let mut area = vec![0.0; mesh.vertices.len()];
    for t in &mesh.triangles {
        let (p, q, r) = (mesh.vertices[t[0] as usize], mesh.vertices[t[1] as usize], mesh.vertices[t[2] as usize]);
        let a = 0.5 * norm(crossv(sub(q, p), sub(r, p)));
        for &v in t {
            area[v as usize] += a / 3.0;
        }
    }
    area
}

/// Discrete Gauss curvature: angle defect over the vertex area.
pub fn gauss_curvature(mesh: &RuledMesh) -> Vec<Option<f64>> {
    let area = vertex_areas(mesh);
    angle_defects(mesh).iter().zip(&area).map(|(d, &a)| d.map(|d| d / a)).collect()
}

/// Discrete mean curvature normal `H n = (Delta r) / 2` by the cotangent
/// Laplacian with barycentric vertex areas, at interior vertices. Its length
/// is |H|; its sign against a unit normal n gives H in that orientation.
pub fn mean_curvature_normal(mesh: &RuledMesh) -> Vec<Option<[f64; 3]>> {
    let inside = interior(mesh);
    let area = vertex_areas(mesh);
    let mut lap = vec![[0.0; 3]; mesh.vertices.len()];
    for t in &mesh.triangles {
        for k in 0..3 {
            let (i, j, l) = (t[k] as usize, t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize);
            let (a, b) = (sub(mesh.vertices[j], mesh.vertices[i]), sub(mesh.vertices[l], mesh.vertices[i]));
            let cot = dot(a, b) / norm(crossv(a, b));
            if !cot.is_finite() {
                continue;
            }
            let d = sub(mesh.vertices[l], mesh.vertices[j]);
            for c in 0..3 {
                lap[j][c] += cot * d[c];
                lap[l][c] -= cot * d[c];
            }
        }
    }
    (0..mesh.vertices.len())
        .map(|v| inside[v].then(|| std::array::from_fn(|c| lap[v][c] / (2.0 * area[v]) / 2.0)))
        .collect()
}
