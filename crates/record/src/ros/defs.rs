//! Message definition texts embedded by the writers, and layout detection from a
//! stored definition.
//!
//! The `.msg` files in `defs/` are the texts Python `rosbags` generates
//! (`Typestore.generate_msgdef`): the main type, then each dependency after a line of
//! 80 `=` and `MSG: pkg/Type`. ROS 1 md5sums are the canonical ROS 1 ones (checked by
//! `tests/fixtures/ros/make_fixtures.py` against upstream control_msgs/sensor_msgs).

use super::msgs::{MsgKind, StateLayout};

/// ROS 1 `message_definition` text and `md5sum` of a message type.
pub(crate) fn ros1(kind: MsgKind) -> (&'static str, &'static str) {
    match kind {
        MsgKind::JointState => (
            include_str!("defs/ros1_joint_state.msg"),
            "3066dcd76a6cfaef579bd0f34173e9fd",
        ),
        MsgKind::JointTrajectory => (
            include_str!("defs/ros1_joint_trajectory.msg"),
            "65b4f94a94d1ed67169da35a02f33d3f",
        ),
        MsgKind::FollowJointTrajectoryActionGoal => (
            include_str!("defs/ros1_action_goal.msg"),
            "cff5c1d533bf2f82dd0138d57f4304bb",
        ),
        MsgKind::JointTrajectoryControllerState => (
            include_str!("defs/ros1_controller_state.msg"),
            "10817c60c2486ef6b33e97dcd87f4474",
        ),
    }
}

/// ROS 2 `ros2msg` schema text of a message type, or `None` where ROS 2 has no such
/// topic type (the actionlib goal).
pub(crate) fn ros2(kind: MsgKind, layout: StateLayout) -> Option<&'static str> {
    Some(match (kind, layout) {
        (MsgKind::JointState, _) => include_str!("defs/ros2_joint_state.msg"),
        (MsgKind::JointTrajectory, _) => include_str!("defs/ros2_joint_trajectory.msg"),
        (MsgKind::JointTrajectoryControllerState, StateLayout::Classic) => {
            include_str!("defs/ros2_controller_state_humble.msg")
        }
        (MsgKind::JointTrajectoryControllerState, StateLayout::Jazzy) => {
            include_str!("defs/ros2_controller_state_jazzy.msg")
        }
        (MsgKind::FollowJointTrajectoryActionGoal, _) => return None,
    })
}

/// Layout of a `JointTrajectoryControllerState` from its stored definition (`.msg` or
/// `.idl` text): a top-level field `reference` means jazzy, `desired` without it classic.
pub(crate) fn state_layout(definition: &str) -> Option<StateLayout> {
    let main = definition.split("\n=====").next().unwrap_or_default();
    let fields: Vec<&str> = main
        .lines()
        .map(|l| l.split('#').next().unwrap_or_default())
        .filter_map(|l| l.split_whitespace().nth(1))
        .map(|name| name.trim_end_matches(';'))
        .collect();
    if fields.contains(&"reference") {
        Some(StateLayout::Jazzy)
    } else if fields.contains(&"desired") {
        Some(StateLayout::Classic)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded texts must equal what `rosbags` generates (`expected.json` msgdefs).
    #[test]
    fn definitions_match_rosbags() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../tests/fixtures/ros/expected.json"
        );
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let defs = &doc["msgdefs"];
        for kind in MsgKind::ALL {
            let (text, md5) = ros1(kind);
            let want = &defs["ros1"][kind.ros1_name()];
            assert_eq!(text, want["text"].as_str().unwrap(), "{kind:?} ROS 1 text");
            assert_eq!(md5, want["md5"].as_str().unwrap(), "{kind:?} md5");
        }
        for (kind, layout, key) in [
            (
                MsgKind::JointState,
                StateLayout::Classic,
                "sensor_msgs/msg/JointState".to_string(),
            ),
            (
                MsgKind::JointTrajectory,
                StateLayout::Classic,
                "trajectory_msgs/msg/JointTrajectory".to_string(),
            ),
            (
                MsgKind::JointTrajectoryControllerState,
                StateLayout::Classic,
                format!(
                    "{}#humble",
                    MsgKind::JointTrajectoryControllerState.ros2_name()
                ),
            ),
            (
                MsgKind::JointTrajectoryControllerState,
                StateLayout::Jazzy,
                format!(
                    "{}#jazzy",
                    MsgKind::JointTrajectoryControllerState.ros2_name()
                ),
            ),
        ] {
            assert_eq!(
                ros2(kind, layout).unwrap(),
                defs["ros2"][&key]["text"].as_str().unwrap(),
                "{key}"
            );
        }
    }

    #[test]
    fn layout_from_msg_and_idl_text() {
        assert_eq!(
            state_layout(
                ros2(MsgKind::JointTrajectoryControllerState, StateLayout::Jazzy).unwrap()
            ),
            Some(StateLayout::Jazzy)
        );
        assert_eq!(
            state_layout(
                ros2(
                    MsgKind::JointTrajectoryControllerState,
                    StateLayout::Classic
                )
                .unwrap()
            ),
            Some(StateLayout::Classic)
        );
        let idl = "module control_msgs { module msg { struct JointTrajectoryControllerState {\n  std_msgs::msg::Header header;\n  trajectory_msgs::msg::JointTrajectoryPoint reference;\n};};};";
        assert_eq!(state_layout(idl), Some(StateLayout::Jazzy));
        assert_eq!(state_layout("# comment only desired\nstring x"), None);
    }
}
