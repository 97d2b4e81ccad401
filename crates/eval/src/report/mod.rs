//! The report: `REPORT.md`, `results.json` and the PNG figures, all written atomically into
//! one folder. Nothing is written when any number is NaN or infinite.

mod adaptation;
mod discussion;
mod figures;
mod format;
mod gap;
mod kinds;
mod lookahead;
mod markdown;
mod mixes;
mod plot;
mod tune;
mod velocity;

use crate::experiments::examples::ExampleData;
use crate::results::Results;
use crate::EvalError;
use record::write_atomic;
use std::path::Path;

/// File names inside the report folder.
pub const REPORT_MD: &str = "REPORT.md";
pub const RESULTS_JSON: &str = "results.json";

/// Write `REPORT.md`, `results.json` and the figures into `dir` (created if missing).
///
/// Figures: the shoulder-yaw and end-effector examples when `examples` is given, the pre-grasp
/// clearance trace when it carries one, and the speed sweep when `results` has one.
/// The results are checked for non-finite numbers first; on failure nothing is written.
pub fn write_report(
    dir: &Path,
    results: &Results,
    examples: Option<&ExampleData>,
) -> Result<(), EvalError> {
    results.check_finite()?;
    if let Some(ex) = examples {
        ex.check_finite()?;
    }
    std::fs::create_dir_all(dir).map_err(|source| EvalError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    if let Some(ex) = examples {
        figures::joint_example(&dir.join(markdown::FIG_JOINT), ex)?;
        figures::eef_example(&dir.join(markdown::FIG_EEF), ex)?;
    }
    let trace = examples.and_then(|e| e.pregrasp.as_ref());
    if let Some(t) = trace {
        figures::pregrasp(&dir.join(markdown::FIG_PREGRASP), t)?;
    }
    if !results.speed_sweep.is_empty() {
        figures::speed_sweep(
            &dir.join(markdown::FIG_SPEED),
            &results.speed_sweep,
            results.run.joints,
        )?;
    }
    let json_path = dir.join(RESULTS_JSON);
    let json = serde_json::to_vec_pretty(results).map_err(|source| EvalError::Json {
        path: json_path.clone(),
        source,
    })?;
    write_atomic(&json_path, &json)?;
    let md = markdown::render(results, examples.is_some(), trace.is_some());
    Ok(write_atomic(&dir.join(REPORT_MD), md.as_bytes())?)
}
