//! Decode every fixture written by Python `rosbags` and compare with `expected.json`.

mod ros_common;

use record::ros::{
    self, JointState, JointTrajectory, LogFormat, Message, RosError, StateLayout, Storage,
};
use ros_common::{close, expected, fixtures, json};
use serde_json::Value;

fn entries() -> Vec<Value> {
    expected()["fixtures"]
        .as_array()
        .expect("fixtures list")
        .clone()
}

fn open(entry: &Value) -> ros::Log {
    let path = fixtures().join(entry["path"].as_str().unwrap());
    ros::open(&path).unwrap_or_else(|e| panic!("open {}: {e}", path.display()))
}

#[test]
fn every_fixture_lists_expected_topics() {
    for entry in entries() {
        let log = open(&entry);
        let name = entry["path"].as_str().unwrap();
        let listed = log.list().unwrap_or_else(|e| panic!("{name}: {e}"));
        let want = entry["topics"].as_object().unwrap();
        assert_eq!(listed.len(), want.len(), "{name}: topic count");
        for t in listed {
            let w = &want[&t.topic];
            assert_eq!(
                t.msg_type,
                w["type"].as_str().unwrap(),
                "{name} {}",
                t.topic
            );
            assert_eq!(t.count, w["count"].as_u64().unwrap(), "{name} {}", t.topic);
            match (t.rate_hz, w["rate_hz"].as_f64()) {
                (Some(a), Some(b)) => {
                    assert!(close(a, b, 1e-9), "{name} {}: rate {a} vs {b}", t.topic)
                }
                (a, b) => assert_eq!(a, b, "{name} {}: rate", t.topic),
            }
            if let Some(layout) = w.get("layout").and_then(Value::as_str) {
                let want = if layout == "jazzy" {
                    StateLayout::Jazzy
                } else {
                    StateLayout::Classic
                };
                assert_eq!(t.layout, Some(want), "{name} {}", t.topic);
            }
        }
        let format_ok = match log.format() {
            LogFormat::Ros1Bag => entry["kind"] == "ros1",
            LogFormat::Rosbag2(_) => entry["kind"] == "ros2",
        };
        assert!(format_ok, "{name}: format {:?}", log.format());
    }
}

#[test]
fn every_fixture_decodes_to_expected_values() {
    let mut checked = 0;
    for entry in entries() {
        let log = open(&entry);
        let name = entry["path"].as_str().unwrap();
        for (topic, want) in entry["topics"].as_object().unwrap() {
            let Some(exp) = want.get("messages") else {
                continue;
            };
            if exp["count"] == 0 {
                continue;
            }
            let msgs: Vec<Message> = log
                .messages(&[topic])
                .unwrap()
                .collect::<Result<_, _>>()
                .unwrap_or_else(|e| panic!("{name} {topic}: {e}"));
            assert_eq!(
                msgs.len() as u64,
                exp["count"].as_u64().unwrap(),
                "{name} {topic}"
            );
            for s in exp["samples"].as_array().unwrap() {
                let i = s["index"].as_u64().unwrap() as usize;
                let mut want = s.clone();
                want.as_object_mut().unwrap().remove("index");
                assert_eq!(json::message(&msgs[i]), want, "{name} {topic}[{i}]");
                checked += 1;
            }
            if let Some(sum) = exp.get("sum_position") {
                check_joint_state_totals(name, topic, &msgs, exp, sum.as_f64().unwrap());
            }
        }
    }
    assert!(checked >= 50, "only {checked} samples compared");
}

fn check_joint_state_totals(
    name: &str,
    topic: &str,
    msgs: &[Message],
    exp: &Value,
    sum_position: f64,
) {
    let states: Vec<&JointState> = msgs
        .iter()
        .map(|m| match &m.msg {
            ros::RosMsg::JointState(s) => s,
            other => panic!("{name} {topic}: {:?}", other.kind()),
        })
        .collect();
    let sum =
        |f: fn(&JointState) -> &Vec<f64>| states.iter().flat_map(|s| f(s).iter()).sum::<f64>();
    assert!(
        close(sum(|s| &s.position), sum_position, 1e-12),
        "{name} {topic}: sum position"
    );
    assert!(
        close(
            sum(|s| &s.velocity),
            exp["sum_velocity"].as_f64().unwrap(),
            1e-12
        ),
        "{name}: sum velocity"
    );
    let effort = exp["sum_effort"].as_f64().unwrap();
    assert!(
        close(sum(|s| &s.effort), effort, 1e-12) || effort == 0.0,
        "{name}: sum effort"
    );
    let n_names: usize = states.iter().map(|s| s.name.len()).sum();
    assert_eq!(
        n_names as u64,
        exp["n_names"].as_u64().unwrap(),
        "{name}: names"
    );
    let log_times: Vec<u64> = msgs.iter().map(|m| m.log_time_ns).collect();
    let stamps: Vec<i64> = states.iter().map(|s| s.header.stamp.as_nanos()).collect();
    assert_eq!(
        serde_json::to_value(&log_times).unwrap(),
        exp["log_times_ns"],
        "{name}: log times"
    );
    assert_eq!(
        serde_json::to_value(&stamps).unwrap(),
        exp["stamps_ns"],
        "{name}: stamps"
    );
    assert!(
        stamps.windows(2).any(|w| w[0] == w[1]),
        "{name}: fixture should hold duplicated stamps"
    );
}

#[test]
fn split_bag_reads_both_files_in_order() {
    let log = ros::open(fixtures().join("ros2/traj_js_split")).unwrap();
    assert_eq!(log.format(), LogFormat::Rosbag2(Storage::Mcap));
    assert_eq!(log.files().len(), 2);
    let js = log.read::<JointState>("/joint_states").unwrap();
    assert_eq!(js.len(), 150);
    assert!(js.windows(2).all(|w| w[0].log_time_ns <= w[1].log_time_ns));
    // Also readable through the metadata.yaml path and with it missing (directory scan).
    let via_yaml = ros::open(fixtures().join("ros2/traj_js_split/metadata.yaml")).unwrap();
    assert_eq!(
        via_yaml.read::<JointState>("/joint_states").unwrap().len(),
        150
    );
    let dir = tempfile::tempdir().unwrap();
    for f in log.files() {
        std::fs::copy(f, dir.path().join(f.file_name().unwrap())).unwrap();
    }
    let scanned = ros::open(dir.path()).unwrap();
    assert_eq!(scanned.read::<JointState>("/joint_states").unwrap(), js);
}

#[test]
fn single_storage_files_open_without_folder() {
    let db3 = ros::open(fixtures().join("ros2/traj_js_db3/traj_js_db3.db3")).unwrap();
    assert_eq!(
        db3.read::<JointTrajectory>("/arm_controller/joint_trajectory")
            .unwrap()
            .len(),
        4
    );
    let part = ros::open(fixtures().join("ros2/traj_js_split/traj_js_split_1.mcap")).unwrap();
    assert!(!part.read::<JointState>("/joint_states").unwrap().is_empty());
}

#[test]
fn typed_errors_name_topic_and_types() {
    let log = ros::open(fixtures().join("ros1/traj_js_lz4.bag")).unwrap();
    match log.read::<JointState>("/never_published") {
        Err(RosError::EmptyTopic { topic, .. }) => assert_eq!(topic, "/never_published"),
        other => panic!("{other:?}"),
    }
    match log.read::<JointTrajectory>("/joint_states") {
        Err(RosError::WrongType {
            expected, actual, ..
        }) => {
            assert_eq!(expected, "trajectory_msgs/JointTrajectory");
            assert_eq!(actual, "sensor_msgs/JointState");
        }
        other => panic!("{other:?}"),
    }
    match log.messages(&["/rosout_text"]) {
        Err(RosError::UnsupportedType { msg_type, .. }) => assert_eq!(msg_type, "std_msgs/String"),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("unsupported topic accepted"),
    }
    match log.messages(&["/nope"]) {
        Err(RosError::TopicNotFound { available, .. }) => {
            assert!(available.contains(&"/joint_states".to_string()))
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("missing topic accepted"),
    }
    let err = ros::open(fixtures().join("expected.json")).err().unwrap();
    assert!(matches!(err, RosError::UnknownFormat { .. }), "{err}");
    let err = ros::open(fixtures().join("no_such.bag")).err().unwrap();
    assert!(matches!(err, RosError::Io { .. }), "{err}");
}

#[test]
fn truncated_bag_yields_messages_then_truncated_error() {
    let bytes = std::fs::read(fixtures().join("ros1/traj_js_lz4.bag")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.bag");
    std::fs::write(&path, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let log = ros::open(&path).unwrap();
    let items: Vec<_> = log.messages::<&str>(&[]).unwrap().collect();
    let ok = items.iter().filter(|r| r.is_ok()).count();
    assert!(ok > 0, "no message before the cut");
    match items.last() {
        Some(Err(RosError::Truncated {
            path: p, offset, ..
        })) => {
            assert_eq!(p, &path);
            assert!(*offset > 0);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(log.list(), Err(RosError::Truncated { .. })));
}

#[test]
fn bad_message_error_names_field_and_time() {
    // Corrupt one JointState body inside an uncompressed ROS 2 MCAP written by us.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("one.bag");
    let js = JointState {
        name: vec!["a".into(), "b".into()],
        position: vec![1.0, 2.0],
        ..Default::default()
    };
    ros::write_bag1(&path, [Message::new("/js", 5_000_000_000, js)]).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    // The second name string "b" is preceded by its u32 length 1; make it huge.
    let needle = [1u8, 0, 0, 0, b'b'];
    let at = bytes.windows(5).position(|w| w == needle).unwrap();
    bytes[at + 3] = 0x40;
    std::fs::write(&path, &bytes).unwrap();
    let log = ros::open(&path).unwrap();
    let err = log.messages(&["/js"]).unwrap().next().unwrap().unwrap_err();
    match &err {
        RosError::BadMessage {
            topic,
            time_ns,
            source,
            ..
        } => {
            assert_eq!(topic, "/js");
            assert_eq!(*time_ns, 5_000_000_000);
            assert_eq!(source.field, "name[1]");
            assert_eq!(source.msg_type, "sensor_msgs/JointState");
        }
        other => panic!("{other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("/js") && text.contains("name[1]") && text.contains("5000000000"),
        "{text}"
    );
}
