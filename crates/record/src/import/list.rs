//! What is in a log: every topic with its type, count and rate, and the joint names its
//! messages carry (what `foresight import --list` prints).

use std::path::Path;

use super::{csv, ImportError};
use crate::ros::{RosMsg, TopicInfo};

/// One topic of a log and the joints found in it.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicSummary {
    /// Topic, type, count, log-time range and rate ([`crate::ros::Log::list`]). For a CSV
    /// file: the file name, type `csv`, the row count and the rate of the `time` column.
    pub info: TopicInfo,
    /// Joint names over all messages, in order of first appearance (empty for types without
    /// joints or that are not decoded).
    pub joints: Vec<String>,
}

/// Every topic of the log at `path` (a ROS log or a CSV sample table), sorted by name.
/// Reads every decodable message once to collect the joint names.
pub fn list(path: &Path) -> Result<Vec<TopicSummary>, ImportError> {
    if csv::is_csv(path) {
        let (joints, count, rate_hz) = csv::summary(path)?;
        let info = TopicInfo {
            topic: path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            msg_type: "csv".into(),
            kind: None,
            layout: None,
            count,
            first_ns: None,
            last_ns: None,
            rate_hz,
        };
        return Ok(vec![TopicSummary { info, joints }]);
    }
    let log = crate::ros::open(path)?;
    let mut out: Vec<TopicSummary> = log
        .list()?
        .iter()
        .map(|info| TopicSummary {
            info: info.clone(),
            joints: Vec::new(),
        })
        .collect();
    // The last name list seen per topic: most messages repeat it.
    let mut last: Vec<Vec<String>> = vec![Vec::new(); out.len()];
    for m in log.messages::<&str>(&[])? {
        let m = m?;
        let names = match &m.msg {
            RosMsg::JointState(s) => &s.name,
            RosMsg::JointTrajectory(t) => &t.joint_names,
            RosMsg::FollowJointTrajectoryActionGoal(g) => &g.goal.trajectory.joint_names,
            RosMsg::JointTrajectoryControllerState(s) => &s.joint_names,
        };
        let kind = m.msg.kind();
        let Some(i) = out
            .iter()
            .position(|t| t.info.topic == *m.topic && t.info.kind == Some(kind))
        else {
            continue;
        };
        if last[i] == *names {
            continue;
        }
        last[i].clone_from(names);
        let t = &mut out[i];
        for n in names {
            if !t.joints.contains(n) {
                t.joints.push(n.clone());
            }
        }
    }
    Ok(out)
}
