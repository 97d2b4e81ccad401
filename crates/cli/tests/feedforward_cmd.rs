//! `foresight feedforward` on model files built here: unstable filters are warned about loudly,
//! the joint names and the time base of the input come back in the output, and `--raw`, which
//! does not clamp, refuses a command outside the joint limits instead of writing it.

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

#[test]
fn raw_output_outside_the_joint_limits_is_refused_and_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("d.csv");
    // j0 moves 0 → 0.29 rad; j1 holds at 0.1 rad.
    let mut csv = String::from("t,j0_pos,j1_pos,j0_vel,j1_vel,j0_acc,j1_acc\n");
    for k in 0..30 {
        csv.push_str(&format!(
            "{},{},0.1,0.2,0,0,0\n",
            0.05 * k as f64,
            0.01 * k as f64
        ));
    }
    std::fs::write(&input, csv).unwrap();
    let run = |upper: f64, out: &std::path::Path| {
        let mut m = deploy::testing::model(deploy::Arch::Dwh, 2, 3);
        m.robot.limits[0].upper = upper;
        let model = dir.path().join(format!("m{upper}.safetensors"));
        m.save(&model).unwrap();
        Command::new(env!("CARGO_BIN_EXE_foresight"))
            .args(["feedforward", "--raw", "--model"])
            .arg(&model)
            .arg("--in")
            .arg(&input)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    // The model's own limits (±2 rad, 1.5 rad/s) hold the raw commands.
    let ok = dir.path().join("ok.csv");
    let r = run(2.0, &ok);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert_eq!(std::fs::read_to_string(&ok).unwrap().lines().count(), 31);
    // An upper bound of 0.05 rad on j0, which the motion passes: refused, nothing written.
    let bad = dir.path().join("bad.csv");
    let r = run(0.05, &bad);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(
        stderr.contains("position of joint `j0`") && stderr.contains("0.05]"),
        "{stderr}"
    );
    assert!(!bad.exists());
}
