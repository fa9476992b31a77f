//! Row builders against direct evaluation of the limits they encode, the
//! viscous approximation's safety and error bound, and the mobility space's
//! closed-form cases and error messages.

use pathdyn_core::space::constraints::{ConstraintSet, Limit, RowTag};
use pathdyn_core::space::polygon::PolygonBuilder;
use pathdyn_core::space::rows::{
    acceleration_rows, append_rows, tool_speed_row, torque_rows, user_row, velocity_rows, Friction,
};
use pathdyn_core::space::{MobilitySpace, SpaceError};
use pathdyn_core::JointSeries;

struct Rng(u64);
impl Rng {
    fn unif(&mut self, a: f64, b: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        a + (b - a) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn series(rng: &mut Rng, n_pts: usize, n: usize, lo: f64, hi: f64) -> JointSeries {
    JointSeries::from_flat(n, (0..n_pts * n).map(|_| rng.unif(lo, hi)).collect())
}

fn grid(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 * 0.1).collect()
}

#[test]
fn torque_rows_evaluate_the_projected_torque() {
    let mut rng = Rng(1);
    let (np, n) = (6, 3);
    let (a, b, c) =
        (series(&mut rng, np, n, -2.0, 2.0), series(&mut rng, np, n, -2.0, 2.0), series(&mut rng, np, n, -5.0, 5.0));
    let mut dqv = series(&mut rng, np, n, -1.0, 1.0);
    dqv.row_mut(2)[1] = 0.0; // joint 1 at rest at point 2
    let (tmin, tmax) = ([-3.0, -4.0, -5.0], [3.0, 6.0, 5.0]);
    let fs = [0.5, 0.7, 0.0];
    let fr = Friction { coulomb: &fs, viscous: &[0.0; 3], chords: 4, x_range: 1.0 };
    let mut cs = ConstraintSet::new(grid(np));
    torque_rows(&mut cs, &a, &b, &c, &tmin, &tmax, Some(&dqv), Some(&fr)).unwrap();
    assert_eq!(cs.m(), 3);
    assert_eq!(cs.tags[1], RowTag { joint: Some(1), limit: Limit::Torque });
    for i in 0..np {
        let r = cs.rows(i);
        for j in 0..n {
            let (sdd, x) = (rng.unif(-3.0, 3.0), rng.unif(0.0, 4.0));
            let qd = dqv.row(i)[j];
            let tau =
                a.row(i)[j] * sdd + b.row(i)[j] * x + c.row(i)[j] + fs[j] * qd.signum() * (qd != 0.0) as i32 as f64;
            assert!((r.value(j, 2.0 * sdd, x) - tau).abs() < 1e-12);
            let widen = if qd == 0.0 { fs[j] } else { 0.0 };
            assert_eq!((r.lo[j], r.hi[j]), (tmin[j] - widen, tmax[j] + widen));
        }
    }
    // Bad input is an error, not a panic.
    assert!(torque_rows(&mut cs, &a, &b, &c, &[1.0, 0.0, 0.0], &[0.0, 1.0, 1.0], None, None).is_err());
    assert!(torque_rows(&mut cs, &a, &b, &c, &tmin[..2], &tmax, None, None).is_err());
    assert!(torque_rows(&mut cs, &a, &b, &c, &tmin, &tmax, None, Some(&fr)).is_err());
}

#[test]
fn viscous_rows_are_a_safe_inner_approximation_within_the_stated_error() {
    let mut rng = Rng(7);
    let (np, n) = (40, 2);
    let (a, b, c) =
        (series(&mut rng, np, n, -2.0, 2.0), series(&mut rng, np, n, -2.0, 2.0), series(&mut rng, np, n, -1.0, 1.0));
    let dqv = series(&mut rng, np, n, -1.5, 1.5);
    let (tmin, tmax) = ([-4.0, -3.0], [4.0, 5.0]);
    let (fs, fd) = ([0.3, 0.0], [0.8, 1.5]);
    let (kc, xr) = (6, 4.0);
    let fr = Friction { coulomb: &fs, viscous: &fd, chords: kc, x_range: xr };
    let mut cs = ConstraintSet::new(grid(np));
    torque_rows(&mut cs, &a, &b, &c, &tmin, &tmax, Some(&dqv), Some(&fr)).unwrap();
    let per = 2 * (kc + 1);
    assert_eq!(cs.m(), n * per);
    let (mut admitted, mut tight_checked) = (0, 0);
    for i in 0..np {
        let r = cs.rows(i);
        for j in 0..n {
            let qd = dqv.row(i)[j];
            let w = fd[j] * qd;
            for _ in 0..400 {
                let (sdd, x) = (rng.unif(-4.0, 4.0), rng.unif(0.0, 2.0 * xr));
                let tau = a.row(i)[j] * sdd + b.row(i)[j] * x + c.row(i)[j] + fs[j] * qd.signum() + w * x.sqrt();
                let rows_ok = (j * per..(j + 1) * per).all(|k| {
                    let v = r.value(k, 2.0 * sdd, x);
                    v >= r.lo[k] - 1e-12 && v <= r.hi[k] + 1e-12
                });
                if rows_ok {
                    admitted += 1;
                    assert!(tau <= tmax[j] + 1e-9 && tau >= tmin[j] - 1e-9, "unsafe: tau {tau} at x {x}");
                }
                if x <= xr {
                    // Error bounds: chords on the side where w sqrt(x) must be
                    // bounded from below, the tangent on the other.
                    let (e_chord, e_tan) = (w.abs() * xr.sqrt() / (4.0 * kc as f64), w.abs() * xr.sqrt() / 4.0);
                    let (e_hi, e_lo) = if w > 0.0 { (e_tan, e_chord) } else { (e_chord, e_tan) };
                    if tau <= tmax[j] - e_hi - 1e-9 && tau >= tmin[j] + e_lo + 1e-9 {
                        assert!(rows_ok, "admissible with margin but cut off: x {x}, w {w}");
                        tight_checked += 1;
                    }
                }
            }
        }
    }
    assert!(admitted > 1000 && tight_checked > 1000, "{admitted} {tight_checked}");
}

#[test]
#[allow(clippy::needless_range_loop)]
fn speed_and_acceleration_rows() {
    let mut rng = Rng(3);
    let (np, n) = (5, 3);
    let dqv = series(&mut rng, np, n, -2.0, 2.0);
    let ddqv = series(&mut rng, np, n, -2.0, 2.0);
    let (vmin, vmax) = ([-1.0, -2.0, -0.5], [2.0, 1.0, 3.0]);
    let mut cs = ConstraintSet::new(grid(np));
    velocity_rows(&mut cs, &dqv, &vmin, &vmax).unwrap();
    acceleration_rows(&mut cs, &dqv, &ddqv, &[-5.0; 3], &[4.0; 3]).unwrap();
    let drn: Vec<f64> = (0..np).map(|_| rng.unif(0.1, 2.0)).collect();
    tool_speed_row(&mut cs, &drn, 0.7).unwrap();
    assert_eq!(cs.m(), 7);
    for i in 0..np {
        let r = cs.rows(i);
        for j in 0..n {
            let qd = dqv.row(i)[j];
            // At the row's limit x, the joint speed q' sd is vmax or vmin.
            let x_lim = r.hi[j] / r.beta[j];
            let speed = qd * x_lim.sqrt();
            let expect = if qd > 0.0 { vmax[j] } else { vmin[j] };
            assert!((speed - expect).abs() < 1e-12);
            assert_eq!(r.alpha[j], 0.0);
            let (sdd, x) = (rng.unif(-2.0, 2.0), rng.unif(0.0, 3.0));
            let qdd = qd * sdd + ddqv.row(i)[j] * x;
            assert!((r.value(3 + j, 2.0 * sdd, x) - qdd).abs() < 1e-12);
        }
        assert!((drn[i] * (r.hi[6] / r.beta[6]).sqrt() - 0.7).abs() < 1e-12);
    }
    assert_eq!(cs.tags[3].limit_name(pathdyn_core::space::Side::Lower), "acceleration_min");
    // Velocity and tool speed only: u is free (unbounded polygons) and the
    // MVC is eq. (14)'s closed form.
    let mut cs2 = ConstraintSet::new(grid(np));
    velocity_rows(&mut cs2, &dqv, &vmin, &vmax).unwrap();
    tool_speed_row(&mut cs2, &drn, 0.7).unwrap();
    let space = MobilitySpace::build(&cs2).unwrap();
    for i in 0..np {
        let mut xl = (0.7 / drn[i]).powi(2);
        for j in 0..n {
            let qd = dqv.row(i)[j];
            let v = if qd > 0.0 { vmax[j] } else { -vmin[j] };
            xl = xl.min((v / qd).powi(2));
        }
        assert!((space.x_max[i] - xl).abs() <= 1e-12 * xl);
        assert!(space.polygons[i].unbounded);
    }
    // The MVC alone (no polygons) is the same, and above it the u-interval
    // is empty and names the speed limit that is exceeded.
    let mut out = Vec::new();
    pathdyn_core::space::mobility::max_velocity_curve(&cs2, &mut PolygonBuilder::new(), &mut out).unwrap();
    assert_eq!(out, space.x_max);
    for i in 0..np {
        let iv = pathdyn_core::space::u_interval(&cs2.rows(i), 1.01 * space.x_max[i]);
        assert!(!iv.is_feasible());
        let Some(pathdyn_core::space::EdgeTag::Row { row, .. }) = iv.hi_by else { panic!("{iv:?}") };
        let r = cs2.rows(i);
        assert!((r.hi[row] / r.beta[row] - space.x_max[i]).abs() <= 1e-12 * space.x_max[i]);
        assert!(pathdyn_core::space::u_interval(&cs2.rows(i), 0.99 * space.x_max[i]).is_feasible());
    }
    assert!(velocity_rows(&mut cs2, &dqv, &[0.5, -1.0, -1.0], &vmax).is_err());
}

#[test]
fn append_rows_equals_push_row() {
    let mut rng = Rng(5);
    let np = 4;
    let vals: Vec<[f64; 5]> = (0..np * 3).map(|_| std::array::from_fn(|_| rng.unif(-1.0, 1.0))).collect();
    let tag = |k: usize| RowTag { joint: Some(k), limit: Limit::User(format!("r{k}")) };
    let mut one = ConstraintSet::new(grid(np));
    for k in 0..3 {
        one.push_row(tag(k), |i| {
            let v = vals[i * 3 + k];
            (v[0], v[1], v[2], v[3], v[4])
        });
    }
    let mut two = ConstraintSet::new(grid(np));
    append_rows(&mut two, vec![tag(0)], |i, out| out[0] = vals[i * 3]);
    append_rows(&mut two, vec![tag(1), tag(2)], |i, out| {
        out[0] = vals[i * 3 + 1];
        out[1] = vals[i * 3 + 2];
    });
    assert_eq!(one, two);
    let col = |k: usize, c: usize| -> Vec<f64> { (0..np).map(|i| vals[i * 3 + k][c]).collect() };
    let mut three = ConstraintSet::new(grid(np));
    for k in 0..3 {
        user_row(&mut three, &format!("r{k}"), Some(k), &col(k, 0), &col(k, 1), &col(k, 2), &col(k, 3), &col(k, 4))
            .unwrap();
    }
    assert_eq!(one, three);
}

#[test]
fn empty_space_names_s_index_and_limits() {
    // Joint 0 does not move along the path at point 2 (a = 0) and gravity
    // needs more than its torque limit: b x + c <= hi has no x >= 0.
    let np = 4;
    let a = JointSeries::from_flat(2, vec![1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0]);
    let b = JointSeries::from_flat(2, vec![0.5; 8]);
    let c = JointSeries::from_flat(2, vec![1.0, 0.0, 1.0, 0.0, 30.0, 0.0, 1.0, 0.0]);
    let mut cs = ConstraintSet::new(grid(np));
    torque_rows(&mut cs, &a, &b, &c, &[-25.0, -10.0], &[25.0, 10.0], None, None).unwrap();
    let err = MobilitySpace::build(&cs).unwrap_err();
    match &err {
        SpaceError::Empty { s, index, clash, .. } => {
            assert_eq!(*index, 2);
            assert!((s - 0.2).abs() < 1e-15);
            let names: Vec<String> = clash.iter().map(|c| c.to_string()).collect();
            assert!(names.contains(&"torque_max of joint 0".to_string()), "{names:?}");
            assert!(names.contains(&"x_min".to_string()), "{names:?}");
        }
        e => panic!("{e:?}"),
    }
    let msg = err.to_string();
    assert!(msg.contains("s = 0.2") && msg.contains("grid point 2") && msg.contains("torque_max of joint 0"), "{msg}");
    let mut out = Vec::new();
    assert!(pathdyn_core::space::mobility::max_velocity_curve(&cs, &mut PolygonBuilder::new(), &mut out).is_err());
}
