//! Training the feed-forward models of Pavlichenko & Behnke (IRC 2021) for flexible-joint arms.
//! Training only: the model file and inference live in `deploy`, which this crate writes.
//!
//! - [`lti`]: dynoNet's MIMO transfer-function layer, plain-Rust kernels and a candle op with an
//!   analytic backward pass;
//! - [`nets`]: the five architectures as candle graphs, built from `deploy::arch`'s layer
//!   table. candle-nn is not used: its `Linear` would need a `VarMap` naming layer of its own
//!   beside the dynoNet names the model file keeps, for a 15-line layer;
//! - [`data`], [`batch`]: windows, hindsight relabelling, the split, minibatches;
//! - [`config`]: the training options; [`init`]: seeded initial weights;
//! - [`mod@train`]: Adam with L2, early stopping, checkpoints ([`checkpoint`]), resume, and
//!   fine-tuning a trained model on new data ([`finetune`]);
//! - [`payload`]: fitting a payload head (`deploy::payload`) to logs recorded with a payload
//!   ([`fit_payload_head`]), least squares rather than training, and refining it from runs of
//!   its own commands ([`refine_payload_head`]).

pub mod batch;
pub mod checkpoint;
pub mod config;
pub mod data;
pub mod error;
pub mod init;
pub mod lti;
pub mod nets;
pub mod optim;
pub mod payload;
pub mod threads;
pub mod train;

pub use config::TrainConfig;
pub use error::LearnError;
pub use nets::Graph;
pub use payload::{fit_payload_head, refine_payload_head, HeadFit, HeadPlan, Refine};
pub use train::{
    finetune, fit, prepare, prepare_finetune, resume, train, Epoch, Prepared, ProgressFn,
    RunOptions,
};
