//! Import speed and memory: logs of 15, 30 and 45 minutes of a 7-joint arm (JointState and a
//! controller state at 100 Hz, one JointTrajectory per 4 s motion at 20 Hz), written as ROS 2
//! MCAP and ROS 1 bag by [`record::ros::write_execution_log`], then imported from commands +
//! JointState, each in a fresh process (5 runs, median wall time). Memory: peak resident
//! anonymous memory (heap; sampled every 2 ms during the import) and the peak resident set
//! (`VmHWM`, which also counts the memory-mapped log's pages, reclaimable page cache).
//!
//! `cargo run --release -p record --example ros_import_bench` (a few minutes; needs ~1 GB of
//! temporary disk).

use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use nalgebra::DMatrix;
use record::import::{self, Arm, ImportOptions};
use record::ros::{self, Executed, LogTopics};
use traj::Trajectory;

const JOINTS: [&str; 7] = [
    "left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2",
];

fn joints() -> Vec<String> {
    JOINTS.map(String::from).to_vec()
}

fn arm() -> Arm {
    let limit: robot::JointLimit = serde_json::from_value(serde_json::json!({
        "lower": -3.0, "upper": 3.0, "velocity": 2.0, "effort": 50.0
    }))
    .expect("a limit");
    Arm {
        robot: "baxter_left".into(),
        joints: joints(),
        limits: vec![limit; 7],
        record_hz: 20.0,
    }
}

/// Motion `i`: 4 s at 20 Hz (81 samples), and its sensed trace at 100 Hz running 0.5 s on.
fn motion(i: usize) -> (Trajectory, Trajectory) {
    let k = 0.5 + 0.1 * (i % 7) as f64;
    let f = |t: f64, j: usize| {
        let t = t.min(4.0);
        let x = k * t + j as f64 + i as f64;
        [0.3 * x.sin(), 0.3 * k * x.cos(), -0.3 * k * k * x.sin()]
    };
    let tr = |dt: f64, rows: usize, lag: f64| {
        let m = |c: usize| DMatrix::from_fn(rows, 7, |r, j| f(r as f64 * dt - lag, j)[c]);
        Trajectory {
            dt,
            joints: joints(),
            pos: m(0),
            vel: m(1),
            acc: m(2),
        }
    };
    (tr(0.05, 81, 0.0), tr(0.01, 451, 0.02))
}

fn write_logs(dir: &Path, minutes: usize) -> Result<(), ros::RosError> {
    // One motion every 4.55 s (4 s desired, 0.5 s settling, on the 20 Hz grid).
    let runs: Vec<(Trajectory, Trajectory)> = (0..minutes * 6000 / 455).map(motion).collect();
    let executed: Vec<Executed> = runs
        .iter()
        .map(|(d, s)| Executed {
            command: d,
            desired: d,
            sensed: s,
        })
        .collect();
    for ext in ["mcap", "bag"] {
        let topics = LogTopics::for_robot("ur5e", ext == "bag");
        let path = dir.join(format!("log_{minutes}min.{ext}"));
        ros::write_execution_log(&path, &topics, &executed, ros::DEFAULT_START_NS)?;
    }
    Ok(())
}

/// `kB` value of `field` in /proc/self/status.
fn status_kb(field: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// In a fresh process: import `path` once; print seconds, recordings, peak anonymous and peak
/// resident memory (MB).
fn import_once(path: &Path) {
    let stop = Arc::new(AtomicBool::new(false));
    let peak = Arc::new(AtomicU64::new(0));
    let sampler = {
        let (stop, peak) = (stop.clone(), peak.clone());
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                peak.fetch_max(status_kb("RssAnon:"), Ordering::Relaxed);
                std::thread::sleep(Duration::from_millis(2));
            }
        })
    };
    let t0 = Instant::now();
    let (data, _) = import::import(path, &arm(), &ImportOptions::default()).expect("import");
    let secs = t0.elapsed().as_secs_f64();
    peak.fetch_max(status_kb("RssAnon:"), Ordering::Relaxed);
    stop.store(true, Ordering::Relaxed);
    sampler.join().expect("sampler");
    println!(
        "{secs} {} {} {}",
        data.records.len(),
        peak.load(Ordering::Relaxed) as f64 / 1024.0,
        status_kb("VmHWM:") as f64 / 1024.0
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() == 3 && args[1] == "import" {
        import_once(Path::new(&args[2]));
        return Ok(());
    }
    let dir = tempfile::tempdir()?;
    let exe = std::env::current_exe()?;
    println!("| log | file (MB) | recordings | import (s, median of 5) | min–max (s) | peak heap (MB) | peak RSS incl. mapped log (MB) |");
    println!("|---|---|---|---|---|---|---|");
    for minutes in [15, 30, 45] {
        write_logs(dir.path(), minutes)?;
        for ext in ["mcap", "bag"] {
            let path = dir.path().join(format!("log_{minutes}min.{ext}"));
            let mb = std::fs::metadata(&path)?.len() as f64 / 1e6;
            let mut runs: Vec<(f64, usize, f64, f64)> = Vec::new();
            for _ in 0..5 {
                let out = Command::new(&exe).arg("import").arg(&path).output()?;
                let text = String::from_utf8_lossy(&out.stdout);
                let v: Vec<f64> = text
                    .split_whitespace()
                    .filter_map(|x| x.parse().ok())
                    .collect();
                if v.len() != 4 {
                    return Err(
                        format!("import failed: {}", String::from_utf8_lossy(&out.stderr)).into(),
                    );
                }
                runs.push((v[0], v[1] as usize, v[2], v[3]));
            }
            runs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (med, recs) = (runs[2].0, runs[2].1);
            let heap = runs.iter().map(|r| r.2).fold(0.0, f64::max);
            let rss = runs.iter().map(|r| r.3).fold(0.0, f64::max);
            println!(
                "| {minutes} min, .{ext} | {mb:.0} | {recs} | {med:.2} | {:.2}–{:.2} | {heap:.0} | {rss:.0} |",
                runs[0].0, runs[4].0
            );
        }
        for ext in ["mcap", "bag"] {
            std::fs::remove_file(dir.path().join(format!("log_{minutes}min.{ext}")))?;
        }
    }
    Ok(())
}
