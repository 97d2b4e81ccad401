//! Regressions of the hardening issue: descriptions that crashed the process, hung, or were
//! accepted but wrong are now clear typed errors (or load correctly), and a long chain costs
//! memory in proportion to its length.

mod common;

use common::assert_close;
use robot::{fk, Data, JointKind, JointSpec, LimitSpec, LinkSpec, Model, RobotError};
use robot::{InertialSpec, RobotSpec};

/// Runs `f` on a thread with a 1 MiB stack (half the default), so a recursion that grows with
/// the input would overflow here and abort the test binary.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap()
}

const INERTIAL: &str = r#"<inertial><mass value="1"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

/// `base` -j1-> `l1`, then `extra` appended inside `<robot>`.
fn one_joint(extra: &str) -> String {
    format!(
        r#"<robot name="r"><link name="base"/><link name="l1">{INERTIAL}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>{extra}</robot>"#
    )
}

#[test]
fn ten_thousand_fixed_links_hanging_off_a_moving_body() {
    let n = 10_000;
    let mut extra = String::new();
    for i in 0..n {
        let parent = if i == 0 {
            "l1".into()
        } else {
            format!("f{}", i - 1)
        };
        extra += &format!(
            r#"<link name="f{i}">{INERTIAL}</link><joint name="fj{i}" type="fixed"><parent link="{parent}"/><child link="f{i}"/><origin xyz="0 0 0.001"/></joint>"#
        );
    }
    let model = on_small_stack(move || Model::from_urdf_str(&one_joint(&extra), "base", "l1"));
    let model = model.unwrap();
    assert_eq!(model.nq(), 1);
    assert_eq!(model.frame_count(), n + 2);
    // n + 1 unit masses, each COM 0.1 m above its link; the links 1 mm apart.
    let com_z = (0..=n).map(|i| 0.1 + 0.001 * i as f64).sum::<f64>() / (n + 1) as f64;
    assert_close("mass", &[model.body(0).mass], &[(n + 1) as f64], 1e-12);
    assert_close("com z", &[model.body(0).com.z], &[com_z], 1e-12);
}

/// The same through a spec, without XML: the builder alone.
#[test]
fn long_hanging_chain_in_a_spec() {
    let n = 50_000;
    let inertial = Some(InertialSpec {
        mass: 1.0,
        xyz: [0.0, 0.0, 0.1],
        rpy: [0.0; 3],
        inertia: [0.01, 0.0, 0.0, 0.01, 0.0, 0.01],
    });
    let link = |name: String| LinkSpec {
        name,
        inertial: inertial.clone(),
    };
    let joint = |name: String, kind, parent: String, child: String| JointSpec {
        name,
        kind,
        parent,
        child,
        xyz: [0.0, 0.0, 0.001],
        rpy: [0.0; 3],
        axis: [0.0, 0.0, 1.0],
        limit: Some(LimitSpec {
            lower: -1.0,
            upper: 1.0,
            velocity: 1.0,
            effort: 1.0,
            acceleration: None,
        }),
    };
    let mut links = vec![link("base".into()), link("l1".into())];
    let mut joints = vec![joint(
        "j1".into(),
        JointKind::Revolute,
        "base".into(),
        "l1".into(),
    )];
    for i in 0..n {
        links.push(link(format!("f{i}")));
        let parent = if i == 0 {
            "l1".into()
        } else {
            format!("f{}", i - 1)
        };
        joints.push(joint(
            format!("fj{i}"),
            JointKind::Fixed,
            parent,
            format!("f{i}"),
        ));
    }
    let spec = RobotSpec {
        name: "long".into(),
        base: "base".into(),
        tip: "l1".into(),
        links,
        joints,
    };
    let model = on_small_stack(move || Model::from_spec(&spec)).unwrap();
    assert_eq!(model.frame_count(), n + 2);
}

#[test]
fn deeply_nested_xml_is_refused_before_parsing() {
    let deep = |n: usize| {
        one_joint(&format!(
            "<gazebo>{}{}</gazebo>",
            "<a>".repeat(n),
            "</a>".repeat(n)
        ))
    };
    let xml = deep(20_000);
    let gazebo_line = 1 + xml[..xml.find("<gazebo>").unwrap()].matches('\n').count();
    let e = on_small_stack(move || Model::from_urdf_str(&xml, "base", "l1")).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("<string>") && text.contains("nests XML elements more than"),
        "{text}"
    );
    let RobotError::TooDeep { limit, line, .. } = e else {
        panic!("{e}")
    };
    assert_eq!(line, gazebo_line);
    // Exactly at the limit (robot > gazebo > a…) loads: Gazebo tags are ignored.
    let xml = deep(limit - 2);
    let model = on_small_stack(move || Model::from_urdf_str(&xml, "base", "l1")).unwrap();
    assert_eq!(model.nq(), 1);
    let xml = deep(limit - 1);
    let e = on_small_stack(move || Model::from_urdf_str(&xml, "base", "l1")).unwrap_err();
    assert!(matches!(e, RobotError::TooDeep { .. }), "{e}");
    // Found by the fuzz test: RustyXML ends `<?xml …?` at the next `>`, so the elements after
    // an unterminated declaration still nest.
    let xml = format!(
        r#"<?xml version="1.0"?{}{}"#,
        "<a>".repeat(5_000),
        "</a>".repeat(5_000)
    );
    let e = on_small_stack(move || Model::from_urdf_str(&xml, "base", "l1")).unwrap_err();
    assert!(matches!(e, RobotError::TooDeep { .. }), "{e}");
}

#[test]
fn closed_loops_are_refused() {
    // base -j1-> l1 -j2-> tip -back-> base: base and tip both on the loop.
    let on_chain = one_joint(
        r#"<link name="tip"/><joint name="j2" type="revolute"><parent link="l1"/><child link="tip"/>
             <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/></joint>
           <joint name="back" type="fixed"><parent link="tip"/><child link="base"/></joint>"#,
    );
    // A loop away from the chain: a -> b -> a.
    let elsewhere = one_joint(
        r#"<link name="a"/><link name="b"/>
           <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
           <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
    );
    for (xml, tip) in [(on_chain, "tip"), (elsewhere, "l1")] {
        let e = Model::from_urdf_str(&xml, "base", tip).unwrap_err();
        assert!(matches!(&e, RobotError::Loop { .. }), "{e}");
        assert!(e.to_string().contains("closed loop"), "{e}");
    }
}

#[test]
fn negative_rate_limits_are_refused() {
    for (field, value) in [("velocity", "-2"), ("effort", "-10")] {
        let xml = one_joint("").replace(
            &format!(r#"{field}="{}""#, &value[1..]),
            &format!(r#"{field}="{value}""#),
        );
        let e = Model::from_urdf_str(&xml, "base", "l1").unwrap_err();
        assert!(
            matches!(&e, RobotError::NegativeLimit { joint, field: f, .. } if joint == "j1" && f == &field),
            "{e}"
        );
    }
    let mut spec =
        RobotSpec::from_toml_str(include_str!("../models/sawyer_right.toml"), "sawyer").unwrap();
    let j = spec
        .joints
        .iter_mut()
        .find(|j| j.name == "right_j3")
        .unwrap();
    j.limit.as_mut().unwrap().acceleration = Some(-1.0);
    let e = Model::from_spec(&spec).unwrap_err();
    assert!(
        matches!(&e, RobotError::NegativeLimit { joint, field: "acceleration", .. } if joint == "right_j3"),
        "{e}"
    );
}

#[test]
fn huge_finite_values_are_refused() {
    let cases = [
        (
            r#"<origin xyz="0 0 0.1"/>
    <axis"#,
            r#"<origin xyz="0 1e308 0.1"/>
    <axis"#,
            "origin xyz",
            "joint `j1`",
        ),
        (
            r#"<mass value="1"/>"#,
            r#"<mass value="1e308"/>"#,
            "mass",
            "link `l1`",
        ),
        (
            r#"<inertial><mass value="1"/><origin xyz="0 0 0.1"/>"#,
            r#"<inertial><mass value="1"/><origin xyz="0 0 1e300"/>"#,
            "inertial origin xyz",
            "link `l1`",
        ),
        (r#"ixx="0.01""#, r#"ixx="1e300""#, "inertia", "link `l1`"),
    ];
    for (from, to, field, owner) in cases {
        let xml = one_joint("");
        assert!(xml.contains(from), "{from}");
        let e = Model::from_urdf_str(&xml.replacen(from, to, 1), "base", "l1").unwrap_err();
        assert!(
            matches!(&e, RobotError::OutOfRange { field: f, owner: o, .. } if *f == field && o == owner),
            "{field}: {e}"
        );
        assert!(e.to_string().contains("outside the physical range"), "{e}");
    }
    // A huge axis is only a direction.
    let xml = one_joint("").replace(r#"axis xyz="0 0 1""#, r#"axis xyz="0 0 1e308""#);
    let model = Model::from_urdf_str(&xml, "base", "l1").unwrap();
    let mut data = Data::new(&model);
    fk(&model, &mut data, &[0.5]).unwrap();
    let frame = data.frame(model.ee_frame());
    assert!(frame.to_homogeneous().iter().all(|x| x.is_finite()));
    assert_close("z", &[frame.translation.z], &[0.1], 1e-15);
}

#[test]
fn a_file_beyond_the_size_limit_is_refused_without_reading_it_all() {
    let file = tempfile::NamedTempFile::new().unwrap();
    file.as_file().set_len(robot::MAX_URDF_BYTES + 10).unwrap(); // sparse: no disk used
    let e = Model::from_urdf_file(file.path(), "base", "tip").unwrap_err();
    assert!(matches!(e, RobotError::TooLarge { .. }), "{e}");
    assert!(
        e.to_string().contains(&file.path().display().to_string()),
        "{e}"
    );
}

/// A 10,000-joint chain loads and runs FK (its `Data` stays O(n): see no_alloc.rs).
#[test]
fn ten_thousand_joint_chain() {
    let n = 10_000;
    let mut extra = String::new();
    for i in 0..n {
        let parent = if i == 0 {
            "l1".into()
        } else {
            format!("m{}", i - 1)
        };
        extra += &format!(
            r#"<link name="m{i}">{INERTIAL}</link><joint name="mj{i}" type="revolute"><parent link="{parent}"/><child link="m{i}"/><origin xyz="0 0 0.001"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
        );
    }
    let model = Model::from_urdf_str(&one_joint(&extra), "base", &format!("m{}", n - 1)).unwrap();
    assert_eq!(model.nq(), n + 1);
    let mut data = Data::new(&model);
    fk(&model, &mut data, &vec![0.0; n + 1]).unwrap();
    let z = data.frame(model.ee_frame()).translation.z;
    assert_close("tip z", &[z], &[0.1 + 0.001 * n as f64], 1e-12);
}
