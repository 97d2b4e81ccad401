//! Plant profiles: every free number of the simulated arm in one TOML file.
//!
//! The rigid part of the arm (kinematics, link masses and inertias, joint limits) comes from
//! the robot named by `robot`: a built-in model (`robot = "baxter_left"`, `"sawyer_right"`) or a
//! URDF chain (`robot = { urdf = "arm.urdf", base = "base", tip = "tool" }`, a relative path
//! being relative to the profile file). Everything the URDF does not say (series-elastic springs,
//! motor inertia, friction, the passive gravity spring, controller gains, the internal model's
//! mismatch, torque-loop bandwidth, latency, sensor resolution and noise, the payload's shape,
//! the settle criterion, the trajectory server's interpolation and the workspace of the
//! training motions) lives in a profile. The built-in Baxter profile is
//! `profiles/baxter.toml`, compiled in with `include_str!`; a user file with the same keys can
//! replace it. Unknown keys, missing keys and physically invalid values are typed errors.
//!
//! Units: rad, rad/s, N m, N m/rad, N m s/rad, kg, kg m², m, s, Hz.

use crate::error::SimError;
use crate::settle::SettleCriterion;
use record::GoalBlend;
use robot::Model;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use traj::{GenConfig, Interpolation, Workspace};

/// The built-in Baxter left-arm profile (TOML source).
pub const BAXTER_TOML: &str = include_str!("../profiles/baxter.toml");
/// The built-in Sawyer right-arm profile (TOML source).
pub const SAWYER_TOML: &str = include_str!("../profiles/sawyer.toml");

/// The robot a profile applies to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RobotRef {
    /// A built-in model: `baxter_left` or `sawyer_right`.
    BuiltIn(String),
    /// The chain `base` → `tip` of a URDF file (relative to the profile file's folder).
    Urdf {
        /// The URDF file.
        urdf: PathBuf,
        /// Base link of the chain.
        base: String,
        /// Tip link (the end effector) of the chain.
        tip: String,
    },
}

/// How the training motions are drawn for this arm.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motions {
    /// Where the end effector may go (m, base frame); absent: joint limits only.
    #[serde(default)]
    pub workspace: Option<Workspace>,
}

/// All free parameters of the plant. See `profiles/baxter.toml` for the meaning and source of
/// every value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Profile name, recorded in datasets.
    pub name: String,
    /// The robot: a built-in model or a URDF chain.
    pub robot: RobotRef,
    /// The trajectory server's interpolation: `bezier` (Baxter) or `minjerk` (Sawyer).
    #[serde(default = "bezier")]
    pub interpolation: Interpolation,
    /// How training and evaluation motions are drawn.
    #[serde(default)]
    pub motions: Motions,
    /// Folder that a relative `robot.urdf` is resolved against (the profile file's).
    #[serde(skip)]
    pub dir: Option<PathBuf>,
    /// Integration, control, trajectory-server and recording rates.
    pub rates: Rates,
    /// Series-elastic actuators, one entry per joint.
    pub actuator: Actuator,
    /// Friction on the link side of the spring, one entry per joint.
    pub link_friction: LinkFriction,
    /// The passive gravity-balancing spring (absent: none).
    #[serde(default)]
    pub gravity_spring: GravitySpring,
    /// The inner joint controller.
    pub controller: Controller,
    /// How the controller's internal rigid-body model differs from the true arm.
    pub internal_model: InternalModel,
    /// Joint position sensors and the velocity estimate.
    pub sensor: Sensor,
    /// Shape of a payload held at the gripper.
    pub payload: PayloadShape,
    /// When the arm counts as settled after the desired end.
    pub settle: SettleCriterion,
    /// How feed-forward commands for this arm end (`[goal_blend]`; absent: Baxter's rule),
    /// copied into every dataset collected with the profile and so into its models.
    #[serde(default, skip_serializing_if = "GoalBlend::is_default")]
    pub goal_blend: GoalBlend,
    /// Divergence guard of the integrator.
    pub guard: Guard,
}

/// Rates (Hz). `physics_hz` must be a multiple of `control_hz`, which must be a multiple of
/// `jtas_hz` and `record_hz`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rates {
    pub physics_hz: u32,
    pub control_hz: u32,
    pub jtas_hz: u32,
    pub record_hz: u32,
}

/// Series-elastic actuator per joint, all in link-side units (gear ratio absorbed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Spring stiffness K (N m/rad).
    pub stiffness: Vec<f64>,
    /// Spring damping D_s (N m s/rad).
    pub spring_damping: Vec<f64>,
    /// Reflected rotor inertia B (kg m²).
    pub motor_inertia: Vec<f64>,
    /// Motor-side viscous friction (N m s/rad).
    pub motor_viscous: Vec<f64>,
    /// Motor-side Coulomb friction (N m).
    pub motor_coulomb: Vec<f64>,
    /// Peak motor torque (N m); the commanded torque is clamped to ±effort.
    pub effort: Vec<f64>,
    /// Bandwidth of the first-order torque loop (Hz).
    pub torque_bandwidth_hz: Vec<f64>,
}

/// Link-side friction per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFriction {
    /// Viscous (N m s/rad).
    pub viscous: Vec<f64>,
    /// Coulomb (N m), smoothed as `c tanh(v / smoothing)`.
    pub coulomb: Vec<f64>,
    /// Velocity scale of the Coulomb smoothing (rad/s).
    pub smoothing: f64,
}

fn bezier() -> Interpolation {
    Interpolation::Bezier
}

/// Ideal zero-free-length spring balancer on one joint: potential `torque · sin(q + phase)`,
/// so it applies `−torque · cos(q + phase)` to the link (N m).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpring {
    /// Index of the joint carrying the spring (s1 = 1).
    pub joint: usize,
    /// Peak torque (N m).
    pub torque: f64,
    /// Phase (rad).
    pub phase: f64,
}

/// The inner joint controller (JCB-like), running at `rates.control_hz`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Controller {
    /// Proportional gain on link-position error (N m/rad).
    pub kp: Vec<f64>,
    /// Derivative gain on the velocity error (N m s/rad).
    pub kd: Vec<f64>,
    /// Integral gain on the position error (N m/(rad s)).
    pub ki: Vec<f64>,
    /// Anti-windup clamp of the integral term (N m).
    pub integral_limit: Vec<f64>,
    /// Whether `position` mode adds the internal model's gravity torque at the measured
    /// position (Baxter always compensates gravity).
    pub position_mode_gravity: bool,
    /// Delay between the trajectory server and the joint controllers (s).
    pub latency_s: f64,
}

/// Mismatch of the controller's internal rigid-body model against the true arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InternalModel {
    /// Factor on each body's mass (the centre of mass is kept).
    pub mass_scale: Vec<f64>,
    /// Factor on each body's rotational inertia about its centre of mass.
    pub inertia_scale: Vec<f64>,
    /// Factor on the gravity vector seen by the internal model.
    pub gravity_scale: f64,
    /// Factor on the passive gravity spring as the internal model knows it.
    pub gravity_spring_scale: f64,
}

/// Link-side position sensor and the velocity estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Encoder resolution: one count is 2π / 2^bits rad.
    pub bits: u32,
    /// Standard deviation of white noise added before quantisation (rad).
    pub noise_std: f64,
    /// Cut-off of the first-order low-pass on the finite-difference velocity (Hz).
    pub velocity_cutoff_hz: f64,
}

/// A payload is a solid sphere of `mass` (chosen per run) at `com` in the gripper frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadShape {
    /// Centre of mass in the end-effector frame (m).
    pub com: [f64; 3],
    /// Sphere radius (m).
    pub radius: f64,
    /// Largest payload accepted (kg).
    pub max_kg: f64,
}

/// Divergence guard: a link or motor speed beyond this is reported as divergence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// rad/s
    pub max_speed: f64,
}

impl Profile {
    /// The built-in, calibrated Baxter left-arm profile.
    pub fn baxter() -> Profile {
        Profile::from_toml_str(BAXTER_TOML, "built-in baxter.toml")
            .expect("the built-in profile is valid (checked by tests)")
    }

    /// The built-in, calibrated Sawyer right-arm profile.
    pub fn sawyer() -> Profile {
        Profile::from_toml_str(SAWYER_TOML, "built-in sawyer.toml")
            .expect("the built-in profile is valid (checked by tests)")
    }

    /// The names of the built-in profiles, as `--profile` accepts them.
    pub const BUILT_IN: [&'static str; 2] = ["baxter", "sawyer"];

    /// A built-in profile by name (`baxter`, `sawyer`), or else the TOML file at that path. A
    /// name that is neither (a typo such as `saywer`) is a [`SimError::ProfileParse`] listing
    /// the built-in names, instead of a bare "file not found".
    pub fn resolve(name_or_path: &str) -> Result<Profile, SimError> {
        match name_or_path {
            "baxter" => Ok(Profile::baxter()),
            "sawyer" => Ok(Profile::sawyer()),
            path if !Path::new(path).exists() => Err(SimError::ProfileParse {
                origin: format!("`{path}`"),
                message: format!(
                    "neither a built-in profile ({}) nor an existing profile file",
                    Profile::BUILT_IN.join(", ")
                ),
            }),
            path => Profile::from_file(Path::new(path)),
        }
    }

    /// Load a profile from a TOML file (at most 1 MB); a relative `robot.urdf` is resolved
    /// against the file's folder.
    pub fn from_file(path: &Path) -> Result<Profile, SimError> {
        let io = |source| SimError::Io {
            action: "read",
            path: path.to_path_buf(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > 1 << 20 {
            return Err(SimError::ProfileParse {
                origin: path.display().to_string(),
                message: format!("{size} bytes; a profile is a small TOML file (at most 1 MB)"),
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let dir = path.parent().map(Path::to_path_buf);
        Profile::parse(&text, &path.display().to_string(), dir)
    }

    /// Parse and validate a profile; `origin` names the source in errors (a relative URDF
    /// path is resolved against the working folder).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Profile, SimError> {
        Profile::parse(text, origin, None)
    }

    fn parse(text: &str, origin: &str, dir: Option<PathBuf>) -> Result<Profile, SimError> {
        let mut profile: Profile = toml::from_str(text).map_err(|e| SimError::ProfileParse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        profile.dir = dir;
        profile.validate(origin)?;
        Ok(profile)
    }

    /// The true rigid-body model of the arm (no payload).
    pub fn model(&self) -> Result<Model, SimError> {
        match &self.robot {
            RobotRef::BuiltIn(name) => {
                Model::built_in(name).ok_or_else(|| SimError::ProfileParse {
                    origin: self.name.clone(),
                    message: format!(
                        "unknown robot `{name}` (built-in: baxter_left, sawyer_right; or give \
                     robot = {{ urdf = \"arm.urdf\", base = \"...\", tip = \"...\" }})"
                    ),
                })
            }
            RobotRef::Urdf { urdf, base, tip } => {
                let path = match &self.dir {
                    Some(d) if urdf.is_relative() => d.join(urdf),
                    _ => urdf.clone(),
                };
                Ok(Model::from_urdf_file(&path, base, tip)?)
            }
        }
    }

    /// The motion generator's settings for this arm: the defaults with the profile's workspace.
    pub fn gen_config(&self) -> GenConfig {
        let mut cfg = GenConfig {
            workspace: self.motions.workspace,
            ..GenConfig::default()
        };
        cfg.timing.dt = 1.0 / self.rates.record_hz as f64;
        cfg
    }

    /// Physics step (s).
    pub fn physics_dt(&self) -> f64 {
        1.0 / self.rates.physics_hz as f64
    }

    /// Control step (s).
    pub fn control_dt(&self) -> f64 {
        1.0 / self.rates.control_hz as f64
    }

    fn validate(&self, origin: &str) -> Result<(), SimError> {
        let nq = self.model()?.nq();
        let bad = |field: &str, value: f64, reason: &'static str| SimError::ProfileValue {
            origin: origin.to_string(),
            field: field.to_string(),
            value,
            reason,
        };
        let a = &self.actuator;
        let c = &self.controller;
        let im = &self.internal_model;
        let lf = &self.link_friction;
        // (field, values, strictly positive, physical upper bound)
        let arrays: [(&str, &Vec<f64>, bool, f64); 15] = [
            ("actuator.stiffness", &a.stiffness, true, 1e6),
            ("actuator.spring_damping", &a.spring_damping, false, 1e4),
            ("actuator.motor_inertia", &a.motor_inertia, true, 1e3),
            ("actuator.motor_viscous", &a.motor_viscous, false, 1e4),
            ("actuator.motor_coulomb", &a.motor_coulomb, false, 1e4),
            ("actuator.effort", &a.effort, true, 1e5),
            (
                "actuator.torque_bandwidth_hz",
                &a.torque_bandwidth_hz,
                true,
                1e4,
            ),
            ("link_friction.viscous", &lf.viscous, false, 1e4),
            ("link_friction.coulomb", &lf.coulomb, false, 1e4),
            ("controller.kp", &c.kp, false, 1e6),
            ("controller.kd", &c.kd, false, 1e5),
            ("controller.ki", &c.ki, false, 1e7),
            ("controller.integral_limit", &c.integral_limit, false, 1e5),
            ("internal_model.mass_scale", &im.mass_scale, true, 10.0),
            (
                "internal_model.inertia_scale",
                &im.inertia_scale,
                true,
                10.0,
            ),
        ];
        for (field, values, strictly_positive, max) in arrays {
            if values.len() != nq {
                return Err(SimError::ProfileJoints {
                    origin: origin.to_string(),
                    field: field.to_string(),
                    expected: nq,
                    got: values.len(),
                });
            }
            for (j, &v) in values.iter().enumerate() {
                let name = format!("{field}[{j}]");
                if !v.is_finite() {
                    return Err(bad(&name, v, "must be finite"));
                }
                if strictly_positive && v <= 0.0 {
                    return Err(bad(&name, v, "must be positive"));
                }
                if v < 0.0 {
                    return Err(bad(&name, v, "must not be negative"));
                }
                if v > max {
                    return Err(SimError::ProfileValue {
                        origin: origin.to_string(),
                        field: name,
                        value: v,
                        reason: "is beyond the physical range of this field",
                    });
                }
            }
        }
        // (field, value, strictly positive, physical upper bound)
        let scalars = [
            ("link_friction.smoothing", lf.smoothing, true, 100.0),
            (
                "gravity_spring.torque",
                self.gravity_spring.torque,
                false,
                1e4,
            ),
            ("controller.latency_s", c.latency_s, false, 1.0),
            (
                "internal_model.gravity_scale",
                im.gravity_scale,
                false,
                10.0,
            ),
            (
                "internal_model.gravity_spring_scale",
                im.gravity_spring_scale,
                false,
                10.0,
            ),
            ("sensor.noise_std", self.sensor.noise_std, false, 1.0),
            (
                "sensor.velocity_cutoff_hz",
                self.sensor.velocity_cutoff_hz,
                true,
                0.5 * self.rates.control_hz as f64,
            ),
            ("payload.radius", self.payload.radius, false, 1.0),
            ("payload.max_kg", self.payload.max_kg, false, 1e3),
            ("settle.pos_tol", self.settle.pos_tol, true, 1.0),
            ("settle.dwell_s", self.settle.dwell_s, false, 10.0),
            ("settle.timeout_s", self.settle.timeout_s, true, 60.0),
            ("guard.max_speed", self.guard.max_speed, true, 1e4),
        ];
        for (field, v, strictly_positive, max) in scalars {
            if !v.is_finite() {
                return Err(bad(field, v, "must be finite"));
            }
            if v < 0.0 || (strictly_positive && v == 0.0) {
                return Err(bad(field, v, "must be positive"));
            }
            if v > max {
                return Err(bad(field, v, "is beyond the physical range of this field"));
            }
        }
        self.goal_blend
            .check()
            .map_err(|e| bad(e.field, e.value, e.reason))?;
        if !self.gravity_spring.phase.is_finite() {
            return Err(bad(
                "gravity_spring.phase",
                self.gravity_spring.phase,
                "must be finite",
            ));
        }
        if self.gravity_spring.joint >= nq {
            return Err(bad(
                "gravity_spring.joint",
                self.gravity_spring.joint as f64,
                "must be a joint index of the robot",
            ));
        }
        if let Some(w) = &self.motions.workspace {
            for (field, v) in [
                ("motions.workspace.z_min", w.z_min),
                ("motions.workspace.z_max", w.z_max),
                ("motions.workspace.front_x", w.front_x),
                ("motions.workspace.side_y", w.side_y),
                ("motions.workspace.x_min", w.x_min),
            ] {
                if !v.is_finite() || v.abs() > 1e3 {
                    return Err(bad(field, v, "must be finite, within ±1000 m"));
                }
            }
            if w.z_min >= w.z_max {
                return Err(bad(
                    "motions.workspace.z_min",
                    w.z_min,
                    "must be below motions.workspace.z_max",
                ));
            }
        }
        if self.payload.com.iter().any(|v| !v.is_finite()) {
            return Err(bad("payload.com", f64::NAN, "must be finite"));
        }
        if !(1..=31).contains(&self.sensor.bits) {
            return Err(bad(
                "sensor.bits",
                self.sensor.bits as f64,
                "must be 1 to 31",
            ));
        }
        let r = &self.rates;
        for (field, v) in [
            ("rates.physics_hz", r.physics_hz),
            ("rates.control_hz", r.control_hz),
            ("rates.jtas_hz", r.jtas_hz),
            ("rates.record_hz", r.record_hz),
        ] {
            if v == 0 {
                return Err(bad(field, 0.0, "must be positive"));
            }
            if v > 100_000 {
                return Err(bad(field, v as f64, "must be at most 100 kHz"));
            }
        }
        if !r.physics_hz.is_multiple_of(r.control_hz) {
            return Err(bad(
                "rates.physics_hz",
                r.physics_hz as f64,
                "must be a multiple of rates.control_hz",
            ));
        }
        for (field, v) in [
            ("rates.jtas_hz", r.jtas_hz),
            ("rates.record_hz", r.record_hz),
        ] {
            if !r.control_hz.is_multiple_of(v) {
                return Err(bad(field, v as f64, "must divide rates.control_hz"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_profile_is_valid_and_round_trips() {
        let p = Profile::baxter();
        assert_eq!(p.actuator.stiffness.len(), 7);
        let text = toml::to_string(&p).unwrap();
        assert_eq!(Profile::from_toml_str(&text, "round trip").unwrap(), p);
    }

    #[test]
    fn unknown_key_is_a_typed_error_naming_it() {
        let text = BAXTER_TOML.replace("[rates]", "[rates]\nwarp_factor = 9");
        match Profile::from_toml_str(&text, "user.toml") {
            Err(SimError::ProfileParse { origin, message }) => {
                assert_eq!(origin, "user.toml");
                assert!(message.contains("warp_factor"), "{message}");
            }
            other => panic!("expected ProfileParse, got {other:?}"),
        }
    }

    #[test]
    fn wrong_joint_count_and_bad_values_are_rejected() {
        let mut p = Profile::baxter();
        p.controller.kp.pop();
        let text = toml::to_string(&p).unwrap();
        assert!(matches!(
            Profile::from_toml_str(&text, "x"),
            Err(SimError::ProfileJoints {
                expected: 7,
                got: 6,
                ..
            })
        ));
        let mut p = Profile::baxter();
        p.actuator.stiffness[3] = -1.0;
        let text = toml::to_string(&p).unwrap();
        match Profile::from_toml_str(&text, "x") {
            Err(SimError::ProfileValue { field, value, .. }) => {
                assert_eq!(field, "actuator.stiffness[3]");
                assert_eq!(value, -1.0);
            }
            other => panic!("expected ProfileValue, got {other:?}"),
        }
        let mut p = Profile::baxter();
        p.rates.physics_hz = 1500;
        let text = toml::to_string(&p).unwrap();
        assert!(matches!(
            Profile::from_toml_str(&text, "x"),
            Err(SimError::ProfileValue { .. })
        ));
    }

    #[test]
    fn values_beyond_their_physical_range_are_refused() {
        // Each of these once passed validation and then aborted, hung or overflowed.
        for (key, value) in [
            ("timeout_s = 3.0", "timeout_s = 1e12"),
            ("timeout_s = 3.0", "timeout_s = 1e300"),
            ("dwell_s = 0.25", "dwell_s = 1e6"),
            ("physics_hz = 2000", "physics_hz = 4294967000"),
            ("stiffness = [843.0,", "stiffness = [1e300,"),
        ] {
            let text = BAXTER_TOML.replacen(key, value, 1);
            assert_ne!(text, BAXTER_TOML, "{key}");
            let err = Profile::from_toml_str(&text, "user.toml").unwrap_err();
            assert!(
                matches!(
                    err,
                    SimError::ProfileValue { .. } | SimError::ProfileParse { .. }
                ),
                "{value}: {err}"
            );
            assert!(err.to_string().contains("user.toml"), "{err}");
        }
    }

    #[test]
    fn both_built_in_profiles_are_valid_and_name_their_robot() {
        let s = Profile::sawyer();
        assert_eq!(s.model().unwrap().name(), "sawyer_right");
        assert_eq!(s.interpolation, Interpolation::MinJerk);
        assert_eq!(Profile::baxter().interpolation, Interpolation::Bezier);
    }

    #[test]
    fn an_unknown_name_lists_the_built_in_profiles() {
        for spec in ["saywer", "no-such-profile.toml"] {
            match Profile::resolve(spec) {
                Err(e @ SimError::ProfileParse { .. }) => {
                    let msg = e.to_string();
                    assert!(msg.contains(spec), "{msg}");
                    assert!(msg.contains("baxter, sawyer"), "{msg}");
                }
                other => panic!("expected ProfileParse for {spec}, got {other:?}"),
            }
        }
    }

    #[test]
    fn missing_file_is_an_io_error_naming_the_path() {
        match Profile::from_file(Path::new("/nonexistent/profile.toml")) {
            Err(SimError::Io { path, .. }) => assert!(path.ends_with("profile.toml")),
            other => panic!("expected Io, got {other:?}"),
        }
    }
}
