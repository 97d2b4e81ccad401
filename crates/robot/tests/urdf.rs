//! URDF loading: the official baxter.urdf gives the same model as the built-in description,
//! and bad input is rejected with an error that names what is wrong.

mod common;

use common::{assert_close, baxter_urdf};
use robot::{aba, crba, fk, Data, LoadWarning, Model, RobotError};

#[test]
fn baxter_urdf_equals_built_in() {
    let built_in = Model::baxter_left();
    let loaded = Model::from_urdf_file(&baxter_urdf(), "base", "left_gripper").unwrap();
    assert_eq!(loaded.joint_names(), built_in.joint_names());
    assert_eq!(loaded.limits(), built_in.limits());
    for i in 0..7 {
        let (a, b) = (loaded.body(i), built_in.body(i));
        assert_close("mass", &[a.mass], &[b.mass], 1e-12);
        assert_close("com", a.com.as_slice(), b.com.as_slice(), 1e-12);
        assert_close("inertia", a.inertia.as_slice(), b.inertia.as_slice(), 1e-12);
    }
    let (mut da, mut db) = (Data::new(&loaded), Data::new(&built_in));
    let q = [0.4, -0.9, 1.1, 1.3, -2.0, 0.7, 2.5];
    let v = [0.3, 0.2, -0.5, 1.0, 2.0, -3.0, 1.0];
    let tau = [1.0, -5.0, 2.0, 3.0, 0.5, -0.2, 0.1];
    fk(&loaded, &mut da, &q).unwrap();
    fk(&built_in, &mut db, &q).unwrap();
    for name in [
        "left_hand",
        "left_gripper",
        "left_hand_camera",
        "left_arm_mount",
    ] {
        let a = da.frame(loaded.frame_id(name).unwrap()).to_homogeneous();
        let b = db.frame(built_in.frame_id(name).unwrap()).to_homogeneous();
        assert_close(name, a.as_slice(), b.as_slice(), 1e-12);
    }
    let ma = crba(&loaded, &mut da, &q).unwrap().clone();
    assert_close(
        "M",
        ma.as_slice(),
        crba(&built_in, &mut db, &q).unwrap().as_slice(),
        1e-12,
    );
    let aa = aba(&loaded, &mut da, &q, &v, &tau).unwrap().to_vec();
    assert_close(
        "aba",
        &aa,
        aba(&built_in, &mut db, &q, &v, &tau).unwrap(),
        1e-12,
    );
}

#[test]
fn other_chains_of_the_same_file() {
    let right = Model::from_urdf_file(&baxter_urdf(), "base", "right_gripper").unwrap();
    assert_eq!(right.nq(), 7);
    assert_eq!(right.joint_names()[0], "right_s0");
    let wrist =
        Model::from_urdf_file(&baxter_urdf(), "left_arm_mount", "left_lower_elbow").unwrap();
    assert_eq!(
        wrist.joint_names(),
        ["left_s0", "left_s1", "left_e0", "left_e1"]
    );
}

/// A two-link arm: `base` -j1-> `l1` -j2-> `l2` -tool-> `tool`. `{j2}` and `{l2}` are patched
/// by the tests.
fn two_link(j2_type: &str, l2_inertial: &str) -> String {
    format!(
        r#"<robot name="two">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2">{l2_inertial}</link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  <joint name="j2" type="{j2_type}"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="0 0 0.3"/></joint>
</robot>"#
    )
}

const GOOD_INERTIAL: &str = r#"<inertial><mass value="0.5"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial>"#;

fn err(xml: &str, base: &str, tip: &str) -> RobotError {
    Model::from_urdf_str(xml, base, tip).expect_err("must be rejected")
}

#[test]
fn good_two_link_loads_and_continuous_is_unlimited() {
    let m = Model::from_urdf_str(&two_link("continuous", GOOD_INERTIAL), "base", "tool").unwrap();
    assert_eq!(m.nq(), 2);
    assert_eq!(m.limits()[1].lower, f64::NEG_INFINITY);
    assert_eq!(m.limits()[1].upper, f64::INFINITY);
    assert_eq!(m.limits()[1].velocity, 2.0);
    // At q = 0 the tool sits 0.5 m above the base; with gravity −z only the tilt matters.
    let mut d = Data::new(&m);
    fk(&m, &mut d, &[0.0, 0.0]).unwrap();
    assert_close(
        "tool",
        d.frame(m.ee_frame()).translation.vector.as_slice(),
        &[0.0, 0.0, 0.5],
        1e-15,
    );
}

#[test]
fn malformed_xml() {
    let e = err("<robot name='x'><link name='a'></robot>", "a", "a");
    assert!(matches!(e, RobotError::Urdf { .. }), "{e}");
    assert!(e.to_string().contains("<string>"), "{e}");
}

#[test]
fn missing_file_names_the_path() {
    let e =
        Model::from_urdf_file(std::path::Path::new("/nonexistent/arm.urdf"), "a", "b").unwrap_err();
    assert!(matches!(e, RobotError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/arm.urdf"), "{e}");
}

#[test]
fn missing_base_or_tip() {
    let xml = two_link("revolute", GOOD_INERTIAL);
    let e = err(&xml, "world", "tool");
    assert!(
        matches!(&e, RobotError::MissingLink { role: "base", link } if link == "world"),
        "{e}"
    );
    let e = err(&xml, "base", "gripper");
    assert!(
        matches!(&e, RobotError::MissingLink { role: "tip", link } if link == "gripper"),
        "{e}"
    );
}

#[test]
fn broken_chain() {
    // The tip is not below the base.
    let e = err(&two_link("revolute", GOOD_INERTIAL), "l2", "l1");
    assert!(
        matches!(&e, RobotError::BrokenChain { root, .. } if root == "base"),
        "{e}"
    );
}

#[test]
fn branching_link_with_two_parents() {
    let xml = two_link("revolute", GOOD_INERTIAL).replace(
        "</robot>",
        r#"<joint name="extra" type="fixed"><parent link="base"/><child link="l2"/></joint></robot>"#,
    );
    let e = err(&xml, "base", "tool");
    assert!(
        matches!(&e, RobotError::Branching { link, first, second } if link == "l2" && first == "j2" && second == "extra"),
        "{e}"
    );
}

#[test]
fn unsupported_joint_type() {
    for kind in ["prismatic", "planar", "floating"] {
        let e = err(&two_link(kind, GOOD_INERTIAL), "base", "tool");
        assert!(
            matches!(&e, RobotError::UnsupportedJoint { joint, kind: k } if joint == "j2" && k == kind),
            "{e}"
        );
    }
}

#[test]
fn zero_and_negative_mass() {
    let e = err(&two_link("revolute", ""), "base", "tool");
    assert!(
        matches!(&e, RobotError::Mass { owner, mass } if owner.contains("j2") && *mass == 0.0),
        "{e}"
    );
    let negative = GOOD_INERTIAL.replace("0.5", "-0.5");
    let e = err(&two_link("revolute", &negative), "base", "tool");
    assert!(
        matches!(&e, RobotError::Mass { owner, .. } if owner.contains("l2")),
        "{e}"
    );
}

#[test]
fn inertia_not_positive_semi_definite_is_refused() {
    let negative = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="-0.001""#);
    let e = err(&two_link("revolute", &negative), "base", "tool");
    assert!(
        matches!(&e, RobotError::Inertia { owner, reason } if owner.contains("l2") && reason.contains("not positive semi-definite")),
        "{e}"
    );
    // Just beyond the tolerance (1e-6 of the largest entry, 0.002 kg m²).
    let slightly = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="-3e-9""#);
    let e = err(&two_link("revolute", &slightly), "base", "tool");
    assert!(matches!(&e, RobotError::Inertia { .. }), "{e}");
    // Not symmetric cannot be written in URDF, but can be built in code.
    let mut body = Model::from_urdf_str(&two_link("revolute", GOOD_INERTIAL), "base", "tool")
        .unwrap()
        .body(1)
        .to_owned();
    body.inertia[(0, 1)] += 1e-4;
    let e = body.validate("test body").unwrap_err();
    assert!(e.to_string().contains("not symmetric"), "{e}");
}

/// Positive semi-definite tensors that no rigid body could have load as Pinocchio loads them,
/// with a warning naming the link and the body it joins.
#[test]
fn implausible_semi_definite_inertia_loads_with_a_warning() {
    let clean = Model::from_urdf_str(&two_link("revolute", GOOD_INERTIAL), "base", "tool").unwrap();
    assert!(clean.warnings().is_empty());
    // Positive moments that break the triangle inequality (0.002 + 0.002 < 0.01).
    let lopsided = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="0.01""#);
    // A moment below zero by about what rounding to 7 digits gives (1e-7 of 0.002 kg m²).
    let rounded = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="-2e-10""#);
    for (inertial, reason) in [(lopsided, "triangle"), (rounded, "slightly negative")] {
        let m = Model::from_urdf_str(&two_link("revolute", &inertial), "base", "tool").unwrap();
        match m.warnings() {
            [LoadWarning::ImplausibleInertia {
                link,
                joint,
                reason: why,
            }] => {
                assert_eq!((link.as_str(), joint.as_str()), ("l2", "j2"));
                assert!(why.contains(reason), "{why}");
            }
            other => panic!("{other:?}"),
        }
        let text = m.warnings()[0].to_string();
        assert!(
            text.contains("link `l2`") && text.contains("`j2`"),
            "{text}"
        );
    }
    // A vendor's placeholder (mass 1e-8, all six entries 1e-8) on a fixed child of l2.
    let xml = two_link("revolute", GOOD_INERTIAL).replace(
        "</robot>",
        r#"<link name="dummy"><inertial><origin xyz="1e-8 1e-8 1e-8"/><mass value="1e-8"/>
             <inertia ixx="1e-8" ixy="1e-8" ixz="1e-8" iyy="1e-8" iyz="1e-8" izz="1e-8"/></inertial></link>
           <joint name="to_dummy" type="fixed"><parent link="l2"/><child link="dummy"/></joint></robot>"#,
    );
    let m = Model::from_urdf_str(&xml, "base", "tool").unwrap();
    assert!(
        matches!(m.warnings(), [LoadWarning::ImplausibleInertia { link, .. }] if link == "dummy"),
        "{:?}",
        m.warnings()
    );
    assert_close("mass", &[m.body(1).mass], &[0.5 + 1e-8], 1e-15);
}

/// URDF 1.2 may give an acceleration limit; earlier versions cannot.
#[test]
fn acceleration_limit_from_urdf_1_2() {
    let xml = two_link("revolute", GOOD_INERTIAL);
    let m = Model::from_urdf_str(&xml, "base", "tool").unwrap();
    assert!(m.limits().iter().all(|l| l.acceleration.is_none()));
    let v12 = xml.replace(
        r#"<robot name="two">"#,
        r#"<robot name="two" version="1.2">"#,
    );
    let v12 = v12.replacen(
        r#"velocity="2"/>"#,
        r#"velocity="2" acceleration="7.5"/>"#,
        1,
    );
    let m = Model::from_urdf_str(&v12, "base", "tool").unwrap();
    assert_eq!(m.limits()[0].acceleration, Some(7.5));
    assert_eq!(m.limits()[1].acceleration, None);
}

#[test]
fn body_without_inertia_about_its_axis() {
    // A point mass on the axis of j2 (y) with no tensor: M would be singular.
    let on_axis = r#"<inertial><mass value="0.5"/><origin xyz="0 0.3 0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>"#;
    let e = err(&two_link("revolute", on_axis), "base", "tool");
    assert!(
        matches!(&e, RobotError::Inertia { owner, reason } if owner.contains("j2") && reason.contains("axis")),
        "{e}"
    );
}

#[test]
fn nan_in_file() {
    let xml = two_link("revolute", GOOD_INERTIAL).replace(r#"xyz="0 0 0.2""#, r#"xyz="0 NaN 0.2""#);
    let e = err(&xml, "base", "tool");
    assert!(
        matches!(&e, RobotError::NonFinite { owner, field: "origin xyz", .. } if owner.contains("j2")),
        "{e}"
    );
    let xml =
        two_link("revolute", GOOD_INERTIAL).replace(r#"mass value="0.5""#, r#"mass value="nan""#);
    let e = err(&xml, "base", "tool");
    assert!(
        matches!(&e, RobotError::NonFinite { owner, field: "mass", .. } if owner.contains("l2")),
        "{e}"
    );
}

#[test]
fn zero_axis_and_inverted_limits() {
    let xml =
        two_link("revolute", GOOD_INERTIAL).replace(r#"axis xyz="0 1 0""#, r#"axis xyz="0 0 0""#);
    assert!(matches!(err(&xml, "base", "tool"), RobotError::ZeroAxis { joint } if joint == "j2"));
    let xml = two_link("revolute", GOOD_INERTIAL).replace(
        r#"<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="-1" upper="1""#,
        r#"<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/><limit lower="1" upper="-1""#,
    );
    assert!(matches!(err(&xml, "base", "tool"), RobotError::Limit { joint, .. } if joint == "j2"));
}

#[test]
fn chain_without_moving_joint() {
    let e = err(&two_link("revolute", GOOD_INERTIAL), "l2", "tool");
    assert!(matches!(e, RobotError::NoJoints { .. }), "{e}");
}

/// A joint about an oblique axis `a` must equal a z joint sandwiched between fixed rotations
/// `Q` and `Qᵀ` with `Q e_z = a`; likewise an axis `-z` is a z joint driven by `-q`.
#[test]
fn oblique_and_negative_axes() {
    use nalgebra::{Rotation3, Vector3};
    let a = Vector3::new(0.3, -0.5, 0.8).normalize();
    let rot = Rotation3::rotation_between(&Vector3::z(), &a).unwrap();
    let rpy = |r: Rotation3<f64>| {
        let (r, p, y) = r.euler_angles();
        format!("{r:?} {p:?} {y:?}")
    };
    let link = |name: &str, mass: f64| {
        format!(
            r#"<link name="{name}"><inertial><mass value="{mass}"/><origin xyz="0.05 0.02 0.1" rpy="0.1 0.2 0.3"/>
               <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.025"/></inertial></link>"#
        )
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str, origin: &str, axis: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>
               <origin {origin}/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>"#
        )
    };
    let o1 = r#"xyz="0 0 0.1""#;
    let o2 = r#"xyz="0.1 0 0.3" rpy="0.2 -0.1 0.4""#;
    let tool = joint(
        "tool",
        "fixed",
        "l2",
        "tool",
        r#"xyz="0.1 0.2 0.3""#,
        "1 0 0",
    );
    let axis = format!("{} {} {}", a.x, a.y, a.z);
    let oblique = format!(
        r#"<robot name="oblique"><link name="base"/>{}{}<link name="tool"/>{}{}{tool}</robot>"#,
        link("l1", 2.0),
        link("l2", 1.0),
        joint("j1", "revolute", "base", "l1", o1, "0 0 -1"),
        joint("j2", "revolute", "l1", "l2", o2, &axis),
    );
    let sandwich = format!(
        r#"<robot name="sandwich"><link name="base"/>{}{}<link name="pre"/><link name="post"/><link name="tool"/>
           {}{}{}{}{tool}</robot>"#,
        link("l1", 2.0),
        link("l2", 1.0),
        joint("j1", "revolute", "base", "l1", o1, "0 0 1"),
        joint("to_pre", "fixed", "l1", "pre", o2, "1 0 0"),
        joint(
            "j2",
            "revolute",
            "pre",
            "post",
            &format!(r#"rpy="{}""#, rpy(rot)),
            "0 0 1"
        ),
        joint(
            "to_l2",
            "fixed",
            "post",
            "l2",
            &format!(r#"rpy="{}""#, rpy(rot.inverse())),
            "1 0 0"
        ),
    );
    let ma = Model::from_urdf_str(&oblique, "base", "tool").unwrap();
    let mb = Model::from_urdf_str(&sandwich, "base", "tool").unwrap();
    let (mut da, mut db) = (Data::new(&ma), Data::new(&mb));
    let flip = |x: [f64; 2]| [-x[0], x[1]];
    for (q, v, tau) in [
        ([0.7, -1.2], [0.5, 2.0], [1.0, -0.3]),
        ([-2.0, 0.4], [-1.0, 0.1], [0.0, 0.5]),
    ] {
        fk(&ma, &mut da, &q).unwrap();
        fk(&mb, &mut db, &flip(q)).unwrap();
        let ta = da.frame(ma.ee_frame()).to_homogeneous();
        let tb = db.frame(mb.ee_frame()).to_homogeneous();
        assert_close("tool pose", ta.as_slice(), tb.as_slice(), 1e-12);
        let m_a = crba(&ma, &mut da, &q).unwrap().clone();
        let m_b = crba(&mb, &mut db, &flip(q)).unwrap().clone();
        let signed = [m_b[(0, 0)], -m_b[(1, 0)], -m_b[(0, 1)], m_b[(1, 1)]];
        assert_close("M", m_a.as_slice(), &signed, 1e-12);
        let acc_a = aba(&ma, &mut da, &q, &v, &tau).unwrap().to_vec();
        let acc_b = aba(&mb, &mut db, &flip(q), &flip(v), &flip(tau)).unwrap();
        assert_close("aba", &acc_a, &[-acc_b[0], acc_b[1]], 1e-12);
    }
}
