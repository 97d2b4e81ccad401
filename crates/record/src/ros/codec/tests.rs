//! Codec unit tests: round trips, exact CDR bytes, and no-panic on any bytes.

use super::{decode, encode};
use crate::ros::error::{DecodeErrorKind, Encoding};
use crate::ros::msgs::*;
use crate::ros::time::{Duration, Header, Time};

fn samples() -> Vec<RosMsg> {
    let point = JointTrajectoryPoint {
        positions: vec![1.0, -2.5],
        velocities: vec![],
        accelerations: vec![0.25, 0.5],
        effort: vec![],
        time_from_start: Duration::from_nanos(-1_250_000_000),
    };
    let header = Header {
        seq: 0,
        stamp: Time::from_nanos(1_700_000_000_123_456_789),
        frame_id: "base".into(),
    };
    let traj = JointTrajectory {
        header: header.clone(),
        joint_names: vec!["a".into(), "bé".into()],
        points: vec![point.clone(); 2],
    };
    let md = MultiDofJointTrajectoryPoint {
        transforms: vec![Transform {
            translation: [1.0, 2.0, 3.0],
            rotation: [0.0, 0.0, 0.0, 1.0],
        }],
        velocities: vec![Twist::default()],
        accelerations: vec![],
        time_from_start: Duration::from_nanos(7),
    };
    let classic = JointTrajectoryControllerState {
        header: header.clone(),
        joint_names: vec!["a".into(), "b".into()],
        desired: point.clone(),
        actual: JointTrajectoryPoint::default(),
        error: point.clone(),
        jazzy: None,
    };
    let mut jazzy = classic.clone();
    jazzy.jazzy = Some(Box::new(ControllerStateJazzy {
        reference: point.clone(),
        multi_dof_joint_names: vec!["planar".into()],
        multi_dof_reference: md.clone(),
        multi_dof_actual: md,
        ..Default::default()
    }));
    vec![
        RosMsg::JointState(JointState {
            header: header.clone(),
            name: vec!["j1".into(), "j2".into(), "".into()],
            position: vec![0.1, 0.2, 0.3],
            velocity: vec![],
            effort: vec![1.0, 2.0, 3.0],
        }),
        RosMsg::JointTrajectory(traj.clone()),
        RosMsg::FollowJointTrajectoryActionGoal(Box::new(FollowJointTrajectoryActionGoal {
            header,
            goal_id: GoalId {
                stamp: Time::from_nanos(5),
                id: "g".into(),
            },
            goal: FollowJointTrajectoryGoal {
                trajectory: traj,
                path_tolerance: vec![JointTolerance {
                    name: "a".into(),
                    position: 0.1,
                    velocity: 0.2,
                    acceleration: 0.3,
                }],
                goal_tolerance: vec![],
                goal_time_tolerance: Duration::from_nanos(500),
            },
        })),
        RosMsg::JointTrajectoryControllerState(Box::new(classic)),
        RosMsg::JointTrajectoryControllerState(Box::new(jazzy)),
    ]
}

fn layout_of(m: &RosMsg) -> Option<StateLayout> {
    match m {
        RosMsg::JointTrajectoryControllerState(s) => Some(s.layout()),
        _ => None,
    }
}

#[test]
fn round_trip_both_encodings() {
    for enc in [Encoding::Cdr, Encoding::Ros1] {
        for m in samples() {
            let mut buf = Vec::new();
            encode(&m, enc, &mut buf).unwrap();
            let back = decode(m.kind(), layout_of(&m), enc, &buf).unwrap();
            assert_eq!(back, m, "{enc:?} {:?}", m.kind());
            if m.kind() == MsgKind::JointTrajectoryControllerState {
                // Unknown layout (no stored definition): guessed from the byte count.
                assert_eq!(
                    decode(m.kind(), None, enc, &buf).unwrap(),
                    m,
                    "{enc:?} guessed layout"
                );
            }
        }
    }
}

#[test]
fn cdr_bytes_are_exact() {
    // JointState{stamp 1 s + 2 ns, frame "xyzw", name ["a"], position [0.5]} as rmw
    // writes it: the f64 array is aligned to 8 relative to the byte after the header.
    let m = RosMsg::JointState(JointState {
        header: Header {
            seq: 0,
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "xyzw".into(),
        },
        name: vec!["a".into()],
        position: vec![0.5],
        velocity: vec![],
        effort: vec![],
    });
    let mut buf = Vec::new();
    encode(&m, Encoding::Cdr, &mut buf).unwrap();
    let mut want = vec![0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]; // encapsulation, sec, nanosec
    want.extend([5, 0, 0, 0, b'x', b'y', b'z', b'w', 0, 0, 0, 0]); // frame_id: len 5, "xyzw\0", pad
    want.extend([1, 0, 0, 0, 2, 0, 0, 0, b'a', 0, 0, 0]); // 1 name: len 2, "a\0", pad
    want.extend([1, 0, 0, 0, 0, 0, 0, 0]); // 1 position, pad to 8 (payload offset 40)
    want.extend(0.5f64.to_le_bytes());
    want.extend([0, 0, 0, 0, 0, 0, 0, 0]); // empty velocity, effort: no padding
    assert_eq!(buf, want);
}

#[test]
fn errors_carry_field_path() {
    let m = &samples()[1];
    let mut buf = Vec::new();
    encode(m, Encoding::Ros1, &mut buf).unwrap();
    let e = decode(m.kind(), None, Encoding::Ros1, &buf[..buf.len() - 3]).unwrap_err();
    assert_eq!(e.field, "points[1].time_from_start");
    assert_eq!(e.msg_type, "trajectory_msgs/JointTrajectory");
    assert!(
        matches!(e.kind, DecodeErrorKind::Truncated { need: 4, have: 1 }),
        "{e}"
    );
    let mut extra = buf.clone();
    extra.push(0);
    assert!(matches!(
        decode(m.kind(), None, Encoding::Ros1, &extra)
            .unwrap_err()
            .kind,
        DecodeErrorKind::TrailingBytes { count: 1 }
    ));
    let bad = decode(MsgKind::JointState, None, Encoding::Cdr, &[0, 7, 0, 0]).unwrap_err();
    assert!(matches!(
        bad.kind,
        DecodeErrorKind::BadEncapsulation { bytes: [0, 7] }
    ));
}

#[test]
fn big_endian_cdr_decodes() {
    // Header stamp {sec 3, nanosec 4}, frame "x", no names, no arrays; big endian.
    let mut b = vec![
        0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 4, 0, 0, 0, 2, b'x', 0, 0, 0,
    ];
    b.extend([0u8; 16]);
    match decode(MsgKind::JointState, None, Encoding::Cdr, &b).unwrap() {
        RosMsg::JointState(s) => assert_eq!(
            (s.header.stamp, s.header.frame_id.as_str()),
            (Time { sec: 3, nanosec: 4 }, "x")
        ),
        other => panic!("{other:?}"),
    }
}

/// Every single-byte change, every truncation and random bytes: errors only, no panic.
#[test]
fn no_panic_on_mutated_bodies() {
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for enc in [Encoding::Cdr, Encoding::Ros1] {
        for m in samples() {
            let mut buf = Vec::new();
            encode(&m, enc, &mut buf).unwrap();
            for layout in [None, Some(StateLayout::Classic), Some(StateLayout::Jazzy)] {
                for cut in 0..buf.len() {
                    let _ = decode(m.kind(), layout, enc, &buf[..cut]);
                }
                for i in 0..buf.len() {
                    for v in [0x00, 0xff, 0x7f, 0x80, buf[i] ^ 1] {
                        let mut b = buf.clone();
                        b[i] = v;
                        let _ = decode(m.kind(), layout, enc, &b);
                    }
                }
                for _ in 0..200 {
                    let len = (rand() % 300) as usize;
                    let b: Vec<u8> = (0..len).map(|_| rand() as u8).collect();
                    let _ = decode(m.kind(), layout, enc, &b);
                }
            }
        }
    }
}

#[test]
fn time_normalisation() {
    assert_eq!(
        Duration::from_parts(1, -1),
        Duration {
            sec: 0,
            nanosec: 999_999_999
        }
    );
    assert_eq!(
        Duration::from_nanos(-1),
        Duration {
            sec: -1,
            nanosec: 999_999_999
        }
    );
    assert_eq!(
        Time::from_parts(0, 2_500_000_000),
        Time {
            sec: 2,
            nanosec: 500_000_000
        }
    );
    assert_eq!(Time { sec: 2, nanosec: 5 }.as_nanos(), 2_000_000_005);
}
