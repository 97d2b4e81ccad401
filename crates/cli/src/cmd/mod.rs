//! Subcommands of the `foresight` binary, one module each.

pub mod calibrate;
pub mod collect;
pub mod export;
pub mod feedforward;
pub mod import;
pub mod models;
pub mod plan;
pub mod plant;
pub mod reproduce;
pub mod robot;
pub mod simulate;
pub mod train;
pub mod tune;
