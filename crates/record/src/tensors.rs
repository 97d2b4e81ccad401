//! safetensors helpers shared by Foresight's file formats (the dataset here, the model file and
//! the training checkpoint elsewhere).
//!
//! Every Foresight safetensors file keeps its metadata in **one** entry, [`META_KEY`], whose
//! value is a JSON object with at least `format` (e.g. `foresight-dataset`) and `version`.
//! One entry, because safetensors stores its metadata as a hash map whose iteration order
//! would otherwise make the bytes of equal files differ between runs; the JSON object is
//! written in the fixed order of the Rust types it comes from.
//!
//! [`read`] checks the 8-byte header length against the file size before it reads the whole
//! file, so a large file of another kind is refused without being loaded; [`open`] names what
//! a file is when it is not the kind expected ("a Foresight dataset", "not a safetensors
//! file", …).

use crate::error::RecordError;
use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;
use std::io::Read;
use std::path::Path;

/// The one metadata key of every Foresight safetensors file.
pub const META_KEY: &str = "foresight";

/// Largest JSON header accepted (bytes); Foresight's headers are a few kB.
const MAX_HEADER: u64 = 16 << 20;

/// One tensor to write: name, dtype, shape and little-endian bytes.
pub type Owned = (String, Dtype, Vec<usize>, Vec<u8>);

/// Little-endian bytes of f32 values.
pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of f64 values.
pub fn f64_bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// f32 values of little-endian bytes (a trailing partial value is ignored).
pub fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// f64 values of little-endian bytes (a trailing partial value is ignored).
pub fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8-byte chunk")))
        .collect()
}

/// u64 values of little-endian bytes (a trailing partial value is ignored).
pub fn u64s(b: &[u8]) -> Vec<u64> {
    b.chunks_exact(8)
        .map(|c| u64::from_le_bytes(c.try_into().expect("8-byte chunk")))
        .collect()
}

/// The safetensors bytes of `tensors` with `header` as the one metadata entry.
pub fn serialize(tensors: &[Owned], header: &serde_json::Value) -> Result<Vec<u8>, String> {
    let views = tensors
        .iter()
        .map(|(n, d, s, b)| TensorView::new(*d, s.clone(), b).map(|v| (n.as_str(), v)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let meta = std::collections::HashMap::from([(META_KEY.to_string(), header.to_string())]);
    safetensors::serialize(views, Some(meta)).map_err(|e| e.to_string())
}

/// Reads a file that should be safetensors: its header length is checked against the file
/// size first, so a large file of another kind is refused before it is read.
pub fn read(path: &Path, expected: &'static str) -> Result<Vec<u8>, RecordError> {
    let io = |action| {
        move |source| RecordError::Io {
            action,
            path: path.to_path_buf(),
            source,
        }
    };
    let mut f = std::fs::File::open(path).map_err(io("open"))?;
    let size = f.metadata().map_err(io("read"))?.len();
    let mut head = [0u8; 8];
    let wrong = |found: String| RecordError::WrongKind {
        path: path.to_path_buf(),
        found,
        expected,
    };
    if size < 8 {
        return Err(wrong(format!("a {size}-byte file, not a safetensors file")));
    }
    f.read_exact(&mut head).map_err(io("read"))?;
    let n = u64::from_le_bytes(head);
    if n > MAX_HEADER || n > size - 8 {
        return Err(wrong(format!(
            "not a safetensors file (it starts with {:?})",
            String::from_utf8_lossy(&head)
        )));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    bytes.extend_from_slice(&head);
    f.read_to_end(&mut bytes).map_err(io("read"))?;
    Ok(bytes)
}

/// The Foresight header object of `bytes`, read from the JSON header alone (so a truncated
/// or corrupted tensor section still shows what the file was meant to be).
fn raw_header(bytes: &[u8]) -> Option<serde_json::Value> {
    let n = usize::try_from(u64::from_le_bytes(bytes.get(..8)?.try_into().ok()?)).ok()?;
    let json: serde_json::Value =
        serde_json::from_slice(bytes.get(8..8usize.checked_add(n)?)?).ok()?;
    serde_json::from_str(json["__metadata__"][META_KEY].as_str()?).ok()
}

/// What `bytes` are, in words, for an error message.
pub fn describe(bytes: &[u8]) -> String {
    let Ok((_, meta)) = SafeTensors::read_metadata(bytes) else {
        let start = String::from_utf8_lossy(&bytes[..bytes.len().min(16)]).into_owned();
        return format!("not a safetensors file (it starts with {start:?})");
    };
    let Some(info) = meta.metadata() else {
        return "a safetensors file without Foresight metadata".into();
    };
    if let Some(v) = info
        .get(META_KEY)
        .and_then(|t| serde_json::from_str::<serde_json::Value>(t).ok())
    {
        let format = v["format"].as_str().unwrap_or("unknown").to_string();
        let kind = format
            .strip_prefix("foresight-")
            .unwrap_or(&format)
            .to_string();
        return format!("a Foresight {kind} file (version {})", v["version"]);
    }
    // Files written before the single metadata entry: `format` was its own key.
    if let Some(f) = info.get("format") {
        return format!("a Foresight file of the old format `{f}`");
    }
    "a safetensors file without Foresight metadata".into()
}

/// Parses `bytes` as a Foresight file of `format` (`path` names it in errors): the tensors and
/// the header object. A file of another kind is a [`RecordError::WrongKind`] naming what it is.
pub fn open<'a>(
    bytes: &'a [u8],
    path: &Path,
    format: &str,
    expected: &'static str,
) -> Result<(SafeTensors<'a>, serde_json::Value), RecordError> {
    let wrong = || RecordError::WrongKind {
        path: path.to_path_buf(),
        found: describe(bytes),
        expected,
    };
    let header = raw_header(bytes).ok_or_else(wrong)?;
    if header["format"].as_str() != Some(format) {
        return Err(wrong());
    }
    let st = SafeTensors::deserialize(bytes).map_err(|e| RecordError::Format {
        path: path.to_path_buf(),
        field: "tensors".into(),
        message: e.to_string(),
    })?;
    Ok((st, header))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_of_another_kind_are_named() {
        let d = tempfile::tempdir().unwrap();
        let csv = d.path().join("x.csv");
        std::fs::write(&csv, "t,a_pos,a_vel,a_acc\n0,0,0,0\n").unwrap();
        let err = read(&csv, "a model file").unwrap_err().to_string();
        assert!(err.contains("not a safetensors file"), "{err}");
        assert!(err.contains("expected a model file"), "{err}");
        let header = serde_json::json!({"format": "foresight-dataset", "version": 2});
        let bytes = serialize(&[], &header).unwrap();
        let err = open(&bytes, &csv, "foresight-model", "a model file")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("a Foresight dataset file (version 2)"),
            "{err}"
        );
        assert!(open(&bytes, &csv, "foresight-dataset", "a dataset").is_ok());
    }

    #[test]
    fn equal_contents_give_equal_bytes() {
        let t: Vec<Owned> = vec![
            ("b".into(), Dtype::F32, vec![2], f32_bytes(&[1.0, 2.0])),
            ("a".into(), Dtype::F64, vec![1], f64_bytes(&[3.0])),
        ];
        let h = serde_json::json!({"format": "f", "version": 1, "z": 1, "a": [1, 2]});
        assert_eq!(serialize(&t, &h).unwrap(), serialize(&t, &h).unwrap());
        assert_eq!(f64s(&f64_bytes(&[1.5, -2.0])), vec![1.5, -2.0]);
        assert_eq!(u64s(&7u64.to_le_bytes()), vec![7]);
    }
}
