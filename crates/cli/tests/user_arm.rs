//! A user's own arm, which exists only in this test: a 3-joint URDF and a profile TOML that
//! names it, through plan → collect → train → feedforward → simulate, with the binary.

mod common;

use common::{ok, s};
use serde_json::Value;
use std::process::Command;

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="tiny_arm">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0 0 0.15"/><mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="l2">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.5"/>
      <inertia ixx="0.003" iyy="0.012" izz="0.012" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="l3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.8"/>
      <inertia ixx="0.001" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" velocity="2.0" effort="40"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="40"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" velocity="2.5" effort="15"/></joint>
  <joint name="tool_joint" type="fixed"><parent link="l3"/><child link="tool"/>
    <origin xyz="0.2 0 0"/></joint>
</robot>
"#;

const PROFILE: &str = r#"
name = "tiny"
robot = { urdf = "tiny_arm.urdf", base = "base", tip = "tool" }
interpolation = "minjerk"

[rates]
physics_hz = 2000
control_hz = 1000
jtas_hz = 100
record_hz = 20

[actuator]
stiffness = [600.0, 600.0, 300.0]
spring_damping = [2.0, 2.0, 1.0]
motor_inertia = [0.5, 0.5, 0.1]
motor_viscous = [2.0, 2.0, 0.5]
motor_coulomb = [0.2, 0.2, 0.05]
effort = [40.0, 40.0, 15.0]
torque_bandwidth_hz = [30.0, 30.0, 40.0]

[link_friction]
viscous = [0.1, 0.1, 0.05]
coulomb = [0.05, 0.05, 0.02]
smoothing = 0.05

[controller]
kp = [100.0, 150.0, 60.0]
ki = [150.0, 200.0, 80.0]
kd = [8.0, 8.0, 2.0]
integral_limit = [5.0, 5.0, 2.0]
position_mode_gravity = true
latency_s = 0.01

[internal_model]
mass_scale = [1.05, 0.95, 1.1]
inertia_scale = [0.95, 1.05, 0.9]
gravity_scale = 0.98
gravity_spring_scale = 1.0

[sensor]
bits = 14
noise_std = 0.0002
velocity_cutoff_hz = 25.0

[payload]
com = [0.0, 0.0, 0.0]
radius = 0.03
max_kg = 1.0

[settle]
pos_tol = 0.008727
dwell_s = 0.25
timeout_s = 3.0

[guard]
max_speed = 60.0
"#;

#[test]
fn a_urdf_arm_goes_from_plan_to_simulated_feedforward() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("tiny_arm.urdf"), URDF).unwrap();
    let profile = d.join("tiny.toml");
    std::fs::write(&profile, PROFILE).unwrap();
    let p = s(&profile);

    let plan = d.join("plan");
    ok(&[
        "plan",
        "--profile",
        p,
        "--minutes",
        "0.3",
        "--seed",
        "5",
        "--out",
        s(&plan),
    ]);
    let desired = plan.join("motion_0000.csv");
    assert!(desired.exists());

    let data = d.join("train.fsd");
    ok(&[
        "collect",
        "--profile",
        p,
        "--minutes",
        "4",
        "--out",
        s(&data),
    ]);
    let model = d.join("dwh.safetensors");
    ok(&[
        "train",
        "--model",
        "dwh",
        "--data",
        s(&data),
        "--quick",
        "--quiet",
        "--out",
        s(&model),
    ]);
    let commands = d.join("commands.csv");
    ok(&[
        "feedforward",
        "--model",
        s(&model),
        "--in",
        s(&desired),
        "--out",
        s(&commands),
    ]);
    let run = |extra: &[&str]| -> Value {
        let mut args = vec!["simulate", "--profile", p, "--in", s(&desired), "--json"];
        args.extend_from_slice(extra);
        serde_json::from_str(ok(&args).trim()).unwrap()
    };
    let baseline = run(&[]);
    let learned = run(&[
        "--commands",
        s(&commands),
        "--out",
        s(&d.join("achieved.csv")),
    ]);
    let pos = |v: &Value| v["metrics"]["pos_rad"].as_f64().unwrap();
    assert!(pos(&baseline) > 0.0 && pos(&learned) > 0.0);
    assert!(
        pos(&learned) < pos(&baseline),
        "learned {} vs baseline {}",
        pos(&learned),
        pos(&baseline)
    );
    let achieved = std::fs::read_to_string(d.join("achieved.csv")).unwrap();
    let header = achieved.lines().next().unwrap();
    assert!(
        header.starts_with("record,sample,time,desired_pos_j1"),
        "{header}"
    );

    // The model knows its robot: a forward model is refused for feed-forward.
    let fin = d.join("fin.safetensors");
    ok(&[
        "train",
        "--model",
        "fin",
        "--data",
        s(&data),
        "--quick",
        "--quiet",
        "--out",
        s(&fin),
    ]);
    let out = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args([
            "feedforward",
            "--model",
            s(&fin),
            "--in",
            s(&desired),
            "--out",
            s(&d.join("x.csv")),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("forward model"));
    assert!(!d.join("x.csv").exists());
}
