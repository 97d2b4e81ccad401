//! Decoded messages as JSON in the shape `tests/fixtures/ros/make_fixtures.py` uses for
//! expected values (shared by the tests and the `write_check_bags` example).

use record::ros::{
    Duration, JointTrajectory, JointTrajectoryPoint, Message, MultiDofJointTrajectoryPoint, RosMsg,
    Time,
};
use serde_json::{json, Map, Value};

pub fn time(t: Time) -> Value {
    json!({"sec": t.sec, "nanosec": t.nanosec})
}

pub fn duration(d: Duration) -> Value {
    json!({"sec": d.sec, "nanosec": d.nanosec})
}

pub fn point(p: &JointTrajectoryPoint) -> Value {
    json!({
        "positions": p.positions, "velocities": p.velocities, "accelerations": p.accelerations,
        "effort": p.effort, "time_from_start": duration(p.time_from_start),
    })
}

fn md_point(p: &MultiDofJointTrajectoryPoint) -> Value {
    let tf: Vec<Vec<f64>> = p
        .transforms
        .iter()
        .map(|t| t.translation.iter().chain(&t.rotation).copied().collect())
        .collect();
    let tw = |v: &[record::ros::Twist]| -> Vec<Vec<f64>> {
        v.iter()
            .map(|t| t.linear.iter().chain(&t.angular).copied().collect())
            .collect()
    };
    json!({
        "transforms": tf, "velocities": tw(&p.velocities), "accelerations": tw(&p.accelerations),
        "time_from_start": duration(p.time_from_start),
    })
}

fn trajectory_body(t: &JointTrajectory, out: &mut Map<String, Value>) {
    out.insert("joint_names".into(), json!(t.joint_names));
    out.insert(
        "points".into(),
        Value::Array(t.points.iter().map(point).collect()),
    );
}

/// `{log_time_ns, stamp (ns), frame_id, <fields>}` as in `expected.json` samples.
pub fn message(m: &Message) -> Value {
    let h = m.msg.header();
    let mut o = Map::new();
    o.insert("log_time_ns".into(), json!(m.log_time_ns));
    o.insert("stamp".into(), json!(h.stamp.as_nanos()));
    o.insert("frame_id".into(), json!(h.frame_id));
    match &m.msg {
        RosMsg::JointState(s) => {
            o.insert("name".into(), json!(s.name));
            o.insert("position".into(), json!(s.position));
            o.insert("velocity".into(), json!(s.velocity));
            o.insert("effort".into(), json!(s.effort));
        }
        RosMsg::JointTrajectory(t) => trajectory_body(t, &mut o),
        RosMsg::FollowJointTrajectoryActionGoal(g) => {
            o.insert(
                "goal_id".into(),
                json!({"stamp": time(g.goal_id.stamp), "id": g.goal_id.id}),
            );
            let t = &g.goal.trajectory;
            let mut traj = Map::new();
            traj.insert("stamp".into(), json!(t.header.stamp.as_nanos()));
            traj.insert("frame_id".into(), json!(t.header.frame_id));
            trajectory_body(t, &mut traj);
            o.insert("trajectory".into(), Value::Object(traj));
            let tol = |v: &[record::ros::JointTolerance]| -> Value {
                v.iter()
                    .map(|t| json!({"name": t.name, "position": t.position, "velocity": t.velocity, "acceleration": t.acceleration}))
                    .collect()
            };
            o.insert("path_tolerance".into(), tol(&g.goal.path_tolerance));
            o.insert("goal_tolerance".into(), tol(&g.goal.goal_tolerance));
            o.insert(
                "goal_time_tolerance".into(),
                duration(g.goal.goal_time_tolerance),
            );
        }
        RosMsg::JointTrajectoryControllerState(s) => {
            o.insert("joint_names".into(), json!(s.joint_names));
            o.insert("desired".into(), point(&s.desired));
            o.insert("actual".into(), point(&s.actual));
            o.insert("error".into(), point(&s.error));
            if let Some(j) = &s.jazzy {
                o.insert("reference".into(), point(&j.reference));
                o.insert("feedback".into(), point(&j.feedback));
                o.insert("output".into(), point(&j.output));
                o.insert(
                    "multi_dof_joint_names".into(),
                    json!(j.multi_dof_joint_names),
                );
                for (k, p) in [
                    ("multi_dof_reference", &j.multi_dof_reference),
                    ("multi_dof_feedback", &j.multi_dof_feedback),
                    ("multi_dof_error", &j.multi_dof_error),
                    ("multi_dof_output", &j.multi_dof_output),
                    ("multi_dof_desired", &j.multi_dof_desired),
                    ("multi_dof_actual", &j.multi_dof_actual),
                ] {
                    o.insert(k.into(), md_point(p));
                }
            }
        }
    }
    Value::Object(o)
}
