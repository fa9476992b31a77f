//! Evaluating each kind of path at 1000 even grid points (the solver's grid).
//!
//! Run briefly: `cargo bench -p pathdyn-core --bench path -- --warm-up-time 1 --measurement-time 2`

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use pathdyn_core::path::{even_grid, CartesianPath, JointPath};

const POINTS: usize = 1000;

fn joint_path() -> JointPath {
    let s: Vec<f64> = (0..50).map(|i| i as f64 * 0.1 + 0.01 * (i as f64).sin()).collect();
    let q: Vec<Vec<f64>> = s.iter().map(|&t| vec![t.sin(), (0.5 * t).cos(), 0.2 * t * t, -t]).collect();
    JointPath::new(&s, &q).expect("valid waypoints")
}

fn cartesian_paths() -> Vec<(&'static str, CartesianPath)> {
    let ring: Vec<[f64; 3]> = (0..20)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / 20.0;
            [0.4 + 0.1 * a.cos(), 0.1 * a.sin(), 0.3 + 0.02 * a]
        })
        .collect();
    vec![
        ("line", CartesianPath::line([0.3, -0.2, 0.2], [0.5, 0.3, 0.4]).unwrap()),
        ("circle", CartesianPath::circle([0.4, 0.0, 0.3], 0.1, [0.0, 0.3, 1.0], 0.0, 1.0).unwrap()),
        ("spiral 6 turns", CartesianPath::spiral([0.3, 0.0], 0.6, 0.1, 6.0, 0.2).unwrap()),
        ("points 20", CartesianPath::points(&ring).unwrap()),
    ]
}

fn bench(c: &mut Criterion) {
    let jp = joint_path();
    let (a, b) = jp.s_range();
    let grid = even_grid(a, b, POINTS).unwrap();
    let n = jp.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    c.bench_function("joint path 50 knots x 4 joints, 1000 points, hinted", |bch| {
        bch.iter(|| {
            let mut hint = 0;
            let mut acc = 0.0;
            for &s in &grid {
                jp.eval_hinted(black_box(s), &mut hint, &mut q, &mut dq, &mut ddq);
                acc += q[0] + dq[1] + ddq[2];
            }
            acc
        })
    });
    c.bench_function("joint path 50 knots x 4 joints, 1000 points, binary search", |bch| {
        bch.iter(|| {
            let mut acc = 0.0;
            for &s in &grid {
                jp.eval(black_box(s), &mut q, &mut dq, &mut ddq);
                acc += q[0] + dq[1] + ddq[2];
            }
            acc
        })
    });
    for (name, path) in cartesian_paths() {
        let grid = even_grid(0.0, path.length(), POINTS).unwrap();
        c.bench_function(&format!("{name}, 1000 points"), |bch| {
            bch.iter(|| {
                let mut acc = 0.0;
                for &s in &grid {
                    let p = path.eval(black_box(s));
                    acc += p.r.x + p.dr.y + p.ddr.z;
                }
                acc
            })
        });
    }
    c.bench_function("spiral 6 turns, construction (arc-length table)", |bch| {
        bch.iter(|| CartesianPath::spiral(black_box([0.3, 0.0]), 0.6, 0.1, 6.0, 0.2).unwrap().length())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
