//! Dataset files (`.fsd`): a [safetensors](https://github.com/huggingface/safetensors) file, so
//! any safetensors reader (Python `safetensors.numpy.load_file`) opens it too.
//!
//! Header metadata: one entry, `foresight`, whose value is the JSON object
//! `{"format": "foresight-dataset", "meta": {DatasetMeta}, "version": 2}` (see
//! [`crate::tensors`] for why one entry). Tensors, R recordings, N joints, little-endian,
//! row-major; the recordings are concatenated in order:
//!
//! | name | dtype | shape | content |
//! |---|---|---|---|
//! | `desired.pos`, `desired.vel`, `desired.acc` | F64 | (ΣT_d, N) | θd, θ̇d, θ̈d |
//! | `command.pos`, `command.vel`, `command.acc` | F64 | (ΣT_c, N) | what was sent |
//! | `achieved.pos`, `achieved.vel`, `achieved.acc` | F64 | (ΣT_a, N) | θa, θ̇a, θ̈a |
//! | `desired.len`, `command.len`, `achieved.len` | U64 | (R) | samples per recording |
//! | `payload_kg`, `speed`, `extra_s` | F64 | (R) | per-recording scalars |
//!
//! Rules, checked on writing and on loading ([`Dataset::validate`]): every trajectory has the
//! dataset's `dt` and joint names and passes [`Trajectory::validate`]; T_d ≥ 2, T_c ≥ T_d
//! (longer by a command tail, `record::GoalBlend::tail_s`) and T_a ≥ T_c; joint names are distinct; one limit per joint; every value is finite. Version 2
//! added `meta.limits`; version 1 files are refused with their version named.

use crate::error::RecordError;
use crate::recording::{Dataset, DatasetMeta, Recording};
use crate::tensors::{self, Owned};
use nalgebra::DMatrix;
use safetensors::tensor::Dtype;
use safetensors::SafeTensors;
use std::path::Path;
use traj::Trajectory;

/// The dataset format version this build writes and reads.
pub const DATASET_VERSION: u32 = 2;
/// Value of the header's `format`.
pub const FORMAT: &str = "foresight-dataset";
pub(crate) const PARTS: [&str; 3] = ["desired", "command", "achieved"];
pub(crate) const CHANNELS: [&str; 3] = ["pos", "vel", "acc"];
const SCALARS: [&str; 3] = ["payload_kg", "speed", "extra_s"];

pub(crate) fn part<'a>(r: &'a Recording, name: &str) -> &'a Trajectory {
    match name {
        "desired" => &r.desired,
        "command" => &r.command,
        _ => &r.achieved,
    }
}

pub(crate) fn channel<'a>(t: &'a Trajectory, name: &str) -> &'a DMatrix<f64> {
    match name {
        "pos" => &t.pos,
        "vel" => &t.vel,
        _ => &t.acc,
    }
}

fn scalar(r: &Recording, name: &str) -> f64 {
    match name {
        "payload_kg" => r.payload_kg,
        "speed" => r.speed,
        _ => r.extra_s,
    }
}

impl Dataset {
    /// Checks the rules in the module docs.
    pub fn validate(&self) -> Result<(), RecordError> {
        let content = |record, field: String, message: String| RecordError::Content {
            record,
            field,
            message,
        };
        let meta = &self.meta;
        if meta.version != DATASET_VERSION {
            return Err(content(
                0,
                "meta.version".into(),
                format!("is {}, this build writes {DATASET_VERSION}", meta.version),
            ));
        }
        if !(meta.dt.is_finite() && meta.dt > 0.0) {
            return Err(content(
                0,
                "meta.dt".into(),
                format!("{} s is not a positive period", meta.dt),
            ));
        }
        meta.goal_blend
            .check()
            .map_err(|e| content(0, format!("meta.{}", e.field), e.to_string()))?;
        let n = meta.joints.len();
        if let Some((k, j)) = meta
            .joints
            .iter()
            .enumerate()
            .find(|(k, j)| meta.joints[..*k].contains(j))
        {
            return Err(content(
                0,
                "meta.joints".into(),
                format!("joint `{j}` appears twice (column {k})"),
            ));
        }
        if meta.limits.len() != n {
            return Err(content(
                0,
                "meta.limits".into(),
                format!("{} limits for {n} joints", meta.limits.len()),
            ));
        }
        for (i, r) in self.records.iter().enumerate() {
            for p in PARTS {
                let t = part(r, p);
                if (t.dt - meta.dt).abs() > 1e-12 {
                    return Err(content(
                        i,
                        format!("{p}.dt"),
                        format!("{} differs from meta.dt {}", t.dt, meta.dt),
                    ));
                }
                if t.joints != meta.joints {
                    return Err(content(
                        i,
                        format!("{p}.joints"),
                        "differ from meta.joints".into(),
                    ));
                }
                t.validate()
                    .map_err(|e| content(i, p.to_string(), e.to_string()))?;
            }
            let (d, c, a) = (r.desired.len(), r.command.len(), r.achieved.len());
            if d < 2 || c < d || a < c {
                return Err(content(
                    i,
                    "len".into(),
                    format!(
                        "desired {d}, command {c}, achieved {a} samples; \
                         need desired ≥ 2, command ≥ desired and achieved ≥ command"
                    ),
                ));
            }
            for s in SCALARS {
                let v = scalar(r, s);
                if !v.is_finite() {
                    return Err(content(i, s.into(), format!("non-finite value {v}")));
                }
            }
        }
        Ok(())
    }

    /// Serialises to the `.fsd` bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, RecordError> {
        self.validate()?;
        let mut bufs: Vec<Owned> = Vec::new();
        let n = self.meta.joints.len();
        let r_count = self.records.len();
        for p in PARTS {
            let rows: usize = self.records.iter().map(|r| part(r, p).len()).sum();
            for c in CHANNELS {
                let mut bytes = Vec::with_capacity(rows * n * 8);
                for r in &self.records {
                    for row in channel(part(r, p), c).row_iter() {
                        for v in row.iter() {
                            bytes.extend_from_slice(&v.to_le_bytes());
                        }
                    }
                }
                bufs.push((format!("{p}.{c}"), Dtype::F64, vec![rows, n], bytes));
            }
            let lens: Vec<u8> = self
                .records
                .iter()
                .flat_map(|r| (part(r, p).len() as u64).to_le_bytes())
                .collect();
            bufs.push((format!("{p}.len"), Dtype::U64, vec![r_count], lens));
        }
        for s in SCALARS {
            let vals: Vec<f64> = self.records.iter().map(|r| scalar(r, s)).collect();
            bufs.push((
                s.into(),
                Dtype::F64,
                vec![r_count],
                tensors::f64_bytes(&vals),
            ));
        }
        let header = serde_json::json!({
            "format": FORMAT,
            "version": DATASET_VERSION,
            "meta": &self.meta,
        });
        tensors::serialize(&bufs, &header).map_err(|message| RecordError::Content {
            record: 0,
            field: "file".into(),
            message,
        })
    }

    /// Writes the dataset to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), RecordError> {
        crate::write_atomic(path, &self.to_bytes()?)
    }

    /// Reads a dataset written by [`Dataset::save`].
    pub fn load(path: &Path) -> Result<Dataset, RecordError> {
        let bytes = tensors::read(path, "a Foresight dataset (.fsd)")?;
        Dataset::from_bytes(&bytes, path)
    }

    /// Parses `.fsd` bytes; `path` names the source in errors.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Dataset, RecordError> {
        let fmt = |field: &str, message: String| RecordError::Format {
            path: path.to_path_buf(),
            field: field.to_string(),
            message,
        };
        let (st, header) = tensors::open(bytes, path, FORMAT, "a Foresight dataset (.fsd)")?;
        let version = &header["version"];
        if version.as_u64() != Some(u64::from(DATASET_VERSION)) {
            return Err(RecordError::Version {
                path: path.to_path_buf(),
                found: version.to_string(),
                supported: DATASET_VERSION,
            });
        }
        let meta: DatasetMeta = serde_json::from_value(header["meta"].clone())
            .map_err(|e| fmt("meta", e.to_string()))?;
        let n = meta.joints.len();
        let r_count = st
            .tensor("speed")
            .map_err(|e| fmt("speed", e.to_string()))?
            .shape()
            .first()
            .copied()
            .unwrap_or(0);
        let mut parts: Vec<Vec<Trajectory>> = Vec::new();
        for p in PARTS {
            let name = format!("{p}.len");
            let lens = tensors::u64s(tensor(&st, &name, Dtype::U64, &[r_count], &fmt)?);
            let lens: Vec<usize> = lens
                .into_iter()
                .map(|l| usize::try_from(l).unwrap_or(usize::MAX))
                .collect();
            let rows = lens
                .iter()
                .try_fold(0usize, |a, &l| a.checked_add(l))
                .ok_or_else(|| fmt(&name, "sample counts overflow".into()))?;
            let mut mats = Vec::with_capacity(3);
            for c in CHANNELS {
                let name = format!("{p}.{c}");
                let shape = [rows, n];
                mats.push(floats(&st, &name, &shape, &fmt)?);
            }
            let mut start = 0;
            let mut trajs = Vec::with_capacity(r_count);
            for &len in &lens {
                let m = |k: usize| {
                    DMatrix::from_row_slice(len, n, &mats[k][start * n..(start + len) * n])
                };
                trajs.push(Trajectory {
                    dt: meta.dt,
                    joints: meta.joints.clone(),
                    pos: m(0),
                    vel: m(1),
                    acc: m(2),
                });
                start += len;
            }
            parts.push(trajs);
        }
        let scalars: Vec<Vec<f64>> = SCALARS
            .iter()
            .map(|s| floats(&st, s, &[r_count], &fmt))
            .collect::<Result<_, _>>()?;
        let mut parts = parts.into_iter();
        let (Some(desired), Some(command), Some(achieved)) =
            (parts.next(), parts.next(), parts.next())
        else {
            return Err(fmt("len", "missing parts".into()));
        };
        let records = desired
            .into_iter()
            .zip(command)
            .zip(achieved)
            .enumerate()
            .map(|(i, ((desired, command), achieved))| Recording {
                desired,
                command,
                achieved,
                payload_kg: scalars[0][i],
                speed: scalars[1][i],
                extra_s: scalars[2][i],
            })
            .collect();
        let ds = Dataset { meta, records };
        ds.validate().map_err(|e| fmt("content", e.to_string()))?;
        Ok(ds)
    }
}

/// The raw bytes of tensor `name`, checked for dtype and shape.
fn tensor<'a>(
    st: &'a SafeTensors,
    name: &str,
    dtype: Dtype,
    shape: &[usize],
    fmt: &impl Fn(&str, String) -> RecordError,
) -> Result<&'a [u8], RecordError> {
    let t = st.tensor(name).map_err(|e| fmt(name, e.to_string()))?;
    if t.dtype() != dtype {
        return Err(fmt(
            name,
            format!("dtype {:?}, expected {dtype:?}", t.dtype()),
        ));
    }
    if t.shape() != shape {
        return Err(fmt(
            name,
            format!("shape {:?}, expected {shape:?}", t.shape()),
        ));
    }
    Ok(t.data())
}

/// The finite f64 values of tensor `name`.
fn floats(
    st: &SafeTensors,
    name: &str,
    shape: &[usize],
    fmt: &impl Fn(&str, String) -> RecordError,
) -> Result<Vec<f64>, RecordError> {
    let v = tensors::f64s(tensor(st, name, Dtype::F64, shape, fmt)?);
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(fmt(
            name,
            format!("non-finite value {} at element {i}", v[i]),
        ));
    }
    Ok(v)
}
