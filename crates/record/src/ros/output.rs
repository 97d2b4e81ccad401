//! The one way the ROS writers put a file on disk: through [`crate::write_atomic_with`], so a
//! failing encoder or a full disk leaves the old file (or nothing), never half a bag.

use std::io::Write;
use std::path::Path;

use super::error::RosError;

/// Atomically write `path` with whatever `fill` streams into the writer it is given. A
/// [`RosError`] raised inside `fill` (a message that does not encode) is returned as itself,
/// after the temporary file has been removed.
pub(crate) fn write_file(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), RosError>,
) -> Result<(), RosError> {
    let mut failed = None;
    let written = crate::write_atomic_with(path, |w| {
        fill(w).map_err(|e| {
            let io = std::io::Error::other(e.to_string());
            failed = Some(e);
            io
        })
    });
    match (failed, written) {
        (Some(e), _) => Err(e),
        (None, Err(e)) => Err(e.into()),
        (None, Ok(())) => Ok(()),
    }
}
