//! Logs the way a real arm writes them: executed trajectories as a ROS bag
//! ([`write_execution_log`]) and planned motions as commands to replay ([`write_plan`]).
//!
//! An execution log holds, per trajectory, what a recorder on the robot would have caught:
//! - the command, one `JointTrajectory` (or, in a ROS 1 bag for Baxter and Sawyer, one
//!   `FollowJointTrajectoryActionGoal` on the trajectory action's goal topic) whose points are
//!   the command's rows, `dt` apart, with positions, velocities and accelerations;
//! - `JointState` at the sensor rate: the sensor's positions and velocity estimates (noise and
//!   quantisation included) from the trajectory's start until the recording ended;
//! - a JointTrajectoryController-style state at the same instants: the reference (the desired
//!   trajectory between its points as a controller interpolates it, [`super::interp`]), the
//!   feedback (the sensor) and their difference; jazzy layout in ROS 2, classic in ROS 1.
//!
//! Trajectory `i + 1` starts one command period after the last recorded sample of trajectory
//! `i`, on the command grid, so the stamps of every recording fall on its own grid. Each
//! message is logged [`LOG_DELAY_NS`] after its stamp, as a recorder receives it.

use std::path::Path;

use traj::Trajectory;

use super::interp::{Interpolant, Knots};
use super::{
    write_bag1, write_mcap, ControllerStateJazzy, Duration, FollowJointTrajectoryActionGoal,
    FollowJointTrajectoryGoal, GoalId, Header, JointState, JointTrajectory,
    JointTrajectoryControllerState, JointTrajectoryPoint, Message, RosError, Time,
};

/// Delay between a message's stamp and its log (receive) time (ns): 0.5 ms.
pub const LOG_DELAY_NS: i64 = 500_000;

/// Default start of a log: 2023-11-14T22:13:20Z (ns since the Unix epoch), within ROS 1's
/// 32-bit seconds.
pub const DEFAULT_START_NS: i64 = 1_700_000_000_000_000_000;

/// The topics of a log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogTopics {
    /// `sensor_msgs/JointState` feedback.
    pub joint_states: String,
    /// Commands.
    pub commands: String,
    /// Commands as ROS 1 `FollowJointTrajectoryActionGoal` instead of `JointTrajectory`.
    pub action_goals: bool,
    /// The JointTrajectoryController-style state.
    pub controller_state: String,
}

impl LogTopics {
    /// The topics a real `robot` logs: in a ROS 1 bag, Baxter's and Sawyer's SDK names
    /// (`/robot/joint_states`, `/robot/limb/<side>/follow_joint_trajectory/goal`, and a
    /// `/robot/limb/<side>/state` for the controller state, which those SDKs do not publish);
    /// otherwise ros2_control's (`/joint_states`, `/arm_controller/joint_trajectory`,
    /// `/arm_controller/controller_state`; in ROS 1 the controller's `command` and `state`).
    pub fn for_robot(robot: &str, ros1: bool) -> Self {
        let side = if robot.starts_with("sawyer") || robot.ends_with("_right") {
            "right"
        } else {
            "left"
        };
        if ros1 && (robot.starts_with("baxter") || robot.starts_with("sawyer")) {
            let limb = format!("/robot/limb/{side}");
            return Self {
                joint_states: "/robot/joint_states".into(),
                commands: format!("{limb}/follow_joint_trajectory/goal"),
                action_goals: true,
                controller_state: format!("{limb}/state"),
            };
        }
        let (cmd, state) = if ros1 {
            ("command", "state")
        } else {
            ("joint_trajectory", "controller_state")
        };
        Self {
            joint_states: "/joint_states".into(),
            commands: format!("/arm_controller/{cmd}"),
            action_goals: false,
            controller_state: format!("/arm_controller/{state}"),
        }
    }
}

/// Whether `path` is to be a ROS 1 bag (`.bag`) or a ROS 2 MCAP file (`.mcap`).
pub fn is_ros1_path(path: &Path) -> Result<bool, RosError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("bag") => Ok(true),
        Some(e) if e.eq_ignore_ascii_case("mcap") => Ok(false),
        _ => Err(RosError::UnknownFormat {
            path: path.to_path_buf(),
            detail: "a log to write must end in .bag (ROS 1) or .mcap (ROS 2)".into(),
        }),
    }
}

/// One executed trajectory.
#[derive(Clone, Copy, Debug)]
pub struct Executed<'a> {
    /// What was sent (rows `dt` apart, rad, rad/s, rad/s²).
    pub command: &'a Trajectory,
    /// What was asked for (the controller's reference), with the command's `dt` and joints.
    pub desired: &'a Trajectory,
    /// The sensor's positions (rad) and velocity estimates (rad/s) at the sensor rate from
    /// the start (row `k` at `k · sensed.dt`).
    pub sensed: &'a Trajectory,
}

/// Write `runs` as an execution log at `path` (`.bag`: ROS 1, `.mcap`: ROS 2), the first
/// starting at `start_ns` (ns since the Unix epoch). Messages are made as they are written:
/// memory stays flat however long the log.
pub fn write_execution_log(
    path: &Path,
    topics: &LogTopics,
    runs: &[Executed<'_>],
    start_ns: i64,
) -> Result<(), RosError> {
    let ros1 = is_ros1_path(path)?;
    for (i, r) in runs.iter().enumerate() {
        for (what, tr) in [
            ("command", r.command),
            ("desired", r.desired),
            ("sensed", r.sensed),
        ] {
            check(path, topics, i, what, tr)?;
            if tr.joints != r.desired.joints {
                let detail = format!("joints {:?}, desired has {:?}", tr.joints, r.desired.joints);
                return Err(write_error(
                    path,
                    &topics.commands,
                    &format!("{what} {i}"),
                    detail,
                ));
            }
        }
    }
    let mut starts = Vec::with_capacity(runs.len());
    let mut t = start_ns;
    for r in runs {
        starts.push(t);
        let step = ns(r.command.dt);
        let sensed = r.sensed.len() as i64 * ns(r.sensed.dt);
        t += (sensed + step - 1) / step * step;
    }
    let messages = runs
        .iter()
        .zip(starts)
        .enumerate()
        .flat_map(|(i, (r, t0))| run_messages(topics, ros1, i, r, t0));
    if ros1 {
        write_bag1(path, messages)
    } else {
        write_mcap(path, messages)
    }
}

/// Write `plan` as commands to replay at `path` (`.bag` or `.mcap`): one command per
/// trajectory on `topics.commands`, the first starting at `start_ns`, each next one `pause_s`
/// after the previous one's last point (time for the arm to settle).
pub fn write_plan(
    path: &Path,
    topics: &LogTopics,
    plan: &[Trajectory],
    start_ns: i64,
    pause_s: f64,
) -> Result<(), RosError> {
    let ros1 = is_ros1_path(path)?;
    if !(pause_s.is_finite() && pause_s >= 0.0) {
        return Err(write_error(
            path,
            &topics.commands,
            "pause_s",
            format!("{pause_s} s"),
        ));
    }
    let mut t = start_ns;
    let mut messages = Vec::with_capacity(plan.len());
    for (i, tr) in plan.iter().enumerate() {
        check(path, topics, i, "plan", tr)?;
        messages.push(command_message(topics, ros1, i, tr, t));
        t += ns(tr.duration()) + ns(pause_s);
    }
    if ros1 {
        write_bag1(path, &messages)
    } else {
        write_mcap(path, &messages)
    }
}

fn ns(s: f64) -> i64 {
    (s * 1e9).round() as i64
}

fn write_error(path: &Path, topic: &str, field: &str, detail: String) -> RosError {
    RosError::Write {
        path: path.to_path_buf(),
        topic: topic.into(),
        field: field.into(),
        detail,
    }
}

/// A trajectory that can be written: consistent, finite, at least one row.
fn check(
    path: &Path,
    topics: &LogTopics,
    index: usize,
    what: &str,
    tr: &Trajectory,
) -> Result<(), RosError> {
    tr.validate().map_err(|e| {
        write_error(
            path,
            &topics.commands,
            &format!("{what} trajectory {index}"),
            e.to_string(),
        )
    })
}

fn header(t_ns: i64) -> Header {
    Header {
        seq: 0,
        stamp: Time::from_nanos(t_ns),
        frame_id: String::new(),
    }
}

fn row(m: &nalgebra::DMatrix<f64>, r: usize) -> Vec<f64> {
    m.row(r).iter().copied().collect()
}

/// The command of trajectory `index`, starting at `t0`, as the topics want it.
fn command_message(
    topics: &LogTopics,
    ros1: bool,
    index: usize,
    tr: &Trajectory,
    t0: i64,
) -> Message {
    let dt = ns(tr.dt);
    let traj = JointTrajectory {
        header: header(t0),
        joint_names: tr.joints.clone(),
        points: (0..tr.len())
            .map(|k| JointTrajectoryPoint {
                positions: row(&tr.pos, k),
                velocities: row(&tr.vel, k),
                accelerations: row(&tr.acc, k),
                effort: Vec::new(),
                time_from_start: Duration::from_nanos(k as i64 * dt),
            })
            .collect(),
    };
    let log_ns = (t0 + LOG_DELAY_NS) as u64;
    if ros1 && topics.action_goals {
        let goal = FollowJointTrajectoryActionGoal {
            header: header(t0),
            goal_id: GoalId {
                stamp: Time::from_nanos(t0),
                id: format!("/foresight-{}-{t0}", index + 1),
            },
            goal: FollowJointTrajectoryGoal {
                trajectory: traj,
                path_tolerance: Vec::new(),
                goal_tolerance: Vec::new(),
                goal_time_tolerance: Duration::from_nanos(100_000_000),
            },
        };
        Message::new(&topics.commands, log_ns, goal)
    } else {
        Message::new(&topics.commands, log_ns, traj)
    }
}

/// Every message of one run, in log-time order.
fn run_messages(
    topics: &LogTopics,
    ros1: bool,
    index: usize,
    r: &Executed<'_>,
    t0: i64,
) -> Vec<Message> {
    let d = r.desired;
    let dt = ns(d.dt);
    let reference = Interpolant::new(Knots {
        t_ns: (0..d.len() as i64).map(|k| k * dt).collect(),
        pos: d.pos.clone(),
        vel: Some(d.vel.clone()),
        acc: Some(d.acc.clone()),
    })
    .expect("a validated trajectory has knots");
    let n = d.dof();
    let s = r.sensed;
    let mut out = Vec::with_capacity(1 + 2 * s.len());
    out.push(command_message(topics, ros1, index, r.command, t0));
    let (mut p, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..s.len() {
        let since = ns(k as f64 * s.dt);
        let t = t0 + since;
        let log_ns = (t + LOG_DELAY_NS) as u64;
        let (pos, vel) = (row(&s.pos, k), row(&s.vel, k));
        reference.sample(since, &mut p, &mut v, &mut a);
        let js = JointState {
            header: header(t),
            name: s.joints.clone(),
            position: pos.clone(),
            velocity: vel.clone(),
            effort: Vec::new(),
        };
        out.push(Message::new(&topics.joint_states, log_ns, js));
        let tfs = Duration::from_nanos(since);
        let set = JointTrajectoryPoint {
            positions: p.clone(),
            velocities: v.clone(),
            accelerations: a.clone(),
            effort: Vec::new(),
            time_from_start: tfs,
        };
        let error = JointTrajectoryPoint {
            positions: p.iter().zip(&pos).map(|(x, y)| x - y).collect(),
            velocities: v.iter().zip(&vel).map(|(x, y)| x - y).collect(),
            time_from_start: tfs,
            ..Default::default()
        };
        let fb = JointTrajectoryPoint {
            positions: pos,
            velocities: vel,
            time_from_start: tfs,
            ..Default::default()
        };
        let mut state = JointTrajectoryControllerState {
            header: header(t),
            joint_names: d.joints.clone(),
            error,
            ..Default::default()
        };
        if ros1 {
            state.desired = set;
            state.actual = fb;
        } else {
            state.jazzy = Some(Box::new(ControllerStateJazzy {
                reference: set,
                feedback: fb,
                ..Default::default()
            }));
        }
        out.push(Message::new(&topics.controller_state, log_ns, state));
    }
    out
}
