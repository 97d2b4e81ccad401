//! The log writers: `write_plan` puts each trajectory's rows into one command at the right
//! time; `write_execution_log` refuses what it cannot write and leaves no file.

use nalgebra::DMatrix;
use record::ros::{self, Executed, LogTopics, RosError, RosMsg};
use traj::Trajectory;

fn trajectory(rows: usize, phase: f64) -> Trajectory {
    let m = |c: usize| {
        DMatrix::from_fn(rows, 2, |r, j| {
            (r as f64 * 0.1 + j as f64 + phase + c as f64).sin()
        })
    };
    Trajectory {
        dt: 0.05,
        joints: vec!["a".into(), "b".into()],
        pos: m(0),
        vel: m(1),
        acc: m(2),
    }
}

#[test]
fn a_plan_is_one_command_per_trajectory_spaced_by_its_duration_and_the_pause() {
    let dir = tempfile::tempdir().unwrap();
    let plan = [
        trajectory(21, 0.0),
        trajectory(11, 1.0),
        trajectory(31, 2.0),
    ];
    for (robot, ext, goals) in [
        ("sawyer", "bag", true),
        ("ur5e", "mcap", false),
        ("ur5e", "bag", false),
    ] {
        let topics = LogTopics::for_robot(robot, ext == "bag");
        assert_eq!(topics.action_goals, goals);
        let path = dir.path().join(format!("plan_{robot}.{ext}"));
        ros::write_plan(&path, &topics, &plan, ros::DEFAULT_START_NS, 1.5).unwrap();
        let log = ros::open(&path).unwrap();
        let msgs: Vec<_> = log
            .messages(&[&topics.commands])
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(msgs.len(), 3);
        // Starts: 0, 1.0 + 1.5, 2.5 + 0.5 + 1.5 s.
        for (m, (tr, start_s)) in msgs.iter().zip(plan.iter().zip([0.0, 2.5, 4.5])) {
            let t = match &m.msg {
                RosMsg::FollowJointTrajectoryActionGoal(g) => &g.goal.trajectory,
                RosMsg::JointTrajectory(t) => t,
                other => panic!("{other:?}"),
            };
            let want = ros::DEFAULT_START_NS + (start_s * 1e9) as i64;
            assert_eq!(t.header.stamp.as_nanos(), want);
            assert_eq!(t.joint_names, tr.joints);
            assert_eq!(t.points.len(), tr.len());
            for (k, p) in t.points.iter().enumerate() {
                assert_eq!(p.time_from_start.as_nanos(), k as i64 * 50_000_000);
                assert_eq!(
                    p.positions,
                    tr.pos.row(k).iter().copied().collect::<Vec<_>>()
                );
                assert_eq!(
                    p.velocities,
                    tr.vel.row(k).iter().copied().collect::<Vec<_>>()
                );
            }
        }
    }
    assert_eq!(
        LogTopics::for_robot("sawyer", true).commands,
        "/robot/limb/right/follow_joint_trajectory/goal"
    );
    assert_eq!(
        LogTopics::for_robot("baxter_left", true).joint_states,
        "/robot/joint_states"
    );
}

#[test]
fn unwritable_logs_are_errors_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let topics = LogTopics::for_robot("ur5e", false);
    let d = trajectory(10, 0.0);
    let mut bad = trajectory(46, 0.0);
    bad.dt = 0.01;
    bad.pos[(7, 1)] = f64::NAN;
    let runs = [Executed {
        command: &d,
        desired: &d,
        sensed: &bad,
    }];
    let err = ros::write_execution_log(&dir.path().join("x.mcap"), &topics, &runs, 0).unwrap_err();
    assert!(
        matches!(&err, RosError::Write { field, .. } if field == "sensed trajectory 0"),
        "{err}"
    );
    let err = ros::write_execution_log(&dir.path().join("x.txt"), &topics, &runs, 0).unwrap_err();
    assert!(matches!(err, RosError::UnknownFormat { .. }), "{err}");
    let err = ros::write_plan(
        &dir.path().join("p.bag"),
        &topics,
        std::slice::from_ref(&d),
        0,
        f64::NAN,
    )
    .unwrap_err();
    assert!(matches!(err, RosError::Write { .. }), "{err}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
