//! A quick subset of the calibration protocol: the orderings the paper's real robot shows must
//! hold on the simulated baseline (the full figures are in CALIBRATION.md).

use eval::calibrate::{run, CalibrateOptions};
use sim::Profile;

#[test]
fn quick_calibration_shows_the_real_robots_orderings() {
    let opts = CalibrateOptions {
        n_eval: 12,
        n_sweep: 6,
        n_payload: 12,
        speeds: vec![0.4, 1.0, 1.4],
        payloads: vec![1.1],
    };
    let r = run(&Profile::baxter(), 3, &opts).unwrap();
    let b = r.baseline.pos.mean;
    assert!(r.baseline.pos.ci95 > 0.0 && r.baseline.pos.ci95 < b);
    // Plain position mode is clearly worse than the inverse-dynamics baseline.
    assert!(
        r.position_mode.pos.mean > 1.3 * b,
        "{} vs {b}",
        r.position_mode.pos.mean
    );
    // Error grows with the maximum speed.
    let pos: Vec<f64> = r.speed_sweep.iter().map(|p| p.pos).collect();
    assert!(pos.windows(2).all(|w| w[1] > w[0]), "{pos:?}");
    // An unmodelled 1.1 kg payload raises the error (on the same motions, 0 kg first).
    assert_eq!(r.payload[0].kg, 0.0);
    assert!(
        r.payload[1].pos > 1.15 * r.payload[0].pos,
        "{:?}",
        r.payload
    );
    // The JSON has the documented shape.
    let v = serde_json::to_value(&r).unwrap();
    for key in ["pos", "vel", "eef_cm", "extra_s"] {
        assert!(v["baseline"][key]["mean"].is_f64() && v["position_mode"][key]["ci95"].is_f64());
    }
    assert!(v["speed_sweep"][0]["speed"].is_f64() && v["payload"][1]["kg"].is_f64());
}
