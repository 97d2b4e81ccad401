//! Mutation fuzzing: truncate, flip and overwrite bytes of every fixture file and
//! check that opening, listing and reading never panics (errors are fine).
//! Deterministic (fixed seeds); `ROS_FUZZ_ITERS` raises the count per file.

mod ros_common;

use std::path::Path;

use record::ros;

/// xorshift64*: small, deterministic, no dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One mutation of `orig`, chosen by the RNG.
fn mutate(orig: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = orig.to_vec();
    match rng.below(5) {
        0 => b.truncate(rng.below(orig.len())),
        1 => {
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
        }
        2 => {
            // Overwrite 4 bytes: hits length fields with small, huge or random values.
            let i = rng.below(b.len().saturating_sub(4));
            let v: u32 = match rng.below(3) {
                0 => rng.next() as u32,
                1 => u32::MAX - rng.below(16) as u32,
                _ => rng.below(64) as u32,
            };
            b[i..i + 4].copy_from_slice(&v.to_le_bytes());
        }
        3 => {
            let i = rng.below(b.len());
            let n = rng.below(64).min(b.len() - i);
            b[i..i + n].fill(0);
        }
        _ => {
            let i = rng.below(b.len());
            b.insert(i, rng.next() as u8);
        }
    }
    b
}

/// Open, list and read everything; return the number of decoded messages.
fn exercise(path: &Path) -> usize {
    let Ok(log) = ros::open(path) else { return 0 };
    let _ = log.list();
    let Ok(it) = log.messages::<&str>(&[]) else {
        return 0;
    };
    it.take(100_000).filter(Result::is_ok).count()
}

/// Fuzz one storage file in place inside a copy of its folder (so rosbag2 folders
/// keep their metadata.yaml and sibling files).
fn fuzz_file(file: &Path, open_path_rel: Option<&str>, iters: usize, seed: u64) {
    let dir = tempfile::tempdir().unwrap();
    let src_dir = file.parent().unwrap();
    for e in std::fs::read_dir(src_dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let target = dir.path().join(file.file_name().unwrap());
    let open_path = open_path_rel.map_or(target.clone(), |_| dir.path().to_path_buf());
    let orig = std::fs::read(file).unwrap();
    assert!(
        exercise(&open_path) > 0,
        "{} does not read before mutation",
        file.display()
    );
    let mut rng = Rng(seed);
    for i in 0..iters {
        let bytes = mutate(&orig, &mut rng);
        std::fs::write(&target, &bytes).unwrap();
        let r = std::panic::catch_unwind(|| exercise(&open_path));
        if r.is_err() {
            let keep = std::env::temp_dir().join(format!(
                "ros_fuzz_panic_{i}_{}",
                file.file_name().unwrap().to_string_lossy()
            ));
            std::fs::write(&keep, &bytes).unwrap();
            panic!(
                "panic on mutation {i} of {} (seed {seed}); input saved to {}",
                file.display(),
                keep.display()
            );
        }
    }
}

fn iters(default: usize) -> usize {
    std::env::var("ROS_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn fuzz_ros1_bags() {
    let f = ros_common::fixtures();
    for (i, name) in [
        "ros1/state_none.bag",
        "ros1/traj_js_lz4.bag",
        "ros1/goal_js_bz2.bag",
    ]
    .iter()
    .enumerate()
    {
        fuzz_file(&f.join(name), None, iters(400), 0x9e37_79b9 + i as u64);
    }
}

#[test]
fn fuzz_ros2_mcap() {
    let f = ros_common::fixtures();
    fuzz_file(&f.join("ros2/state_humble.mcap"), None, iters(400), 7);
    fuzz_file(
        &f.join("ros2/traj_js_split/traj_js_split_0.mcap"),
        Some("dir"),
        iters(250),
        8,
    );
    fuzz_file(
        &f.join("ros2/traj_js_split/traj_js_split_1.mcap"),
        Some("dir"),
        iters(250),
        9,
    );
    fuzz_file(
        &f.join("ros2/traj_js_split/metadata.yaml"),
        Some("dir"),
        iters(150),
        10,
    );
}

#[test]
fn fuzz_import_fixtures() {
    let f = ros_common::fixtures();
    fuzz_file(&f.join("ros1/import_goal_js.bag"), None, iters(200), 15);
    fuzz_file(
        &f.join("ros2/import_state_jazzy.mcap"),
        None,
        iters(200),
        16,
    );
    fuzz_file(
        &f.join("ros2/import_traj_js_split/import_traj_js_split_1.mcap"),
        Some("dir"),
        iters(200),
        17,
    );
}

#[test]
fn fuzz_ros2_db3() {
    let f = ros_common::fixtures();
    fuzz_file(
        &f.join("ros2/state_jazzy_db3/state_jazzy_db3.db3"),
        Some("dir"),
        iters(200),
        11,
    );
    fuzz_file(
        &f.join("ros2/traj_js_db3/traj_js_db3.db3"),
        Some("dir"),
        iters(150),
        12,
    );
}

#[test]
fn fuzz_written_bags_message_bodies() {
    // Our own outputs: the bag has uncompressed chunks, so mutations land in ROS 1
    // message bodies; the MCAP has zstd chunks (exercises decompression).
    let dir = tempfile::tempdir().unwrap();
    let src = ros::open(ros_common::fixtures().join("ros1/goal_js_bz2.bag")).unwrap();
    let msgs: Vec<ros::Message> = src
        .messages::<&str>(&[])
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let bag = dir.path().join("w.bag");
    ros::write_bag1(&bag, &msgs).unwrap();
    fuzz_file(&bag, None, iters(400), 13);
    let jazzy = ros::open(ros_common::fixtures().join("ros2/state_jazzy_db3")).unwrap();
    let msgs: Vec<ros::Message> = jazzy
        .messages::<&str>(&[])
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let mcap = dir.path().join("w.mcap");
    ros::write_mcap(&mcap, &msgs).unwrap();
    fuzz_file(&mcap, None, iters(400), 14);
}
