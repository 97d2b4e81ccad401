//! The command topic: every `JointTrajectory` (or ROS 1 action goal) reduced to the arm's
//! joints, with its start time, checked.

use nalgebra::DMatrix;

use super::feedback::{Pick, Picker, Where};
use super::ImportError;
use crate::ros::interp::{Interpolant, Knots};
use crate::ros::{JointTrajectory, Log, RosError, RosMsg, Time};

/// One commanded trajectory.
pub(crate) struct Command {
    /// Index of the message on the topic.
    pub index: usize,
    /// Time of its first point (ns since the Unix epoch).
    pub start_ns: i64,
    /// Its points, times from the first point; `None` for an empty trajectory (a stop).
    pub path: Option<Interpolant>,
}

/// Every command on `topic`, in order. `log_time`: start at the receive time instead of the
/// stamp. A zero stamp means "start on receipt" (ROS): the action goal's stamp, else the log
/// time.
pub(crate) fn read(
    log: &Log,
    topic: &str,
    joints: &[String],
    log_time: bool,
) -> Result<Vec<Command>, ImportError> {
    let at = Where::new(log.path(), topic);
    let mut picker = Picker::new(joints);
    let mut out: Vec<Command> = Vec::new();
    for (index, m) in log.messages(&[topic])?.enumerate() {
        let m = m?;
        let (traj, outer) = match &m.msg {
            RosMsg::JointTrajectory(t) => (t, Time::default()),
            RosMsg::FollowJointTrajectoryActionGoal(g) => (&g.goal.trajectory, g.header.stamp),
            other => {
                let detail = format!("{:?} is not a command", other.kind());
                return Err(at.bad(m.log_time_ns as i64, "type", detail));
            }
        };
        let zero = Time::default();
        let base = match (log_time, traj.header.stamp, outer) {
            (false, s, _) if s != zero => s.as_nanos(),
            (false, _, s) if s != zero => s.as_nanos(),
            _ => m.log_time_ns as i64,
        };
        let command = command(&at, &mut picker, index, base, traj)?;
        if let Some(prev) = out.last() {
            if command.start_ns < prev.start_ns {
                return Err(ImportError::NonMonotonic {
                    path: at.path.clone(),
                    topic: at.topic.clone(),
                    time_ns: command.start_ns,
                    field: if log_time { "log time" } else { "header.stamp" }.into(),
                    back_ns: prev.start_ns.saturating_sub(command.start_ns),
                });
            }
        }
        out.push(command);
    }
    if out.is_empty() {
        return Err(RosError::EmptyTopic {
            path: at.path,
            topic: at.topic,
        }
        .into());
    }
    Ok(out)
}

fn command(
    at: &Where,
    picker: &mut Picker,
    index: usize,
    base_ns: i64,
    traj: &JointTrajectory,
) -> Result<Command, ImportError> {
    let Some(first) = traj.points.first() else {
        return Ok(Command {
            index,
            start_ns: base_ns,
            path: None,
        });
    };
    let names = &traj.joint_names;
    let cols = match picker.pick(names) {
        Pick::Found(i) => i.to_vec(),
        Pick::None(j) | Pick::Missing(j) => return Err(at.missing(Some(base_ns), j, names)),
    };
    let n = cols.len();
    let m = traj.points.len();
    let t0 = first.time_from_start.as_nanos();
    let start_ns = base_ns.saturating_add(t0);
    let has_vel = traj.points.iter().all(|p| !p.velocities.is_empty());
    let has_acc = has_vel && traj.points.iter().all(|p| !p.accelerations.is_empty());
    let (mut pos, mut vel, mut acc) = (
        DMatrix::zeros(m, n),
        DMatrix::zeros(m, n),
        DMatrix::zeros(m, n),
    );
    let mut t_ns = Vec::with_capacity(m);
    let mut row = Vec::with_capacity(n);
    for (i, p) in traj.points.iter().enumerate() {
        let t = p.time_from_start.as_nanos().saturating_sub(t0);
        if let Some(&last) = t_ns.last() {
            if t <= last {
                let detail = format!(
                    "{} s is not after the previous point's {} s",
                    (t + t0) as f64 * 1e-9,
                    (last + t0) as f64 * 1e-9
                );
                return Err(at.bad(start_ns, format!("points[{i}].time_from_start"), detail));
            }
        }
        t_ns.push(t);
        for (on, field, values, m) in [
            (true, "positions", &p.positions, &mut pos),
            (has_vel, "velocities", &p.velocities, &mut vel),
            (has_acc, "accelerations", &p.accelerations, &mut acc),
        ] {
            if !on {
                continue;
            }
            at.take(
                start_ns,
                &format!("points[{i}].{field}"),
                values,
                names,
                &cols,
                &mut row,
            )?;
            if row.is_empty() {
                let detail = "no positions".to_string();
                return Err(at.bad(start_ns, format!("points[{i}].{field}"), detail));
            }
            for (j, &v) in row.iter().enumerate() {
                m[(i, j)] = v;
            }
        }
    }
    let knots = Knots {
        t_ns,
        pos,
        vel: has_vel.then_some(vel),
        acc: has_acc.then_some(acc),
    };
    let path = Interpolant::new(knots).map_err(|e| at.bad(start_ns, "points", e.to_string()))?;
    Ok(Command {
        index,
        start_ns,
        path: Some(path),
    })
}
