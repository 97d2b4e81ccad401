//! Which topics of a log an import reads: the ones asked for, checked, or the ones the log
//! has exactly one of.

use super::{ImportError, ImportOptions};
use crate::ros::{Log, MsgKind, RosError, TopicInfo};

/// What an import read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Source {
    /// Commands (JointTrajectory or action goals) cut the recordings and give the desired
    /// trajectory; `feedback` (JointState or controller state) gives the achieved one.
    Commands { commands: String, feedback: String },
    /// A controller-state topic alone: the reference is the desired trajectory.
    ControllerState { topic: String },
    /// A CSV sample table.
    Csv,
}

const COMMANDS: [MsgKind; 2] = [
    MsgKind::JointTrajectory,
    MsgKind::FollowJointTrajectoryActionGoal,
];

/// Pick the source of `log` for `options`.
pub(crate) fn select(log: &Log, options: &ImportOptions) -> Result<Source, ImportError> {
    let topics = log.list()?;
    let state_kind = [MsgKind::JointTrajectoryControllerState];
    if let Some(state) = &options.controller_state {
        let state = checked(log, topics, state, &state_kind)?;
        return Ok(match &options.commands {
            Some(c) => Source::Commands {
                commands: checked(log, topics, c, &COMMANDS)?,
                feedback: state,
            },
            None => Source::ControllerState { topic: state },
        });
    }
    let commands = match &options.commands {
        Some(c) => Some(checked(log, topics, c, &COMMANDS)?),
        None => only(log, topics, &COMMANDS, "command")?,
    };
    let state = || only(log, topics, &state_kind, "controller state");
    let Some(commands) = commands else {
        if options.joint_states.is_none() {
            if let Some(topic) = state()? {
                return Ok(Source::ControllerState { topic });
            }
        }
        return Err(ImportError::Topics {
            path: log.path().to_path_buf(),
            detail: format!(
                "no command topic (JointTrajectory or FollowJointTrajectoryActionGoal) and no \
                 controller state topic; topics: {}",
                names(topics)
            ),
        });
    };
    let feedback = match &options.joint_states {
        Some(t) => checked(log, topics, t, &[MsgKind::JointState])?,
        None if topics
            .iter()
            .any(|t| t.topic == "/joint_states" && t.kind == Some(MsgKind::JointState)) =>
        {
            checked(log, topics, "/joint_states", &[MsgKind::JointState])?
        }
        None => match only(log, topics, &[MsgKind::JointState], "JointState")? {
            Some(t) => checked(log, topics, &t, &[MsgKind::JointState])?,
            None => state()?.ok_or_else(|| ImportError::Topics {
                path: log.path().to_path_buf(),
                detail: format!("no JointState topic; topics: {}", names(topics)),
            })?,
        },
    };
    Ok(Source::Commands { commands, feedback })
}

/// `topic`, if the log has it with one of `kinds` and at least one message.
fn checked(
    log: &Log,
    topics: &[TopicInfo],
    topic: &str,
    kinds: &[MsgKind],
) -> Result<String, ImportError> {
    let path = log.path().to_path_buf();
    let Some(t) = topics.iter().find(|t| t.topic == topic) else {
        return Err(RosError::TopicNotFound {
            path,
            topic: topic.into(),
            available: topics.iter().map(|t| t.topic.clone()).collect(),
        }
        .into());
    };
    if !t.kind.is_some_and(|k| kinds.contains(&k)) {
        let ros1 = !t.msg_type.contains("/msg/");
        let expected: Vec<&str> = kinds
            .iter()
            .map(|k| if ros1 { k.ros1_name() } else { k.ros2_name() })
            .collect();
        return Err(RosError::WrongType {
            path,
            topic: topic.into(),
            expected: expected.join(" or "),
            actual: t.msg_type.clone(),
        }
        .into());
    }
    if t.count == 0 {
        return Err(RosError::EmptyTopic {
            path,
            topic: topic.into(),
        }
        .into());
    }
    Ok(topic.to_string())
}

/// The log's one topic of `kinds` (`None` if it has none); several are an error.
fn only(
    log: &Log,
    topics: &[TopicInfo],
    kinds: &[MsgKind],
    what: &str,
) -> Result<Option<String>, ImportError> {
    let found: Vec<&TopicInfo> = topics
        .iter()
        .filter(|t| t.kind.is_some_and(|k| kinds.contains(&k)))
        .collect();
    match found.as_slice() {
        [] => Ok(None),
        [t] => Ok(Some(t.topic.clone())),
        many => Err(ImportError::Topics {
            path: log.path().to_path_buf(),
            detail: format!(
                "several {what} topics ({}): choose one",
                many.iter()
                    .map(|t| t.topic.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }),
    }
}

fn names(topics: &[TopicInfo]) -> String {
    let v: Vec<String> = topics
        .iter()
        .map(|t| format!("{} ({})", t.topic, t.msg_type))
        .collect();
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}
