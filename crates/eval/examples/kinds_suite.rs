//! Times the motion-kinds suite on the built-in Baxter with trained models and prints its
//! numbers: `cargo run --release -p eval --example kinds_suite -- MODELS_DIR [N] [SPEED] [SEED]`,
//! where MODELS_DIR holds any of fc, rnn, dwh, fin_dwh, fin_dwh_unfrozen `.safetensors`
//! (e.g. the `--work` folder of `foresight reproduce`).

use deploy::ModelFile;
use eval::{kinds_suite, Methods, Setup};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = PathBuf::from(
        args.first()
            .ok_or("usage: kinds_suite MODELS_DIR [N] [SPEED] [SEED]")?,
    );
    let n: usize = args.get(1).map_or(Ok(30), |s| s.parse())?;
    let speed: f64 = args.get(2).map_or(Ok(1.0), |s| s.parse())?;
    let seed: u64 = args.get(3).map_or(Ok(1), |s| s.parse())?;
    let load = |key: &str| {
        let path = dir.join(format!("{key}.safetensors"));
        path.exists().then(|| ModelFile::load(&path)).transpose()
    };
    let (fc, rnn, dwh) = (load("fc")?, load("rnn")?, load("dwh")?);
    let (fin_dwh, unfrozen) = (load("fin_dwh")?, load("fin_dwh_unfrozen")?);
    let methods = Methods {
        fc: fc.as_ref(),
        rnn: rnn.as_ref(),
        dwh: dwh.as_ref(),
        fin_dwh: fin_dwh.as_ref(),
        fin_dwh_unfrozen: unfrozen.as_ref(),
    };
    let profile = sim::Profile::baxter();
    let quiet = |_: &str, _: usize, _: usize| {};
    let setup = Setup {
        profile: &profile,
        seed,
        progress: &quiet,
    };
    let start = Instant::now();
    let suite = kinds_suite(&setup, &methods, n, speed)?;
    let secs = start.elapsed().as_secs_f64();
    let keys: Vec<&str> = methods.learned().iter().map(|(k, _)| *k).collect();
    println!(
        "kinds_suite: n = {n} per kind, {speed} rad/s, seed {seed}, methods {keys:?}: {secs:.1} s"
    );
    println!(
        "| kind | method | pos rad | pos % | vel % | eef cm | eef % | extra s | extra % | no later |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let pct = |p: Option<f64>| p.map_or("—".to_string(), |p| format!("{p:+.0}"));
    for row in &suite.kinds {
        for (key, m) in &row.methods {
            let i = m.improvement_pct.unwrap_or_default();
            println!(
                "| {} ({:.1}) | {key} | {:.4} | {} | {} | {:.2} | {} | {:.2} | {} | {} |",
                row.kind,
                row.speed,
                m.pos.mean,
                pct(i.pos),
                pct(i.vel),
                m.eef_cm.mean,
                pct(i.eef_cm),
                m.extra_s.mean,
                pct(i.extra_s),
                row.no_later
                    .get(key)
                    .map_or("—".to_string(), |c| format!("{c}/{n}"))
            );
        }
    }
    Ok(())
}
