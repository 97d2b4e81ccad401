//! Bags written by Foresight, for Python `rosbags` to read back:
//! `tests/fixtures/ros/make_fixtures.py check DIR` (run by `.ci/ros-clients.sh`).
//!
//! Writes to `DIR`:
//! - every `rosbags` fixture re-encoded with `write_bag1` / `write_mcap`, in its own ROS
//!   version and across (ROS 1 → MCAP, ROS 2 → bag);
//! - an execution log ([`ros::write_execution_log`], what `foresight collect --bag` writes)
//!   and a plan ([`ros::write_plan`]) in both formats;
//!
//! and `DIR/manifest.json` with every message as this crate reads it back, plus, for the
//! execution logs, the layout `check` verifies on its own (stamps, reference = command points
//! on the grid, feedback = JointState).
//!
//! `cargo run --release -p record --example ros_write_check -- /tmp/foresight_bags`

#[path = "../tests/ros_common/json.rs"]
mod json;

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;
use record::ros::{self, Executed, LogTopics, Message, MsgKind, RosMsg, StateLayout};
use serde_json::{json, Map, Value};
use traj::Trajectory;

const FIXTURES: [&str; 10] = [
    "ros1/traj_js_lz4.bag",
    "ros1/goal_js_bz2.bag",
    "ros1/state_none.bag",
    "ros1/import_goal_js.bag",
    "ros2/traj_js_split",
    "ros2/traj_js_db3",
    "ros2/state_humble.mcap",
    "ros2/state_jazzy_db3",
    "ros2/import_traj_js_split",
    "ros2/import_state_jazzy.mcap",
];

/// Can this message go into the other ROS version's format?
fn portable(m: &Message, to_ros1: bool) -> bool {
    match &m.msg {
        RosMsg::FollowJointTrajectoryActionGoal(_) => to_ros1,
        RosMsg::JointTrajectoryControllerState(s) => !to_ros1 || s.layout() == StateLayout::Classic,
        _ => true,
    }
}

fn manifest_entry(path: &str, ros1: bool, msgs: &[Message]) -> Value {
    let mut topics = Map::new();
    for m in msgs {
        let kind: MsgKind = m.msg.kind();
        let t = topics.entry(m.topic.to_string()).or_insert_with(|| {
            json!({"type": if ros1 { kind.ros1_name() } else { kind.ros2_name() }, "messages": []})
        });
        let mut j = json::message(m);
        if !ros1 {
            // ROS 2 headers have no seq; nothing else changes.
            j.as_object_mut().unwrap().remove("seq");
        }
        t["messages"].as_array_mut().unwrap().push(j);
    }
    json!({"path": path, "kind": if ros1 { "ros1" } else { "ros2" }, "topics": topics})
}

/// Read back everything in `path`.
fn read_back(path: &Path) -> Result<Vec<Message>, ros::RosError> {
    ros::open(path)?.messages::<&str>(&[])?.collect()
}

/// A smooth 20 Hz trajectory of `n` samples and its sensed trace at 100 Hz.
fn run(n: usize, k: f64) -> (Trajectory, Trajectory) {
    let joints: Vec<String> = ["left_s0", "left_s1", "left_e0"].map(String::from).to_vec();
    let f = |t: f64, j: usize| {
        [
            (k * t + j as f64).sin(),
            k * (k * t + j as f64).cos(),
            -k * k * (k * t + j as f64).sin(),
        ]
    };
    let traj = |dt: f64, rows: usize, lag: f64| {
        let m = |c: usize| DMatrix::from_fn(rows, 3, |r, j| f(r as f64 * dt - lag, j)[c]);
        Trajectory {
            dt,
            joints: joints.clone(),
            pos: m(0),
            vel: m(1),
            acc: m(2),
        }
    };
    (traj(0.05, n, 0.0), traj(0.01, (n + 3) * 5 - 4, 0.03))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: ros_write_check OUT_DIR")?,
    );
    std::fs::create_dir_all(&out)?;
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/ros");
    let mut bags = Vec::new();
    for rel in FIXTURES {
        let log = ros::open(fixtures.join(rel))?;
        let msgs: Vec<Message> = log.messages::<&str>(&[])?.collect::<Result<_, _>>()?;
        let stem = rel.replace(['/', '.'], "_");
        let src_ros1 = matches!(log.format(), ros::LogFormat::Ros1Bag);
        for to_ros1 in [true, false] {
            let keep: Vec<Message> = msgs
                .iter()
                .filter(|m| portable(m, to_ros1))
                .cloned()
                .collect();
            if keep.is_empty() {
                continue;
            }
            let name = format!(
                "{}{stem}.{}",
                if to_ros1 == src_ros1 { "" } else { "x_" },
                if to_ros1 { "bag" } else { "mcap" }
            );
            if to_ros1 {
                ros::write_bag1(out.join(&name), &keep)?;
            } else {
                ros::write_mcap(out.join(&name), &keep)?;
            }
            bags.push(manifest_entry(&name, to_ros1, &keep));
            println!("wrote {name} ({} messages)", keep.len());
        }
    }
    let runs = [run(30, 1.3), run(24, -0.9)];
    let executed: Vec<Executed> = runs
        .iter()
        .map(|(d, s)| Executed {
            command: d,
            desired: d,
            sensed: s,
        })
        .collect();
    for (robot, ext) in [
        ("baxter_left", "bag"),
        ("baxter_left", "mcap"),
        ("ur5e", "bag"),
    ] {
        let ros1 = ext == "bag";
        let topics = LogTopics::for_robot(robot, ros1);
        let name = format!("execution_{robot}.{ext}");
        ros::write_execution_log(&out.join(&name), &topics, &executed, ros::DEFAULT_START_NS)?;
        let mut entry = manifest_entry(&name, ros1, &read_back(&out.join(&name))?);
        entry["execution"] = json!({
            "joint_states": topics.joint_states, "commands": topics.commands,
            "controller_state": topics.controller_state, "dt_ns": 50_000_000,
            "sensor_dt_ns": 10_000_000, "delay_ns": ros::LOG_DELAY_NS,
        });
        bags.push(entry);
        println!("wrote {name}");
        let plan: Vec<Trajectory> = runs.iter().map(|r| r.0.clone()).collect();
        let name = format!("plan_{robot}.{ext}");
        ros::write_plan(&out.join(&name), &topics, &plan, ros::DEFAULT_START_NS, 2.0)?;
        bags.push(manifest_entry(&name, ros1, &read_back(&out.join(&name))?));
        println!("wrote {name}");
    }
    let manifest = serde_json::to_string(&json!({"bags": bags}))?;
    record::write_atomic(&out.join("manifest.json"), manifest.as_bytes())?;
    Ok(())
}
