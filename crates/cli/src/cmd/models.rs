//! `foresight models`: the five architectures with their parameter counts and the paper's
//! optimiser settings; `--json` prints `{NAME: {"params": N, ...}}`.

use deploy::Arch;
use serde_json::{json, Map, Value};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), std::convert::Infallible> {
    if args.json {
        let mut all = Map::new();
        for a in Arch::ALL {
            let mut v = json!({
                "params": a.params_for(7, 1),
                "structure": a.describe(7, 1),
                "lr": a.paper_lr(),
                "batch": a.paper_batch(),
                "sequence": a.is_sequence(),
            });
            if a == Arch::FinDwh {
                v["fin_params"] = Value::from(Arch::Fin.params_for(7, 1));
            }
            all.insert(a.name().to_string(), v);
        }
        println!("{}", Value::Object(all));
        return Ok(());
    }
    println!(
        "{:<8} {:>7}  {:>7} {:>5}  structure",
        "model", "params", "lr", "batch"
    );
    for a in Arch::ALL {
        println!(
            "{:<8} {:>7}  {:>7.1e} {:>5}  {}",
            a.name(),
            a.params_for(7, 1),
            a.paper_lr(),
            a.paper_batch(),
            a.describe(7, 1)
        );
    }
    println!(
        "fin_dwh counts its DWH only; its frozen FIN adds {}.",
        Arch::Fin.params_for(7, 1)
    );
    println!(
        "rnn: the paper reports 7,772; its described structure (h = 14, with biases) has 8,476."
    );
    Ok(())
}
