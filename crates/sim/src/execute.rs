//! Executing one trajectory on the plant, the way Baxter's trajectory action server and joint
//! controllers would, and recording what happened.
//!
//! Time bases (all from the profile): physics steps at `physics_hz`, the controller and the
//! sensors at `control_hz`, the trajectory server samples its Bezier interpolation of the
//! 20 Hz command points at `jtas_hz` (Baxter: 100 Hz) and each sample reaches the controller
//! `latency_s` later, held until the next one. Recording happens at the command rate.
//!
//! Before t = 0 the arm rests in the equilibrium of the controller holding the first command
//! point. After the last point the server holds it; the run goes on until the settle tracker
//! ([`crate::settle`]) is satisfied or its timeout passes, so the achieved trajectory is usually
//! longer than the desired one. The command may be longer than the desired trajectory (a
//! command tail, `record::GoalBlend::tail_s`): the settle is still counted from the desired
//! end, and the run records at least until the last command point.

use crate::controller::{internal_model, Controller, Mode};
use crate::error::SimError;
use crate::plant::Plant;
use crate::profile::Profile;
use crate::sensor::Sensor;
use crate::settle::{Settle, Verdict};
use nalgebra::{DMatrix, Matrix3, Vector3};
use record::Recording;
use robot::{Model, Payload};
use traj::jtas::Channels;
use traj::Server;
use traj::Trajectory;

/// Extra outputs of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExecuteOptions {
    /// Also return the sensor readings at the control rate (for collision checks and plots).
    pub full_rate: bool,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Execution {
    /// The 20 Hz recording.
    pub recording: Recording,
    /// Sensor positions and velocity estimates at the control rate (acc: spline derivative of
    /// the velocity), from t = 0 to the end of the recording; only with `full_rate`.
    pub full_rate: Option<Trajectory>,
    /// The plant's true link velocities (rad/s) at the recording's instants, one row per row
    /// of `recording.achieved`: noise-free, so only a simulator has them (a diagnostic of how
    /// much of the measured velocity error is the sensor's).
    pub true_vel: DMatrix<f64>,
}

/// A plant ready to run trajectories: the profile, the true arm with its payload, and the
/// controller's internal model. Build once, run many (it is `Sync`).
#[derive(Clone, Debug)]
pub struct Simulator {
    profile: Profile,
    arm: Model,
    internal: Model,
    payload_kg: f64,
}

impl Simulator {
    /// A simulator for `profile` with `payload_kg` (kg) held at the gripper, which the
    /// controller's internal model is not told about.
    pub fn new(profile: &Profile, payload_kg: f64) -> Result<Simulator, SimError> {
        let max = profile.payload.max_kg;
        if !(0.0..=max).contains(&payload_kg) {
            return Err(SimError::OutOfRange {
                what: "payload (kg)",
                value: payload_kg,
                lower: 0.0,
                upper: max,
            });
        }
        let mut arm = profile.model()?;
        let internal = internal_model(&arm, profile)?;
        if payload_kg > 0.0 {
            let r = profile.payload.radius;
            arm.set_payload(Some(Payload {
                mass: payload_kg,
                com: Vector3::from(profile.payload.com),
                inertia: Matrix3::identity() * (0.4 * payload_kg * r * r),
            }));
        }
        Ok(Simulator {
            profile: profile.clone(),
            arm,
            internal,
            payload_kg,
        })
    }

    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// The true arm (with payload).
    pub fn arm(&self) -> &Model {
        &self.arm
    }

    /// Check a desired/command pair against the robot, the profile and the joint limits.
    pub fn validate(&self, desired: &Trajectory, command: &Trajectory) -> Result<(), SimError> {
        let model = &self.arm;
        for (what, tr) in [("desired", desired), ("command", command)] {
            check_shape(model, what, tr)?;
            let want = 1.0 / self.profile.rates.record_hz as f64;
            if (tr.dt - want).abs() > 1e-9 * want {
                return Err(SimError::Period {
                    what,
                    dt: tr.dt,
                    expected: want,
                });
            }
        }
        if command.len() < desired.len() {
            return Err(SimError::Dimension {
                what: "command samples (at least the desired samples)",
                expected: desired.len(),
                got: command.len(),
            });
        }
        for (r, row) in command.pos.row_iter().enumerate() {
            for (j, &p) in row.iter().enumerate() {
                let l = model.limits()[j];
                if p < l.lower || p > l.upper {
                    return Err(SimError::PositionLimit {
                        sample: r,
                        joint: model.joint_names()[j].clone(),
                        value: p,
                        lower: l.lower,
                        upper: l.upper,
                    });
                }
                let v = command.vel[(r, j)];
                if v.abs() > l.velocity {
                    return Err(SimError::VelocityLimit {
                        sample: r,
                        joint: model.joint_names()[j].clone(),
                        value: v,
                        limit: l.velocity,
                    });
                }
            }
        }
        Ok(())
    }

    /// Execute `command` in `mode`, recording against `desired` (rad, 20 Hz; the same for the
    /// plain baseline). `speed` (rad/s) is stored in the recording; `seed` drives the sensor
    /// noise.
    pub fn run(
        &self,
        mode: Mode,
        desired: &Trajectory,
        command: &Trajectory,
        speed: f64,
        seed: u64,
        options: ExecuteOptions,
    ) -> Result<Execution, SimError> {
        self.validate(desired, command)?;
        if !speed.is_finite() || speed < 0.0 {
            return Err(SimError::OutOfRange {
                what: "speed (rad/s)",
                value: speed,
                lower: 0.0,
                upper: f64::INFINITY,
            });
        }
        let p = &self.profile;
        let n = self.arm.nq();
        let rates = &p.rates;
        let dtc = p.control_dt();
        let per_control = (rates.physics_hz / rates.control_hz) as usize;
        let per_record = (desired.dt * rates.control_hz as f64).round() as usize;
        let per_server = (rates.control_hz / rates.jtas_hz) as usize;
        let latency = (p.controller.latency_s * rates.control_hz as f64).round() as usize;
        let channels = if mode.sends_derivatives() {
            Channels::ALL
        } else {
            Channels::POSITIONS
        };

        let mut plant = Plant::new(&self.arm, p);
        let mut ctrl = Controller::new(&self.internal, p, mode);
        let mut sensor = Sensor::new(&p.sensor, n, dtc, seed);
        let first: Vec<f64> = command.pos.row(0).iter().copied().collect();
        let interp = Server::new(p.interpolation, command, channels, &first)?;
        let (mut cp, mut cv, mut ca) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        interp.sample(0.0, &mut cp, &mut cv, &mut ca)?;
        self.start_at_rest(&mut plant, &mut ctrl, &cp)?;
        sensor.reset(&plant.state.q);
        ctrl.set_command(&cp, &cv, &ca)?;

        let (t_len, c_len) = (desired.len(), command.len());
        let target: Vec<f64> = desired.pos.row(t_len - 1).iter().copied().collect();
        let mut settle = Settle::new(&p.settle, desired.dt);
        let max_rows = c_len.max(
            t_len + ((p.settle.timeout_s + p.settle.dwell_s) / desired.dt).ceil() as usize + 1,
        );
        let mut pos_rows = Vec::with_capacity(max_rows * n);
        let mut vel_rows = Vec::with_capacity(max_rows * n);
        let mut true_rows = Vec::with_capacity(max_rows * n);
        let mut full_pos = Vec::new();
        let mut full_vel = Vec::new();
        if options.full_rate {
            full_pos.reserve(max_rows * per_record * n);
            full_vel.reserve(max_rows * per_record * n);
        }
        let mut tau = vec![0.0; n];
        let mut extra_s = None;
        for k in 0usize.. {
            if k > 0 {
                sensor.read(&plant.state.q);
            }
            if options.full_rate {
                full_pos.extend_from_slice(&sensor.pos);
                full_vel.extend_from_slice(&sensor.vel);
            }
            if k.is_multiple_of(per_record) {
                pos_rows.extend_from_slice(&sensor.pos);
                vel_rows.extend_from_slice(&sensor.vel);
                true_rows.extend_from_slice(&plant.state.v);
                let rows = k / per_record + 1;
                if rows >= t_len && extra_s.is_none() {
                    match settle.push(&sensor.pos, &target) {
                        Verdict::Pending => {}
                        Verdict::Settled(s) | Verdict::TimedOut(s) => extra_s = Some(s),
                    }
                }
                if extra_s.is_some() && rows >= c_len {
                    break;
                }
            }
            if k >= latency && (k - latency).is_multiple_of(per_server) {
                interp.sample((k - latency) as f64 * dtc, &mut cp, &mut cv, &mut ca)?;
                ctrl.set_command(&cp, &cv, &ca)?;
            }
            ctrl.torque(&cp, &cv, &sensor.pos, &sensor.vel, &mut tau)?;
            for _ in 0..per_control {
                plant.step(&tau)?;
            }
        }

        let achieved = measured(desired, desired.dt, &pos_rows, &vel_rows)?;
        let full_rate = if options.full_rate {
            Some(measured(desired, dtc, &full_pos, &full_vel)?)
        } else {
            None
        };
        Ok(Execution {
            recording: Recording {
                desired: desired.clone(),
                command: command.clone(),
                achieved,
                payload_kg: self.payload_kg,
                speed,
                extra_s: extra_s.unwrap_or(p.settle.timeout_s),
            },
            full_rate,
            true_vel: DMatrix::from_row_slice(true_rows.len() / n, n, &true_rows),
        })
    }

    /// Put the arm at rest where the controller holding command `cmd` has settled: the
    /// integral term carries what the feed-forward misses (up to its clamp) and the position
    /// error the rest, Kp (cmd − q) + I + τ_ff(q) = g(q) − τ_gs(q), by fixed-point iteration.
    fn start_at_rest(
        &self,
        plant: &mut Plant,
        ctrl: &mut Controller,
        cmd: &[f64],
    ) -> Result<(), SimError> {
        let n = cmd.len();
        let mut q = cmd.to_vec();
        let (mut need, mut ff, mut miss) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for _ in 0..20 {
            plant.holding_torque(&q, &mut need)?;
            ctrl.static_feedforward(cmd, &q, &mut ff)?;
            for j in 0..n {
                miss[j] = need[j] - ff[j];
            }
            ctrl.set_integral(&miss);
            for j in 0..n {
                let kp = ctrl.kp()[j];
                if ctrl.mode() != Mode::Torque && kp > 0.0 {
                    q[j] = cmd[j] + (ff[j] + ctrl.integral()[j] - need[j]) / kp;
                }
            }
        }
        plant.holding_torque(&q, &mut need)?;
        plant.hold(&q, &need);
        Ok(())
    }
}

/// A measured trajectory from row-major position and velocity samples; the acceleration is
/// the cubic-spline (not-a-knot) derivative of the velocity, as the paper estimates θ̈a.
fn measured(like: &Trajectory, dt: f64, pos: &[f64], vel: &[f64]) -> Result<Trajectory, SimError> {
    let n = like.dof();
    let rows = pos.len() / n;
    let vel = DMatrix::from_row_slice(rows, n, vel);
    let acc = traj::spline_derivative_columns(dt, &vel)?;
    Ok(Trajectory {
        dt,
        joints: like.joints.clone(),
        pos: DMatrix::from_row_slice(rows, n, pos),
        vel,
        acc,
    })
}

/// The trajectory's own consistency ([`Trajectory::validate`]), then its joints against the
/// robot's.
fn check_shape(model: &Model, what: &'static str, tr: &Trajectory) -> Result<(), SimError> {
    let n = model.nq();
    if tr.dof() != n {
        return Err(SimError::Dimension {
            what: if what == "desired" {
                "desired joints"
            } else {
                "command joints"
            },
            expected: n,
            got: tr.dof(),
        });
    }
    for (i, (got, want)) in tr.joints.iter().zip(model.joint_names()).enumerate() {
        if got != want {
            return Err(SimError::JointName {
                what,
                index: i,
                expected: want.clone(),
                got: got.clone(),
            });
        }
    }
    tr.validate()?;
    Ok(())
}

/// Execute one trajectory: [`Simulator::run`] without the extra outputs.
pub fn execute(
    profile: &Profile,
    mode: Mode,
    payload_kg: f64,
    desired: &Trajectory,
    command: &Trajectory,
    speed: f64,
    seed: u64,
) -> Result<Recording, SimError> {
    Ok(Simulator::new(profile, payload_kg)?
        .run(
            mode,
            desired,
            command,
            speed,
            seed,
            ExecuteOptions::default(),
        )?
        .recording)
}
