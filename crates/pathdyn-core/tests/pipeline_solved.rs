//! `pipeline::solve_profile` hands back the extremals solver's maximum
//! velocity curve (so that callers need not compute it again): it must be the
//! curve the polygons give (eq. 14, an independent implementation), and the
//! pipeline's one-pass rows must be those of the one-kind builders.

use pathdyn_core::path::JointPath;
use pathdyn_core::pipeline::{constraint_set, solve_profile, LimitSpec, Method};
use pathdyn_core::projection::coefficients;
use pathdyn_core::robot::builtin::VerticalArm;
use pathdyn_core::space::mobility::max_velocity_curve;
use pathdyn_core::space::polygon::PolygonBuilder;
use pathdyn_core::space::rows::{acceleration_rows, torque_rows, velocity_rows};
use pathdyn_core::space::ConstraintSet;

#[test]
fn extremals_hand_back_the_polygons_mvc_and_reachability_none() {
    let chain = VerticalArm::default().chain();
    let s = [0.0, 0.3, 0.7, 1.0];
    let q = vec![vec![0.0, 0.2, 0.4], vec![0.4, 0.5, 0.1], vec![0.9, 0.3, -0.3], vec![1.2, 0.6, 0.2]];
    let joints = JointPath::new(&s, &q).unwrap().sample(300).unwrap();
    let co = coefficients(&chain, joints);
    let limits = LimitSpec {
        torque: Some((vec![-30.0, -120.0, -40.0], vec![30.0, 120.0, 40.0])),
        velocity: Some(vec![2.0, 2.5, 3.0]),
        acceleration: Some(vec![8.0, 9.0, 10.0]),
        ..LimitSpec::default()
    };
    let cs = constraint_set(&chain, &co, None, &limits).unwrap();

    // The one-pass set equals the one-kind builders called in turn.
    let mut one = ConstraintSet::new(co.s().to_vec());
    let (tmin, tmax) = limits.torque.clone().unwrap();
    torque_rows(&mut one, &co.a, &co.b, &co.c, &tmin, &tmax, None, None).unwrap();
    let v = limits.velocity.clone().unwrap();
    velocity_rows(&mut one, &co.joints.dq, &v.iter().map(|x| -x).collect::<Vec<_>>(), &v).unwrap();
    let a = limits.acceleration.clone().unwrap();
    acceleration_rows(&mut one, &co.joints.dq, &co.joints.ddq, &a.iter().map(|x| -x).collect::<Vec<_>>(), &a).unwrap();
    assert_eq!(cs, one);

    let ex = solve_profile(&cs, Method::Extremals, 0.0, 0.0).unwrap();
    let mvc = ex.mvc_x.expect("the extremals solver computes the MVC");
    let mut poly = Vec::new();
    max_velocity_curve(&cs, &mut PolygonBuilder::new(), &mut poly).unwrap();
    assert_eq!(mvc.len(), poly.len());
    for (i, (m, p)) in mvc.iter().zip(&poly).enumerate() {
        assert!(m.is_finite() && *m > 0.0, "point {i}: {m}");
        assert!((m - p).abs() <= 1e-9 * p.max(1.0), "point {i}: extremals {m} vs polygons {p}");
    }
    // The profile lies under the curve it came with.
    assert!(ex.profile.x.iter().zip(&mvc).all(|(x, m)| *x <= m * (1.0 + 1e-9)));
    let re = solve_profile(&cs, Method::Reachability, 0.0, 0.0).unwrap();
    assert!(re.mvc_x.is_none());
}
