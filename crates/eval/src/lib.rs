//! Evaluation: the paper's protocol on the simulated (or a real) arm.
//!
//! The protocol's metrics ([`metrics`]), statistics ([`Stat`]) and the paper's numbers
//! ([`paper`]) live here once, so calibration ([`calibrate`]) and evaluation measure the same
//! thing: joint position and velocity error per point summed over
//! joints (rad, rad/s), end-effector error per point (cm), extra time to settle (s), and the
//! feed-forward runtime per trajectory (s), each as a mean with its 95% t-interval and the
//! improvement over the baseline in percent.
//!
//! Experiments (one function each): the main tables (baseline, position mode, FC, RNN, DWH,
//! FIN-DWH, and the FIN-unfrozen ablation), the payload table, the error-versus-speed sweep,
//! the example trajectories behind the figures, the pre-grasp collision check, and (beyond the
//! paper) payload adaptation by fine-tuning FIN-DWH on payload logs. The report
//! writer turns a [`Results`] and an [`ExampleData`] into `REPORT.md`, `results.json` and PNG
//! figures, all written atomically, refusing non-finite numbers.

pub mod calibrate;
mod error;
pub mod experiments;
pub mod geometry;
pub mod metrics;
pub mod paper;
mod report;
mod results;
pub mod schedule;
mod simulate;
mod stat;

pub use error::EvalError;
pub use experiments::examples::{EefPaths, ExampleData, JointSeries, PregraspTrace};
pub use experiments::{
    adaptation, examples, kinds_suite, lookahead_study, main_table, mix_study, own_runs,
    payload_table, pregrasp, run_all, speed_sweep, tune_and_save, tune_blend, tune_lead,
    tuning_motions, AdaptationPlan, BlendPlan, LeadPlan, LookaheadEpoch, Methods, MixRow, MixStudy,
    PregraspGeometry, Progress, Scale, Setup, BLEND_MOTIONS, BLEND_POS_TOLERANCE, BLEND_SOONER_SE,
    LEAD_MOTIONS,
};
pub use geometry::OrientedBox;
pub use report::{write_report, REPORT_MD, RESULTS_JSON};
pub use results::{
    AdaptationLimits, AdaptationRow, AdaptationSummary, BlendPoint, HeadStats, Improvement,
    KindRow, KindsSummary, LookaheadRow, MethodSummary, PayloadRow, PregraspSummary, PregraspTrial,
    Results, RunInfo, SeedSpread, SpeedRow, TuneRow,
};
pub use schedule::{train_all, Job, Learned, Trained};
pub use simulate::{simulate, Metrics, Simulated};
pub use stat::{improvement_pct, Stat};
