//! The simulated flexible-joint arm: plant, inner controllers, trajectory-server
//! interpolation, sensors, payloads, profiles and collection. It writes `record::Recording`s
//! and `record::Dataset`s; the metrics, the paper's numbers and the calibration protocol live
//! in `eval`.
//!
//! Data flow of one run ([`execute`]): 20 Hz command points → the trajectory server's
//! interpolation (Baxter's Bezier, [`traj::jtas`], or Sawyer's minimum jerk, [`traj::minjerk`])
//! sampled at 100 Hz, delayed by the latency → inner
//! controller at 1 kHz ([`controller`]) → torque loop, motor, series-elastic spring and rigid
//! links integrated at 2 kHz ([`plant`]) → 14-bit sensors and the velocity estimate
//! ([`sensor`]) → a 20 Hz `record::Recording` that runs on until the arm settles ([`settle`]).
//! All free numbers live in one [`Profile`] file.

// The numeric kernels walk several per-joint arrays in lock-step by joint index; iterator
// zips of five slices would hide the equations they implement.
#![allow(clippy::needless_range_loop)]

mod collect;
pub mod controller;
mod error;
mod execute;
pub mod plan;
pub mod plant;
mod profile;
pub mod sensor;
pub mod settle;

pub use collect::{
    collect, commanded_dataset, dataset, dataset_with_sensor, job_seed, mixed_dataset, Job,
};
pub use controller::Mode;
pub use error::SimError;
pub use execute::{execute, ExecuteOptions, Execution, Simulator};
pub use plan::{plan, Plan, PlanSummary};
pub use profile::{
    Actuator, Controller as ControllerProfile, GravitySpring, Guard, InternalModel, LinkFriction,
    Motions, PayloadShape, Profile, Rates, RobotRef, Sensor as SensorProfile, BAXTER_TOML,
    SAWYER_TOML,
};
pub use settle::SettleCriterion;
