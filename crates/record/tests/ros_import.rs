//! `record::import` on synthetic logs with analytic content: values against the closed form
//! and the interpolation error bound, segmenting and settling, and every kind of bad log.

mod ros_common;

use std::path::{Path, PathBuf};

use record::import::{self, ImportError, ImportOptions, Source};
use record::ros::{self, Message, RosError, RosMsg};
use ros_common::synth::{self, Motion, LAG, T0};

const DT: f64 = 0.05;

fn write(dir: &Path, name: &str, msgs: &[Message]) -> PathBuf {
    let path = dir.join(name);
    if name.ends_with(".bag") {
        ros::write_bag1(&path, msgs).unwrap();
    } else {
        ros::write_mcap(&path, msgs).unwrap();
    }
    path
}

/// Three motions, each starting where the one before ends.
fn motions() -> Vec<Motion> {
    Motion::chain(vec![
        Motion::new(1.5, 1.0),
        Motion::new(2.0, -0.8),
        Motion::new(1.2, 0.5),
    ])
}

/// Whether `t` (s from a motion's start) is within `h` of a kink of θ̇a (where θ̈a jumps).
fn near_kink(m: &Motion, t: f64, h: f64) -> bool {
    [LAG, m.t + LAG].iter().any(|k| (t - k).abs() < h)
}

/// The import of a 100 Hz JointState stream 3 ms off the grid: desired exact, achieved within
/// the linear-interpolation bound |e| ≤ h²/8 · max|f''| (h = 10 ms) of the closed form, where
/// f is θa for positions and θ̇a for velocities (Lipschitz bound h/2 · max|θ̈a| next to the
/// kinks of θ̇a at the start and end of the motion).
#[test]
fn resampled_feedback_is_within_the_interpolation_bound() {
    let dir = tempfile::tempdir().unwrap();
    let ms = motions();
    let log = synth::log(&ms, 1.0, 10_000_000, 3_000_000, true);
    for name in ["a.mcap", "a.bag"] {
        let path = write(dir.path(), name, &log.messages);
        let (data, report) =
            import::import(&path, &synth::arm(), &ImportOptions::default()).unwrap();
        assert_eq!(
            report.source,
            Source::Commands {
                commands: "/cmd".into(),
                feedback: "/joint_states".into()
            }
        );
        assert!(report.skipped.is_empty(), "{:?}", report.skipped);
        assert_eq!(data.records.len(), 3);
        assert_eq!(data.meta.profile, "real");
        assert_eq!(data.meta.joints, synth::joints());
        let h = 0.01;
        for (m, r) in ms.iter().zip(&data.records) {
            let w = std::f64::consts::PI / m.t;
            assert_eq!(r.desired.len(), (m.t / DT).round() as usize + 1);
            assert_eq!(r.command, r.desired);
            for j in 0..3 {
                let amax = m.a[j].abs() * w * w;
                let jmax = amax * w;
                for k in 0..r.achieved.len() {
                    let t = k as f64 * DT;
                    if k < r.desired.len() {
                        let d = m.desired(j, t);
                        for (c, got) in [
                            r.desired.pos[(k, j)],
                            r.desired.vel[(k, j)],
                            r.desired.acc[(k, j)],
                        ]
                        .into_iter()
                        .enumerate()
                        {
                            assert!(
                                (got - d[c]).abs() < 1e-12,
                                "desired {c} at {t}: {got} vs {}",
                                d[c]
                            );
                        }
                    }
                    let a = m.achieved(j, t);
                    let bound_p = h * h / 8.0 * amax + 1e-12;
                    let e = (r.achieved.pos[(k, j)] - a[0]).abs();
                    assert!(
                        e <= bound_p,
                        "{name} pos j{j} t={t}: {e} > {bound_p} ({} vs {})",
                        r.achieved.pos[(k, j)],
                        a[0]
                    );
                    let bound_v = if near_kink(m, t, h) {
                        h / 2.0 * amax
                    } else {
                        h * h / 8.0 * jmax
                    } + 1e-12;
                    let e = (r.achieved.vel[(k, j)] - a[1]).abs();
                    assert!(e <= bound_v, "{name} vel j{j} t={t}: {e} > {bound_v}");
                }
            }
            // Extra time: the settle rule on the closed form (0.5°, dwell 0.25 s).
            let target: Vec<f64> = (0..3).map(|j| m.desired(j, m.t)[0]).collect();
            let inside = |k: usize| {
                (0..3).all(|j| (m.achieved(j, k as f64 * DT)[0] - target[j]).abs() <= 0.008727)
            };
            let end = r.desired.len() - 1;
            let first = (end..).find(|&k| (k..=k + 5).all(inside)).unwrap();
            assert!(
                (r.extra_s - (first - end) as f64 * DT).abs() < 1e-12,
                "{} vs {first}",
                r.extra_s
            );
            assert_eq!(r.achieved.len(), first + 5 + 1);
        }
    }
}

/// Without velocities in the messages (1 kHz), θ̇a is the spline derivative of the resampled
/// position: within 2e-3 rad/s of the closed form away from the kinks (the not-a-knot spline
/// through 20 Hz samples of a smooth motion; cos-shaped motions of 1.2–2 s here).
#[test]
fn missing_velocities_are_differentiated() {
    let dir = tempfile::tempdir().unwrap();
    let ms = motions();
    let log = synth::log(&ms, 1.0, 1_000_000, 0, false);
    let path = write(dir.path(), "b.mcap", &log.messages);
    let (data, _) = import::import(&path, &synth::arm(), &ImportOptions::default()).unwrap();
    for (m, r) in ms.iter().zip(&data.records) {
        for k in 2..r.achieved.len() - 2 {
            let t = k as f64 * DT;
            if near_kink(m, t, 2.0 * DT) {
                continue;
            }
            for j in 0..3 {
                let e = (r.achieved.vel[(k, j)] - m.achieved(j, t)[1]).abs();
                assert!(e < 2e-3, "t={t} j{j}: {e}");
            }
        }
    }
}

/// Awkward logs give the same dataset: duplicated stamps, messages of another publisher
/// (no arm joint) on the feedback topic, and a split of the log into two MCAP files.
#[test]
fn duplicates_and_other_publishers_change_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth::log(&motions(), 1.0, 10_000_000, 3_000_000, true);
    let base = write(dir.path(), "base.mcap", &log.messages);
    let (want, _) = import::import(&base, &synth::arm(), &ImportOptions::default()).unwrap();

    let mut odd = Vec::new();
    for (i, m) in log.messages.iter().enumerate() {
        odd.push(m.clone());
        if let RosMsg::JointState(js) = &m.msg {
            if i % 9 == 0 {
                odd.push(Message::new("/joint_states", m.log_time_ns + 1, js.clone()));
            }
            if i % 13 == 0 {
                let mut g = js.clone();
                g.name = vec!["gripper_l".into(), "gripper_r".into()];
                g.position = vec![0.01, 0.02];
                g.velocity = vec![];
                g.header.stamp = ros::Time::from_nanos(g.header.stamp.as_nanos() + 1);
                odd.push(Message::new("/joint_states", m.log_time_ns + 2, g));
            }
        }
    }
    let path = write(dir.path(), "odd.bag", &odd);
    let (got, report) = import::import(&path, &synth::arm(), &ImportOptions::default()).unwrap();
    assert!(report.duplicates > 10);
    assert_eq!(got, want);

    // Split into a rosbag2 folder of two MCAP files.
    let split = dir.path().join("split");
    std::fs::create_dir(&split).unwrap();
    let half = log.messages.len() / 2;
    ros::write_mcap(split.join("split_0.mcap"), &log.messages[..half]).unwrap();
    ros::write_mcap(split.join("split_1.mcap"), &log.messages[half..]).unwrap();
    let (got, _) = import::import(&split, &synth::arm(), &ImportOptions::default()).unwrap();
    assert_eq!(got, want);
}

#[test]
fn log_time_shifts_the_feedback_by_the_receive_delay() {
    let dir = tempfile::tempdir().unwrap();
    let ms = motions();
    let log = synth::log(&ms, 1.0, 10_000_000, 0, true);
    let path = write(dir.path(), "c.mcap", &log.messages);
    let stamp = import::import(&path, &synth::arm(), &ImportOptions::default())
        .unwrap()
        .0;
    let options = ImportOptions {
        log_time: true,
        ..ImportOptions::default()
    };
    let logged = import::import(&path, &synth::arm(), &options).unwrap().0;
    // Commands are logged at their stamp, feedback 0.3 ms late: the log-time grid sees the
    // arm 0.3 ms earlier, |Δθ| ≤ 0.3 ms · max|θ̇a| (≤ 0.55 rad/s here) plus interpolation.
    let mut max = 0.0f64;
    for (a, b) in stamp.records.iter().zip(&logged.records) {
        let rows = a.achieved.len().min(b.achieved.len());
        for k in 0..rows {
            for j in 0..3 {
                max = max.max((a.achieved.pos[(k, j)] - b.achieved.pos[(k, j)]).abs());
            }
        }
    }
    assert!(max > 1e-6 && max < 0.3e-3 * 0.6 + 1e-4, "{max}");
}

#[test]
fn a_trajectory_cut_short_by_the_next_is_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let ms = motions();
    let mut log = synth::log(&ms, 1.0, 10_000_000, 3_000_000, true);
    // The second command now starts 0.5 s into the first one.
    for m in &mut log.messages {
        if let RosMsg::JointTrajectory(t) = &mut m.msg {
            if t.header.stamp.as_nanos() == log.starts[1] {
                t.header.stamp = ros::Time::from_nanos(T0 + 500_000_000);
            }
        }
    }
    let path = write(dir.path(), "d.mcap", &log.messages);
    let (data, report) = import::import(&path, &synth::arm(), &ImportOptions::default()).unwrap();
    assert_eq!(data.records.len(), 2);
    assert_eq!(report.skipped.len(), 1);
    assert_eq!(report.skipped[0].index, 0);
    assert!(
        report.skipped[0].reason.contains("next trajectory"),
        "{:?}",
        report.skipped
    );
}

/// Run an import expected to fail.
fn fails(path: &Path, options: &ImportOptions) -> ImportError {
    match import::import(path, &synth::arm(), options) {
        Ok(_) => panic!("{} imported", path.display()),
        Err(e) => e,
    }
}

fn joint_state_mut(m: &mut Message) -> Option<&mut ros::JointState> {
    match &mut m.msg {
        RosMsg::JointState(js) => Some(js),
        _ => None,
    }
}

#[test]
fn bad_logs_are_typed_errors_naming_file_topic_time_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth::log(&motions(), 1.0, 10_000_000, 3_000_000, true);
    let default = ImportOptions::default();
    let js_at = |msgs: &[Message], n: usize| {
        msgs.iter()
            .enumerate()
            .filter(|(_, m)| matches!(m.msg, RosMsg::JointState(_)))
            .nth(n)
            .map(|(i, _)| i)
            .unwrap()
    };

    // Non-monotonic stamps.
    let mut msgs = log.messages.clone();
    let (i, k) = (js_at(&msgs, 50), js_at(&msgs, 51));
    let (a, b) = (msgs[i].msg.header().stamp, msgs[k].msg.header().stamp);
    joint_state_mut(&mut msgs[i]).unwrap().header.stamp = b;
    joint_state_mut(&mut msgs[k]).unwrap().header.stamp = a;
    let path = write(dir.path(), "mono.mcap", &msgs);
    match fails(&path, &default) {
        ImportError::NonMonotonic {
            path: p,
            topic,
            time_ns,
            field,
            back_ns,
        } => {
            assert_eq!(
                (p, topic.as_str(), field.as_str()),
                (path.clone(), "/joint_states", "header.stamp")
            );
            assert_eq!((time_ns, back_ns), (a.as_nanos(), 10_000_000));
        }
        e => panic!("{e}"),
    }

    // A gap of 0.3 s inside a recording.
    let mut msgs = log.messages.clone();
    let first = js_at(&msgs, 60);
    let gone: Vec<usize> = (60..90).map(|n| js_at(&log.messages, n)).collect();
    let resume = log.messages[js_at(&log.messages, 90)]
        .msg
        .header()
        .stamp
        .as_nanos();
    let _ = first;
    for i in gone.into_iter().rev() {
        msgs.remove(i);
    }
    let path = write(dir.path(), "gap.bag", &msgs);
    match fails(&path, &default) {
        ImportError::Gap {
            topic,
            time_ns,
            gap_s,
            limit_s,
            ..
        } => {
            assert_eq!(
                (topic.as_str(), time_ns, limit_s),
                ("/joint_states", resume, 0.1)
            );
            assert!((gap_s - 0.31).abs() < 1e-9, "{gap_s}");
        }
        e => panic!("{e}"),
    }
    let loose = ImportOptions {
        max_gap_s: 0.5,
        ..ImportOptions::default()
    };
    assert!(import::import(&path, &synth::arm(), &loose).is_ok());

    // NaN in a position.
    let mut msgs = log.messages.clone();
    let i = js_at(&msgs, 77);
    let js = joint_state_mut(&mut msgs[i]).unwrap();
    let col = js.name.iter().position(|n| n == "arm_joint_2").unwrap();
    js.position[col] = f64::NAN;
    let t = js.header.stamp.as_nanos();
    let path = write(dir.path(), "nan.mcap", &msgs);
    match fails(&path, &default) {
        ImportError::NonFinite {
            topic,
            time_ns,
            field,
            value,
            ..
        } => {
            assert_eq!(
                (topic.as_str(), time_ns, field.as_str()),
                ("/joint_states", t, "position[arm_joint_2]")
            );
            assert!(value.is_nan());
        }
        e => panic!("{e}"),
    }

    // A missing joint (the message has the others).
    let mut msgs = log.messages.clone();
    let i = js_at(&msgs, 33);
    let js = joint_state_mut(&mut msgs[i]).unwrap();
    let col = js.name.iter().position(|n| n == "arm_joint_3").unwrap();
    js.name.remove(col);
    js.position.remove(col);
    js.velocity.remove(col);
    let t = js.header.stamp.as_nanos();
    let path = write(dir.path(), "missing.mcap", &msgs);
    match fails(&path, &default) {
        ImportError::MissingJoint {
            topic,
            time_ns,
            joint,
            ..
        } => {
            assert_eq!(
                (topic.as_str(), time_ns, joint.as_str()),
                ("/joint_states", Some(t), "arm_joint_3")
            );
        }
        e => panic!("{e}"),
    }
    // An arm the log does not know at all.
    let mut other = synth::arm();
    other.joints[0] = "elbow".into();
    let path = write(dir.path(), "ok.mcap", &log.messages);
    match import::import(&path, &other, &default).unwrap_err() {
        ImportError::MissingJoint { topic, joint, .. } => {
            assert_eq!((topic.as_str(), joint.as_str()), ("/cmd", "elbow"));
        }
        e => panic!("{e}"),
    }

    // A wrong message type, a missing topic.
    let wrong = ImportOptions {
        commands: Some("/joint_states".into()),
        ..ImportOptions::default()
    };
    match fails(&path, &wrong) {
        ImportError::Log(RosError::WrongType { topic, actual, .. }) => {
            assert_eq!(
                (topic.as_str(), actual.as_str()),
                ("/joint_states", "sensor_msgs/msg/JointState")
            );
        }
        e => panic!("{e}"),
    }
    let absent = ImportOptions {
        joint_states: Some("/robot/joint_states".into()),
        ..ImportOptions::default()
    };
    assert!(matches!(
        fails(&path, &absent),
        ImportError::Log(RosError::TopicNotFound { .. })
    ));

    // A truncated file: the container error names it, no dataset comes back.
    let bag = write(dir.path(), "cut.bag", &log.messages);
    let bytes = std::fs::read(&bag).unwrap();
    std::fs::write(&bag, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let e = fails(&bag, &default);
    assert!(e.to_string().contains("cut.bag"), "{e}");
    assert!(matches!(e, ImportError::Log(_)), "{e}");

    // A NaN in a command point.
    let mut msgs = log.messages.clone();
    let c = msgs
        .iter()
        .position(|m| matches!(m.msg, RosMsg::JointTrajectory(_)))
        .unwrap();
    if let RosMsg::JointTrajectory(t) = &mut msgs[c].msg {
        let col = t
            .joint_names
            .iter()
            .position(|n| n == "arm_joint_1")
            .unwrap();
        t.points[3].velocities[col] = f64::INFINITY;
    }
    let path = write(dir.path(), "cmdnan.mcap", &msgs);
    match fails(&path, &default) {
        ImportError::NonFinite { topic, field, .. } => {
            assert_eq!(
                (topic.as_str(), field.as_str()),
                ("/cmd", "points[3].velocities[arm_joint_1]")
            );
        }
        e => panic!("{e}"),
    }
}

#[test]
fn an_empty_topic_is_an_error() {
    // The rosbags fixture has a JointTrajectory topic with no message.
    let path = ros_common::fixtures().join("ros2/traj_js_db3");
    let options = ImportOptions {
        commands: Some("/never_published".into()),
        ..ImportOptions::default()
    };
    let mut arm = synth::arm();
    arm.joints = (1..=7).map(|i| format!("arm_joint_{i}")).collect();
    arm.limits = vec![synth::limit(2.0); 7];
    match import::import(&path, &arm, &options).unwrap_err() {
        ImportError::Log(RosError::EmptyTopic { topic, .. }) => {
            assert_eq!(topic, "/never_published")
        }
        e => panic!("{e}"),
    }
}

/// A controller-state topic alone: motions found where the reference moves, the reference
/// as the desired trajectory, the feedback as the achieved one.
#[test]
fn controller_state_alone_is_segmented_by_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let ms = motions();
    let log = synth::log(&ms, 1.0, 10_000_000, 0, true);
    let mut starts = log.starts.iter();
    let _ = starts.next();
    let mut msgs = Vec::new();
    for m in &log.messages {
        let RosMsg::JointState(js) = &m.msg else {
            continue;
        };
        let t = js.header.stamp.as_nanos();
        let i = log.starts.iter().rposition(|&s| s <= t).unwrap_or(0);
        let since = (t - log.starts[i]) as f64 * 1e-9;
        let motion = &ms[i];
        let pick = |c: usize| -> Vec<f64> { (0..3).map(|j| motion.desired(j, since)[c]).collect() };
        let feedback: Vec<f64> = (0..3)
            .map(|j| {
                js.position[js
                    .name
                    .iter()
                    .position(|n| *n == synth::joints()[j])
                    .unwrap()]
            })
            .collect();
        let point = |pos: Vec<f64>, vel: Vec<f64>, acc: Vec<f64>| ros::JointTrajectoryPoint {
            positions: pos,
            velocities: vel,
            accelerations: acc,
            ..Default::default()
        };
        let state = ros::JointTrajectoryControllerState {
            header: js.header.clone(),
            joint_names: synth::joints(),
            desired: point(pick(0), pick(1), pick(2)),
            actual: point(feedback, vec![], vec![]),
            ..Default::default()
        };
        msgs.push(Message::new("/arm/state", m.log_time_ns, state));
    }
    let path = write(dir.path(), "state.bag", &msgs);
    let (data, report) = import::import(&path, &synth::arm(), &ImportOptions::default()).unwrap();
    assert_eq!(
        report.source,
        Source::ControllerState {
            topic: "/arm/state".into()
        }
    );
    assert_eq!(data.records.len(), 3, "{:?}", report.skipped);
    for (m, r) in ms.iter().zip(&data.records) {
        // The reference moves from the second message on: the motion starts at the first
        // (the held start) and its last change is at T, so the grid is the command's.
        assert_eq!(r.desired.len(), (m.t / DT).round() as usize + 1);
        for k in 0..r.desired.len() {
            for j in 0..3 {
                let d = m.desired(j, k as f64 * DT);
                assert!((r.desired.pos[(k, j)] - d[0]).abs() < 1e-12);
                assert!((r.desired.vel[(k, j)] - d[1]).abs() < 1e-12);
            }
        }
        let k = r.desired.len() / 2;
        assert!((r.achieved.pos[(k, 0)] - m.achieved(0, k as f64 * DT)[0]).abs() < 1e-12);
    }
}

#[test]
fn list_names_every_topic_and_the_joints_found() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth::log(&motions(), 1.0, 10_000_000, 0, true);
    let path = write(dir.path(), "l.bag", &log.messages);
    let topics = import::list(&path).unwrap();
    assert_eq!(topics.len(), 2);
    let cmd = &topics[0];
    assert_eq!((cmd.info.topic.as_str(), cmd.info.count), ("/cmd", 3));
    assert_eq!(cmd.info.msg_type, "trajectory_msgs/JointTrajectory");
    let mut want = synth::joints();
    want.push("gripper".into());
    let mut got = cmd.joints.clone();
    got.sort();
    assert_eq!(got, want);
    let js = &topics[1];
    assert!(js.joints.contains(&"head_pan".to_string()) && js.joints.len() == 4);
    assert!((js.info.rate_hz.unwrap() - 100.0).abs() < 0.1);
}

/// Mutated logs never panic the import (errors are fine).
#[test]
fn mutated_logs_never_panic_the_import() {
    let dir = tempfile::tempdir().unwrap();
    let log = synth::log(
        &[Motion::new(0.6, 1.0), Motion::new(0.5, 0.5)],
        0.6,
        10_000_000,
        0,
        true,
    );
    let iters: usize = std::env::var("ROS_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    for name in ["f.bag", "f.mcap"] {
        let path = write(dir.path(), name, &log.messages);
        let orig = std::fs::read(&path).unwrap();
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..iters {
            let mut b = orig.clone();
            for _ in 0..1 + next() % 6 {
                let i = (next() % b.len() as u64) as usize;
                b[i] ^= 1 << (next() % 8);
            }
            if next() % 4 == 0 {
                b.truncate((next() % b.len() as u64) as usize);
            }
            std::fs::write(&path, &b).unwrap();
            let _ = import::import(&path, &synth::arm(), &ImportOptions::default());
            let _ = import::list(&path);
        }
    }
}
