//! Unusable and violated rows reach the reachability solver's error the same
//! way whichever row of a point they are in: the stage loop only notes them
//! and a row-by-row pass names the first, in row order.

use pathdyn_core::solve::reachability::solve;
use pathdyn_core::space::{ConstraintSet, Limit, RowTag};

/// A point mass on a grid of 20: `-1 <= u/2 <= 1` (row 0), `x <= 4`
/// (row 1), and a row in neither variable `-1 <= g <= 1` (row 2, g = 0.5).
fn set() -> ConstraintSet {
    let s: Vec<f64> = (0..20).map(|i| i as f64 / 19.0).collect();
    let mut cs = ConstraintSet::new(s);
    let inf = f64::INFINITY;
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Torque }, |_| (0.5, 0.0, 0.0, -1.0, 1.0));
    cs.push_row(RowTag { joint: Some(0), limit: Limit::Velocity }, |_| (0.0, 1.0, 0.0, -inf, 4.0));
    cs.push_row(RowTag { joint: None, limit: Limit::User("z".into()) }, |_| (0.0, 0.0, 0.5, -1.0, 1.0));
    cs
}

#[test]
fn the_clean_set_solves() {
    let sol = solve(&set(), 0.0, 0.0).unwrap();
    // Bang-bang with |u| <= 2 from rest to rest over s in [0, 1]: the peak
    // x = 1 at s = 1/2 stays under the speed limit x <= 4.
    let top = sol.profile.x.iter().cloned().fold(0.0, f64::max);
    assert!((top - 1.0).abs() < 0.06, "{top}");
}

#[test]
fn unusable_numbers_name_the_row_and_point() {
    for (p, k, field) in [(7, 1, "lo"), (3, 0, "alpha"), (12, 2, "gamma"), (18, 0, "hi")] {
        let mut cs = set();
        let o = p * cs.m() + k;
        match field {
            "lo" => cs.lo[o] = f64::NAN,
            "alpha" => cs.alpha[o] = f64::INFINITY,
            "gamma" => cs.gamma[o] = f64::NAN,
            _ => cs.hi[o] = f64::NAN,
        }
        let e = solve(&cs, 0.0, 0.0).unwrap_err();
        assert_eq!((e.limit.as_str(), e.index), ("constraint_set", p), "{e:?}");
        assert!(e.reason.contains(&format!("row {k} at point {p}")), "{}", e.reason);
    }
}

#[test]
fn a_violated_row_in_neither_variable_is_named() {
    let mut cs = set();
    let m = cs.m();
    cs.gamma[5 * m + 2] = 2.0;
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    assert_eq!((e.limit.as_str(), e.index, e.joint), ("z_max", 5, None), "{e:?}");
    assert!(e.reason.contains("does not depend on the motion"), "{}", e.reason);
    cs.gamma[5 * m + 2] = -2.0;
    assert_eq!(solve(&cs, 0.0, 0.0).unwrap_err().limit, "z_min");
}

#[test]
fn the_first_failing_row_of_a_point_is_the_one_named() {
    // Row 0 unusable, row 2 violated: the unusable row comes first.
    let mut cs = set();
    let m = cs.m();
    cs.beta[9 * m] = f64::NAN;
    cs.gamma[9 * m + 2] = 3.0;
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    assert_eq!((e.limit.as_str(), e.index), ("constraint_set", 9), "{e:?}");
    // A violated row before an unusable one: the violated row is named.
    let mut cs = set();
    cs.push_row(RowTag { joint: Some(1), limit: Limit::Acceleration }, |_| (0.5, 0.0, 0.0, -1.0, 1.0));
    let m = cs.m();
    cs.gamma[9 * m + 2] = 3.0;
    cs.lo[9 * m + 3] = f64::NAN;
    let e = solve(&cs, 0.0, 0.0).unwrap_err();
    assert_eq!((e.limit.as_str(), e.index), ("z_max", 9), "{e:?}");
}
