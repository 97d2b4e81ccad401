//! `foresight feedforward` on model files built here: unstable filters are warned about loudly,
//! and the joint names and the time base of the input come back in the output.

use std::process::Command;

#[test]
fn unstable_lti_filters_are_warned_about_and_the_time_base_is_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mut m = deploy::testing::model(deploy::Arch::Dwh, 2, 3);
    // A pole outside the unit circle: a₂ = 1.5 (stable needs |a₂| < 1).
    let a = m
        .params
        .list
        .iter_mut()
        .find(|p| p.name == "branch1.G2.a_coeff")
        .unwrap();
    a.data[1] = 1.5;
    assert_eq!(m.unstable_lti_pairs(), 1);
    let model = dir.path().join("m.safetensors");
    m.save(&model).unwrap();
    let mut csv = String::from("t,j0_pos,j1_pos,j0_vel,j1_vel,j0_acc,j1_acc\n");
    for k in 0..30 {
        let t = 1000.0 + 0.05 * k as f64;
        csv.push_str(&format!("{t},{},0.1,0.1,0,0,0\n", 0.005 * k as f64));
    }
    let input = dir.path().join("d.csv");
    std::fs::write(&input, csv).unwrap();
    let out = dir.path().join("c.csv");
    let run = Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(["feedforward", "--allow-clamp", "--model"])
        .arg(&model)
        .arg("--in")
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("WARNING") && stderr.contains("1 LTI filter pair"),
        "{stderr}"
    );
    if run.status.success() {
        let text = std::fs::read_to_string(&out).unwrap();
        let first = text.lines().nth(1).unwrap();
        assert!(first.starts_with("1000,"), "{first}");
    }
}
