//! The payload-adaptation study (issue 13) from a trained FIN-DWH file, printed as JSON:
//!
//! `cargo run --release -p eval --example adaptation -- BASE.safetensors WORK_DIR [SEED [N_EVAL
//! [MINUTES,... [LR [EPOCHS [PATIENCE [BATCH [LR_FINAL [TRAIN_FIN]]]]]]]]]` (defaults: seed 1, as `foresight reproduce`; 20
//! motions; 1,2,5,10 minutes at 1.1 kg; `TrainConfig::finetune`). Fine-tuned models go to
//! WORK_DIR.

use eval::{adaptation, AdaptationPlan, Setup};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [base, work, rest @ ..] = args.as_slice() else {
        return Err("usage: adaptation BASE.safetensors WORK_DIR [SEED [N_EVAL [MINUTES,... [LR [EPOCHS [PATIENCE [BATCH [LR_FINAL [TRAIN_FIN]]]]]]]]]".into());
    };
    let seed = rest.first().map_or(Ok(1), |s| s.parse())?;
    let mut plan = AdaptationPlan::issue(seed);
    if let Some(n) = rest.get(1) {
        plan.n_eval = n.parse()?;
    }
    if let Some(m) = rest.get(2) {
        plan.minutes = m.split(',').map(str::parse).collect::<Result<_, _>>()?;
    }
    if let Some(lr) = rest.get(3) {
        plan.finetune.lr = lr.parse()?;
    }
    if let Some(e) = rest.get(4) {
        plan.finetune.epochs = e.parse()?;
    }
    if let Some(p) = rest.get(5) {
        plan.finetune.patience = p.parse()?;
    }
    if let Some(b) = rest.get(6) {
        plan.finetune.batch = b.parse()?;
    }
    if let Some(f) = rest.get(7) {
        plan.finetune.lr_final = Some(f.parse()?);
    }
    if let Some(t) = rest.get(8) {
        plan.finetune.train_fin = t.parse()?;
    }
    let base = deploy::ModelFile::load(&PathBuf::from(base))?;
    let profile = sim::Profile::baxter();
    let progress = |stage: &str, done: usize, total: usize| {
        if done == total {
            eprintln!("{stage}: {done}/{total}");
        }
    };
    let setup = Setup {
        profile: &profile,
        seed,
        progress: &progress,
    };
    let work = PathBuf::from(work);
    std::fs::create_dir_all(&work)?;
    let start = std::time::Instant::now();
    let summary = adaptation(&setup, &base, &plan, &work)?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    eprintln!("wall time {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
