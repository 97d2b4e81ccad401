//! `foresight`: the command-line front end. One module per subcommand in `cmd/`; each returns
//! its own typed error, printed here with its causes and a non-zero exit status.

mod cmd;
mod progress;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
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
    /// Show a robot model (chain, limits, kinematics, dynamics); `robot ik`: inverse kinematics.
    Robot(cmd::robot::Args),
    /// Run the functional training motions through the simulated arm into a dataset file.
    Collect(cmd::collect::Args),
    /// Export a dataset file to CSV.
    Export(cmd::export::Args),
    /// Turn a real arm's log (ROS 1 bag, ROS 2 MCAP or rosbag2 folder, CSV) into a dataset file.
    Import(cmd::import::Args),
    /// Run the paper's protocol on the simulated baseline and compare with the real robot.
    Calibrate(cmd::calibrate::Args),
    /// Train a model (fc, rnn, dwh, fin, fin-dwh) on a dataset file.
    Train(cmd::train::Args),
    /// Turn a desired trajectory CSV into feed-forward commands with a trained model.
    Feedforward(cmd::feedforward::Args),
    /// Tune a model's correction lead and goal blend on a simulated arm with training motions,
    /// or set a given lead.
    Tune(cmd::tune::Args),
    /// List the model architectures with their parameter counts.
    Models(cmd::models::Args),
    /// Run a desired trajectory (or learned commands) on a simulated arm and print its metrics.
    Simulate(cmd::simulate::Args),
    /// Write the paper's training motions for an arm as trajectory CSV files to run on it.
    Plan(cmd::plan::Args),
}

/// The command line, with every option value allowed to be a negative number: `--payload -3`
/// reaches the command (whose range check then names the value) instead of being taken for a
/// flag, so `--payload=-3` is not needed.
fn command() -> clap::Command {
    Cli::command().mut_subcommands(|sub| {
        sub.mut_args(|a| {
            if a.get_action().takes_values() {
                a.allow_negative_numbers(true)
            } else {
                a
            }
        })
    })
}

fn main() -> ExitCode {
    let mut cli_command = command();
    let matches = cli_command.get_matches_mut();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.format(&mut cli_command).exit());
    let result: Result<(), Box<dyn std::error::Error>> = match cli.command {
        Command::Reproduce(args) => cmd::reproduce::run(&args).map_err(Into::into),
        Command::Robot(args) => cmd::robot::run(&args).map_err(Into::into),
        Command::Collect(args) => cmd::collect::run(&args).map_err(Into::into),
        Command::Export(args) => cmd::export::run(&args).map_err(Into::into),
        Command::Import(args) => cmd::import::run(&args).map_err(Into::into),
        Command::Calibrate(args) => cmd::calibrate::run(&args).map_err(Into::into),
        Command::Train(args) => cmd::train::run(&args).map_err(Into::into),
        Command::Feedforward(args) => cmd::feedforward::run(&args).map_err(Into::into),
        Command::Tune(args) => cmd::tune::run(&args).map_err(Into::into),
        Command::Models(args) => cmd::models::run(&args).map_err(Into::into),
        Command::Simulate(args) => cmd::simulate::run(&args).map_err(Into::into),
        Command::Plan(args) => cmd::plan::run(&args).map_err(Into::into),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_numbers_are_values_not_flags() {
        command().debug_assert();
        let m = command()
            .try_get_matches_from([
                "foresight",
                "collect",
                "--payload",
                "-3",
                "--minutes",
                "-0.5",
            ])
            .expect("negative values parse");
        let (_, sub) = m.subcommand().unwrap();
        assert_eq!(sub.get_one::<f64>("payload"), Some(&-3.0));
        assert_eq!(sub.get_one::<f64>("minutes"), Some(&-0.5));
        // A real unknown flag is still an error.
        assert!(command()
            .try_get_matches_from(["foresight", "collect", "--payload", "-x"])
            .is_err());
    }
}
