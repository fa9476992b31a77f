//! Comparing polygons given as vertex lists.

/// Agreement of two vertex coordinates: 1e-9 relative to 1 + |v|.
pub fn tol(v: f64) -> f64 {
    1e-9 * (1.0 + v.abs())
}

/// Compare two vertex lists up to a cyclic shift.
pub fn same_polygon(p: &[[f64; 2]], q: &[[f64; 2]]) -> Result<(), String> {
    if p.len() != q.len() {
        return Err(format!("{} vs {} vertices:\n{p:?}\n{q:?}", p.len(), q.len()));
    }
    if p.is_empty() {
        return Ok(());
    }
    let d = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs().max((a[1] - b[1]).abs());
    let shift = (0..q.len()).min_by(|&i, &j| d(p[0], q[i]).total_cmp(&d(p[0], q[j]))).unwrap();
    for k in 0..p.len() {
        let (a, b) = (p[k], q[(k + shift) % q.len()]);
        if (a[0] - b[0]).abs() > tol(a[0]) || (a[1] - b[1]).abs() > tol(a[1]) {
            return Err(format!("vertex {k}: {a:?} vs {b:?}\n{p:?}\n{q:?}"));
        }
    }
    Ok(())
}
