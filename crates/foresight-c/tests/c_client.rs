//! Compiles `tests/c/client.c` with the system C compiler (`cc`, or `$CC`) against this crate's
//! shared library and the committed header, and runs it on a model and a trajectory whose
//! expected commands this test computes with `deploy` directly. The C side compares bit for bit.

use deploy::{commands_raw, feedforward, testing, Arch, Net, Stepper};
use nalgebra::DMatrix;
use std::path::{Path, PathBuf};
use std::process::Command;
use traj::Trajectory;

/// The folder holding `libforesight_c.so` of this build: the test executable's own.
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable");
    exe.parent().expect("deps folder").to_path_buf()
}

/// A smooth desired trajectory over 7 joints of amplitude `amp` (rad) at 4 rad/s: 2.1 swings
/// past the test model's limits (±2 rad, 1.5 rad/s), 0.2 stays well inside them.
fn desired(t_len: usize, amp: f64) -> Trajectory {
    let s = |t: usize, j: usize| 0.2 * t as f64 + 0.9 * j as f64;
    let w = 4.0;
    Trajectory {
        dt: 0.05,
        joints: (0..7).map(|j| format!("j{j}")).collect(),
        pos: DMatrix::from_fn(t_len, 7, |t, j| amp * s(t, j).sin()),
        vel: DMatrix::from_fn(t_len, 7, |t, j| amp * w * s(t, j).cos()),
        acc: DMatrix::from_fn(t_len, 7, |t, j| -amp * w * w * s(t, j).sin()),
    }
}

fn rows(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .flat_map(|t| m.row(t).iter().copied().collect::<Vec<_>>())
        .collect()
}

/// The data file `client.c` reads (its header comment gives the layout): `d` swings past the
/// limits, `tame` stays inside them (raw commands are refused outside the limits).
fn data(d: &Trajectory, tame: &Trajectory, m: &deploy::ModelFile) -> Vec<u8> {
    let net = Net::new(m).unwrap();
    let (ff, report) = feedforward(&net, d, &m.robot.limits).unwrap();
    let raw = commands_raw(&net, &mut net.workspace(), tame).unwrap();
    deploy::check_limits(&raw, &m.robot.limits).expect("tame raw commands within the limits");
    let swung = commands_raw(&net, &mut net.workspace(), d).unwrap();
    assert!(deploy::check_limits(&swung, &m.robot.limits).is_err());
    let mut stepper = Stepper::from_model(m).unwrap();
    let decel = deploy::GoalBlend::decel_s(d);
    stepper.set_end(d.len(), decel).unwrap();
    let (mut steps, mut clamped) = (Vec::new(), 0);
    let mut w = vec![0.0; stepper.window_len()];
    for t in 0..d.len() - 1 {
        stepper.window_of(d, t, &mut w).unwrap();
        let mut cmd = [0.0; 21];
        clamped += stepper.step(&w, &mut cmd).unwrap().total();
        steps.extend_from_slice(&cmd);
    }
    assert!(report.total() > 0 && clamped > 0, "the test should clamp");
    let mut out: Vec<u8> = [d.len() as u64, 7]
        .iter()
        .flat_map(|v| v.to_ne_bytes())
        .collect();
    let values = [
        rows(&d.pos),
        rows(&d.vel),
        rows(&d.acc),
        rows(&ff.pos),
        rows(&ff.vel),
        rows(&ff.acc),
        vec![report.total() as f64],
        rows(&tame.pos),
        rows(&tame.vel),
        rows(&tame.acc),
        rows(&raw.pos),
        rows(&raw.vel),
        steps,
        vec![clamped as f64],
        vec![decel, stepper.points() as f64],
    ];
    for v in values.iter().flatten() {
        out.extend_from_slice(&v.to_ne_bytes());
    }
    out
}

#[test]
fn a_c_program_gets_the_rust_numbers() {
    let dir = tempfile::tempdir().unwrap();
    // A lead of 1.25 samples: the stream runs 3 samples behind its newest point.
    let model = deploy::ModelFile {
        lead_s: 0.0625,
        ..testing::model(Arch::FinDwh, 7, 2)
    };
    let (model_path, fin_path, data_path) = (
        dir.path().join("fin_dwh.safetensors"),
        dir.path().join("fin.safetensors"),
        dir.path().join("expected.bin"),
    );
    model.save(&model_path).unwrap();
    testing::model(Arch::Fin, 7, 1).save(&fin_path).unwrap();
    std::fs::write(
        &data_path,
        data(&desired(60, 2.1), &desired(60, 0.2), &model),
    )
    .unwrap();

    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = library_dir();
    assert!(
        lib.join("libforesight_c.so").is_file(),
        "no libforesight_c.so in {}",
        lib.display()
    );
    let exe = dir.path().join("client");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let build = Command::new(&cc)
        .args([
            "-std=c11",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O1",
        ])
        .arg("-I")
        .arg(here.join("../../include"))
        .arg(here.join("tests/c/client.c"))
        .arg("-L")
        .arg(&lib)
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .args(["-lforesight_c", "-lm", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cc}: {e}"));
    assert!(
        build.status.success(),
        "{cc} failed:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let run = Command::new(&exe)
        .args([&model_path, &fin_path, &data_path])
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert!(run.status.success(), "C client failed:\n{stdout}{stderr}");
    assert!(stdout.contains(" 0 failed"), "{stdout}");
}
