//! `foresight export`: a dataset file to CSV (`meta.json`, `records.csv`, `samples.csv`).

use record::{Dataset, RecordError};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Dataset file (`.fsd`).
    dataset: PathBuf,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> Result<(), RecordError> {
    let dataset = Dataset::load(&args.dataset)?;
    dataset.export_csv(&args.out)?;
    println!(
        "exported {} recordings of {} to {}",
        dataset.records.len(),
        args.dataset.display(),
        args.out.display()
    );
    Ok(())
}
