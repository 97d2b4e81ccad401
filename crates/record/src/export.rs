//! CSV export of a dataset, for spreadsheets and plotting tools.

use crate::atomic::{write_atomic, write_atomic_with};
use crate::error::RecordError;
use crate::fsd::{channel, part, CHANNELS, PARTS};
use crate::recording::{Dataset, Recording};
use std::io::Write;
use std::path::Path;

impl Dataset {
    /// Exports to CSV in folder `dir`: `meta.json` (the metadata), `records.csv` (one row per
    /// recording: index, payload_kg, speed, extra_s, sample counts) and `samples.csv` (one row
    /// per achieved sample: record, sample, time (s), then for every joint the desired, command
    /// and achieved position, velocity and acceleration; desired and command cells are empty
    /// past their ends: the desired end, and the command's, later by a command tail).
    pub fn export_csv(&self, dir: &Path) -> Result<(), RecordError> {
        self.validate()?;
        let meta = serde_json::to_string_pretty(&self.meta).expect("plain data serialises");
        write_atomic(&dir.join("meta.json"), meta.as_bytes())?;
        write_atomic_with(&dir.join("records.csv"), |w| {
            writeln!(
                w,
                "record,payload_kg,speed,extra_s,desired_len,achieved_len"
            )?;
            for (i, r) in self.records.iter().enumerate() {
                let (d, a) = (r.desired.len(), r.achieved.len());
                writeln!(w, "{i},{},{},{},{d},{a}", r.payload_kg, r.speed, r.extra_s)?;
            }
            Ok(())
        })?;
        write_atomic_with(&dir.join("samples.csv"), |w| {
            write_samples(w, &self.meta.joints, self.meta.dt, &self.records)
        })
    }
}

/// Writes `records` as the sample table of [`Dataset::export_csv`]: a header `record,sample,
/// time` then `{desired,command,achieved}_{pos,vel,acc}_{joint}` for every joint, and one row
/// per achieved sample (time in s from the recording's start; desired and command cells are
/// empty past their ends: the desired end, and the command's, later by a command tail). `foresight simulate` writes its output in this layout too.
pub fn write_samples(
    w: &mut dyn Write,
    joints: &[String],
    dt: f64,
    records: &[Recording],
) -> std::io::Result<()> {
    write!(w, "record,sample,time")?;
    for j in joints {
        for p in PARTS {
            for c in CHANNELS {
                write!(w, ",{p}_{c}_{j}")?;
            }
        }
    }
    writeln!(w)?;
    for (i, r) in records.iter().enumerate() {
        for s in 0..r.achieved.len() {
            write!(w, "{i},{s},{}", s as f64 * dt)?;
            for j in 0..joints.len() {
                for p in PARTS {
                    let t = part(r, p);
                    for c in CHANNELS {
                        if s < t.len() {
                            write!(w, ",{}", channel(t, c)[(s, j)])?;
                        } else {
                            write!(w, ",")?;
                        }
                    }
                }
            }
            writeln!(w)?;
        }
    }
    Ok(())
}
