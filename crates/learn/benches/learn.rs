//! Speed of the learning crate (medians; run with `cargo bench -p learn`):
//! - deployment inference of FIN-DWH over one 80-point trajectory (79 windows);
//! - one training epoch of each model over 700 synthetic trajectories of 80 points, read from
//!   the loss CSV (`seconds`: training pass plus validation pass).
//!
//! candle's matmul is pinned to one thread (`RAYON_NUM_THREADS=1`), as recommended for these
//! small tensors. Arguments: `--inference-only`, or `--model NAME` to time one model (FIN-DWH
//! trains its FIN first).

#[path = "../tests/common/mod.rs"]
mod common;

use deploy::window::window;
use deploy::{Arch, ModelFile, Norm};
use learn::{train, RunOptions, TrainConfig};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median time of `deploy::Net::run` over the 79 windows of one 80-point trajectory.
fn inference(m: &ModelFile) -> f64 {
    let net = deploy::Net::new(m).expect("deploy");
    let d = common::desired(80, 1);
    let mut w = vec![0.0; 79 * 42];
    for t in 0..79 {
        window(
            &d.pos,
            &d.vel,
            &d.acc,
            d.len(),
            t,
            1,
            &mut w[t * 42..(t + 1) * 42],
        );
    }
    let mut y = vec![0.0; 79 * 14];
    let mut ws = net.workspace();
    let times = (0..5000)
        .map(|_| {
            let t0 = Instant::now();
            net.run(&mut ws, &w, &mut y).expect("run");
            t0.elapsed().as_secs_f64()
        })
        .collect();
    median(times)
}

/// A FIN-DWH with freshly initialised weights (timing does not depend on their values).
fn fin_dwh() -> ModelFile {
    let norm = |ni: usize, no: usize| Norm {
        in_mean: vec![0.0; ni],
        in_std: vec![1.0; ni],
        out_mean: vec![0.0; no],
        out_std: vec![1.0; no],
    };
    let model = |arch: Arch, fin: Option<Box<ModelFile>>| ModelFile {
        arch,
        robot: common::robot(),
        joints: common::joints(),
        dt: common::DT,
        lookahead: 1,
        norm: norm(42, 14),
        params: learn::init::init(&arch.specs(7, 1), 1),
        fin,
        fin_steps: 1,
        lead_s: 0.0,
        train: None,
    };
    model(Arch::FinDwh, Some(Box::new(model(Arch::Fin, None))))
}

fn main() {
    std::env::set_var("RAYON_NUM_THREADS", "1");
    println!(
        " fin_dwh: deployment inference of one 80-point trajectory: median {:.1} µs",
        1e6 * inference(&fin_dwh())
    );
    if std::env::args().any(|a| a == "--inference-only") {
        return;
    }
    let ds = common::dataset_len(700, 80);
    let dir = tempfile::tempdir().expect("temp dir");
    let quiet = RunOptions::default();
    let mut fin = None;
    let only: Option<Arch> = std::env::args()
        .skip_while(|a| a != "--model")
        .nth(1)
        .map(|a| a.parse().expect("--model fc|rnn|dwh|fin|fin-dwh"));
    for arch in [Arch::Fin, Arch::Fc, Arch::Dwh, Arch::FinDwh, Arch::Rnn] {
        if only.is_some_and(|o| o != arch && !(o == Arch::FinDwh && arch == Arch::Fin)) {
            continue;
        }
        let out = dir.path().join(format!("{arch}.safetensors"));
        let cfg = TrainConfig {
            epochs: 3,
            val_frac: 0.1,
            ..TrainConfig::paper(arch)
        };
        let t0 = Instant::now();
        let m = train(arch, &ds, &cfg, fin.as_ref(), &out, &quiet).expect("training");
        let total = t0.elapsed().as_secs_f64();
        let csv = std::fs::read_to_string(out.with_extension("loss.csv")).expect("csv");
        let secs: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect();
        println!(
            "{arch:>8}: epoch median {:.3} s over 630 train + 70 val trajectories of 80 points \
             (batch {}), 3 epochs + setup {:.2} s",
            median(secs),
            cfg.batch,
            total
        );
        if arch == Arch::Fin {
            fin = Some(m);
        }
    }
}
