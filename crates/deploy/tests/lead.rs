//! The correction lead (`deploy::advance_correction`): checked against analytic shifts (a
//! correction sampled from a known function, advanced by whole and fractional samples), in
//! feed-forward through the shift-equivariance of its filter (inside the trajectory, commands
//! with a lead of L samples are the lead-0 commands' corrections L rows later), and in the
//! model file (saved and read back; missing reads 0; out of range refused, naming the field).

use deploy::{advance_correction, testing, Arch, ModelFile, Net, MAX_LEAD_S};
use std::path::Path;

const DT: f64 = 0.05;

fn desired() -> traj::Trajectory {
    let joints = vec!["j0".to_string(), "j1".to_string()];
    traj::min_jerk_move(joints, &[0.1, -0.2], &[0.9, 0.4], 3.0, DT).unwrap()
}

/// `desired` plus the correction c_j(t) = f(t, j) on positions and 2 f on velocities.
fn corrected(d: &traj::Trajectory, f: impl Fn(f64, usize) -> f64) -> traj::Trajectory {
    let mut c = d.clone();
    for t in 0..d.len() {
        for j in 0..d.dof() {
            c.pos[(t, j)] += f(t as f64, j);
            c.vel[(t, j)] += 2.0 * f(t as f64, j);
        }
    }
    c
}

#[test]
fn whole_and_fractional_leads_shift_the_correction_and_hold_the_end() {
    let d = desired();
    let t_len = d.len();
    let last = (t_len - 1) as f64;
    let f = |t: f64, j: usize| 1e-3 * (j as f64 + 1.0) * (t * 0.3).sin();
    for lead in [1.0, 2.0, 0.5, 1.25] {
        let mut c = corrected(&d, f);
        c.acc.fill(3.0);
        advance_correction(&mut c, &d, lead);
        for t in 0..t_len {
            for j in 0..2 {
                // Row 0 stays; later rows take the correction `lead` samples on, linearly
                // between samples, the last sample held.
                let want = if t == 0 {
                    f(0.0, j)
                } else {
                    let x = (t as f64 + lead).min(last);
                    let (a, b) = (x.floor(), (x.floor() + 1.0).min(last));
                    let w = x - x.floor();
                    (1.0 - w) * f(a, j) + w * f(b, j)
                };
                let got = c.pos[(t, j)] - d.pos[(t, j)];
                assert!(
                    (got - want).abs() < 1e-15,
                    "lead {lead}, t {t}: {got} vs {want}"
                );
                let got_v = c.vel[(t, j)] - d.vel[(t, j)];
                assert!((got_v - 2.0 * want).abs() < 1e-15);
                assert_eq!(c.acc[(t, j)], 3.0, "accelerations are not touched");
            }
        }
    }
    // A linear correction advanced by λ is the line at t + λ exactly (inside).
    let line = |t: f64, _: usize| 1e-4 * t;
    let mut c = corrected(&d, line);
    advance_correction(&mut c, &d, 0.75);
    for t in 1..t_len - 1 {
        let got = c.pos[(t, 0)] - d.pos[(t, 0)];
        assert!((got - line(t as f64 + 0.75, 0)).abs() < 1e-15);
    }
    // Lead 0 changes nothing.
    let before = corrected(&d, f);
    let mut same = before.clone();
    advance_correction(&mut same, &d, 0.0);
    assert_eq!(same, before);
}

#[test]
fn inside_the_trajectory_feedforward_with_a_lead_is_the_lead_free_correction_moved_earlier() {
    let d = desired();
    let free = testing::wide_limit();
    let limits = [free, free];
    let m0 = testing::model(Arch::Dwh, 2, 5);
    let lead = 2usize;
    let m2 = ModelFile {
        lead_s: lead as f64 * m0.dt,
        ..m0.clone()
    };
    let (c0, _) = deploy::feedforward(&Net::new(&m0).unwrap(), &d, &limits).unwrap();
    let (c2, _) = deploy::feedforward(&Net::new(&m2).unwrap(), &d, &limits).unwrap();
    // The Savitzky–Golay filter is a convolution: away from its ends (10 samples), from the
    // first row and from the goal blend, shifting its input shifts its output.
    let blend = m0.robot.goal_blend.samples(&d);
    let (from, to) = (12, d.len() - blend - lead - 12);
    assert!(to > from + 10, "a long enough interior");
    let mut moved = 0.0f64;
    for t in from..to {
        for j in 0..2 {
            let want = c0.pos[(t + lead, j)] - d.pos[(t + lead, j)];
            let got = c2.pos[(t, j)] - d.pos[(t, j)];
            assert!(
                (got - want).abs() < 1e-12,
                "t {t}, joint {j}: {got} vs {want}"
            );
            let want_v = c0.vel[(t + lead, j)] - d.vel[(t + lead, j)];
            assert!((c2.vel[(t, j)] - d.vel[(t, j)] - want_v).abs() < 1e-12);
            moved = moved.max((got - (c0.pos[(t, j)] - d.pos[(t, j)])).abs());
        }
    }
    assert!(moved > 1e-6, "the lead moves the commands ({moved})");
    // Both end on the goal.
    let end = d.len() - 1;
    assert_eq!(c2.pos.row(end), d.pos.row(end));
}

#[test]
fn the_lead_is_saved_read_back_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    let m = ModelFile {
        lead_s: 0.0625,
        ..testing::model(Arch::FinDwh, 3, 2)
    };
    m.save(&path).unwrap();
    assert_eq!(ModelFile::load(&path).unwrap().lead_s, 0.0625);
    // Lead 0 is left out of the file, and a file without the key reads 0.
    let zero = ModelFile {
        lead_s: 0.0,
        ..m.clone()
    };
    let bytes = zero.to_bytes().unwrap();
    assert!(!String::from_utf8_lossy(&bytes).contains("lead_s"));
    assert_eq!(
        ModelFile::from_bytes(&bytes, Path::new("z"))
            .unwrap()
            .lead_s,
        0.0
    );
    for bad in [-0.01, f64::NAN, MAX_LEAD_S + 0.5, f64::INFINITY] {
        let wrong = ModelFile {
            lead_s: bad,
            ..m.clone()
        };
        let e = wrong.to_bytes().unwrap_err().to_string();
        assert!(e.contains("lead_s"), "{bad}: {e}");
    }
}
