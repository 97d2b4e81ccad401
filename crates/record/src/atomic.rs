//! The one atomic writer: every file Foresight writes goes through it.
//!
//! The bytes go to a temporary file in the target's folder (so the rename cannot cross file
//! systems), which is flushed, fsynced and then renamed over the target: a reader sees the old
//! file or the new one, never a part. On every error path the temporary file is removed
//! (`tempfile` deletes it on drop), so a full disk or a failing writer leaves nothing behind.
//! A target that exists and is not a regular file (a FIFO, a device, a directory, a socket)
//! is refused: renaming over it would replace, say, `/dev/null` with a regular file.
//! Missing parent folders are created (the one rule for every command).

use crate::error::RecordError;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What kind of non-regular file `path` is, when it exists and is not a regular file.
fn non_regular(path: &Path) -> Option<&'static str> {
    let ft = std::fs::metadata(path).ok()?.file_type();
    if ft.is_file() {
        return None;
    }
    if ft.is_dir() {
        return Some("a directory");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if ft.is_fifo() {
            return Some("a FIFO");
        }
        if ft.is_char_device() || ft.is_block_device() {
            return Some("a device");
        }
        if ft.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// Checks, before any work is done, that `path` can be the target of [`write_atomic`]: it is
/// absent or a regular file. Commands call it up front, so a long run does not fail at its end.
pub fn check_target(path: &Path) -> Result<(), RecordError> {
    match non_regular(path) {
        Some(kind) => Err(RecordError::NotRegular {
            path: path.to_path_buf(),
            kind,
        }),
        None => Ok(()),
    }
}

/// Removes temporary files that an interrupted [`write_atomic`] of `path` left behind (a kill
/// between creating and renaming them); returns how many were removed. Long runs that rewrite
/// a file often (training checkpoints) call it when they start.
pub fn remove_stale_temporaries(path: &Path) -> usize {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return 0;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.", name.to_string_lossy());
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .filter_map(Result::ok)
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with(&prefix) && n.ends_with(".tmp") && e.path().is_file()
        })
        .filter(|e| std::fs::remove_file(e.path()).is_ok())
        .count()
}

/// Atomically writes `bytes` to `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Atomically writes to `path` whatever `fill` streams into the buffered writer it is given.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), RecordError> {
    check_target(path)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let io = |action: &'static str| {
        let path = path.to_path_buf();
        move |source| RecordError::Io {
            action,
            path,
            source,
        }
    };
    std::fs::create_dir_all(&dir).map_err(io("create the folder of"))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(&dir)
        .map_err(io("create a temporary file for"))?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w).map_err(io("write"))?;
        w.flush().map_err(io("write"))?;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::Permissions::from_mode(0o644);
        tmp.as_file()
            .set_permissions(mode)
            .map_err(io("set permissions of"))?;
    }
    tmp.as_file().sync_all().map_err(io("sync"))?;
    tmp.persist(path)
        .map_err(|e| io("rename into place")(e.error))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn writes_replaces_and_creates_parents() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a/b/f.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert!(leftovers(&d.path().join("a/b")).is_empty());
    }

    #[test]
    fn a_failing_writer_leaves_the_old_file_and_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("f.txt");
        write_atomic(&p, b"old").unwrap();
        let err = write_atomic_with(&p, |w| {
            w.write_all(b"partial")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(
            matches!(
                err,
                RecordError::Io {
                    action: "write",
                    ..
                }
            ),
            "{err}"
        );
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert!(leftovers(d.path()).is_empty(), "{:?}", leftovers(d.path()));
    }

    #[test]
    fn stale_temporaries_are_removed() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("m.ckpt");
        std::fs::write(d.path().join(".m.ckpt.a1b2.tmp"), b"x").unwrap();
        std::fs::write(d.path().join(".other.a1b2.tmp"), b"x").unwrap();
        assert_eq!(remove_stale_temporaries(&p), 1);
        assert_eq!(leftovers(d.path()), vec![".other.a1b2.tmp".to_string()]);
    }

    #[test]
    fn refuses_directories_and_fifos() {
        let d = tempfile::tempdir().unwrap();
        let err = write_atomic(d.path(), b"x").unwrap_err();
        assert!(
            matches!(
                err,
                RecordError::NotRegular {
                    kind: "a directory",
                    ..
                }
            ),
            "{err}"
        );
        #[cfg(unix)]
        {
            let fifo = d.path().join("pipe");
            let ok = std::process::Command::new("mkfifo")
                .arg(&fifo)
                .status()
                .map(|s| s.success())
                .unwrap_or(false);
            if ok {
                let err = write_atomic(&fifo, b"x").unwrap_err();
                assert!(matches!(
                    err,
                    RecordError::NotRegular { kind: "a FIFO", .. }
                ));
                use std::os::unix::fs::FileTypeExt;
                assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
            }
            let err = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
            assert!(matches!(
                err,
                RecordError::NotRegular {
                    kind: "a device",
                    ..
                }
            ));
        }
        assert!(leftovers(d.path()).is_empty());
    }
}
