//! Inverse kinematics, checked independently through forward kinematics (itself checked
//! against Pinocchio): random configurations inside the limits give reachable targets; IK must
//! find joint angles inside the limits whose FK is on the target, to the tolerance.

mod common;

use nalgebra::{UnitQuaternion, Vector3};
use robot::{fk, ik, Data, IkOptions, IkTarget, IkWorkspace, Model, RobotError};

use common::Rng;

impl Rng {
    fn inside(&mut self, model: &Model) -> Vec<f64> {
        model
            .limits()
            .iter()
            .map(|l| l.lower + (l.upper - l.lower) * self.uniform())
            .collect()
    }
}

fn middle(model: &Model) -> Vec<f64> {
    model
        .limits()
        .iter()
        .map(|l| 0.5 * (l.lower + l.upper))
        .collect()
}

/// The end-effector pose at `q`.
fn pose(model: &Model, data: &mut Data, q: &[f64]) -> (Vector3<f64>, UnitQuaternion<f64>) {
    fk(model, data, q).unwrap();
    let f = data.frame(model.ee_frame());
    (f.translation.vector, f.rotation)
}

/// IK of `count` targets FK(q*) with q* uniform in the limits, from `start(q*)`; returns how
/// many converged, and checks each solution through FK and against the limits.
fn round_trips(
    model: &Model,
    with_orientation: bool,
    count: usize,
    seed: u64,
    start: impl Fn(&[f64], &mut Rng) -> Vec<f64>,
) -> usize {
    let opts = IkOptions::default();
    let mut rng = Rng(seed);
    let mut data = Data::new(model);
    let mut ws = IkWorkspace::new(model);
    let mut converged = 0;
    for _ in 0..count {
        let q_star = rng.inside(model);
        let (p, r) = pose(model, &mut data, &q_star);
        let target = IkTarget {
            position: p,
            orientation: with_orientation.then_some(r),
        };
        let q0 = start(&q_star, &mut rng);
        let Ok(solution) = ik(model, &mut ws, &target, &q0, &opts) else {
            continue;
        };
        converged += 1;
        let q = solution.q.to_vec();
        for (x, l) in q.iter().zip(model.limits()) {
            assert!(l.lower <= *x && *x <= l.upper, "{x} outside {l:?}");
        }
        let (p_ik, r_ik) = pose(model, &mut data, &q);
        let dp = (p_ik - p).norm();
        assert!(dp <= opts.position_tolerance, "position off by {dp} m");
        assert!((dp - solution.position_error).abs() < 1e-12);
        if with_orientation {
            let angle = r_ik.angle_to(&r);
            assert!(angle <= opts.orientation_tolerance, "{angle} rad");
        }
    }
    converged
}

#[test]
fn round_trip_from_the_middle_of_the_limits() {
    for model in [Model::baxter_left(), Model::sawyer_right()] {
        for with_orientation in [false, true] {
            let n = 150;
            let ok = round_trips(&model, with_orientation, n, 11, |_, _| middle(&model));
            // Measured: all 600 converge (1199 of 1200 with another seed). A failure is a
            // typed error, never a wrong answer.
            assert!(
                ok >= n - 3,
                "{} orientation {with_orientation}: {ok}/{n}",
                model.name()
            );
        }
    }
}

#[test]
fn round_trip_from_a_nearby_start_always_converges() {
    for model in [Model::baxter_left(), Model::sawyer_right()] {
        let n = 100;
        let nearby = |q: &[f64], rng: &mut Rng| -> Vec<f64> {
            q.iter().map(|x| x + 0.3 * (rng.uniform() - 0.5)).collect()
        };
        let ok = round_trips(&model, true, n, 5, nearby);
        assert_eq!(ok, n, "{}", model.name());
    }
}

#[test]
fn out_of_reach_is_a_typed_error() {
    let model = Model::sawyer_right();
    let mut ws = IkWorkspace::new(&model);
    let target = IkTarget {
        position: Vector3::new(3.0, 0.0, 0.5),
        orientation: None,
    };
    let e = ik(
        &model,
        &mut ws,
        &target,
        &middle(&model),
        &IkOptions::default(),
    )
    .unwrap_err();
    match e {
        RobotError::IkNotConverged {
            attempts,
            position_error,
            ..
        } => {
            assert_eq!(attempts, IkOptions::default().restarts + 1);
            // Sawyer reaches about 1.1 m from j1; the target is 3 m out.
            assert!(position_error > 1.5, "{position_error}");
        }
        other => panic!("{other}"),
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    let model = Model::baxter_left();
    let mut ws = IkWorkspace::new(&model);
    let good = IkTarget {
        position: Vector3::new(0.6, 0.6, 0.2),
        orientation: None,
    };
    let opts = IkOptions::default();
    let nan = IkTarget {
        position: Vector3::new(0.6, f64::NAN, 0.2),
        ..good
    };
    let e = ik(&model, &mut ws, &nan, &middle(&model), &opts).unwrap_err();
    assert!(
        matches!(e, RobotError::NonFiniteInput { index: 1, .. }),
        "{e}"
    );
    let e = ik(&model, &mut ws, &good, &[0.0; 3], &opts).unwrap_err();
    assert!(matches!(e, RobotError::Dimension { got: 3, .. }), "{e}");
    for bad in [
        IkOptions {
            position_tolerance: 0.0,
            ..opts
        },
        IkOptions {
            damping: f64::INFINITY,
            ..opts
        },
        IkOptions {
            max_step: -1.0,
            ..opts
        },
    ] {
        let e = ik(&model, &mut ws, &good, &middle(&model), &bad).unwrap_err();
        assert!(matches!(e, RobotError::InvalidOption { .. }), "{e}");
    }
    let mut other = IkWorkspace::new(&Model::from_urdf_str(TWO_JOINTS, "base", "tip").unwrap());
    let e = ik(&model, &mut other, &good, &middle(&model), &opts).unwrap_err();
    assert!(matches!(e, RobotError::Dimension { .. }), "{e}");
}

/// The same problem gives the same answer, bit for bit.
#[test]
fn deterministic() {
    let model = Model::baxter_left();
    let target = IkTarget {
        position: Vector3::new(0.7, 0.5, 0.1),
        orientation: Some(UnitQuaternion::from_euler_angles(0.1, 1.4, 0.3)),
    };
    let solve = || {
        let mut ws = IkWorkspace::new(&model);
        let s = ik(
            &model,
            &mut ws,
            &target,
            &middle(&model),
            &IkOptions::default(),
        );
        s.map(|s| s.q.to_vec()).map_err(|e| e.to_string())
    };
    assert_eq!(solve(), solve());
}

/// A planar two-link arm (lengths 0.5 m and 0.4 m, about y): the analytic elbow solution.
#[test]
fn two_link_arm_matches_the_analytic_solution() {
    let model = Model::from_urdf_str(TWO_JOINTS, "base", "tip").unwrap();
    let mut ws = IkWorkspace::new(&model);
    let (x, z) = (0.6, 0.3);
    let target = IkTarget {
        position: Vector3::new(x, 0.0, z),
        orientation: None,
    };
    // Starting bent one way keeps that elbow; q2 from the law of cosines.
    let s = ik(&model, &mut ws, &target, &[0.0, 1.0], &IkOptions::default()).unwrap();
    let (l1, l2) = (0.5_f64, 0.4_f64);
    let c2 = (x * x + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    let q2 = c2.acos();
    // Rotation about +y tilts +z towards +x: q1 is measured from the z axis.
    let q1 = x.atan2(z) - (l2 * q2.sin()).atan2(l1 + l2 * q2.cos());
    common::assert_close("q", s.q, &[q1, q2], 1e-5);
}

const TWO_JOINTS: &str = r#"<robot name="planar">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><origin xyz="0 0 0.25"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><origin xyz="0 0 0.2"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial></link>
  <link name="tip"/>
  <joint name="q1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="q2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="to_tip" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0 0 0.4"/></joint>
</robot>"#;
