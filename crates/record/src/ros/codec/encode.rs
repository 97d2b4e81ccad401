//! Message layouts, encoded through [`WireWrite`] (same code for CDR and ROS 1).

use super::cdr::CdrWriter;
use super::ros1::Ros1Writer;
use super::{EResult, WireWrite};
use crate::ros::error::Encoding;
use crate::ros::msgs::*;

/// Encode `msg` into `buf` (cleared first) in the given wire format.
pub(crate) fn encode(msg: &RosMsg, encoding: Encoding, buf: &mut Vec<u8>) -> EResult<()> {
    buf.clear();
    match encoding {
        Encoding::Cdr => body(&mut CdrWriter::new(buf), msg),
        Encoding::Ros1 => body(&mut Ros1Writer::new(buf), msg),
    }
}

fn body<W: WireWrite>(w: &mut W, msg: &RosMsg) -> EResult<()> {
    match msg {
        RosMsg::JointState(m) => joint_state(w, m),
        RosMsg::JointTrajectory(m) => joint_trajectory(w, m),
        RosMsg::FollowJointTrajectoryActionGoal(m) => action_goal(w, m),
        RosMsg::JointTrajectoryControllerState(m) => controller_state(w, m),
    }
}

fn joint_state<W: WireWrite>(w: &mut W, m: &JointState) -> EResult<()> {
    w.header(&m.header)?;
    w.string_seq("name", &m.name)?;
    w.f64_seq("position", &m.position)?;
    w.f64_seq("velocity", &m.velocity)?;
    w.f64_seq("effort", &m.effort)
}

fn point<W: WireWrite>(w: &mut W, p: &JointTrajectoryPoint) -> EResult<()> {
    w.f64_seq("positions", &p.positions)?;
    w.f64_seq("velocities", &p.velocities)?;
    w.f64_seq("accelerations", &p.accelerations)?;
    w.f64_seq("effort", &p.effort)?;
    w.duration("time_from_start", p.time_from_start)
}

fn joint_trajectory<W: WireWrite>(w: &mut W, m: &JointTrajectory) -> EResult<()> {
    w.header(&m.header)?;
    w.string_seq("joint_names", &m.joint_names)?;
    w.seq_len("points", m.points.len())?;
    m.points
        .iter()
        .try_for_each(|p| point(w, p).map_err(|e| e.within("points")))
}

fn tolerances<W: WireWrite>(w: &mut W, name: &str, v: &[JointTolerance]) -> EResult<()> {
    w.seq_len(name, v.len())?;
    for t in v {
        w.string(name, &t.name)?;
        w.f64(t.position);
        w.f64(t.velocity);
        w.f64(t.acceleration);
    }
    Ok(())
}

fn action_goal<W: WireWrite>(w: &mut W, m: &FollowJointTrajectoryActionGoal) -> EResult<()> {
    w.header(&m.header)?;
    w.time("goal_id.stamp", m.goal_id.stamp)?;
    w.string("goal_id.id", &m.goal_id.id)?;
    let g = &m.goal;
    joint_trajectory(w, &g.trajectory).map_err(|e| e.within("goal.trajectory"))?;
    tolerances(w, "goal.path_tolerance", &g.path_tolerance)?;
    tolerances(w, "goal.goal_tolerance", &g.goal_tolerance)?;
    w.duration("goal.goal_time_tolerance", g.goal_time_tolerance)
}

fn vec3<W: WireWrite>(w: &mut W, v: &[f64]) {
    v.iter().for_each(|x| w.f64(*x));
}

fn md_point<W: WireWrite>(w: &mut W, name: &str, p: &MultiDofJointTrajectoryPoint) -> EResult<()> {
    w.seq_len(name, p.transforms.len())?;
    for t in &p.transforms {
        vec3(w, &t.translation);
        vec3(w, &t.rotation);
    }
    for twists in [&p.velocities, &p.accelerations] {
        w.seq_len(name, twists.len())?;
        for t in twists.iter() {
            vec3(w, &t.linear);
            vec3(w, &t.angular);
        }
    }
    w.duration(name, p.time_from_start)
}

fn controller_state<W: WireWrite>(w: &mut W, m: &JointTrajectoryControllerState) -> EResult<()> {
    w.header(&m.header)?;
    w.string_seq("joint_names", &m.joint_names)?;
    let Some(j) = &m.jazzy else {
        point(w, &m.desired).map_err(|e| e.within("desired"))?;
        point(w, &m.actual).map_err(|e| e.within("actual"))?;
        return point(w, &m.error).map_err(|e| e.within("error"));
    };
    for (name, p) in [
        ("reference", &j.reference),
        ("feedback", &j.feedback),
        ("error", &m.error),
        ("output", &j.output),
        ("desired", &m.desired),
        ("actual", &m.actual),
    ] {
        point(w, p).map_err(|e| e.within(name))?;
    }
    w.string_seq("multi_dof_joint_names", &j.multi_dof_joint_names)?;
    for (name, p) in [
        ("multi_dof_reference", &j.multi_dof_reference),
        ("multi_dof_feedback", &j.multi_dof_feedback),
        ("multi_dof_error", &j.multi_dof_error),
        ("multi_dof_output", &j.multi_dof_output),
        ("multi_dof_desired", &j.multi_dof_desired),
        ("multi_dof_actual", &j.multi_dof_actual),
    ] {
        md_point(w, name, p)?;
    }
    Ok(())
}
