//! Checking a given motion against the mobility space (§5.1): does it stay
//! inside, where and by how much does it leave.

use super::Profile;
use crate::space::{ConstraintSet, Side};

/// Tolerances of the check.
pub mod tol {
    /// A row counts as violated when it exceeds its bound by more than this
    /// fraction of max(1, |bound|): rounding in the coefficients must not
    /// flag a motion that rides exactly on a limit (as a time-optimal one
    /// does), while any physical excess (> 1e-9 relative) is reported.
    pub const CHECK_REL: f64 = 1e-9;
}

/// One stretch of grid points where a row is violated.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// s of the first grid point of the stretch.
    pub s: f64,
    /// Its grid index.
    pub index: usize,
    /// The row.
    pub row: usize,
    /// The bound crossed.
    pub side: Side,
    /// The largest excess over the bound within the stretch, in the row's
    /// units (N m for a torque, rad/s^2 for an acceleration, (rad/s)^2 for a
    /// speed row, which bounds the square).
    pub excess: f64,
}

/// The result of a check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// True when no row is violated anywhere.
    pub feasible: bool,
    /// The stretches, ordered by s, then row.
    pub violations: Vec<Violation>,
}

/// Interpolate a profile given as sd at points `s_prof` (linear in s) onto a
/// grid; outside the profile's range the end values hold. Returns x = sd^2.
pub fn resample_speed(s_prof: &[f64], sd_prof: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.len());
    let mut k = 0;
    for &s in grid {
        let sd = if s_prof.is_empty() {
            0.0
        } else if s <= s_prof[0] {
            sd_prof[0]
        } else if s >= s_prof[s_prof.len() - 1] {
            sd_prof[sd_prof.len() - 1]
        } else {
            while k + 1 < s_prof.len() && s_prof[k + 1] < s {
                k += 1;
            }
            let w = (s - s_prof[k]) / (s_prof[k + 1] - s_prof[k]);
            sd_prof[k] + w * (sd_prof[k + 1] - sd_prof[k])
        };
        out.push(sd * sd);
    }
    out
}

/// Check a profile on the constraint set's grid: the rows of point i at
/// `(u_i, x_i)`, the last point's at `(u_{N-2}, x_{N-1})`.
pub fn check(cs: &ConstraintSet, profile: &Profile) -> CheckReport {
    let points = cs.points();
    let m = cs.m();
    let u = profile.u();
    // For every row, the stretch currently open (start index, side, excess).
    let mut open: Vec<Option<(usize, Side, f64)>> = vec![None; m];
    let mut violations = Vec::new();
    let close = |k: usize, st: (usize, Side, f64), v: &mut Vec<Violation>| {
        v.push(Violation { s: cs.s[st.0], index: st.0, row: k, side: st.1, excess: st.2 });
    };
    for i in 0..points {
        let ui = if points < 2 { 0.0 } else { u[i.min(points - 2)] };
        let x = profile.x[i];
        let rows = cs.rows(i);
        for k in 0..m {
            let v = rows.value(k, ui, x);
            let over_hi = v - rows.hi[k];
            let under_lo = rows.lo[k] - v;
            let hit = if over_hi > tol::CHECK_REL * rows.hi[k].abs().max(1.0) {
                Some((Side::Upper, over_hi))
            } else if under_lo > tol::CHECK_REL * rows.lo[k].abs().max(1.0) {
                Some((Side::Lower, under_lo))
            } else {
                None
            };
            match (hit, open[k]) {
                (Some((side, e)), Some((start, open_side, worst))) if side == open_side => {
                    open[k] = Some((start, side, worst.max(e)));
                }
                (Some((side, e)), prev) => {
                    if let Some(st) = prev {
                        close(k, st, &mut violations);
                    }
                    open[k] = Some((i, side, e));
                }
                (None, Some(st)) => {
                    close(k, st, &mut violations);
                    open[k] = None;
                }
                (None, None) => {}
            }
        }
    }
    for (k, st) in open.iter().enumerate() {
        if let Some(st) = st {
            close(k, *st, &mut violations);
        }
    }
    violations.sort_by(|a, b| a.index.cmp(&b.index).then(a.row.cmp(&b.row)));
    CheckReport { feasible: violations.is_empty(), violations }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{Limit, RowTag};

    #[test]
    fn a_stretch_over_a_bound_is_reported_once_with_its_worst_excess() {
        // One row: x <= 1 (a speed limit). Profile x = 0, 2, 3, 0.5, 0, 4.
        let mut cs = ConstraintSet::new((0..6).map(f64::from).collect());
        cs.push_row(RowTag { joint: Some(1), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, f64::NEG_INFINITY, 1.0));
        let p = Profile { s: cs.s.clone(), x: vec![0.0, 2.0, 3.0, 0.5, 0.0, 4.0] };
        let r = check(&cs, &p);
        assert!(!r.feasible);
        assert_eq!(r.violations.len(), 2);
        assert_eq!((r.violations[0].index, r.violations[0].excess), (1, 2.0));
        assert_eq!((r.violations[1].index, r.violations[1].excess), (5, 3.0));
    }

    #[test]
    fn the_last_point_is_checked_with_the_last_interval_slope() {
        // Row u <= 1. x rises by 2 over the last interval: u = 2 there, so
        // points N-2 and N-1 both violate, one stretch from N-2.
        let mut cs = ConstraintSet::new(vec![0.0, 1.0, 2.0]);
        cs.push_row(RowTag { joint: None, limit: Limit::Acceleration }, |_| (1.0, 0.0, 0.0, f64::NEG_INFINITY, 1.0));
        let p = Profile { s: cs.s.clone(), x: vec![0.0, 0.5, 2.5] };
        let r = check(&cs, &p);
        assert_eq!(r.violations.len(), 1);
        assert_eq!(r.violations[0].index, 1);
        assert!((r.violations[0].excess - 1.0).abs() < 1e-15);
    }

    #[test]
    fn resampling_is_linear_in_s_and_holds_the_ends() {
        let x = resample_speed(&[0.0, 1.0], &[1.0, 3.0], &[-1.0, 0.0, 0.5, 1.0, 2.0]);
        assert_eq!(x, vec![1.0, 1.0, 4.0, 9.0, 9.0]);
    }
}
