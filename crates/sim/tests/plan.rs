//! Planned training motions stay inside the robot's limits with the documented margin, for
//! many seeds, and are written as trajectory CSV files that read back exactly.

use sim::{plan, Profile};

/// Checks every sample against `limits` shrunk by `margin`, written out here independently of
/// `Trajectory::check_limits_within`.
fn inside(tr: &traj::Trajectory, limits: &[robot::JointLimit], margin: f64) -> Result<(), String> {
    for (j, l) in limits.iter().enumerate() {
        let inset = margin * (l.upper - l.lower);
        for t in 0..tr.len() {
            let (q, v, a) = (tr.pos[(t, j)], tr.vel[(t, j)], tr.acc[(t, j)]);
            if q < l.lower + inset || q > l.upper - inset {
                return Err(format!("joint {j} sample {t}: position {q}"));
            }
            if v.abs() > (1.0 - margin) * l.velocity {
                return Err(format!("joint {j} sample {t}: velocity {v}"));
            }
            if let Some(amax) = l.acceleration {
                if a.abs() > (1.0 - margin) * amax {
                    return Err(format!("joint {j} sample {t}: acceleration {a}"));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn planned_motions_respect_the_limits_with_a_margin_for_many_seeds() {
    for profile in Profile::BUILT_IN.map(|n| Profile::resolve(n).unwrap()) {
        let model = profile.model().unwrap();
        for seed in 0..12 {
            let p = plan(&profile, 0.5, seed).unwrap();
            assert!(
                p.summary.count >= 5,
                "{}: {} motions",
                profile.name,
                p.summary.count
            );
            assert!(
                (p.summary.total_s - 30.0).abs() < 10.0,
                "{}",
                p.summary.total_s
            );
            for m in &p.motions {
                inside(&m.traj, model.limits(), sim::plan::LIMIT_MARGIN)
                    .unwrap_or_else(|e| panic!("{} seed {seed}: {e}", profile.name));
            }
        }
    }
}

#[test]
fn plans_are_written_as_csv_that_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let p = plan(&Profile::baxter(), 0.3, 4).unwrap();
    p.save(dir.path()).unwrap();
    for (i, m) in p.motions.iter().enumerate() {
        let back = traj::csv::read(&dir.path().join(sim::plan::motion_file(i))).unwrap();
        assert_eq!(back.t0, 0.0);
        assert_eq!(back.traj.joints, m.traj.joints);
        let err = (&back.traj.pos - &m.traj.pos).amax();
        assert!(err < 1e-12, "motion {i}: {err}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("plan.json")).unwrap())
            .unwrap();
    assert_eq!(summary["count"], p.motions.len());
    assert_eq!(summary["robot"], "baxter_left");
}
