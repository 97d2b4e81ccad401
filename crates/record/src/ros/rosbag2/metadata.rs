//! The parts of a rosbag2 `metadata.yaml` the reader needs.

use std::fs;
use std::path::{Path, PathBuf};

use yaml_rust2::{Yaml, YamlLoader};

use crate::ros::error::RosError;

/// Storage plugin of a rosbag2 folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    Mcap,
    Sqlite3,
}

/// rosbag2 compression (`compression_mode`, always zstd in practice).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Compression {
    None,
    /// Each storage file is one zstd frame (`*.mcap.zstd`, `*.db3.zstd`).
    File,
    /// Each message body is one zstd frame.
    Message,
}

#[derive(Debug)]
pub(crate) struct Metadata {
    pub storage: Storage,
    pub compression: Compression,
    /// Storage files in recording order, resolved against the folder.
    pub files: Vec<PathBuf>,
}

/// Read `dir/metadata.yaml`. Without one, use every `.mcap` / `.db3` file of the
/// folder in natural order (`x_2` before `x_10`).
pub(crate) fn read(dir: &Path) -> Result<Metadata, RosError> {
    let yaml_path = dir.join("metadata.yaml");
    if !yaml_path.exists() {
        return scan(dir);
    }
    let text = fs::read_to_string(&yaml_path).map_err(|e| RosError::io(&yaml_path, e))?;
    let bad = |detail: String| RosError::Metadata {
        path: yaml_path.clone(),
        detail,
    };
    let docs = YamlLoader::load_from_str(&text).map_err(|e| bad(e.to_string()))?;
    let info =
        &docs.first().ok_or_else(|| bad("empty document".into()))?["rosbag2_bagfile_information"];
    if info.is_badvalue() {
        return Err(bad("no rosbag2_bagfile_information".into()));
    }
    let storage = match info["storage_identifier"].as_str() {
        Some("mcap") => Storage::Mcap,
        Some("sqlite3") => Storage::Sqlite3,
        other => return Err(bad(format!("unknown storage_identifier {other:?}"))),
    };
    let compression = match (
        info["compression_mode"].as_str().unwrap_or(""),
        info["compression_format"].as_str().unwrap_or(""),
    ) {
        ("" | "NONE" | "none", _) => Compression::None,
        (mode, "zstd") if mode.eq_ignore_ascii_case("file") => Compression::File,
        (mode, "zstd") if mode.eq_ignore_ascii_case("message") => Compression::Message,
        (mode, format) => return Err(bad(format!("unsupported compression {mode:?}/{format:?}"))),
    };
    let names: Vec<&str> = match &info["relative_file_paths"] {
        Yaml::Array(a) => a.iter().filter_map(Yaml::as_str).collect(),
        _ => return Err(bad("no relative_file_paths list".into())),
    };
    let files = names
        .into_iter()
        .map(|n| resolve(dir, n))
        .collect::<Vec<_>>();
    if files.is_empty() {
        return Err(bad("relative_file_paths is empty".into()));
    }
    Ok(Metadata {
        storage,
        compression,
        files,
    })
}

/// A listed file: relative to the folder (version ≥ 4) or to its parent (older).
fn resolve(dir: &Path, name: &str) -> PathBuf {
    let direct = dir.join(name);
    if direct.exists() {
        return direct;
    }
    Path::new(name)
        .file_name()
        .map(|f| dir.join(f))
        .unwrap_or(direct)
}

fn scan(dir: &Path) -> Result<Metadata, RosError> {
    let entries = fs::read_dir(dir).map_err(|e| RosError::io(dir, e))?;
    let mut files: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    let ext = |p: &PathBuf| {
        p.extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_string()
    };
    let storage = if files.iter().any(|p| ext(p) == "mcap") {
        Storage::Mcap
    } else {
        Storage::Sqlite3
    };
    let want = if storage == Storage::Mcap {
        "mcap"
    } else {
        "db3"
    };
    files.retain(|p| ext(p) == want);
    if files.is_empty() {
        return Err(RosError::UnknownFormat {
            path: dir.into(),
            detail: "folder has no metadata.yaml, .mcap or .db3 file".into(),
        });
    }
    files.sort_by_key(|p| natural_key(p));
    Ok(Metadata {
        storage,
        compression: Compression::None,
        files,
    })
}

/// Sort key: file name with its trailing split number parsed (`bag_10.mcap` → ("bag_", 10)).
fn natural_key(p: &Path) -> (String, u64, String) {
    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let digits = stem.len() - stem.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    let (head, num) = stem.split_at(stem.len() - digits);
    (head.to_string(), num.parse().unwrap_or(0), stem.to_string())
}
