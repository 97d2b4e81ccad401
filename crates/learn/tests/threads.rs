//! Same seed, same weights, whatever candle's matmul thread count (its own test binary, so
//! changing `RAYON_NUM_THREADS` cannot race with other tests).

mod common;

use deploy::Arch;
use learn::{train, RunOptions, TrainConfig};

#[test]
fn weights_do_not_depend_on_the_thread_count() {
    let ds = common::dataset(8);
    let dir = tempfile::tempdir().unwrap();
    let mut runs = Vec::new();
    for threads in ["2", "1"] {
        std::env::set_var("RAYON_NUM_THREADS", threads);
        let cfg = TrainConfig {
            epochs: 2,
            batch: 256,
            ..TrainConfig::paper(Arch::Fc)
        };
        let out = dir.path().join(format!("fc{threads}.safetensors"));
        runs.push(train(Arch::Fc, &ds, &cfg, None, &out, &RunOptions::default()).unwrap());
    }
    assert_eq!(runs[0].params, runs[1].params);
}
