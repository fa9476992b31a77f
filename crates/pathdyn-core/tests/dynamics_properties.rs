//! Properties of RNEA, CRBA, FD and the path coefficients over hundreds of
//! random states of the vertical arms (1, 2, 3, 5 links) and of random chains
//! (random origins, axes, inertias, some prismatic joints). Each test checks
//! one algorithm against another or against a physical law.

mod support;

use nalgebra::Matrix6xX;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Translation3, UnitQuaternion};
use pathdyn_core::robot::dynamics::*;
use pathdyn_core::robot::kinematics::{tip_jacobian, tip_pose};
use pathdyn_core::robot::Chain;
use support::dynamics::*;

/// Random states per chain.
const STATES: usize = 25;
/// Agreement of two exact algorithms (rounding only), relative to the size
/// of the compared numbers.
const EXACT: f64 = 1e-9;
/// Agreement with a central finite difference (step `H`): truncation
/// ~ H^2 * third derivative plus rounding ~ 1e-16 / H.
const FD_TOL: f64 = 1e-6;
const H: f64 = 1e-5;

fn chains() -> Vec<(String, Chain)> {
    test_chains(&mut Rng::new(7), 4)
}

fn id(chain: &Chain, ws: &mut Workspace, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let mut tau = vec![0.0; chain.dof()];
    rnea(chain, ws, q, qd, qdd, &mut tau);
    tau
}

fn grav(chain: &Chain, ws: &mut Workspace, q: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; chain.dof()];
    gravity_torques(chain, ws, q, &mut g);
    g
}

fn mass(chain: &Chain, ws: &mut Workspace, q: &[f64]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(0, 0);
    crba(chain, ws, q, &mut m);
    m
}

fn axpy(q: &[f64], h: f64, d: &[f64]) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

#[test]
fn mass_matrix_is_spd_and_matches_rnea() {
    let mut rng = Rng::new(11);
    let mut count = 0;
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let zero = vec![0.0; n];
        for _ in 0..STATES {
            let (q, _, qdd) = random_state(&mut rng, &chain);
            let m = mass(&chain, &mut ws, &q);
            assert_eq!(m.shape(), (n, n));
            assert!((&m - m.transpose()).amax() <= EXACT * m.amax(), "{name}: M not symmetric");
            let eig = m.clone().symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "{name}: M not positive definite, eigenvalues {eig}");
            // M qdd = ID(q, 0, qdd) - g(q)
            let lhs = &m * DVector::from_column_slice(&qdd);
            let g = grav(&chain, &mut ws, &q);
            let tau = id(&chain, &mut ws, &q, &zero, &qdd);
            let rhs: Vec<f64> = tau.iter().zip(&g).map(|(t, g)| t - g).collect();
            let scale = 1.0 + max_abs(&rhs);
            assert!(max_diff(lhs.as_slice(), &rhs) < EXACT * scale, "{name}: M qdd {lhs} vs {rhs:?}");
            // g(q) = ID(q, 0, 0)
            let g2 = id(&chain, &mut ws, &q, &zero, &zero);
            assert!(max_diff(&g, &g2) < EXACT * (1.0 + max_abs(&g)), "{name}: g");
            count += 1;
        }
    }
    assert!(count >= 500);
}

/// The mass matrix from body Jacobians, `M = Σ_k m_k Jv_kᵀ Jv_k + Jw_kᵀ R_k Ic_k R_kᵀ Jw_k`,
/// with `J_k` the Jacobian of body k's centre of mass from the kinematics
/// module (a sub-chain ending at body k, tip at its centre of mass); and the
/// gravity vector as the gradient of the potential `V = -Σ m_k gravity · c_k`.
#[test]
fn mass_matrix_and_gravity_match_energy_from_kinematics() {
    let mut rng = Rng::new(12);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let subs: Vec<Chain> = (0..n)
            .map(|k| {
                let mut s = chain.clone();
                s.joints.truncate(k + 1);
                s.bodies.truncate(k + 1);
                s.tip = Isometry3::from_parts(Translation3::from(chain.bodies[k].com), UnitQuaternion::identity());
                s
            })
            .collect();
        let potential = |q: &[f64]| -> f64 {
            subs.iter()
                .enumerate()
                .map(|(k, s)| -chain.bodies[k].mass * chain.gravity.dot(&tip_pose(s, &q[..k + 1]).translation.vector))
                .sum()
        };
        for _ in 0..STATES / 5 {
            let (q, _, _) = random_state(&mut rng, &chain);
            let mut m_ref = DMatrix::<f64>::zeros(n, n);
            let mut jk = Matrix6xX::zeros(0);
            for (k, s) in subs.iter().enumerate() {
                tip_jacobian(s, &q[..k + 1], &mut jk);
                let mut jfull = DMatrix::<f64>::zeros(6, n);
                jfull.view_mut((0, 0), (6, k + 1)).copy_from(&jk);
                let r = *tip_pose(s, &q[..k + 1]).rotation.to_rotation_matrix().matrix();
                let b = &chain.bodies[k];
                let iw: Matrix3<f64> = r * b.inertia_com * r.transpose();
                let jv = jfull.rows(0, 3);
                let jw = jfull.rows(3, 3);
                m_ref += jv.transpose() * jv * b.mass + jw.transpose() * iw * jw;
            }
            let m = mass(&chain, &mut ws, &q);
            assert!((&m - &m_ref).amax() < EXACT * (1.0 + m_ref.amax()), "{name}: M {m} vs {m_ref}");
            let g = grav(&chain, &mut ws, &q);
            for i in 0..n {
                let mut e = vec![0.0; n];
                e[i] = 1.0;
                let dv = (potential(&axpy(&q, H, &e)) - potential(&axpy(&q, -H, &e))) / (2.0 * H);
                assert!((dv - g[i]).abs() < FD_TOL * (1.0 + g[i].abs()), "{name}: g[{i}] = {} vs dV/dq {dv}", g[i]);
            }
        }
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let mut rng = Rng::new(13);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let mut qdd2 = vec![0.0; n];
        for _ in 0..STATES {
            let (q, qd, qdd) = random_state(&mut rng, &chain);
            let tau = id(&chain, &mut ws, &q, &qd, &qdd);
            forward_dynamics(&chain, &mut ws, &q, &qd, &tau, &mut qdd2);
            // Error amplified by the condition number of M.
            let m = mass(&chain, &mut ws, &q);
            let eig = m.symmetric_eigenvalues();
            let cond = eig.max() / eig.min();
            assert!(
                max_diff(&qdd, &qdd2) < EXACT * cond.max(1.0) * (1.0 + max_abs(&qdd)),
                "{name}: qdd {qdd:?} vs FD {qdd2:?} (cond {cond})"
            );
        }
    }
}

/// `qdᵀ (Ṁ - 2C) qd = 0`, i.e. `qdᵀ Ṁ qd = 2 qdᵀ (C qd)`, with
/// `Ṁ = (M(q + h qd) - M(q - h qd)) / 2h` and `C qd` from `coriolis_torques`.
#[test]
fn skew_symmetry_of_mdot_minus_2c() {
    let mut rng = Rng::new(14);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let mut cq = vec![0.0; n];
        for _ in 0..STATES {
            let (q, qd, _) = random_state(&mut rng, &chain);
            let mdot =
                (mass(&chain, &mut ws, &axpy(&q, H, &qd)) - mass(&chain, &mut ws, &axpy(&q, -H, &qd))) / (2.0 * H);
            let v = DVector::from_column_slice(&qd);
            let lhs = (v.transpose() * &mdot * &v)[(0, 0)];
            coriolis_torques(&chain, &mut ws, &q, &qd, &mut cq);
            let rhs = 2.0 * v.dot(&DVector::from_column_slice(&cq));
            assert!((lhs - rhs).abs() < FD_TOL * (1.0 + rhs.abs() + lhs.abs()), "{name}: {lhs} vs {rhs}");
            // and C qd = ID(q, qd, 0) - g(q)
            let tau = id(&chain, &mut ws, &q, &qd, &vec![0.0; n]);
            let g = grav(&chain, &mut ws, &q);
            let expect: Vec<f64> = tau.iter().zip(&g).map(|(t, g)| t - g).collect();
            assert!(max_diff(&cq, &expect) < EXACT * (1.0 + max_abs(&expect)), "{name}: C qd");
        }
    }
}

/// Power balance: along `q(t) = q + qd t + qdd t²/2`,
/// `dE_kin/dt = qdᵀ (tau - g)` at `t = 0`, with `E = qdᵀ M qd / 2` and the
/// derivative by central differences.
#[test]
fn power_balance_along_random_motions() {
    let mut rng = Rng::new(15);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        for _ in 0..STATES {
            let (q, qd, qdd) = random_state(&mut rng, &chain);
            let mut energy = |t: f64| {
                let qt: Vec<f64> = (0..n).map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t).collect();
                let vt = DVector::from_iterator(n, (0..n).map(|i| qd[i] + qdd[i] * t));
                0.5 * (vt.transpose() * mass(&chain, &mut ws, &qt) * &vt)[(0, 0)]
            };
            let de = (energy(H) - energy(-H)) / (2.0 * H);
            let tau = id(&chain, &mut ws, &q, &qd, &qdd);
            let g = grav(&chain, &mut ws, &q);
            let power: f64 = (0..n).map(|i| qd[i] * (tau[i] - g[i])).sum();
            assert!((de - power).abs() < FD_TOL * (1.0 + power.abs()), "{name}: dE/dt {de} vs power {power}");
        }
    }
}

/// The fused projection equals three separate RNEA calls, and
/// `a = M q'`, `b = M q'' + C(q, q') q'`.
#[test]
fn path_coefficients_equal_separate_rnea_calls() {
    let mut rng = Rng::new(16);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut cq = vec![0.0; n];
        let zero = vec![0.0; n];
        for _ in 0..STATES {
            let (q, dq, ddq) = random_state(&mut rng, &chain);
            path_coefficients(&chain, &mut ws, &q, &dq, &ddq, &mut a, &mut b, &mut c);
            let g = id(&chain, &mut ws, &q, &zero, &zero);
            let ta = id(&chain, &mut ws, &q, &zero, &dq);
            let tb = id(&chain, &mut ws, &q, &dq, &ddq);
            let ea: Vec<f64> = (0..n).map(|i| ta[i] - g[i]).collect();
            let eb: Vec<f64> = (0..n).map(|i| tb[i] - g[i]).collect();
            let s = 1.0 + max_abs(&ea) + max_abs(&eb) + max_abs(&g);
            assert!(max_diff(&a, &ea) < EXACT * s, "{name}: a {a:?} vs {ea:?}");
            assert!(max_diff(&b, &eb) < EXACT * s, "{name}: b {b:?} vs {eb:?}");
            assert!(max_diff(&c, &g) < EXACT * s, "{name}: c {c:?} vs {g:?}");
            let m = mass(&chain, &mut ws, &q);
            coriolis_torques(&chain, &mut ws, &q, &dq, &mut cq);
            let ma = &m * DVector::from_column_slice(&dq);
            let mb = &m * DVector::from_column_slice(&ddq) + DVector::from_column_slice(&cq);
            assert!(max_diff(&a, ma.as_slice()) < EXACT * s, "{name}: a vs M q'");
            assert!(max_diff(&b, mb.as_slice()) < EXACT * s, "{name}: b vs M q'' + C q'");
            // tau = a sdd + b sd^2 + c equals ID along q(s(t)) with
            // qd = q' sd, qdd = q' sdd + q'' sd^2.
            let (sd, sdd) = (rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0));
            let qd: Vec<f64> = dq.iter().map(|x| x * sd).collect();
            let qdd: Vec<f64> = (0..n).map(|i| dq[i] * sdd + ddq[i] * sd * sd).collect();
            let tau = id(&chain, &mut ws, &q, &qd, &qdd);
            let proj: Vec<f64> = (0..n).map(|i| a[i] * sdd + b[i] * sd * sd + c[i]).collect();
            assert!(max_diff(&tau, &proj) < EXACT * (s + max_abs(&tau)) * 10.0, "{name}: projection");
        }
    }
}

/// A workspace reused with a changed chain (same size) refreshes its cache;
/// one built for another size resizes.
#[test]
fn workspace_follows_chain_changes() {
    let mut rng = Rng::new(17);
    let c1 = random_chain(&mut rng, 5, 0.3);
    let mut c2 = c1.clone();
    c2.joints[2].origin = Isometry3::from_parts(Translation3::new(0.1, 0.2, 0.3), rng.rotation());
    c2.bodies[3].mass *= 2.0;
    c2.joints[4].kind = match c2.joints[4].kind {
        pathdyn_core::robot::JointKind::Revolute => pathdyn_core::robot::JointKind::Prismatic,
        pathdyn_core::robot::JointKind::Prismatic => pathdyn_core::robot::JointKind::Revolute,
    };
    let (q, qd, qdd) = random_state(&mut rng, &c1);
    let mut ws = Workspace::new(&c1);
    let t1 = id(&c1, &mut ws, &q, &qd, &qdd);
    let t2 = id(&c2, &mut ws, &q, &qd, &qdd);
    let t2_fresh = id(&c2, &mut Workspace::new(&c2), &q, &qd, &qdd);
    assert!(max_diff(&t1, &t2) > 1e-3, "the change matters");
    assert_eq!(t2, t2_fresh);
    let c3 = random_chain(&mut rng, 3, 0.3);
    let (q3, qd3, qdd3) = random_state(&mut rng, &c3);
    assert_eq!(id(&c3, &mut ws, &q3, &qd3, &qdd3), id(&c3, &mut Workspace::new(&c3), &q3, &qd3, &qdd3));
}

/// The grid sweep (several points per pass, its own sine and cosine) equals
/// the one-point projection at every point, for grids of 1 to 9 points (full
/// and short batches) and for angles beyond the lane sine's own range.
#[test]
fn grid_projection_equals_the_one_point_projection() {
    use pathdyn_core::robot::batch::path_coefficients_grid;
    let mut rng = Rng::new(61);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = Workspace::new(&chain);
        for points in 1..=9 {
            let (mut q, mut dq, mut ddq) = (Vec::new(), Vec::new(), Vec::new());
            for p in 0..points {
                let (mut qp, dqp, ddqp) = random_state(&mut rng, &chain);
                if p == 5 {
                    // Out of the lane sine's range: that batch falls back to libm.
                    qp[0] += 2e5;
                }
                q.extend(qp);
                dq.extend(dqp);
                ddq.extend(ddqp);
            }
            let len = points * n;
            let (mut a, mut b, mut c) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
            path_coefficients_grid(&chain, &q, &dq, &ddq, &mut a, &mut b, &mut c);
            let (mut a1, mut b1, mut c1) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for p in 0..points {
                let r = p * n..(p + 1) * n;
                path_coefficients(
                    &chain,
                    &mut ws,
                    &q[r.clone()],
                    &dq[r.clone()],
                    &ddq[r.clone()],
                    &mut a1,
                    &mut b1,
                    &mut c1,
                );
                let s = 1.0 + max_abs(&a1) + max_abs(&b1) + max_abs(&c1);
                for (what, grid, one) in [("a", &a, &a1), ("b", &b, &b1), ("c", &c, &c1)] {
                    let d = max_diff(&grid[r.clone()], one);
                    assert!(d < 1e-13 * s, "{name}, {points} points, point {p}: {what} differs by {d:e}");
                }
            }
        }
    }
}

/// The grid sweep's joint wrenches equal the one-point reaction
/// coefficients, and their driven components are the torque coefficients.
#[test]
fn grid_wrenches_equal_the_one_point_reaction_coefficients() {
    use pathdyn_core::robot::batch::{path_coefficients_grid, path_wrenches_along_grid, path_wrenches_grid};
    use pathdyn_core::robot::reactions::{driven_component, path_reaction_coefficients, ReactionWorkspace};
    let mut rng = Rng::new(62);
    for (name, chain) in chains() {
        let n = chain.dof();
        let mut ws = ReactionWorkspace::new(&chain);
        for points in [1, 3, 4, 7] {
            let (mut q, mut dq, mut ddq) = (Vec::new(), Vec::new(), Vec::new());
            for _ in 0..points {
                let (qp, dqp, ddqp) = random_state(&mut rng, &chain);
                q.extend(qp);
                dq.extend(dqp);
                ddq.extend(ddqp);
            }
            let len = points * n;
            let mut w = [vec![[0.0; 6]; len], vec![[0.0; 6]; len], vec![[0.0; 6]; len]];
            let [wa, wb, wc] = &mut w;
            path_wrenches_grid(&chain, &q, &dq, &ddq, [wa, wb, wc]);
            // Along a motion: the same combination as ReactionCoefficients::wrench, bit for bit.
            let sdd: Vec<f64> = (0..points).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let sd2: Vec<f64> = (0..points).map(|_| rng.uniform(0.0, 4.0)).collect();
            let mut along = vec![[0.0; 6]; len];
            path_wrenches_along_grid(&chain, &q, &dq, &ddq, &sdd, &sd2, &mut along);
            for k in 0..len {
                let (a, b, c, p) = (w[0][k], w[1][k], w[2][k], k / n);
                let want: [f64; 6] = std::array::from_fn(|r| a[r] * sdd[p] + b[r] * sd2[p] + c[r]);
                assert_eq!(along[k], want, "{name}: wrench along the motion, entry {k}");
            }
            let (mut a, mut b, mut c) = (vec![0.0; len], vec![0.0; len], vec![0.0; len]);
            path_coefficients_grid(&chain, &q, &dq, &ddq, &mut a, &mut b, &mut c);
            let mut one = [vec![[0.0; 6]; n], vec![[0.0; 6]; n], vec![[0.0; 6]; n]];
            for p in 0..points {
                let r = p * n..(p + 1) * n;
                let [oa, ob, oc] = &mut one;
                path_reaction_coefficients(&chain, &mut ws, &q[r.clone()], &dq[r.clone()], &ddq[r.clone()], oa, ob, oc);
                for ch in 0..3 {
                    let s = 1.0 + one[ch].iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                    for j in 0..n {
                        let (g, o) = (w[ch][p * n + j], one[ch][j]);
                        let d = (0..6).map(|k| (g[k] - o[k]).abs()).fold(0.0, f64::max);
                        assert!(d < 1e-13 * s, "{name}, point {p}, joint {j}, channel {ch}: {d:e}");
                        let jt = &chain.joints[j];
                        let tau = [&a, &b, &c][ch][p * n + j];
                        let drv = driven_component(jt.kind, &jt.axis, &g);
                        assert!((drv - tau).abs() < 1e-12 * s, "{name}: driven component {drv} vs torque {tau}");
                    }
                }
            }
        }
    }
}
