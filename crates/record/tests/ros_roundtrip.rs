//! write → read round trips for both writers, and writer error cases.

mod ros_common;

use record::ros::*;

fn header(ns: i64, frame: &str) -> Header {
    Header {
        seq: 0,
        stamp: Time::from_nanos(ns),
        frame_id: frame.into(),
    }
}

fn point(k: usize, t_ns: i64, full: bool) -> JointTrajectoryPoint {
    let v = |s: f64| (0..k).map(|i| s * (i as f64 + 0.5)).collect::<Vec<_>>();
    JointTrajectoryPoint {
        positions: v(0.1),
        velocities: if full { v(-0.2) } else { vec![] },
        accelerations: if full { v(0.3) } else { vec![] },
        effort: vec![],
        time_from_start: Duration::from_nanos(t_ns),
    }
}

fn names(n: usize, rot: usize) -> Vec<String> {
    let mut v: Vec<String> = (0..n).map(|i| format!("joint_{i}")).collect();
    v.rotate_left(rot % n.max(1));
    v
}

/// Messages covering every type and the awkward cases (reordered and extra joints,
/// empty arrays, non-ASCII names, negative durations, multi-DOF fields).
fn sample(jazzy: bool, ros1: bool) -> Vec<Message> {
    let t0: i64 = 1_700_000_000_000_000_000;
    let mut out = Vec::new();
    for i in 0..50usize {
        let n = 7 + i % 3;
        let mut js = JointState {
            header: header(t0 + i as i64 * 1_000_000, "base"),
            name: names(n, i),
            position: (0..n).map(|j| (i * j) as f64 * 1e-3).collect(),
            velocity: if i % 2 == 0 { vec![0.5; n] } else { vec![] },
            effort: vec![],
        };
        if ros1 {
            js.header.seq = i as u32;
        }
        out.push(Message::new(
            "/joint_states",
            (t0 + i as i64 * 1_000_000 + 17) as u64,
            js,
        ));
    }
    let traj = JointTrajectory {
        header: header(t0, "wörld"),
        joint_names: names(9, 4),
        points: vec![point(9, 250_000_000, true), point(9, 500_000_000, false)],
    };
    out.push(Message::new("/cmd", t0 as u64 + 5, traj.clone()));
    let mut state = JointTrajectoryControllerState {
        header: header(t0 + 3, ""),
        joint_names: names(7, 2),
        desired: point(7, -1_500_000_000, true),
        actual: point(7, 0, false),
        error: point(7, 1, true),
        jazzy: None,
    };
    if jazzy {
        let md = MultiDofJointTrajectoryPoint {
            transforms: vec![Transform {
                translation: [1.0, 2.0, 3.0],
                rotation: [0.0, 0.0, 0.0, 1.0],
            }],
            velocities: vec![Twist {
                linear: [0.1, 0.2, 0.3],
                angular: [0.4, 0.5, 0.6],
            }],
            accelerations: vec![],
            time_from_start: Duration::from_nanos(42),
        };
        state.desired = JointTrajectoryPoint::default();
        state.jazzy = Some(Box::new(ControllerStateJazzy {
            reference: point(7, 3, true),
            feedback: point(7, 4, false),
            output: point(7, 5, true),
            multi_dof_joint_names: vec!["planar".into()],
            multi_dof_reference: md.clone(),
            multi_dof_feedback: md.clone(),
            multi_dof_error: md.clone(),
            multi_dof_output: md.clone(),
            multi_dof_desired: MultiDofJointTrajectoryPoint::default(),
            multi_dof_actual: md,
        }));
    }
    out.push(Message::new("/state", t0 as u64 + 9, state));
    if ros1 {
        let goal = FollowJointTrajectoryActionGoal {
            header: header(t0 + 11, ""),
            goal_id: GoalId {
                stamp: Time::from_nanos(t0 + 11),
                id: "/move_group-1".into(),
            },
            goal: FollowJointTrajectoryGoal {
                trajectory: traj,
                path_tolerance: vec![JointTolerance {
                    name: "joint_0".into(),
                    position: 0.1,
                    velocity: 0.2,
                    acceleration: 0.0,
                }],
                goal_tolerance: vec![],
                goal_time_tolerance: Duration::from_nanos(500_000_000),
            },
        };
        out.push(Message::new("/goal", t0 as u64 + 11, goal));
    }
    out
}

fn read_back(path: &std::path::Path) -> Vec<Message> {
    let log = open(path).unwrap();
    log.messages::<&str>(&[])
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn by_topic(mut v: Vec<Message>) -> Vec<Message> {
    v.sort_by(|a, b| (&a.topic, a.log_time_ns).cmp(&(&b.topic, b.log_time_ns)));
    v
}

#[test]
fn mcap_round_trip_both_layouts() {
    let dir = tempfile::tempdir().unwrap();
    for jazzy in [false, true] {
        let path = dir.path().join(format!("rt_{jazzy}.mcap"));
        let msgs = sample(jazzy, false);
        write_mcap(&path, &msgs).unwrap();
        assert_eq!(
            by_topic(read_back(&path)),
            by_topic(msgs.clone()),
            "jazzy={jazzy}"
        );
        let log = open(&path).unwrap();
        let state = log
            .list()
            .unwrap()
            .iter()
            .find(|t| t.topic == "/state")
            .unwrap()
            .clone();
        let want = if jazzy {
            StateLayout::Jazzy
        } else {
            StateLayout::Classic
        };
        assert_eq!(state.layout, Some(want));
        assert_eq!(
            state.msg_type,
            "control_msgs/msg/JointTrajectoryControllerState"
        );
    }
}

#[test]
fn bag1_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rt.bag");
    let msgs = sample(false, true);
    write_bag1(&path, &msgs).unwrap();
    assert_eq!(read_back(&path), msgs);
    let log = open(&path).unwrap();
    let js = log
        .list()
        .unwrap()
        .iter()
        .find(|t| t.topic == "/joint_states")
        .unwrap()
        .clone();
    assert_eq!(
        (js.count, js.msg_type.as_str()),
        (50, "sensor_msgs/JointState")
    );
    assert!(ros_common::close(js.rate_hz.unwrap(), 1000.0, 1e-9));
}

#[test]
fn bag1_many_chunks_and_unindexed() {
    // > 768 KiB of messages forces several chunks; zeroing index_pos makes it unindexed.
    let big: Vec<Message> = (0..6000u64)
        .map(|i| {
            let js = JointState {
                header: header(i as i64 * 10_000_000, ""),
                name: names(12, i as usize),
                position: vec![i as f64; 12],
                velocity: vec![0.0; 12],
                effort: vec![1.0; 12],
            };
            Message::new("/joint_states", 1_000_000_000 + i * 10_000_000, js)
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.bag");
    write_bag1(&path, &big).unwrap();
    assert_eq!(read_back(&path), big);
    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes.windows(10).position(|w| w == b"index_pos=").unwrap() + 10;
    bytes[at..at + 8].fill(0);
    std::fs::write(&path, &bytes).unwrap();
    assert_eq!(read_back(&path), big);
}

#[test]
fn writers_reject_what_the_format_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let jazzy = sample(true, false)
        .into_iter()
        .find(|m| &*m.topic == "/state")
        .unwrap();
    let err = write_bag1(dir.path().join("a.bag"), [&jazzy]).unwrap_err();
    assert!(
        matches!(&err, RosError::Write { topic, .. } if topic == "/state"),
        "{err}"
    );

    let goal = sample(false, true)
        .into_iter()
        .find(|m| &*m.topic == "/goal")
        .unwrap();
    let err = write_mcap(dir.path().join("a.mcap"), [&goal]).unwrap_err();
    assert!(matches!(err, RosError::Write { .. }), "{err}");

    let js = Message::new("/x", 1, JointState::default());
    let jt = Message::new("/x", 2, JointTrajectory::default());
    assert!(matches!(
        write_mcap(dir.path().join("b.mcap"), [&js, &jt]),
        Err(RosError::Write { .. })
    ));
    assert!(matches!(
        write_bag1(dir.path().join("b.bag"), [&js, &jt]),
        Err(RosError::Write { .. })
    ));

    let mut far = JointState::default();
    far.header.stamp = Time {
        sec: 1 << 40,
        nanosec: 0,
    };
    let err = write_mcap(dir.path().join("c.mcap"), [Message::new("/x", 1, far)]).unwrap_err();
    assert!(
        matches!(&err, RosError::Write { field, .. } if field == "header.stamp"),
        "{err}"
    );
    // Nothing half-written: no output and no temporary file is left by any failure.
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_failed_write_keeps_the_previous_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = sample(false, true);
    let bad = [
        Message::new("/x", 1, JointState::default()),
        Message::new("/x", 2, JointTrajectory::default()),
    ];
    for name in ["keep.bag", "keep.mcap"] {
        let path = dir.path().join(name);
        let msgs: Vec<Message> = good
            .iter()
            .filter(|m| name.ends_with(".bag") || &*m.topic != "/goal")
            .cloned()
            .collect();
        let write = |p: &std::path::Path, m: &[Message]| {
            if name.ends_with(".bag") {
                write_bag1(p, m)
            } else {
                write_mcap(p, m)
            }
        };
        write(&path, &msgs).unwrap();
        let before = std::fs::read(&path).unwrap();
        assert!(write(&path, &bad).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before, "{name}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}
