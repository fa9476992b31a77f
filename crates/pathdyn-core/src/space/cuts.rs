//! The seed's own polygon evaluation (§3.2, eq. 16), kept as an independent
//! check of [`super::polygon`]: cut the plane at a level `x_m`, intersect the
//! strips one by one on that cut (widest strip first, as the seed orders them
//! by width), and keep the smallest interval between a point of an upper
//! bound and a point of a lower bound. Many cuts trace the polygon.
//!
//! This module allocates and is O(m^2) per cut set; it is for tests and
//! diagnostics, not for the solvers.

use super::constraints::Rows;

/// Slack of a cut: an interval narrower than zero by this much (relative to
/// `1 + |u|`) still counts as one point, as at a vertex where the exact cut
/// is a single point and rounding puts its ends 1e-16 apart the wrong way.
pub const CUT_REL: f64 = 1e-9;

/// The interval `[u_lo, u_hi]` of one cut at `x` (eq. 16), or `None` when no
/// u is admissible there (or `x < 0`). Infinite ends where nothing bounds u.
pub fn cut(rows: &Rows<'_>, x: f64) -> Option<(f64, f64)> {
    if x < 0.0 {
        return None;
    }
    // Each strip's interval on the cut, with its width |hi - lo| / |alpha|.
    let mut strips: Vec<(f64, f64, f64)> = Vec::with_capacity(rows.len());
    for k in 0..rows.len() {
        let (a, b, c, lo, hi) = (rows.alpha[k], rows.beta[k], rows.gamma[k], rows.lo[k], rows.hi[k]);
        let rest = b * x + c;
        if a == 0.0 {
            let slack = CUT_REL * (1.0 + rest.abs());
            if rest > hi + slack || rest < lo - slack {
                return None;
            }
            continue;
        }
        let (p, q) = ((lo - rest) / a, (hi - rest) / a);
        let (s_lo, s_hi) = if a > 0.0 { (p, q) } else { (q, p) };
        strips.push((s_hi - s_lo, s_lo, s_hi));
    }
    strips.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for &(_, s_lo, s_hi) in &strips {
        lo = lo.max(s_lo);
        hi = hi.min(s_hi);
    }
    let scale = 1.0 + lo.abs().min(1e300) + hi.abs().min(1e300);
    if lo > hi + CUT_REL * scale {
        return None;
    }
    if lo > hi {
        let m = 0.5 * (lo + hi);
        return Some((m, m));
    }
    Some((lo, hi))
}

/// All x where two boundary lines of the rows cross (and the heights of the
/// x-only bounds, and 0): the only heights where a polygon can have a vertex.
pub fn candidate_heights(rows: &Rows<'_>) -> Vec<f64> {
    // Lines a u + b x = r.
    let mut lines: Vec<(f64, f64, f64)> = vec![(0.0, 1.0, 0.0)];
    for k in 0..rows.len() {
        for bound in [rows.lo[k], rows.hi[k]] {
            if bound.is_finite() {
                lines.push((rows.alpha[k], rows.beta[k], bound - rows.gamma[k]));
            }
        }
    }
    let mut xs = vec![0.0];
    for (i, &(a1, b1, r1)) in lines.iter().enumerate() {
        if a1 == 0.0 && b1 != 0.0 {
            xs.push(r1 / b1);
        }
        for &(a2, b2, r2) in &lines[i + 1..] {
            let det = a1 * b2 - a2 * b1;
            // Lines parallel up to rounding cross nowhere that matters.
            if det.abs() > 1e-12 * ((a1 * b2).abs() + (a2 * b1).abs()) {
                xs.push((a1 * r2 - a2 * r1) / det);
            }
        }
    }
    xs.retain(|x| x.is_finite() && *x >= 0.0);
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * (1.0 + b.abs()));
    xs
}

/// The polygon reconstructed from cuts at every candidate height (§3.2):
/// counter-clockwise, from the lowest-x lowest-u vertex, points that lie on
/// a straight edge removed. `None` when every cut is empty. The rows must
/// bound u on both sides wherever x is admissible.
pub fn polygon_by_cuts(rows: &Rows<'_>) -> Option<Vec<[f64; 2]>> {
    let cuts: Vec<(f64, f64, f64)> =
        candidate_heights(rows).into_iter().filter_map(|x| cut(rows, x).map(|(lo, hi)| (x, lo, hi))).collect();
    if cuts.is_empty() {
        return None;
    }
    let mut v: Vec<[f64; 2]> = Vec::new();
    let (x0, lo0, hi0) = cuts[0];
    v.push([lo0, x0]);
    v.push([hi0, x0]);
    for &(x, _, hi) in &cuts[1..] {
        v.push([hi, x]);
    }
    for &(x, lo, _) in cuts.iter().rev() {
        v.push([lo, x]);
    }
    Some(simplify(v))
}

/// Remove repeated points and points within 1e-10 (relative) of the chord
/// between their neighbours (cyclic): cut points that fall on an edge.
pub fn simplify(mut v: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let close = |a: [f64; 2], b: [f64; 2]| {
        (a[0] - b[0]).abs() <= 1e-11 * (1.0 + a[0].abs()) && (a[1] - b[1]).abs() <= 1e-11 * (1.0 + a[1].abs())
    };
    loop {
        let n = v.len();
        if n <= 1 {
            return v;
        }
        let mut removed = false;
        for k in 0..n {
            let (p, c, q) = (v[(k + n - 1) % n], v[k], v[(k + 1) % n]);
            // Distance of c from the chord p-q, and c between p and q.
            let d = [q[0] - p[0], q[1] - p[1]];
            let e = [c[0] - p[0], c[1] - p[1]];
            let len = d[0].hypot(d[1]);
            let dist = (d[0] * e[1] - d[1] * e[0]).abs() / len;
            let t = (d[0] * e[0] + d[1] * e[1]) / (len * len);
            let flat =
                n > 2 && len > 0.0 && dist <= 1e-10 * (1.0 + c[0].abs() + c[1].abs()) && (0.0..=1.0).contains(&t);
            if close(p, c) || flat {
                v.remove(k);
                removed = true;
                break;
            }
        }
        if !removed {
            return v;
        }
    }
}
