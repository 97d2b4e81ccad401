//! The built-in arms: the lookup by name, and the Sawyer description against the official URDF
//! it was generated from and the limits of shared/robots/SAWYER.md.

mod common;

use common::{assert_close, sawyer_urdf};
use robot::{aba, crba, fk, Data, Model};

#[test]
fn lookup_by_name() {
    assert_eq!(Model::BUILT_IN, ["baxter_left", "sawyer_right"]);
    for (name, model) in [
        ("baxter_left", Model::baxter_left()),
        ("sawyer_right", Model::sawyer_right()),
    ] {
        let found = Model::built_in(name).unwrap();
        assert_eq!(found.name(), name);
        assert_eq!(found.joint_names(), model.joint_names());
        assert_eq!(found.limits(), model.limits());
    }
    assert!(Model::built_in("sawyer").is_none());
    assert!(Model::built_in("").is_none());
}

#[test]
fn sawyer_equals_its_urdf() {
    let built_in = Model::sawyer_right();
    let loaded = Model::from_urdf_file(&sawyer_urdf(), "base", "right_hand").unwrap();
    assert_eq!(loaded.joint_names(), built_in.joint_names());
    assert_eq!(built_in.frame_name(built_in.ee_frame()), "right_hand");
    for (a, b) in loaded.limits().iter().zip(built_in.limits()) {
        assert_eq!(
            (a.lower, a.upper, a.velocity, a.effort),
            (b.lower, b.upper, b.velocity, b.effort)
        );
        assert_eq!(a.acceleration, None, "the URDF (1.0) has none");
    }
    for i in 0..7 {
        let (a, b) = (loaded.body(i), built_in.body(i));
        assert_close("mass", &[a.mass], &[b.mass], 1e-15);
        assert_close("com", a.com.as_slice(), b.com.as_slice(), 1e-15);
        assert_close("inertia", a.inertia.as_slice(), b.inertia.as_slice(), 1e-15);
    }
    let (mut da, mut db) = (Data::new(&loaded), Data::new(&built_in));
    let q = [0.4, -0.9, 1.1, 1.3, -2.0, 0.7, 2.5];
    let v = [0.3, 0.2, -0.5, 1.0, 2.0, -3.0, 1.0];
    let tau = [1.0, -5.0, 2.0, 3.0, 0.5, -0.2, 0.1];
    fk(&loaded, &mut da, &q).unwrap();
    fk(&built_in, &mut db, &q).unwrap();
    for frame in [
        "right_hand",
        "right_l6",
        "right_hand_camera",
        "head_camera",
        "right_arm_base_link",
    ] {
        let a = da.frame(loaded.frame_id(frame).unwrap()).to_homogeneous();
        let b = db.frame(built_in.frame_id(frame).unwrap()).to_homogeneous();
        assert_close(frame, a.as_slice(), b.as_slice(), 1e-15);
    }
    let ma = crba(&loaded, &mut da, &q).unwrap().clone();
    let mb = crba(&built_in, &mut db, &q).unwrap();
    assert_close("M", ma.as_slice(), mb.as_slice(), 1e-15);
    let aa = aba(&loaded, &mut da, &q, &v, &tau).unwrap().to_vec();
    assert_close(
        "aba",
        &aa,
        aba(&built_in, &mut db, &q, &v, &tau).unwrap(),
        1e-15,
    );
}

/// SAWYER.md's joint table and its acceleration limits (sawyer_simulator's configuration).
#[test]
fn sawyer_limits_are_the_fact_sheet() {
    let table = [
        (3.0503, 3.0503, 1.74, 80.0, 10.0),
        (3.8095, 2.2736, 1.328, 80.0, 8.0),
        (3.0426, 3.0426, 1.957, 40.0, 10.0),
        (3.0439, 3.0439, 1.957, 40.0, 10.0),
        (2.9761, 2.9761, 3.485, 9.0, 12.0),
        (2.9761, 2.9761, 3.485, 9.0, 12.0),
        (4.7124, 4.7124, 4.545, 9.0, 12.0),
    ];
    let m = Model::sawyer_right();
    for (i, (l, (lo, up, vel, eff, acc))) in m.limits().iter().zip(table).enumerate() {
        assert_eq!(m.joint_names()[i], format!("right_j{i}"));
        assert_eq!(
            (l.lower, l.upper, l.velocity, l.effort, l.acceleration),
            (-lo, up, vel, eff, Some(acc)),
            "right_j{i}"
        );
    }
    assert!(Model::baxter_left()
        .limits()
        .iter()
        .all(|l| l.acceleration.is_none()));
}
