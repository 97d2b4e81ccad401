//! After `Data::new` (and the first `crba`, which allocates M), the algorithms never touch the
//! heap; nor does `ik` after `IkWorkspace::new`; and a `Data` is O(n) in size (counted by a
//! global allocator).

use nalgebra::Vector3;
use robot::{
    aba, crba, fk, gravity, ik, jacobian, nle, rnea, Data, IkOptions, IkTarget, IkWorkspace,
    JointKind, JointSpec, LimitSpec, LinkSpec, Model, RobotSpec,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// Counts this thread's allocations (tests run on parallel threads).
struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        let _ = BYTES.try_with(|n| n.set(n.get() + layout.size()));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn bytes() -> usize {
    BYTES.with(Cell::get)
}

#[test]
fn algorithms_do_not_allocate() {
    let model = Model::baxter_left();
    let mut data = Data::new(&model);
    let q = [0.1, -0.5, 0.2, 0.8, -0.3, 1.2, 0.4];
    let v = [0.5, 0.4, -0.3, 0.2, 1.0, -1.0, 2.0];
    let before = allocations();
    crba(&model, &mut data, &q).unwrap();
    assert_eq!(
        allocations() - before,
        1,
        "the first crba allocates M, once"
    );
    let before = allocations();
    for _ in 0..10 {
        fk(&model, &mut data, &q).unwrap();
        jacobian(&model, &mut data, &q).unwrap();
        rnea(&model, &mut data, &q, &v, &v).unwrap();
        gravity(&model, &mut data, &q).unwrap();
        nle(&model, &mut data, &q, &v).unwrap();
        crba(&model, &mut data, &q).unwrap();
        aba(&model, &mut data, &q, &v, &v).unwrap();
    }
    assert_eq!(allocations() - before, 0);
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
    let before = allocations();
    let solution = ik(&model, &mut ws, &target, &q0, &IkOptions::default()).unwrap();
    assert!(solution.position_error <= 1e-6);
    assert_eq!(allocations() - before, 0);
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
    let before = bytes();
    let data = Data::new(&model);
    let per_joint = (bytes() - before) / n;
    assert!(per_joint < 2_000, "{per_joint} bytes per joint");
    drop(data);
}
