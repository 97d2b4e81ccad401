//! Motions of a controller-state topic without commands: where the reference moves.
//!
//! A held reference repeats the same value; a trajectory makes it change every message. A
//! motion starts at the message before the reference's first change (the controller starts
//! from where it holds) or, where the change is a jump larger than the joint's speed limit
//! allows over the message interval, at the jump itself (a new trajectory that starts
//! elsewhere). Its desired part ends at the last change; the reference holds that value
//! afterwards, which is the final desired position the settle test aims at.

use robot::JointLimit;

use super::feedback::{Feedback, Sample};
use super::ImportError;

/// Changes below this (rad) count as a held reference (float noise of a republished value).
const HELD_RAD: f64 = 1e-12;

/// One motion of the reference.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Motion {
    pub index: usize,
    /// First grid time (ns).
    pub start_ns: i64,
    /// Time of the last change of the reference (ns).
    pub end_ns: i64,
    /// The reference from the last change on (rad).
    pub target: Vec<f64>,
    /// The log ended before the reference stopped changing.
    pub unfinished: bool,
}

/// Every motion of the reference in `feedback` (one pass over the topic).
pub(crate) fn motions(
    feedback: &mut Feedback<'_>,
    limits: &[JointLimit],
) -> Result<Vec<Motion>, ImportError> {
    let mut out = Vec::new();
    let (mut cur, mut prev) = (Sample::default(), Sample::default());
    let mut has_prev = false;
    let mut open: Option<Motion> = None;
    while feedback.next_into(&mut cur)? {
        if has_prev {
            let (r, p) = (reference(&cur), reference(&prev));
            let dt_s = cur.t_ns.saturating_sub(prev.t_ns) as f64 * 1e-9;
            let delta = |j: usize| (r[j] - p[j]).abs();
            if (0..r.len()).any(|j| delta(j) > HELD_RAD) {
                let jump = (0..r.len()).any(|j| delta(j) > limits[j].velocity * dt_s);
                if jump {
                    out.extend(open.take());
                }
                let m = open.get_or_insert_with(|| Motion {
                    index: out.len(),
                    start_ns: if jump { cur.t_ns } else { prev.t_ns },
                    end_ns: cur.t_ns,
                    target: Vec::new(),
                    unfinished: false,
                });
                m.end_ns = cur.t_ns;
                m.target.clear();
                m.target.extend_from_slice(r);
            } else {
                out.extend(open.take());
            }
        }
        std::mem::swap(&mut cur, &mut prev);
        has_prev = true;
    }
    if let Some(mut m) = open {
        m.unfinished = true;
        out.push(m);
    }
    Ok(out)
}

fn reference(s: &Sample) -> &[f64] {
    s.reference.as_ref().map_or(&[], |r| &r.pos)
}
