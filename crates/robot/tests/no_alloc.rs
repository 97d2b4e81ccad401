//! After `Data::new` (and the first `crba`, which allocates M), the algorithms never touch the
//! heap; nor does `ik` after `IkWorkspace::new`; and a `Data` is O(n) in size (counted by a
//! global allocator, `allocation-counter`'s, per thread).

use nalgebra::Vector3;
use robot::{
    aba, crba, fk, gravity, ik, jacobian, nle, rnea, Data, IkOptions, IkTarget, IkWorkspace,
    JointKind, JointSpec, LimitSpec, LinkSpec, Model, RobotSpec,
};
#[test]
fn algorithms_do_not_allocate() {
    let model = Model::baxter_left();
    let mut data = Data::new(&model);
    let q = [0.1, -0.5, 0.2, 0.8, -0.3, 1.2, 0.4];
    let v = [0.5, 0.4, -0.3, 0.2, 1.0, -1.0, 2.0];
    let first = allocation_counter::measure(|| {
        crba(&model, &mut data, &q).unwrap();
    });
    assert_eq!(first.count_total, 1, "the first crba allocates M, once");
    let steady = allocation_counter::measure(|| {
        for _ in 0..10 {
            fk(&model, &mut data, &q).unwrap();
            jacobian(&model, &mut data, &q).unwrap();
            rnea(&model, &mut data, &q, &v, &v).unwrap();
            gravity(&model, &mut data, &q).unwrap();
            nle(&model, &mut data, &q, &v).unwrap();
            crba(&model, &mut data, &q).unwrap();
            aba(&model, &mut data, &q, &v, &v).unwrap();
        }
    });
    assert_eq!(steady.count_total, 0);
}

#[test]
fn ik_does_not_allocate() {
    let model = Model::sawyer_right();
    let mut ws = IkWorkspace::new(&model);
    let target = IkTarget {
        position: Vector3::new(0.6, 0.3, 0.4),
        orientation: None,
    };
    let q0 = [0.0; 7];
    let mut solution = None;
    let info = allocation_counter::measure(|| {
        solution = Some(ik(&model, &mut ws, &target, &q0, &IkOptions::default()).unwrap());
    });
    assert!(solution.unwrap().position_error <= 1e-6);
    assert_eq!(info.count_total, 0);
}

/// A `Data` costs O(n) until M is asked for: a 10,000-joint chain's is a few MB, where its M
/// alone would be 800 MB.
#[test]
fn data_of_a_long_chain_is_linear_in_its_length() {
    let n = 10_000;
    let link = |i: usize| LinkSpec {
        name: format!("l{i}"),
        inertial: Some(robot::InertialSpec {
            mass: 1.0,
            xyz: [0.0, 0.0, 0.05],
            rpy: [0.0; 3],
            inertia: [0.01, 0.0, 0.0, 0.01, 0.0, 0.01],
        }),
    };
    let joint = |i: usize| JointSpec {
        name: format!("j{i}"),
        kind: JointKind::Revolute,
        parent: format!("l{i}"),
        child: format!("l{}", i + 1),
        xyz: [0.0, 0.0, 0.1],
        rpy: [0.0; 3],
        axis: [0.0, 1.0, 0.0],
        limit: Some(LimitSpec::default()),
    };
    let spec = RobotSpec {
        name: "long".into(),
        base: "l0".into(),
        tip: format!("l{n}"),
        links: (0..=n).map(link).collect(),
        joints: (0..n).map(joint).collect(),
    };
    let model = Model::from_spec(&spec).unwrap();
    let mut data = None;
    let info = allocation_counter::measure(|| data = Some(Data::new(&model)));
    let per_joint = info.bytes_total as usize / n;
    assert!(per_joint < 2_000, "{per_joint} bytes per joint");
    drop(data);
}
