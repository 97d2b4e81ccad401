//! The five architectures: names, tensor layouts (dynoNet/PyTorch names and shapes), parameter
//! counts and the paper's optimiser settings.
//!
//! With N joints and a lookahead of k future points the input window has 3N(k + 1) elements
//! ([`crate::window::width`]; 6N for the paper's k = 1) and the output 2N ([θ(t+1), θ̇(t+1)]);
//! the paper's numbers are for N = 7, k = 1. Tensor names follow PyTorch `nn.Sequential` numbering (a ReLU
//! sits at the odd indices), so `net.0`, `net.2`, `net.4` are the Linear layers of an MLP and a
//! DWH branch is `branchK.{G1, F.net.0, F.net.2, G2}` exactly as in dynoNet's reference model.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Arch {
    /// Inverse model, MLP 6N→64→32→2N (window width W = 6N at k = 1; W→64→32→2N in general).
    Fc,
    /// Inverse model, recurrent: (6N+h)→64→32→2N and (6N+h)→32→h, h = 2N, ReLU between
    /// layers, linear outputs (the new hidden state is the second MLP's output). With biases
    /// this has 8,476 parameters for N = 7; the paper's 7,772 follows from no combination of
    /// h, bias use and input width that fits its description, so the described structure wins.
    Rnn,
    /// Inverse model, dynoNet Wiener–Hammerstein with two branches.
    Dwh,
    /// Forward model (forward-inference network), MLP 6N→64→32→2N: command → achieved.
    Fin,
    /// Inverse model, DWH over concat(input, FIN(input)) with FIN frozen inside.
    FinDwh,
}

/// How a parameter is initialised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Init {
    /// dynoNet's LTI coefficients: uniform in (−0.01, 0.01).
    Lti,
    /// PyTorch's Linear default: uniform in ±1/√fan_in (weights and biases alike).
    Linear {
        /// Inputs of the layer.
        fan_in: usize,
    },
}

/// One tensor of a model: name, shape and initialisation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Spec {
    /// dynoNet/PyTorch-style name, e.g. `branch1.G1.b_coeff`.
    pub name: String,
    /// Shape (PyTorch convention: Linear weight (out, in), LTI (out, in, n)).
    pub shape: Vec<usize>,
    /// How it starts.
    pub init: Init,
}

/// Hidden widths of the FC/FIN/RNN layers (the DWH static block uses [`H2`]).
pub const H1: usize = 64;
/// Second hidden width, and the DWH static block's hidden width.
pub const H2: usize = 32;
/// LTI orders of both DWH blocks: n_b = 2, n_a = 2, n_k = 0.
pub const LTI_NB: usize = 2;
/// Denominator coefficients of both DWH blocks.
pub const LTI_NA: usize = 2;
/// Input delay of both DWH blocks.
pub const LTI_NK: usize = 0;

/// Tensor name prefix of the frozen FIN inside a FIN-DWH file.
pub const FIN_PREFIX: &str = "fin.";

/// The layer table of one architecture for N joints: the one place layer widths and counts
/// live. The candle graph (`learn`), the deployment forward ([`crate::Net`]) and the tensor
/// list ([`Arch::specs`]) are all built from it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One MLP, tensors `net.{0,2,4}`: widths input, hidden…, output.
    Mlp {
        /// Layer widths.
        net: Vec<usize>,
    },
    /// The RNN: `out.net` maps concat(input, h) to the output, `hidden.net` to the next h.
    Rnn {
        /// Widths of the output MLP.
        out: Vec<usize>,
        /// Widths of the hidden-state MLP.
        hidden: Vec<usize>,
    },
    /// Two Wiener–Hammerstein branches `branchK.{G1, F.net, G2}`, K = 1, 2.
    Dwh {
        /// Input channels of G1 (the window width W, or W + 2Ns with the FIN's s predictions
        /// appended: 6N and 8N at k = 1, s = 1).
        inputs: usize,
        /// Widths of the static block F (G1's outputs first, G2's inputs last).
        f: Vec<usize>,
    },
}

impl Layout {
    /// Each MLP's tensor prefix and widths, in file order.
    pub fn mlps(&self) -> Vec<(String, &[usize])> {
        match self {
            Layout::Mlp { net } => vec![("net".into(), net)],
            Layout::Rnn { out, hidden } => {
                vec![("out.net".into(), out), ("hidden.net".into(), hidden)]
            }
            Layout::Dwh { f, .. } => (1..=2)
                .map(|k| (format!("{}.F.net", branch(k)), f.as_slice()))
                .collect(),
        }
    }
}

/// Number of parameters in `specs` (the product of each shape, summed).
pub fn count(specs: &[Spec]) -> usize {
    specs
        .iter()
        .map(|s| s.shape.iter().product::<usize>())
        .sum()
}

/// Tensor prefix of DWH branch `k` (1 or 2).
pub fn branch(k: usize) -> String {
    format!("branch{k}")
}

fn mlp(prefix: &str, sizes: &[usize], out: &mut Vec<Spec>) {
    for (k, w) in sizes.windows(2).enumerate() {
        let init = Init::Linear { fan_in: w[0] };
        out.push(Spec {
            name: format!("{prefix}.{}.weight", 2 * k),
            shape: vec![w[1], w[0]],
            init,
        });
        out.push(Spec {
            name: format!("{prefix}.{}.bias", 2 * k),
            shape: vec![w[1]],
            init,
        });
    }
}

fn lti(prefix: &str, inp: usize, outp: usize, out: &mut Vec<Spec>) {
    for (c, n) in [("b_coeff", LTI_NB), ("a_coeff", LTI_NA)] {
        out.push(Spec {
            name: format!("{prefix}.{c}"),
            shape: vec![outp, inp, n],
            init: Init::Lti,
        });
    }
}

fn widths(w: &[usize]) -> String {
    w.iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join("->")
}

impl Arch {
    /// All five, in the paper's order.
    pub const ALL: [Arch; 5] = [Arch::Fc, Arch::Rnn, Arch::Dwh, Arch::Fin, Arch::FinDwh];

    /// Lower-case name used on the command line and in files (`fin_dwh` for FIN-DWH).
    pub fn name(self) -> &'static str {
        match self {
            Arch::Fc => "fc",
            Arch::Rnn => "rnn",
            Arch::Dwh => "dwh",
            Arch::Fin => "fin",
            Arch::FinDwh => "fin_dwh",
        }
    }

    /// The layer table for `n` joints and `lookahead` future points (input window
    /// [`crate::window::width`], output 2N), a FIN-DWH with the paper's one FIN prediction.
    pub fn layout(self, n: usize, lookahead: usize) -> Layout {
        self.layout_steps(n, lookahead, 1)
    }

    /// [`Arch::layout`] with a FIN-DWH's DWH reading `fin_steps` FIN predictions of 2N values
    /// each beside the window ([`crate::ModelFile::fin_steps`]); the other architectures have
    /// no FIN and ignore it.
    pub fn layout_steps(self, n: usize, lookahead: usize, fin_steps: usize) -> Layout {
        let (i, o) = (crate::window::width(n, lookahead), 2 * n);
        match self {
            Arch::Fc | Arch::Fin => Layout::Mlp {
                net: vec![i, H1, H2, o],
            },
            Arch::Rnn => Layout::Rnn {
                out: vec![i + o, H1, H2, o],
                hidden: vec![i + o, H2, o],
            },
            Arch::Dwh => Layout::Dwh {
                inputs: i,
                f: vec![2 * n, H2, n],
            },
            Arch::FinDwh => Layout::Dwh {
                inputs: i + o * fin_steps,
                f: vec![2 * n, H2, n],
            },
        }
    }

    /// One-line description of the structure for `n` joints and `lookahead` future points,
    /// from [`Arch::layout`].
    pub fn describe(self, n: usize, lookahead: usize) -> String {
        let role = if self.is_inverse() {
            "inverse model"
        } else {
            "forward model: command -> achieved"
        };
        let body = match self.layout(n, lookahead) {
            Layout::Mlp { net } => format!("MLP {}", widths(&net)),
            Layout::Rnn { out, hidden } => format!(
                "RNN h={}: {} and {}",
                hidden[hidden.len() - 1],
                widths(&out),
                widths(&hidden)
            ),
            Layout::Dwh { inputs, f } => format!(
                "2 branches of LTI({inputs}->{}) -> {} -> LTI({n}->{n}), n_b={LTI_NB} n_a={LTI_NA}",
                f[0],
                widths(&f)
            ),
        };
        let fin = if self == Arch::FinDwh {
            ", over concat(input, FIN(input)), FIN frozen"
        } else {
            ""
        };
        format!("{body}{fin} ({role})")
    }

    /// True for the models trained on whole sequences (state carried over time).
    pub fn is_sequence(self) -> bool {
        matches!(self, Arch::Rnn | Arch::Dwh | Arch::FinDwh)
    }

    /// True for the inverse models trained by hindsight relabelling (all but FIN): their
    /// outputs are commands. FIN is a forward model: its outputs are predicted arm states.
    pub fn is_inverse(self) -> bool {
        self != Arch::Fin
    }

    /// `inverse` or `forward`, as the model file records it.
    pub fn kind(self) -> &'static str {
        if self.is_inverse() {
            "inverse"
        } else {
            "forward"
        }
    }

    /// The trainable tensors for `n` joints and `lookahead` future points, in file order
    /// (FIN-DWH: without its FIN, with one FIN prediction).
    pub fn specs(self, n: usize, lookahead: usize) -> Vec<Spec> {
        self.specs_steps(n, lookahead, 1)
    }

    /// [`Arch::specs`] for a FIN-DWH reading `fin_steps` FIN predictions
    /// ([`Arch::layout_steps`]).
    pub fn specs_steps(self, n: usize, lookahead: usize, fin_steps: usize) -> Vec<Spec> {
        let mut s = Vec::new();
        match self.layout_steps(n, lookahead, fin_steps) {
            Layout::Mlp { net } => mlp("net", &net, &mut s),
            Layout::Rnn { out, hidden } => {
                mlp("out.net", &out, &mut s);
                mlp("hidden.net", &hidden, &mut s);
            }
            Layout::Dwh { inputs, f } => {
                for k in 1..=2 {
                    let b = branch(k);
                    lti(&format!("{b}.G1"), inputs, f[0], &mut s);
                    mlp(&format!("{b}.F.net"), &f, &mut s);
                    lti(&format!("{b}.G2"), f[f.len() - 1], n, &mut s);
                }
            }
        }
        s
    }

    /// Number of trainable parameters for `n` joints and `lookahead` future points (FIN-DWH:
    /// one FIN prediction, without its frozen FIN).
    pub fn params_for(self, n: usize, lookahead: usize) -> usize {
        count(&self.specs(n, lookahead))
    }

    /// The paper's learning rate.
    pub fn paper_lr(self) -> f64 {
        match self {
            Arch::Fc => 2e-4,
            Arch::Rnn => 1.5e-4,
            Arch::Dwh | Arch::Fin | Arch::FinDwh => 1e-4,
        }
    }

    /// The paper's minibatch size (points for FC/FIN, sequences for RNN/DWH/FIN-DWH).
    pub fn paper_batch(self) -> usize {
        match self {
            Arch::Fc => 24,
            Arch::Rnn => 48,
            Arch::Dwh | Arch::Fin | Arch::FinDwh => 32,
        }
    }
}

impl fmt::Display for Arch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Arch {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "fc" => Ok(Arch::Fc),
            "rnn" => Ok(Arch::Rnn),
            "dwh" => Ok(Arch::Dwh),
            "fin" => Ok(Arch::Fin),
            "fin_dwh" | "findwh" => Ok(Arch::FinDwh),
            _ => Err(format!(
                "unknown architecture `{s}` (expected fc, rnn, dwh, fin, fin-dwh)"
            )),
        }
    }
}
