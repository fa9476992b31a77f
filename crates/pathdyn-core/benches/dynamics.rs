//! Timing of RNEA, CRBA, the fused path coefficients and forward dynamics
//! for the default vertical arm (3 joints), a UR5-like chain (6) and a
//! Panda-like chain (7), built from published DH parameters with plausible
//! masses and inertias.
//!
//! The whole-grid projection (1000 points) one point at a time and with
//! several points per pass (`robot::batch`).
//!
//! `cargo bench -p pathdyn-core --bench dynamics -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use pathdyn_core::robot::batch::{kernel_name, path_coefficients_grid};
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::robot::dynamics::*;
use pathdyn_core::robot::{Chain, Inertia, Joint, JointKind, JointLimits, DEFAULT_GRAVITY};
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

fn revolute_z(i: usize, origin: Isometry3<f64>) -> Joint {
    Joint {
        name: format!("joint{i}"),
        kind: JointKind::Revolute,
        origin,
        axis: Vector3::z_axis(),
        limits: JointLimits::default(),
        friction: 0.0,
        damping: 0.0,
    }
}

fn body(mass: f64, com: [f64; 3], diag: [f64; 3]) -> Inertia {
    // A small off-diagonal part, as identified inertias have.
    let d = Matrix3::from_diagonal(&Vector3::from(diag));
    let off = Matrix3::new(0.0, 1.0, -0.5, 1.0, 0.0, 0.3, -0.5, 0.3, 0.0) * (0.02 * diag[0].min(diag[1]).min(diag[2]));
    Inertia { mass, com: Vector3::from(com), inertia_com: d + off }
}

/// UR5 (standard DH: `Rz(θ) Tz(d) Tx(a) Rx(α)`): joint i turns about z of
/// the frame left by the fixed part of link i-1.
fn ur5() -> Chain {
    let d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823];
    let a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let mass = [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879];
    let fixed = |k: usize| {
        Isometry3::from_parts(Translation3::new(0.0, 0.0, d[k]), UnitQuaternion::identity())
            * Isometry3::from_parts(
                Translation3::new(a[k], 0.0, 0.0),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha[k]),
            )
    };
    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    for i in 0..6 {
        let origin = if i == 0 { Isometry3::identity() } else { fixed(i - 1) };
        joints.push(revolute_z(i, origin));
        let l = (a[i] * a[i] + d[i] * d[i]).sqrt().max(0.05);
        let m = mass[i];
        bodies.push(body(
            m,
            [a[i] / 2.0, 0.01, d[i] / 2.0],
            [m * l * l / 12.0 + 0.002, m * l * l / 12.0 + 0.002, 0.004 * m],
        ));
    }
    Chain { joints, bodies, tip: fixed(5), gravity: Vector3::from(DEFAULT_GRAVITY) }
}

/// Franka Panda (Craig's modified DH: `Rx(α) Tx(a) Tz(d) Rz(θ)`), masses
/// and centres of mass of the identified model, rounded.
fn panda() -> Chain {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
    let alpha = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2];
    let mass = [4.97, 0.646, 3.228, 3.587, 1.226, 1.666, 0.735];
    let com = [
        [0.0039, 0.0021, -0.0476],
        [-0.0031, -0.0287, 0.0029],
        [0.0275, 0.0392, -0.0665],
        [-0.0532, 0.1044, 0.0275],
        [-0.0120, 0.0411, -0.0383],
        [0.0601, -0.0141, -0.0105],
        [0.0105, 0.0043, 0.0611],
    ];
    let diag = [
        [0.70, 0.70, 0.009],
        [0.008, 0.028, 0.026],
        [0.037, 0.036, 0.011],
        [0.026, 0.020, 0.027],
        [0.036, 0.029, 0.008],
        [0.002, 0.004, 0.005],
        [0.013, 0.011, 0.005],
    ];
    let mut joints = Vec::new();
    let mut bodies = Vec::new();
    for i in 0..7 {
        let origin = Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha[i]),
        ) * Isometry3::translation(a[i], 0.0, d[i]);
        joints.push(revolute_z(i, origin));
        bodies.push(body(mass[i], com[i], diag[i]));
    }
    Chain { joints, bodies, tip: Isometry3::translation(0.0, 0.0, 0.107), gravity: Vector3::from(DEFAULT_GRAVITY) }
}

fn state(n: usize, k: f64) -> Vec<f64> {
    (0..n).map(|i| k * ((i as f64 + 1.0) * 0.7).sin()).collect()
}

fn bench(c: &mut Criterion) {
    let robots = [("vertical_arm_3", VerticalArm::default().chain()), ("ur5_6", ur5()), ("panda_7", panda())];
    for (name, chain) in &robots {
        let n = chain.dof();
        let mut ws = Workspace::new(chain);
        let (q, qd, qdd) = (state(n, 1.2), state(n, -0.8), state(n, 2.0));
        let mut tau = vec![0.0; n];
        let (mut a, mut b, mut cc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut m = DMatrix::zeros(n, n);
        let mut group = c.benchmark_group(*name);
        group.bench_function("rnea", |bch| {
            bch.iter(|| rnea(chain, &mut ws, black_box(&q), black_box(&qd), black_box(&qdd), &mut tau))
        });
        group.bench_function("crba", |bch| bch.iter(|| crba(chain, &mut ws, black_box(&q), &mut m)));
        group.bench_function("path_coefficients", |bch| {
            bch.iter(|| {
                path_coefficients(
                    chain,
                    &mut ws,
                    black_box(&q),
                    black_box(&qd),
                    black_box(&qdd),
                    &mut a,
                    &mut b,
                    &mut cc,
                )
            })
        });
        // The whole grid: 1000 points one at a time, and several per pass.
        const POINTS: usize = 1000;
        let grid = |k: f64| -> Vec<f64> {
            (0..POINTS * n).map(|i| k * ((i % n) as f64 + 1.0 + i as f64 * 1e-3).sin()).collect()
        };
        let (gq, gdq, gddq) = (grid(1.2), grid(-0.8), grid(2.0));
        let (mut ga, mut gb, mut gc) = (vec![0.0; POINTS * n], vec![0.0; POINTS * n], vec![0.0; POINTS * n]);
        group.bench_function("path_coefficients_1000_points", |bch| {
            bch.iter(|| {
                for p in 0..POINTS {
                    let r = p * n..(p + 1) * n;
                    path_coefficients(
                        chain,
                        &mut ws,
                        &gq[r.clone()],
                        &gdq[r.clone()],
                        &gddq[r.clone()],
                        &mut ga[r.clone()],
                        &mut gb[r.clone()],
                        &mut gc[r],
                    );
                }
            })
        });
        group.bench_function(format!("path_coefficients_grid_1000_points_{}", kernel_name()), |bch| {
            bch.iter(|| path_coefficients_grid(chain, black_box(&gq), &gdq, &gddq, &mut ga, &mut gb, &mut gc))
        });
        group.bench_function("gravity_torques", |bch| {
            bch.iter(|| gravity_torques(chain, &mut ws, black_box(&q), &mut tau))
        });
        group.bench_function("forward_dynamics", |bch| {
            bch.iter(|| forward_dynamics(chain, &mut ws, black_box(&q), black_box(&qd), black_box(&qdd), &mut tau))
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
