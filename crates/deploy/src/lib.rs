//! Deployment: the model file and inference, for a robot's control stack. No candle, no
//! simulator: a user who only runs feed-forward needs this crate alone.
//!
//! - [`ModelFile`] ([`model_file`]): safetensors with dynoNet names, the robot and its limits,
//!   the architecture and whether it is an inverse or a forward model;
//! - [`arch`]: the five architectures and their layer table, read by the trainer and by
//!   [`Net`] alike;
//! - [`Net`] + [`Workspace`] ([`net`]): the allocation-free forward pass, one window per
//!   [`Net::step`] for streaming or a whole trajectory with [`Net::run`];
//! - [`feedforward()`] ([`mod@feedforward`]): desired trajectory → commands, with the model's
//!   correction lead ([`advance_correction`]), the Savitzky–Golay filter, the goal blend, the
//!   matching acceleration ([`match_acceleration`]) and the joint limits;
//! - [`payload`]: the payload head, a linear correction fitted to logs for a payload the
//!   network was trained without, applied by [`feedforward()`];
//! - [`window`]: the input window of the point t and the k points after it (6N values for the
//!   paper's k = 1), shared with training;
//! - [`Stepper`] ([`stream`]): one window in, one clamped command out, for a real-time loop
//!   (no allocation, no lock, no panic).

mod accel;
pub mod arch;
mod error;
pub mod feedforward;
mod lead;
pub mod model_file;
pub mod net;
mod norm;
mod params;
pub mod payload;
pub mod stream;
pub mod testing;
pub mod window;

pub use accel::match_acceleration;
pub use arch::{Arch, Init, Layout, Spec};
pub use error::DeployError;
pub use feedforward::{
    blend_goal, check_limits, clamp, commands_raw, corrected, extended, feedforward,
    feedforward_raw, ClampReport, SAVGOL_ORDER, SAVGOL_WINDOW,
};
pub use lead::{advance_correction, check_lead, MAX_LEAD_S};
pub use model_file::{ModelFile, RobotInfo, TrainInfo, MODEL_VERSION};
pub use net::{Net, StepFault, Workspace};
pub use norm::Norm;
pub use params::{Param, Params};
pub use payload::PayloadHead;
pub use record::GoalBlend;
pub use stream::{
    clamp_acceleration, clamp_command, fill_window, fill_window_rows, velocity_bounds, Clamped,
    Sample, Stepper,
};
