//! ROS 2 MCAP writer (rosbag2 layout): profile `ros2`, one `ros2msg` schema per type
//! with the full definition text, one `cdr` channel per topic, zstd chunks, summary
//! and indexes written by the `mcap` crate. The file is streamed through
//! [`crate::write_atomic_with`] (the `mcap` writer's no-seek mode buffers one chunk).

use std::borrow::Borrow;
use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::Path;

use mcap::records::MessageHeader;
use mcap::write::NoSeek;
use mcap::{Compression, WriteOptions};

use crate::ros::codec::encode;
use crate::ros::defs;
use crate::ros::error::{Encoding, RosError};
use crate::ros::log::Message;
use crate::ros::msgs::{MsgKind, RosMsg, StateLayout};
use crate::ros::output::write_file;

/// Write `messages` to a new ROS 2 MCAP file at `path` (overwritten if it exists).
///
/// Supported: `JointState`, `JointTrajectory`, `JointTrajectoryControllerState` (the
/// layout, humble or jazzy, is taken from the first message of each topic). Log times
/// are ns since the Unix epoch (also used as publish time). Readable by `ros2 bag`,
/// Python `rosbags` and this module. Messages are encoded as they come, so a lazy iterator
/// keeps memory flat; nothing is left at `path` if one fails.
pub fn write_mcap<I>(path: impl AsRef<Path>, messages: I) -> Result<(), RosError>
where
    I: IntoIterator,
    I::Item: Borrow<Message>,
{
    let path = path.as_ref();
    write_file(path, |out| stream(path, out, messages))
}

fn stream<I>(path: &Path, out: &mut dyn Write, messages: I) -> Result<(), RosError>
where
    I: IntoIterator,
    I::Item: Borrow<Message>,
{
    let mcap_err = |source| RosError::Mcap {
        path: path.into(),
        source,
    };
    let write_err = |topic: &str, field: &str, detail: String| RosError::Write {
        path: path.into(),
        topic: topic.into(),
        field: field.into(),
        detail,
    };
    let mut w = WriteOptions::new()
        .profile("ros2")
        .library("foresight record::ros")
        .compression(Some(Compression::Zstd))
        .disable_seeking(true)
        .create(NoSeek::new(out))
        .map_err(mcap_err)?;

    let mut schemas: HashMap<(MsgKind, StateLayout), u16> = HashMap::new();
    // topic → (channel id, type, layout, next sequence number)
    let mut channels: HashMap<String, (u16, MsgKind, StateLayout, u32)> = HashMap::new();
    let qos = BTreeMap::from([("offered_qos_profiles".to_string(), "[]".to_string())]);
    let mut body = Vec::new();
    for m in messages {
        let m = m.borrow();
        let topic = &*m.topic;
        let kind = m.msg.kind();
        let layout = match &m.msg {
            RosMsg::JointTrajectoryControllerState(s) => s.layout(),
            _ => StateLayout::Classic,
        };
        let chan = match channels.get_mut(topic) {
            Some(c) if (c.1, c.2) == (kind, layout) => c,
            Some(c) => {
                let detail = format!(
                    "topic already has type {} ({:?} layout), got {} ({layout:?})",
                    c.1.ros2_name(),
                    c.2,
                    kind.ros2_name()
                );
                return Err(write_err(topic, "type", detail));
            }
            None => {
                let text = defs::ros2(kind, layout).ok_or_else(|| {
                    write_err(
                        topic,
                        "type",
                        format!("{} has no ROS 2 topic type", kind.ros1_name()),
                    )
                })?;
                let schema = match schemas.get(&(kind, layout)) {
                    Some(&id) => id,
                    None => {
                        let id = w
                            .add_schema(kind.ros2_name(), "ros2msg", text.as_bytes())
                            .map_err(mcap_err)?;
                        schemas.insert((kind, layout), id);
                        id
                    }
                };
                let id = w
                    .add_channel(schema, topic, "cdr", &qos)
                    .map_err(mcap_err)?;
                channels
                    .entry(topic.to_string())
                    .or_insert((id, kind, layout, 0))
            }
        };
        encode(&m.msg, Encoding::Cdr, &mut body)
            .map_err(|e| write_err(topic, &e.field, e.detail))?;
        let header = MessageHeader {
            channel_id: chan.0,
            sequence: chan.3,
            log_time: m.log_time_ns,
            publish_time: m.log_time_ns,
        };
        chan.3 = chan.3.wrapping_add(1);
        w.write_to_known_channel(&header, &body).map_err(mcap_err)?;
    }
    w.finish().map_err(mcap_err)?;
    Ok(())
}
