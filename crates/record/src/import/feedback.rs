//! The feedback stream of a log: one [`Sample`] per message, the arm's joints picked by
//! name, time checked to move forward, values checked finite. Reads lazily, one message at
//! a time.

use std::path::{Path, PathBuf};

use super::ImportError;
use crate::ros::{Log, Messages, RosMsg};

/// The arm's joints in one message: the values, in the arm's order, or why not.
#[derive(Debug)]
pub(crate) struct Picker {
    joints: Vec<String>,
    /// Index map of the last name list seen (most messages repeat it).
    names: Vec<String>,
    index: Vec<usize>,
}

/// The result of looking the arm's joints up in a message's names.
pub(crate) enum Pick<'a> {
    /// Column of each arm joint in the message.
    Found(&'a [usize]),
    /// The message carries none of the arm's joints (the first of them is given).
    None(&'a str),
    /// The message carries some but lacks this one.
    Missing(&'a str),
}

/// Marks an arm joint the current name list lacks.
const ABSENT: usize = usize::MAX;

impl Picker {
    pub fn new(joints: &[String]) -> Self {
        Self {
            joints: joints.to_vec(),
            names: Vec::new(),
            index: vec![ABSENT; joints.len()],
        }
    }

    pub fn pick(&mut self, names: &[String]) -> Pick<'_> {
        if names != self.names.as_slice() {
            self.names = names.to_vec();
            self.index = self
                .joints
                .iter()
                .map(|j| names.iter().position(|n| n == j).unwrap_or(ABSENT))
                .collect();
        }
        match self.index.iter().position(|&i| i == ABSENT) {
            None => Pick::Found(&self.index),
            Some(_) if self.index.iter().all(|&i| i == ABSENT) => Pick::None(&self.joints[0]),
            Some(j) => Pick::Missing(&self.joints[j]),
        }
    }
}

/// A controller reference at one instant (rad, rad/s, rad/s²); `vel`/`acc` empty if absent.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RefPoint {
    pub pos: Vec<f64>,
    pub vel: Vec<f64>,
    pub acc: Vec<f64>,
}

/// One feedback message, reduced to the arm's joints.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Sample {
    /// Stamp or log time (ns since the Unix epoch).
    pub t_ns: i64,
    /// Measured positions (rad), arm order.
    pub pos: Vec<f64>,
    /// Measured velocities (rad/s); empty when the message has none.
    pub vel: Vec<f64>,
    /// The controller reference, for a controller-state topic.
    pub reference: Option<RefPoint>,
}

/// Context for errors about one topic.
#[derive(Clone, Debug)]
pub(crate) struct Where {
    pub path: PathBuf,
    pub topic: String,
}

impl Where {
    pub fn new(path: &Path, topic: &str) -> Self {
        Self {
            path: path.to_path_buf(),
            topic: topic.to_string(),
        }
    }

    pub fn bad(&self, time_ns: i64, field: impl Into<String>, detail: String) -> ImportError {
        ImportError::BadField {
            path: self.path.clone(),
            topic: self.topic.clone(),
            time_ns,
            field: field.into(),
            detail,
        }
    }

    pub fn missing(&self, time_ns: Option<i64>, joint: &str, found: &[String]) -> ImportError {
        ImportError::MissingJoint {
            path: self.path.clone(),
            topic: self.topic.clone(),
            time_ns,
            joint: joint.to_string(),
            found: found.to_vec(),
        }
    }

    /// `values[index[i]]` for every arm joint into `out`, checked finite; `field` is the
    /// message field (`position`, `feedback.velocities`, ...). Empty `values` give empty
    /// `out` (the quantity is absent); any other length than `names` is an error.
    pub fn take(
        &self,
        time_ns: i64,
        field: &str,
        values: &[f64],
        names: &[String],
        index: &[usize],
        out: &mut Vec<f64>,
    ) -> Result<(), ImportError> {
        out.clear();
        if values.is_empty() {
            return Ok(());
        }
        if values.len() != names.len() {
            return Err(self.bad(
                time_ns,
                field,
                format!("{} values for {} joint names", values.len(), names.len()),
            ));
        }
        for &i in index {
            let v = values[i];
            if !v.is_finite() {
                return Err(ImportError::NonFinite {
                    path: self.path.clone(),
                    topic: self.topic.clone(),
                    time_ns,
                    field: format!("{field}[{}]", names[i]),
                    value: v,
                });
            }
            out.push(v);
        }
        Ok(())
    }
}

/// Feedback samples of one topic, in log order.
pub(crate) struct Feedback<'a> {
    pub at: Where,
    messages: Messages<'a>,
    picker: Picker,
    log_time: bool,
    last_ns: Option<i64>,
    /// Messages seen with the arm's joints.
    pub used: usize,
    /// Messages dropped for repeating the previous stamp.
    pub duplicates: usize,
}

impl<'a> Feedback<'a> {
    /// Feedback from `topic` (JointState or JointTrajectoryControllerState).
    pub fn open(
        log: &'a Log,
        topic: &str,
        joints: &[String],
        log_time: bool,
    ) -> Result<Self, ImportError> {
        Ok(Self {
            at: Where::new(log.path(), topic),
            messages: log.messages(&[topic])?,
            picker: Picker::new(joints),
            log_time,
            last_ns: None,
            used: 0,
            duplicates: 0,
        })
    }

    /// The next sample into `out`; `false` at the end of the topic.
    pub fn next_into(&mut self, out: &mut Sample) -> Result<bool, ImportError> {
        loop {
            let Some(m) = self.messages.next() else {
                return Ok(false);
            };
            let m = m?;
            let t = if self.log_time {
                m.log_time_ns as i64
            } else {
                m.msg.header().stamp.as_nanos()
            };
            // Names, measurement, field names of the measurement, and the reference.
            let (names, meas, fields, reference) = match &m.msg {
                RosMsg::JointState(s) => (
                    &s.name,
                    [&s.position, &s.velocity],
                    ["position", "velocity"],
                    None,
                ),
                RosMsg::JointTrajectoryControllerState(s) => {
                    let (fields, part) = if s.jazzy.is_some() {
                        (["feedback.positions", "feedback.velocities"], "reference")
                    } else {
                        (["actual.positions", "actual.velocities"], "desired")
                    };
                    let fb = s.measured();
                    (
                        &s.joint_names,
                        [&fb.positions, &fb.velocities],
                        fields,
                        Some((s.setpoint(), part)),
                    )
                }
                other => {
                    let detail = format!("{:?} is not feedback", other.kind());
                    return Err(self.at.bad(t, "type", detail));
                }
            };
            let index = match self.picker.pick(names) {
                Pick::None(_) => continue,
                Pick::Missing(j) => return Err(self.at.missing(Some(t), j, names)),
                Pick::Found(i) => i.to_vec(),
            };
            if let Some(last) = self.last_ns {
                if t < last {
                    return Err(ImportError::NonMonotonic {
                        path: self.at.path.clone(),
                        topic: self.at.topic.clone(),
                        time_ns: t,
                        field: self.time_field().into(),
                        back_ns: last.saturating_sub(t),
                    });
                }
                if t == last {
                    self.duplicates += 1;
                    continue;
                }
            }
            let at = &self.at;
            at.take(t, fields[0], meas[0], names, &index, &mut out.pos)?;
            if out.pos.is_empty() {
                return Err(at.bad(t, fields[0], "no positions".into()));
            }
            at.take(t, fields[1], meas[1], names, &index, &mut out.vel)?;
            out.reference = match reference {
                None => None,
                Some((p, part)) => {
                    let mut r = out.reference.take().unwrap_or_default();
                    for (field, values, out) in [
                        ("positions", &p.positions, &mut r.pos),
                        ("velocities", &p.velocities, &mut r.vel),
                        ("accelerations", &p.accelerations, &mut r.acc),
                    ] {
                        at.take(t, &format!("{part}.{field}"), values, names, &index, out)?;
                    }
                    if r.pos.is_empty() {
                        let field = format!("{part}.positions");
                        return Err(at.bad(t, field, "no positions".into()));
                    }
                    Some(r)
                }
            };
            out.t_ns = t;
            self.last_ns = Some(t);
            self.used += 1;
            return Ok(true);
        }
    }

    /// The time field in use, for error messages.
    pub fn time_field(&self) -> &'static str {
        if self.log_time {
            "log time"
        } else {
            "header.stamp"
        }
    }

    /// After the stream: an error if no message carried the arm's joints.
    pub fn check_used(&self, joints: &[String]) -> Result<(), ImportError> {
        if self.used == 0 {
            return Err(self.at.missing(None, &joints[0], &[]));
        }
        Ok(())
    }
}
