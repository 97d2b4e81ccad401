//! `foresight`: the command-line front end. One module per subcommand in `cmd/`; each returns
//! its own typed error, printed here with its causes and a non-zero exit status.

mod cmd;
mod progress;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "foresight",
    version,
    about = "Learned feed-forward for flexible-joint arms"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the whole paper on the built-in simulated Baxter: calibrate, collect, train, evaluate, report.
    Reproduce(cmd::reproduce::Args),
    /// Show a robot model: chain, limits, forward kinematics, gravity, mass matrix, dynamics.
    Robot(cmd::robot::Args),
    /// Run the functional training motions through the simulated arm into a dataset file.
    Collect(cmd::collect::Args),
    /// Export a dataset file to CSV.
    Export(cmd::export::Args),
    /// Run the paper's protocol on the simulated baseline and compare with the real robot.
    Calibrate(cmd::calibrate::Args),
    /// Train a model (fc, rnn, dwh, fin, fin-dwh) on a dataset file.
    Train(cmd::train::Args),
    /// Turn a desired trajectory CSV into feed-forward commands with a trained model.
    Feedforward(cmd::feedforward::Args),
    /// List the model architectures with their parameter counts.
    Models(cmd::models::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), Box<dyn std::error::Error>> = match cli.command {
        Command::Reproduce(args) => cmd::reproduce::run(&args).map_err(Into::into),
        Command::Robot(args) => cmd::robot::run(&args).map_err(Into::into),
        Command::Collect(args) => cmd::collect::run(&args).map_err(Into::into),
        Command::Export(args) => cmd::export::run(&args).map_err(Into::into),
        Command::Calibrate(args) => cmd::calibrate::run(&args).map_err(Into::into),
        Command::Train(args) => cmd::train::run(&args).map_err(Into::into),
        Command::Feedforward(args) => cmd::feedforward::run(&args).map_err(Into::into),
        Command::Models(args) => cmd::models::run(&args).map_err(Into::into),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let mut said = e.to_string();
            eprintln!("error: {said}");
            let mut source = e.source();
            while let Some(cause) = source {
                // Many messages already end with their cause's text; say each thing once.
                let text = cause.to_string();
                if !said.contains(&text) {
                    eprintln!("  caused by: {text}");
                    said.push_str(&text);
                }
                source = cause.source();
            }
            ExitCode::FAILURE
        }
    }
}
