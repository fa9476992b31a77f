//! Checks of the paper formulation (robot::paper) that need no RNEA: closed
//! forms written by hand, conservation of energy, finite differences.
// Body and joint indices are the mathematics here; keep them explicit.
#![allow(clippy::needless_range_loop)]

mod support;

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::paper::*;
use support::paper::{arms_with, random_arm};
use support::rng::SplitMix64 as Rng;

const G: f64 = 9.81;

fn arms(rng: &mut Rng) -> Vec<VerticalArm> {
    arms_with(rng, &[1, 2, 3, 4, 5], 3)
}

/// Central differences of eighth order (first derivative), step h.
fn d1<T, F>(f: F, h: f64) -> T
where
    F: Fn(f64) -> T,
    T: std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T> + std::ops::Add<Output = T>,
{
    let c = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    let mut acc = (f(h) - f(-h)) * (c[0] / h);
    for (k, ck) in c.iter().enumerate().skip(1) {
        let t = (k + 1) as f64 * h;
        acc = acc + (f(t) - f(-t)) * (ck / h);
    }
    acc
}

fn max_abs(v: &DVector<f64>) -> f64 {
    v.amax()
}

fn shifted(q: &[f64], dir: &[f64], t: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(a, b)| a + t * b).collect()
}

#[test]
fn convention_matches_the_problem_format() {
    // all zero: straight up; q1 = π/2 at q0 = 0: along +x; then q0 = π/2: along +y.
    let arm = VerticalArm::default();
    let up = paper_tip_position(&arm, &[0.0, 0.0, 0.0]).unwrap();
    assert!((up - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-15);
    let x = paper_tip_position(&arm, &[0.0, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
    assert!((x - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
    let y = paper_tip_position(&arm, &[std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 0.0]).unwrap();
    assert!((y - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    // elbow at 90°: link 2 points down from the tip of link 1 lying along +x
    let r = paper_com_positions(&arm, &[0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2]).unwrap();
    assert!((r[1] - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-15);
    assert!((r[2] - Vector3::new(0.5, 0.0, -0.25)).norm() < 1e-15);
    // body z axis along the link
    let a = paper_rotations(&arm, &[0.3, 0.7, -0.2]).unwrap();
    let r = paper_com_positions(&arm, &[0.3, 0.7, -0.2]).unwrap();
    let e1 = r[1] / 0.25;
    assert!((a[1].column(2) - e1).norm() < 1e-14);
    for ai in &a {
        assert!((ai * ai.transpose() - Matrix3::identity()).norm() < 1e-14);
        assert!((ai.determinant() - 1.0).abs() < 1e-14);
    }
}

#[test]
fn mass_matrix_symmetric_positive_definite() {
    let mut rng = Rng(1);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..20 {
            let q = rng.vec(n, -3.0, 3.0);
            let m = paper_mass_matrix(&arm, &q).unwrap();
            // symmetric before the symmetrisation too: Jᵀ M J computed by hand
            let j = paper_twist_jacobian(&arm, &q).unwrap();
            let mb = paper_body_mass_matrix(&arm, &q).unwrap();
            let raw = j.transpose() * mb * &j;
            assert!((&raw - raw.transpose()).amax() <= 1e-13 * raw.amax());
            assert!((&raw - &m).amax() <= 1e-13 * raw.amax());
            let eig = m.clone().symmetric_eigen();
            assert!(eig.eigenvalues.min() > 0.0, "not positive definite: {}", eig.eigenvalues);
            assert!(m.cholesky().is_some());
        }
    }
}

#[test]
fn kinetic_energy_from_twists_equals_quadratic_form() {
    let mut rng = Rng(2);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..20 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let m = paper_mass_matrix(&arm, &q).unwrap();
            let qdv = DVector::from_column_slice(&qd);
            let e_q = 0.5 * qdv.dot(&(&m * &qdv));
            let z = paper_twists(&arm, &q, &qd).unwrap();
            let a = paper_rotations(&arm, &q).unwrap();
            // ½ Σ (m v² + ωᵀ Θ ω), Θ from the body frame directly
            let mut e_z = 0.0;
            for b in 0..n {
                let v = z.fixed_rows::<3>(6 * b).into_owned();
                let w = z.fixed_rows::<3>(6 * b + 3).into_owned();
                let (mass, th) = if b == 0 {
                    let bi = arm.base_inertia;
                    (0.0, Matrix3::from_diagonal(&Vector3::new(bi / 2.0, bi / 2.0, bi)))
                } else {
                    let it = arm.links[b - 1].transverse_inertia();
                    (arm.links[b - 1].mass, Matrix3::from_diagonal(&Vector3::new(it, it, 0.0)))
                };
                let wb = a[b].transpose() * w; // body-frame angular velocity
                e_z += 0.5 * (mass * v.norm_squared() + wb.dot(&(th * wb)));
            }
            assert!((e_q - e_z).abs() <= 1e-12 * e_z.abs().max(1e-12), "{e_q} vs {e_z}");
        }
    }
}

#[test]
fn one_link_arm_closed_form() {
    // Base + one link: the centre of mass moves on a sphere of radius d,
    // |v|² = d² (q̇1² + q̇0² sin² q1); the link turns with ω = q̇0 ẑ + q̇1 ŷ',
    // of which the part across the link has |ω⊥|² = q̇1² + q̇0² sin² q1 (zero
    // axial inertia). So with K = m d² + Θ:
    //   E = ½ b q̇0² + ½ K (q̇1² + q̇0² sin² q1),  V = m g d cos q1,
    //   M = diag(b + K sin² q1, K),
    //   τ0 = M00 q̈0 + 2 K sin q1 cos q1 q̇0 q̇1,
    //   τ1 = K q̈1 - K sin q1 cos q1 q̇0² - m g d sin q1.
    let mut rng = Rng(3);
    for _ in 0..10 {
        let arm = random_arm(&mut rng, 1);
        let l = arm.links[0];
        let k = l.mass * l.com * l.com + l.transverse_inertia();
        let b = arm.base_inertia;
        for _ in 0..20 {
            let q = rng.vec(2, -3.0, 3.0);
            let qd = rng.vec(2, -2.0, 2.0);
            let qdd = rng.vec(2, -5.0, 5.0);
            let (s1, c1) = q[1].sin_cos();
            let m = paper_mass_matrix(&arm, &q).unwrap();
            let m_hand = DMatrix::from_row_slice(2, 2, &[b + k * s1 * s1, 0.0, 0.0, k]);
            assert!((&m - &m_hand).amax() <= 1e-13 * m_hand.amax());
            let qdv = DVector::from_column_slice(&qd);
            let e = 0.5 * qdv.dot(&(&m * &qdv));
            let e_hand = 0.5 * b * qd[0] * qd[0] + 0.5 * k * (qd[1] * qd[1] + qd[0] * qd[0] * s1 * s1);
            assert!((e - e_hand).abs() <= 1e-13 * e_hand);
            let tau = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            let t0 = (b + k * s1 * s1) * qdd[0] + 2.0 * k * s1 * c1 * qd[0] * qd[1];
            let t1 = k * qdd[1] - k * s1 * c1 * qd[0] * qd[0] - l.mass * G * l.com * s1;
            let scale = t0.abs().max(t1.abs()).max(1.0);
            assert!((tau[0] - t0).abs() <= 1e-12 * scale, "{} vs {t0}", tau[0]);
            assert!((tau[1] - t1).abs() <= 1e-12 * scale, "{} vs {t1}", tau[1]);
        }
    }
}

#[test]
fn planar_two_link_closed_form_with_base_fixed() {
    // q̇0 = q̈0 = 0: the two links move in a vertical plane. Angles from the
    // vertical, σ1 = q1, σ2 = q1 + q2; with I_i the transverse inertias:
    //   M11 = I1 + m1 d1² + I2 + m2 (l1² + d2² + 2 l1 d2 cos q2)
    //   M12 = I2 + m2 (d2² + l1 d2 cos q2),  M22 = I2 + m2 d2²
    //   h1 = -m2 l1 d2 sin q2 (2 q̇1 q̇2 + q̇2²),  h2 = m2 l1 d2 sin q2 q̇1²
    //   V = g (m1 d1 cos σ1 + m2 (l1 cos σ1 + d2 cos σ2))
    //   g1 = -g (m1 d1 sin σ1 + m2 (l1 sin σ1 + d2 sin σ2)),  g2 = -g m2 d2 sin σ2
    // and no torque about the vertical (all momenta along ŷ').
    let mut rng = Rng(4);
    let mut arms = vec![VerticalArm::default()];
    for _ in 0..10 {
        arms.push(random_arm(&mut rng, 2));
    }
    for arm in arms {
        let [a, b] = [arm.links[0], arm.links[1]];
        let (m1, d1, l1, i1) = (a.mass, a.com, a.length, a.transverse_inertia());
        let (m2, d2, i2) = (b.mass, b.com, b.transverse_inertia());
        for _ in 0..20 {
            let q = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
            let qd = [0.0, rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let qdd = [0.0, rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
            let (s2, c2) = q[2].sin_cos();
            let (ss1, ss2) = (q[1].sin(), (q[1] + q[2]).sin());
            let m11 = i1 + m1 * d1 * d1 + i2 + m2 * (l1 * l1 + d2 * d2 + 2.0 * l1 * d2 * c2);
            let m12 = i2 + m2 * (d2 * d2 + l1 * d2 * c2);
            let m22 = i2 + m2 * d2 * d2;
            let h1 = -m2 * l1 * d2 * s2 * (2.0 * qd[1] * qd[2] + qd[2] * qd[2]);
            let h2 = m2 * l1 * d2 * s2 * qd[1] * qd[1];
            let g1 = -G * (m1 * d1 * ss1 + m2 * (l1 * ss1 + d2 * ss2));
            let g2 = -G * m2 * d2 * ss2;
            let t1 = m11 * qdd[1] + m12 * qdd[2] + h1 + g1;
            let t2 = m12 * qdd[1] + m22 * qdd[2] + h2 + g2;
            let tau = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            let scale = t1.abs().max(t2.abs()).max(1.0);
            assert!(tau[0].abs() <= 1e-12 * scale, "tau0 = {}", tau[0]);
            assert!((tau[1] - t1).abs() <= 1e-12 * scale, "{} vs {t1}", tau[1]);
            assert!((tau[2] - t2).abs() <= 1e-12 * scale, "{} vs {t2}", tau[2]);
            let m = paper_mass_matrix(&arm, &q).unwrap();
            assert!((m[(1, 1)] - m11).abs() <= 1e-13 * m11);
            assert!((m[(1, 2)] - m12).abs() <= 1e-13 * m11);
            assert!((m[(2, 2)] - m22).abs() <= 1e-13 * m11);
        }
    }
}

#[test]
fn power_balance_along_a_random_motion() {
    // dE/dt = q̇ᵀ (τ - g) for E = ½ q̇ᵀ M_q q̇ along q(t) = q + v t + a t²/2 + j t³/6.
    let mut rng = Rng(5);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..5 {
            let (q0, v, a, jk) =
                (rng.vec(n, -3.0, 3.0), rng.vec(n, -2.0, 2.0), rng.vec(n, -3.0, 3.0), rng.vec(n, -3.0, 3.0));
            let state = |t: f64| {
                let q: Vec<f64> =
                    (0..n).map(|i| q0[i] + v[i] * t + a[i] * t * t / 2.0 + jk[i] * t * t * t / 6.0).collect();
                let qd: Vec<f64> = (0..n).map(|i| v[i] + a[i] * t + jk[i] * t * t / 2.0).collect();
                let qdd: Vec<f64> = (0..n).map(|i| a[i] + jk[i] * t).collect();
                (q, qd, qdd)
            };
            let energy = |t: f64| {
                let (q, qd, _) = state(t);
                let qd = DVector::from_column_slice(&qd);
                0.5 * qd.dot(&(paper_mass_matrix(&arm, &q).unwrap() * &qd))
            };
            let de = d1(energy, 1e-3);
            let (q, qd, qdd) = state(0.0);
            let tau = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            let g = paper_gravity(&arm, &q).unwrap();
            let power = DVector::from_column_slice(&qd).dot(&(tau - g));
            let scale = power.abs().max(energy(0.0)).max(1.0);
            assert!((de - power).abs() <= 1e-8 * scale, "dE/dt {de} vs power {power}");
        }
    }
}

#[test]
fn twists_and_velocity_products_against_finite_differences() {
    let mut rng = Rng(6);
    let h = 1e-3;
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..5 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let z = paper_twists(&arm, &q, &qd).unwrap();
            let zdd = paper_twist_velocity_product(&arm, &q, &qd).unwrap();
            let a0 = paper_rotations(&arm, &q).unwrap();
            for b in 0..n {
                // v_C = d/dt r_C(q + t q̇)
                let vfd = d1(|t| paper_com_positions(&arm, &shifted(&q, &qd, t)).unwrap()[b], h);
                let v = z.fixed_rows::<3>(6 * b).into_owned();
                assert!((v - vfd).norm() <= 1e-9 * (1.0 + v.norm()), "body {b}: v {v} vs {vfd}");
                // ω̃ = Ȧ Aᵀ
                let ad = d1(|t| paper_rotations(&arm, &shifted(&q, &qd, t)).unwrap()[b], h);
                let wt = ad * a0[b].transpose();
                let wfd = Vector3::new(wt[(2, 1)], wt[(0, 2)], wt[(1, 0)]);
                assert!((wt + wt.transpose()).norm() < 1e-8);
                let w = z.fixed_rows::<3>(6 * b + 3).into_owned();
                assert!((w - wfd).norm() <= 1e-9 * (1.0 + w.norm()), "body {b}: w {w} vs {wfd}");
            }
            // J̇ q̇ = d/dt [J(q + t q̇) q̇]  (q̈ = 0 along a straight line)
            let qdv = DVector::from_column_slice(&qd);
            let jd = d1(|t| paper_twist_jacobian(&arm, &shifted(&q, &qd, t)).unwrap() * &qdv, h);
            assert!((&zdd - &jd).amax() <= 1e-8 * (1.0 + zdd.amax()), "{zdd} vs {jd}");
            // Ṁ = d/dt M(q + t q̇), with Θ̇ = ω̃Θ - Θω̃
            let md = paper_body_mass_matrix_rate(&arm, &q, &qd).unwrap();
            let mdfd = d1(|t| paper_body_mass_matrix(&arm, &shifted(&q, &qd, t)).unwrap(), h);
            assert!((&md - &mdfd).amax() <= 1e-8 * (1.0 + md.amax()));
        }
    }
}

#[test]
fn velocity_products_equal_christoffel_form() {
    // h = Ṁ_q q̇ - ½ ∂(q̇ᵀ M_q q̇)/∂q, both derivatives by finite differences.
    let mut rng = Rng(7);
    let h = 1e-3;
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..5 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let qdv = DVector::from_column_slice(&qd);
            let mdot = d1(|t| paper_mass_matrix(&arm, &shifted(&q, &qd, t)).unwrap(), h);
            let mut grad = DVector::zeros(n);
            for k in 0..n {
                let mut ek = vec![0.0; n];
                ek[k] = 1.0;
                grad[k] = d1(
                    |t| {
                        let m = paper_mass_matrix(&arm, &shifted(&q, &ek, t)).unwrap();
                        qdv.dot(&(m * &qdv))
                    },
                    h,
                );
            }
            let expect = mdot * &qdv - grad * 0.5;
            let bias = paper_bias(&arm, &q, &qd).unwrap();
            assert!((&bias - &expect).amax() <= 1e-8 * (1.0 + max_abs(&bias)), "{bias} vs {expect}");
            // and the bias is quadratic in q̇
            let bias2 = paper_bias(&arm, &q, &qd.iter().map(|v| 2.0 * v).collect::<Vec<_>>()).unwrap();
            assert!((bias2 - &bias * 4.0).amax() <= 1e-12 * (1.0 + max_abs(&bias)));
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    // V = -Σ m_i gᵀ r_Ci = g Σ m_i z_Ci, g(q) = ∂V/∂q.
    let mut rng = Rng(8);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..5 {
            let q = rng.vec(n, -3.0, 3.0);
            let g = paper_gravity(&arm, &q).unwrap();
            for k in 0..n {
                let mut ek = vec![0.0; n];
                ek[k] = 1.0;
                let dv = d1(
                    |t| {
                        let r = paper_com_positions(&arm, &shifted(&q, &ek, t)).unwrap();
                        G * arm.links.iter().zip(&r[1..]).map(|(l, r)| l.mass * r.z).sum::<f64>()
                    },
                    1e-3,
                );
                assert!((g[k] - dv).abs() <= 1e-8 * (1.0 + g.amax()), "{} vs {dv}", g[k]);
            }
        }
    }
}

#[test]
fn drive_wrenches_project_to_joint_torques() {
    let mut rng = Rng(9);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        let q = rng.vec(n, -3.0, 3.0);
        let tau = rng.vec(n, -50.0, 50.0);
        let fa = paper_drive_wrenches(&arm, &q, &tau).unwrap();
        let j = paper_twist_jacobian(&arm, &q).unwrap();
        let back = j.transpose() * fa;
        assert!((back - DVector::from_column_slice(&tau)).amax() <= 1e-12 * 50.0);
    }
}

#[test]
fn tip_constraint_against_finite_differences() {
    let mut rng = Rng(10);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        for _ in 0..5 {
            let q = rng.vec(n, -3.0, 3.0);
            let qd = rng.vec(n, -2.0, 2.0);
            let zt = paper_tip_height(&arm, &q).unwrap();
            assert!((zt - paper_tip_position(&arm, &q).unwrap().z).abs() < 1e-14);
            let (w, what) = paper_tip_constraint(&arm, &q, &qd).unwrap();
            let vel = d1(|t| paper_tip_height(&arm, &shifted(&q, &qd, t)).unwrap(), 1e-3);
            assert!((w.dot(&DVector::from_column_slice(&qd)) - vel).abs() < 1e-9);
            // second derivative along q + t q̇ (q̈ = 0): the ŵ term
            let acc = d1(
                |t| {
                    let qs = shifted(&q, &qd, t);
                    let (ws, _) = paper_tip_constraint(&arm, &qs, &qd).unwrap();
                    ws.dot(&DVector::from_column_slice(&qd))
                },
                1e-3,
            );
            assert!((what - acc).abs() < 1e-8, "{what} vs {acc}");
        }
    }
}

#[test]
fn path_coefficients_reassemble_inverse_dynamics() {
    // τ = 2A s̈ + B ṡ² + C for q̇ = q' ṡ, q̈ = q' s̈ + q'' ṡ².
    let mut rng = Rng(11);
    for arm in arms(&mut rng) {
        let n = arm.links.len() + 1;
        let q = rng.vec(n, -3.0, 3.0);
        let dq = rng.vec(n, -1.0, 1.0);
        let ddq = rng.vec(n, -1.0, 1.0);
        let (a, b, c) = paper_path_coefficients(&arm, &q, &dq, &ddq).unwrap();
        for _ in 0..5 {
            let sd = rng.uniform(-2.0, 2.0);
            let sdd = rng.uniform(-3.0, 3.0);
            let qd: Vec<f64> = dq.iter().map(|v| v * sd).collect();
            let qdd: Vec<f64> = (0..n).map(|i| dq[i] * sdd + ddq[i] * sd * sd).collect();
            let tau = paper_inverse_dynamics(&arm, &q, &qd, &qdd).unwrap();
            let lin = &a * (2.0 * sdd) + &b * (sd * sd) + &c;
            assert!((&tau - &lin).amax() <= 1e-11 * (1.0 + tau.amax()));
        }
    }
}

#[test]
fn bad_input_gives_errors_not_panics() {
    let arm = VerticalArm::default();
    assert!(matches!(
        paper_mass_matrix(&arm, &[0.0, 0.0]),
        Err(PaperError::Dimension { what: "q", got: 2, expected: 3 })
    ));
    assert!(matches!(
        paper_inverse_dynamics(&arm, &[0.0; 3], &[0.0; 3], &[0.0; 4]),
        Err(PaperError::Dimension { what: "qdd", .. })
    ));
    assert!(matches!(paper_gravity(&arm, &[0.0, f64::NAN, 0.0]), Err(PaperError::NonFinite("q"))));
    // straight up: the tip height is stationary, the constraint degenerate
    assert!(matches!(paper_constraint_multiplier(&arm, &[0.0; 3], &[0.0; 3], &[0.0; 3]), Err(PaperError::Singular(_))));
}
