//! How learned commands end: the goal blend, a fact of the arm carried from its profile into
//! every dataset and model trained on it, so feed-forward and the ILC use the arm's rule.
//!
//! Over the last samples of a trajectory, feed-forward blends the learned commands back onto
//! the desired trajectory, so the final command is the goal and the inner controller's
//! integral can settle the arm exactly there (`deploy::feedforward`). How long that blend
//! should be depends on the arm and on the motion's final deceleration D (from the last peak of
//! the desired speed ‖θ̇d‖ over all joints to the end): the blend spans
//! `decel_share` × (D − `decel_offset_s`), clamped into [`min_s`, `max_s`]. On Baxter that is
//! 0.6 × (D − 0.3 s) within [0.1, 1.5] s: an abrupt stop needs the learned correction until
//! nearly the end, a long approach needs it taken away early. Against the rule before it (half
//! of D within [0.25, 1] s) the first such rule, 0.9 × (D − 0.5 s), settled 100 held-out
//! motions sooner with the same tracking (the final `reproduce` over three training seeds:
//! 0.28 → 0.18 s at the paper's window, 0.20 → 0.099 s with five points of lookahead). Once
//! deployment's filter fitted cubics at the ends, a scan of 16 rules on evaluation seed 7
//! chose 0.8 × (D − 0.4 s), checked on seed 1 with three models each at k = 1 and k = 5:
//! 0.114 → 0.097 s and 0.077 → 0.064 s, the tracking the same. Once feed-forward sent the
//! acceleration matching its velocity command (`deploy::match_acceleration`), which brakes
//! harder, the offset of 0.5 s was better again: chosen on seed 7 among six rules, checked on
//! seed 1 (0.115 → 0.096 s at k = 1). Once feed-forward advanced the correction by each model's
//! tuned lead (`deploy::advance_correction`), a blend that starts later and grows more slowly
//! was better: 0.6 × (D − 0.3 s), chosen on seed 7 among 21 rules, checked on seed 1 (0.108 →
//! 0.070 s at k = 1, the tracking the same; BENCHMARKS.md). On Sawyer, whose plant lags more, a
//! fixed 0.25 s is better.
//!
//! **The command tail** (`tail_s`). A learned correction that is still braking at the desired
//! end must be gone by the final command, and on Sawyer dropping it there lets a joint
//! overshoot the goal by one or two arrival bands, which its integral takes about a second to
//! bring back, while the baseline arrives from behind without overshoot. With a tail,
//! feed-forward runs on the desired trajectory held `tail_s` at its final point and sends all
//! those commands: the blend ends `tail_s` later, once the arm is already at the goal. The
//! commands are then longer than the desired trajectory, and the extra time to settle is still
//! counted from the desired end. Measured on Sawyer (a FIN-DWH model, 30 motions of each kind,
//! BENCHMARKS.md, session 23), 0.5 s settled no later than the baseline on 30, 29 and 30 of
//! the functional, hold and line motions, against 26, 24 and 25 without it. On Baxter the same
//! tail settled later (functional 30 → 26), so its rule has none.
//!
//! The arm's rule is where a model starts: each model file carries its own copy, and tuning
//! on the plant (`eval::tune_and_save`, run by `foresight tune` and `reproduce`) keeps another
//! rule for a model that settles sooner with it; the models that see five future points
//! settle in about half the time with a blend that starts later (BENCHMARKS.md, session 18).
//!
//! [`min_s`]: GoalBlend::min_s
//! [`max_s`]: GoalBlend::max_s

use serde::{Deserialize, Serialize};
use traj::Trajectory;

/// A [`GoalBlend`] value out of range: the field, its value and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {reason}")]
pub struct BadGoalBlend {
    /// Dotted field name, e.g. `goal_blend.min_s`.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// What it must be.
    pub reason: &'static str,
}

/// The goal blend's length rule. Default: Baxter's (0.6 × (deceleration − 0.3 s), 0.1–1.5 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalBlend {
    /// Share of the final deceleration, less `decel_offset_s`, that the blend spans (0 = always
    /// `min_s`).
    pub decel_share: f64,
    /// Deceleration (s) that earns no blend beyond `min_s`; absent in files written before it
    /// existed, which meant 0 (and is left out when 0, so those files read and write as before).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub decel_offset_s: f64,
    /// Shortest blend (s).
    pub min_s: f64,
    /// Longest blend (s).
    pub max_s: f64,
    /// Command tail (s): feed-forward computes its commands for the desired trajectory held
    /// this long at its final point, and sends them all, so the learned correction is taken
    /// away while the arm already rests at the goal rather than at the desired end, where it
    /// is still braking. 0 (the default, and left out of files then): the commands end with
    /// the desired trajectory. See the module docs.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub tail_s: f64,
}

impl Default for GoalBlend {
    fn default() -> Self {
        Self {
            decel_share: 0.6,
            decel_offset_s: 0.3,
            min_s: 0.1,
            max_s: 1.5,
            tail_s: 0.0,
        }
    }
}

impl std::fmt::Display for GoalBlend {
    /// `0.6 × (D − 0.3 s), 0.1–1.5 s`, or `0.25 s` for a fixed length (D: the final
    /// deceleration), then `, tail 0.5 s` when there is a tail.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.decel_share == 0.0 || self.min_s == self.max_s {
            write!(f, "{} s", self.min_s)?;
        } else {
            write!(
                f,
                "{} × (D − {} s), {}–{} s",
                self.decel_share, self.decel_offset_s, self.min_s, self.max_s
            )?;
        }
        if self.tail_s > 0.0 {
            write!(f, ", tail {} s", self.tail_s)?;
        }
        Ok(())
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl GoalBlend {
    /// A blend of `s` seconds whatever the motion (Sawyer's rule, with 0.25 s).
    pub fn fixed(s: f64) -> Self {
        Self {
            decel_share: 0.0,
            decel_offset_s: 0.0,
            min_s: s,
            max_s: s,
            tail_s: 0.0,
        }
    }

    /// The same rule with a command tail of `tail_s` seconds.
    pub fn with_tail(self, tail_s: f64) -> Self {
        Self { tail_s, ..self }
    }

    /// Samples of the command tail at `dt` (s): `tail_s / dt`, rounded.
    pub fn tail_samples(&self, dt: f64) -> usize {
        (self.tail_s / dt).round() as usize
    }

    /// True for the default rule. Files leave it out then, so a file without a goal blend
    /// takes the current default: Baxter files written before 2026-12-22 (which left out the
    /// rule of then, half the deceleration within 0.25–1 s) and before 2026-12-24 (0.9 × (D −
    /// 0.5 s), then 0.8 × (D − 0.4 s), then 0.8 × (D − 0.5 s)) end their commands with today's
    /// rule, the one measured best for that arm.
    pub fn is_default(&self) -> bool {
        *self == GoalBlend::default()
    }

    /// Checks the values: a finite share in [0, 10], an offset in [0, 60] s,
    /// 0 ≤ min_s ≤ max_s ≤ 60 s and a tail in [0, 10] s. The one check of the rule, for
    /// profiles, datasets and model files alike.
    pub fn check(&self) -> Result<(), BadGoalBlend> {
        let bad = |field, value, reason| {
            Err(BadGoalBlend {
                field,
                value,
                reason,
            })
        };
        for (field, value, hi, reason) in [
            (
                "goal_blend.decel_share",
                self.decel_share,
                10.0,
                "must be in [0, 10]",
            ),
            (
                "goal_blend.decel_offset_s",
                self.decel_offset_s,
                60.0,
                "must be in [0, 60] s",
            ),
            ("goal_blend.min_s", self.min_s, 60.0, "must be in [0, 60] s"),
            ("goal_blend.max_s", self.max_s, 60.0, "must be in [0, 60] s"),
            (
                "goal_blend.tail_s",
                self.tail_s,
                10.0,
                "must be in [0, 10] s",
            ),
        ] {
            if !(value.is_finite() && (0.0..=hi).contains(&value)) {
                return bad(field, value, reason);
            }
        }
        if self.min_s > self.max_s {
            return bad(
                "goal_blend.min_s",
                self.min_s,
                "must be at most goal_blend.max_s",
            );
        }
        Ok(())
    }

    /// Samples of the blend for `desired` (at least one, at most its length):
    /// [`GoalBlend::samples_for`] its final deceleration ([`GoalBlend::decel_s`]).
    pub fn samples(&self, desired: &Trajectory) -> usize {
        self.samples_for(GoalBlend::decel_s(desired), desired.dt, desired.len())
    }

    /// Duration of the final deceleration of `desired` (s): from the last sample where the
    /// joint speed (the norm of θ̇d over the joints) stops falling towards the end, to the end.
    pub fn decel_s(desired: &Trajectory) -> f64 {
        let speed = |t: usize| desired.vel.row(t).norm();
        GoalBlend::decel_walk(desired.len(), desired.dt, speed)
    }

    /// [`GoalBlend::decel_s`] of a trajectory given by its velocities alone (rad/s), row-major
    /// (T × `joints` values, T = `vel.len() / joints`), sampled `dt` apart (s): what a caller
    /// holding plain arrays passes to `deploy::Stepper::set_end`. The same arithmetic (the
    /// norm of each row), so the same number.
    pub fn decel_s_rows(vel: &[f64], joints: usize, dt: f64) -> f64 {
        let joints = joints.max(1);
        let speed = |t: usize| {
            nalgebra::DVectorView::from_slice(&vel[t * joints..(t + 1) * joints], joints).norm()
        };
        GoalBlend::decel_walk(vel.len() / joints, dt, speed)
    }

    /// From the end of `t_len` samples `dt` apart, back while `speed` does not fall (s).
    fn decel_walk(t_len: usize, dt: f64, speed: impl Fn(usize) -> f64) -> f64 {
        if t_len == 0 {
            return 0.0;
        }
        let mut peak = t_len - 1;
        while peak > 0 && speed(peak - 1) >= speed(peak) {
            peak -= 1;
        }
        (t_len - 1 - peak) as f64 * dt
    }

    /// Samples of the blend (at least one, at most `t_len`) for a trajectory of `t_len`
    /// samples `dt` apart (s) whose final deceleration lasts `decel_s` (s): the rule's share
    /// of `decel_s` less its offset, within its bounds, rounded to samples. What a stream that
    /// is told where its trajectory ends uses (`deploy::Stepper::set_end`).
    pub fn samples_for(&self, decel_s: f64, dt: f64, t_len: usize) -> usize {
        if t_len == 0 {
            return 1;
        }
        let blend_s = (self.decel_share * (decel_s - self.decel_offset_s).max(0.0))
            .clamp(self.min_s, self.max_s);
        ((blend_s / dt).round() as usize).clamp(1, t_len)
    }

    /// Share of the learned correction (command − desired) kept at sample `t` of a `t_len`-
    /// sample trajectory whose blend spans its last `k` samples ([`GoalBlend::samples`]; at
    /// most `t_len`): 1 before the blend, then 1 − smoothstep((i + 1)/k) at the blend's sample
    /// i, so the final command is exactly the goal. The one per-sample weight of feed-forward
    /// and the ILC alike.
    pub fn kept(t: usize, t_len: usize, k: usize) -> f64 {
        let k = k.min(t_len);
        let start = t_len - k;
        if t < start || k == 0 {
            return 1.0;
        }
        let x = ((t - start + 1) as f64 / k as f64).min(1.0);
        1.0 - x * x * (3.0 - 2.0 * x)
    }
}
