//! Functional pick-and-place motions: joint-space paths between gripper poses in front of and
//! beside the robot, time-parameterised to a maximum joint speed.
//!
//! One motion, for a maximum speed `v` (rad/s):
//! 1. the number of intermediate waypoints is drawn first: none with probability
//!    `1 − waypoint_share`, else 1 or 2 with equal probability (obstacle-avoiding manoeuvres);
//! 2. the start is uniform within the joint limits shrunk by `limit_margin` of each range;
//! 3. the goal is uniform in the box `start ± reach · v` (intersected with the shrunk limits),
//!    so the travel, and hence the duration, scales with the speed;
//! 4. waypoint `k` of `n` is uniform in the box `start + k/(n+1) (goal − start) ± detour`;
//! 5. [`TimedPath`] parameterises the path; the motion is accepted when its duration is in
//!    `[min_duration, max_duration]`, every sample lies within the joint position and velocity
//!    limits, and the end-effector frame (`Model::ee_frame`, `left_gripper` on Baxter) stays in
//!    the [`Workspace`] at every sample. Otherwise steps 2–5 are redrawn.
//!
//! Everything comes from the caller's RNG, so a seeded RNG gives the same motion every time.
//! Positions in rad, speeds in rad/s, durations in s, workspace in m (robot base frame).

use rand::Rng;
use robot::{Data, Model};
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, TrajError};
use crate::timing::{TimedPath, TimingConfig};
use crate::Trajectory;

/// Where the end effector may be, in the base frame (m): above the table and either in front
/// of the robot or to its (left) side. On Baxter x points forward, y to the left, z up; the
/// table top is taken to be 0.2 m below the base origin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workspace {
    /// Lowest allowed height (m): the table top plus a clearance.
    pub z_min: f64,
    /// Highest allowed height (m).
    pub z_max: f64,
    /// Points with `x ≥ front_x` are in front of the robot (m).
    pub front_x: f64,
    /// Points with `y ≥ side_y` are beside the robot (m).
    pub side_y: f64,
    /// Nothing behind `x_min` (m), so side poses do not reach back past the body.
    pub x_min: f64,
}

impl Default for Workspace {
    fn default() -> Self {
        Self {
            z_min: -0.15,
            z_max: 0.6,
            front_x: 0.3,
            side_y: 0.5,
            x_min: -0.1,
        }
    }
}

impl Workspace {
    /// True when the point `[x, y, z]` (m, base frame) is in the workspace.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let [x, y, z] = p;
        (self.z_min..=self.z_max).contains(&z)
            && x >= self.x_min
            && (x >= self.front_x || y >= self.side_y)
    }
}

/// Settings of the generator (see the module docs for how each is used).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenConfig {
    /// Region the end effector stays in (`None`: joint limits only, for arms whose workspace
    /// is not described).
    pub workspace: Option<Workspace>,
    /// Fraction of each joint's range kept clear at both ends when drawing poses.
    pub limit_margin: f64,
    /// Probability that a motion has intermediate waypoints (1 or 2, equally likely).
    pub waypoint_share: f64,
    /// Goal box half-width per unit speed (s, i.e. rad per rad/s).
    pub reach: f64,
    /// Half-width of the box around the straight-line point a waypoint is drawn from (rad).
    pub detour: f64,
    /// Accepted durations (s).
    pub min_duration: f64,
    pub max_duration: f64,
    /// Sample step and acceleration bound.
    pub timing: TimingConfig,
    /// Draws of steps 2–5 before giving up.
    pub max_attempts: usize,
}

impl Default for GenConfig {
    fn default() -> Self {
        Self {
            workspace: Some(Workspace::default()),
            limit_margin: 0.1,
            waypoint_share: 0.6,
            reach: 2.0,
            detour: 0.4,
            min_duration: 3.0,
            max_duration: 4.5,
            timing: TimingConfig::default(),
            max_attempts: 20_000,
        }
    }
}

/// One generated motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The desired trajectory (θd, θ̇d, θ̈d), sampled every `timing.dt` s.
    pub traj: Trajectory,
    /// Maximum joint speed it was parameterised for (rad/s).
    pub speed: f64,
    /// Number of intermediate waypoints (0, 1 or 2).
    pub via: usize,
}

/// Draws functional motions for one robot model.
pub struct Generator<'m> {
    model: &'m Model,
    data: Data,
    cfg: GenConfig,
    /// Joint limits shrunk by the margin (rad).
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl<'m> Generator<'m> {
    /// A generator for `model` (finite position limits needed on every joint).
    pub fn new(model: &'m Model, cfg: GenConfig) -> Result<Self, TrajError> {
        if !(0.0..0.5).contains(&cfg.limit_margin) {
            return Err(TrajError::OutOfRange {
                what: "limit_margin",
                value: cfg.limit_margin,
                lower: 0.0,
                upper: 0.5,
            });
        }
        if !(0.0..=1.0).contains(&cfg.waypoint_share) {
            return Err(TrajError::OutOfRange {
                what: "waypoint_share",
                value: cfg.waypoint_share,
                lower: 0.0,
                upper: 1.0,
            });
        }
        check_positive("reach", cfg.reach)?;
        check_positive("max_duration", cfg.max_duration)?;
        if !(cfg.detour >= 0.0 && cfg.detour.is_finite()) {
            return Err(TrajError::OutOfRange {
                what: "detour",
                value: cfg.detour,
                lower: 0.0,
                upper: f64::INFINITY,
            });
        }
        if !(cfg.min_duration >= 0.0 && cfg.min_duration <= cfg.max_duration) {
            return Err(TrajError::OutOfRange {
                what: "min_duration",
                value: cfg.min_duration,
                lower: 0.0,
                upper: cfg.max_duration,
            });
        }
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        for l in model.limits() {
            let range = l.upper - l.lower;
            if !range.is_finite() || range <= 0.0 {
                return Err(TrajError::OutOfRange {
                    what: "joint position limit range",
                    value: range,
                    lower: 0.0,
                    upper: f64::INFINITY,
                });
            }
            lower.push(l.lower + cfg.limit_margin * range);
            upper.push(l.upper - cfg.limit_margin * range);
        }
        Ok(Self {
            model,
            data: Data::new(model),
            cfg,
            lower,
            upper,
        })
    }

    /// The settings in use.
    pub fn config(&self) -> &GenConfig {
        &self.cfg
    }

    /// The robot model.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Joint limits shrunk by the margin (rad): (lower, upper).
    pub fn shrunk_limits(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// Draw one motion at maximum joint speed `speed` (rad/s).
    pub fn sample<R: Rng>(&mut self, rng: &mut R, speed: f64) -> Result<Sample, TrajError> {
        check_positive("speed", speed)?;
        let via = if rng.random_bool(self.cfg.waypoint_share) {
            1 + rng.random_range(0..2usize)
        } else {
            0
        };
        let vel_limits: Vec<f64> = self.model.limits().iter().map(|l| l.velocity).collect();
        let half = self.cfg.reach * speed;
        for _ in 0..self.cfg.max_attempts {
            let start = self.draw_around(rng, None, 0.0);
            if !self.pose_ok(&start)? {
                continue;
            }
            let goal = self.draw_around(rng, Some(&start), half);
            if !self.pose_ok(&goal)? {
                continue;
            }
            let mut path = vec![start];
            for k in 1..=via {
                let f = k as f64 / (via + 1) as f64;
                let centre: Vec<f64> = path[0]
                    .iter()
                    .zip(&goal)
                    .map(|(a, b)| a + f * (b - a))
                    .collect();
                path.push(self.draw_around(rng, Some(&centre), self.cfg.detour));
            }
            path.push(goal);
            let timed = match TimedPath::new(&path, speed, &vel_limits, &self.cfg.timing) {
                Ok(t) => t,
                Err(TrajError::NonPositive {
                    what: "path length",
                    ..
                }) => continue,
                Err(e) => return Err(e),
            };
            let d = timed.duration();
            if d < self.cfg.min_duration - 1e-9 || d > self.cfg.max_duration + 1e-9 {
                continue;
            }
            let traj = timed.sample(self.model.joint_names().to_vec(), self.cfg.timing.dt)?;
            if self.trajectory_ok(&traj)? {
                return Ok(Sample { traj, speed, via });
            }
        }
        Err(TrajError::GenerationFailed {
            attempts: self.cfg.max_attempts,
            speed,
        })
    }

    /// Uniform in the shrunk limits, or in `centre ± half` intersected with them.
    pub(crate) fn draw_around<R: Rng>(
        &self,
        rng: &mut R,
        centre: Option<&[f64]>,
        half: f64,
    ) -> Vec<f64> {
        (0..self.lower.len())
            .map(|j| {
                let (mut lo, mut hi) = (self.lower[j], self.upper[j]);
                if let Some(c) = centre {
                    lo = lo.max(c[j] - half);
                    hi = hi.min(c[j] + half);
                }
                if hi > lo {
                    rng.random_range(lo..hi)
                } else {
                    lo.min(self.upper[j])
                }
            })
            .collect()
    }

    /// End-effector position (m, base frame) at `q`.
    pub(crate) fn ee_position(&mut self, q: &[f64]) -> Result<[f64; 3], TrajError> {
        robot::fk(self.model, &mut self.data, q).map_err(|e| TrajError::Robot(e.to_string()))?;
        let p = self.data.frame(self.model.ee_frame()).translation.vector;
        Ok([p.x, p.y, p.z])
    }

    /// End effector at `q` inside the workspace (always, without one).
    pub(crate) fn pose_ok(&mut self, q: &[f64]) -> Result<bool, TrajError> {
        let Some(ws) = self.cfg.workspace else {
            return Ok(true);
        };
        let p = self.ee_position(q)?;
        Ok(ws.contains(p))
    }

    /// Every sample within the position and velocity limits and in the workspace.
    fn trajectory_ok(&mut self, traj: &Trajectory) -> Result<bool, TrajError> {
        let mut q = vec![0.0; traj.dof()];
        for t in 0..traj.len() {
            for (j, l) in self.model.limits().iter().enumerate() {
                q[j] = traj.pos[(t, j)];
                if q[j] < l.lower || q[j] > l.upper || traj.vel[(t, j)].abs() > l.velocity {
                    return Ok(false);
                }
            }
            if !self.pose_ok(&q)? {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn draw(n: usize, seed: u64) -> Vec<Sample> {
        let model = Model::baxter_left();
        let mut g = Generator::new(&model, GenConfig::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|k| g.sample(&mut rng, [0.6, 0.8, 1.0][k % 3]).unwrap())
            .collect()
    }

    #[test]
    fn motions_respect_limits_durations_and_workspace() {
        let model = Model::baxter_left();
        let mut data = Data::new(&model);
        let ws = Workspace::default();
        let samples = draw(300, 7);
        let mut with_via = 0;
        let mut speed_reached = 0;
        for s in &samples {
            let t = &s.traj;
            assert_eq!(t.joints, model.joint_names());
            assert!(
                (3.0 - 1e-9..=4.5 + 1e-9).contains(&t.duration()),
                "duration {}",
                t.duration()
            );
            assert!((61..=91).contains(&t.len()));
            for i in 0..t.len() {
                let q: Vec<f64> = t.pos.row(i).iter().copied().collect();
                for (j, l) in model.limits().iter().enumerate() {
                    assert!(q[j] >= l.lower && q[j] <= l.upper, "joint {j} at {}", q[j]);
                    assert!(t.vel[(i, j)].abs() <= s.speed.min(l.velocity) * (1.0 + 1e-9));
                    assert!(
                        t.acc[(i, j)].abs() <= GenConfig::default().timing.acc_max * (1.0 + 1e-6)
                    );
                }
                robot::fk(&model, &mut data, &q).unwrap();
                let p = data.frame(model.ee_frame()).translation.vector;
                assert!(ws.contains([p.x, p.y, p.z]), "sample {i} at {p:?}");
            }
            let last = t.len() - 1;
            assert!(t.vel.row(0).amax() < 1e-12 && t.vel.row(last).amax() < 1e-12);
            assert!(t.acc.row(0).amax() < 1e-12 && t.acc.row(last).amax() < 1e-12);
            with_via += usize::from(s.via > 0);
            speed_reached += usize::from(t.vel.amax() > 0.95 * s.speed);
        }
        // Binomial(300, 0.6): standard deviation 0.028, the bound is 3.5 of them.
        let share = with_via as f64 / samples.len() as f64;
        assert!((share - 0.6).abs() < 0.1, "waypoint share {share}");
        // Most motions are speed-limited rather than acceleration-limited.
        assert!(
            speed_reached > 240,
            "{speed_reached} of 300 reach 95% of their speed"
        );
    }

    #[test]
    fn seeded_and_deterministic() {
        assert_eq!(draw(6, 3), draw(6, 3));
        let (a, b) = (draw(6, 3), draw(6, 4));
        assert!(a.iter().zip(&b).all(|(x, y)| x.traj.pos != y.traj.pos));
    }

    #[test]
    fn rejects_bad_settings() {
        let model = Model::baxter_left();
        let mut g = Generator::new(&model, GenConfig::default()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        for speed in [0.0, -1.0, f64::NAN] {
            assert!(matches!(
                g.sample(&mut rng, speed),
                Err(TrajError::NonPositive { what: "speed", .. })
            ));
        }
        let bad = |f: fn(&mut GenConfig)| {
            let mut c = GenConfig::default();
            f(&mut c);
            Generator::new(&model, c).is_err()
        };
        assert!(bad(|c| c.limit_margin = 0.5));
        assert!(bad(|c| c.waypoint_share = 1.5));
        assert!(bad(|c| c.reach = 0.0));
        assert!(bad(|c| c.min_duration = 5.0));
        assert!(bad(|c| c.detour = f64::NAN));
        // An impossible duration window exhausts the attempts instead of looping forever.
        let cfg = GenConfig {
            min_duration: 4.4,
            max_duration: 4.4,
            max_attempts: 50,
            ..GenConfig::default()
        };
        let mut g = Generator::new(&model, cfg).unwrap();
        assert!(matches!(
            g.sample(&mut rng, 0.05),
            Err(TrajError::GenerationFailed { attempts: 50, .. })
        ));
    }
}
