//! Message layouts, decoded through [`WireRead`] (same code for CDR and ROS 1).

use super::cdr::CdrReader;
use super::ros1::Ros1Reader;
use super::{DResult, WireRead};
use crate::ros::error::{DecodeErrorKind, Encoding};
use crate::ros::msgs::*;

/// Decode one message body. `layout` is only used for the controller state; `None`
/// means "unknown" (no schema stored): the classic layout is tried first and the
/// jazzy one if bytes are left over.
pub(crate) fn decode(
    kind: MsgKind,
    layout: Option<StateLayout>,
    encoding: Encoding,
    data: &[u8],
) -> DResult<RosMsg> {
    let type_name = match encoding {
        Encoding::Cdr => kind.ros2_name(),
        Encoding::Ros1 => kind.ros1_name(),
    };
    let run = |layout: StateLayout| -> DResult<RosMsg> {
        match encoding {
            Encoding::Cdr => body(&mut CdrReader::new(data)?, kind, layout),
            Encoding::Ros1 => body(&mut Ros1Reader::new(data), kind, layout),
        }
    };
    let result = match layout {
        Some(l) => run(l),
        None if kind != MsgKind::JointTrajectoryControllerState => run(StateLayout::Classic),
        None => match run(StateLayout::Classic) {
            Err(e) if matches!(e.kind, DecodeErrorKind::TrailingBytes { .. }) => {
                run(StateLayout::Jazzy)
            }
            other => other,
        },
    };
    result.map_err(|e| e.of_type(type_name))
}

fn body<R: WireRead>(r: &mut R, kind: MsgKind, layout: StateLayout) -> DResult<RosMsg> {
    let msg = match kind {
        MsgKind::JointState => RosMsg::JointState(joint_state(r)?),
        MsgKind::JointTrajectory => RosMsg::JointTrajectory(joint_trajectory(r)?),
        MsgKind::FollowJointTrajectoryActionGoal => {
            RosMsg::FollowJointTrajectoryActionGoal(Box::new(action_goal(r)?))
        }
        MsgKind::JointTrajectoryControllerState => {
            RosMsg::JointTrajectoryControllerState(Box::new(controller_state(r, layout)?))
        }
    };
    r.finish()?;
    Ok(msg)
}

fn joint_state<R: WireRead>(r: &mut R) -> DResult<JointState> {
    Ok(JointState {
        header: r.header()?,
        name: r.string_seq("name")?,
        position: r.f64_seq("position")?,
        velocity: r.f64_seq("velocity")?,
        effort: r.f64_seq("effort")?,
    })
}

fn point<R: WireRead>(r: &mut R) -> DResult<JointTrajectoryPoint> {
    Ok(JointTrajectoryPoint {
        positions: r.f64_seq("positions")?,
        velocities: r.f64_seq("velocities")?,
        accelerations: r.f64_seq("accelerations")?,
        effort: r.f64_seq("effort")?,
        time_from_start: r.duration("time_from_start")?,
    })
}

/// A nested message field: errors get `name.` prefixed to their field path.
fn field<R: WireRead, T>(
    r: &mut R,
    name: &str,
    f: impl FnOnce(&mut R) -> DResult<T>,
) -> DResult<T> {
    f(r).map_err(|e| e.within(name))
}

/// A sequence of nested messages, at least `min_elem` bytes each.
fn seq<R: WireRead, T>(
    r: &mut R,
    name: &'static str,
    min_elem: usize,
    f: impl Fn(&mut R) -> DResult<T>,
) -> DResult<Vec<T>> {
    let n = r.seq_len(name, min_elem)?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        out.push(f(r).map_err(|e| e.within_index(name, i))?);
    }
    Ok(out)
}

/// Smallest encoding of a `JointTrajectoryPoint` (4 empty sequences + a duration).
const MIN_POINT: usize = 24;

fn joint_trajectory<R: WireRead>(r: &mut R) -> DResult<JointTrajectory> {
    Ok(JointTrajectory {
        header: r.header()?,
        joint_names: r.string_seq("joint_names")?,
        points: seq(r, "points", MIN_POINT, point)?,
    })
}

fn tolerance<R: WireRead>(r: &mut R) -> DResult<JointTolerance> {
    Ok(JointTolerance {
        name: r.string("name")?,
        position: r.f64("position")?,
        velocity: r.f64("velocity")?,
        acceleration: r.f64("acceleration")?,
    })
}

fn action_goal<R: WireRead>(r: &mut R) -> DResult<FollowJointTrajectoryActionGoal> {
    let header = r.header()?;
    let goal_id = field(r, "goal_id", |r| {
        Ok(GoalId {
            stamp: r.time("stamp")?,
            id: r.string("id")?,
        })
    })?;
    let goal = field(r, "goal", |r| {
        Ok(FollowJointTrajectoryGoal {
            trajectory: field(r, "trajectory", joint_trajectory)?,
            path_tolerance: seq(r, "path_tolerance", 28, tolerance)?,
            goal_tolerance: seq(r, "goal_tolerance", 28, tolerance)?,
            goal_time_tolerance: r.duration("goal_time_tolerance")?,
        })
    })?;
    Ok(FollowJointTrajectoryActionGoal {
        header,
        goal_id,
        goal,
    })
}

fn vec3<R: WireRead>(r: &mut R) -> DResult<[f64; 3]> {
    Ok([r.f64("x")?, r.f64("y")?, r.f64("z")?])
}

fn transform<R: WireRead>(r: &mut R) -> DResult<Transform> {
    let translation = field(r, "translation", vec3)?;
    let rotation = field(r, "rotation", |r| {
        Ok([r.f64("x")?, r.f64("y")?, r.f64("z")?, r.f64("w")?])
    })?;
    Ok(Transform {
        translation,
        rotation,
    })
}

fn twist<R: WireRead>(r: &mut R) -> DResult<Twist> {
    Ok(Twist {
        linear: field(r, "linear", vec3)?,
        angular: field(r, "angular", vec3)?,
    })
}

fn md_point<R: WireRead>(r: &mut R) -> DResult<MultiDofJointTrajectoryPoint> {
    Ok(MultiDofJointTrajectoryPoint {
        transforms: seq(r, "transforms", 56, transform)?,
        velocities: seq(r, "velocities", 48, twist)?,
        accelerations: seq(r, "accelerations", 48, twist)?,
        time_from_start: r.duration("time_from_start")?,
    })
}

fn controller_state<R: WireRead>(
    r: &mut R,
    layout: StateLayout,
) -> DResult<JointTrajectoryControllerState> {
    let header = r.header()?;
    let joint_names = r.string_seq("joint_names")?;
    if layout == StateLayout::Classic {
        return Ok(JointTrajectoryControllerState {
            header,
            joint_names,
            desired: field(r, "desired", point)?,
            actual: field(r, "actual", point)?,
            error: field(r, "error", point)?,
            jazzy: None,
        });
    }
    let reference = field(r, "reference", point)?;
    let feedback = field(r, "feedback", point)?;
    let error = field(r, "error", point)?;
    let output = field(r, "output", point)?;
    let desired = field(r, "desired", point)?;
    let actual = field(r, "actual", point)?;
    let jazzy = ControllerStateJazzy {
        reference,
        feedback,
        output,
        multi_dof_joint_names: r.string_seq("multi_dof_joint_names")?,
        multi_dof_reference: field(r, "multi_dof_reference", md_point)?,
        multi_dof_feedback: field(r, "multi_dof_feedback", md_point)?,
        multi_dof_error: field(r, "multi_dof_error", md_point)?,
        multi_dof_output: field(r, "multi_dof_output", md_point)?,
        multi_dof_desired: field(r, "multi_dof_desired", md_point)?,
        multi_dof_actual: field(r, "multi_dof_actual", md_point)?,
    };
    Ok(JointTrajectoryControllerState {
        header,
        joint_names,
        desired,
        actual,
        error,
        jazzy: Some(Box::new(jazzy)),
    })
}
