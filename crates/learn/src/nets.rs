//! The five models as candle graphs (training and reference forward).
//!
//! Networks work in standardised units: the caller standardises inputs and de-standardises
//! outputs with the model's `deploy::Norm`. MLPs take (points, 6N) or (batch, time, 6N);
//! sequence models take (batch, time, 6N) and start every sequence from rest (zero LTI state,
//! zero RNN hidden state). FIN inside FIN-DWH receives the FIN-DWH-standardised input mapped
//! into FIN's own standardisation by a fixed per-channel affine map, and its standardised
//! output is appended to the input (56 channels for N = 7).

use crate::error::LearnError;
use crate::lti::LtiOp;
use candle_core::{DType, Device, Result as CResult, Tensor, Var, D};
use deploy::arch::{branch, FIN_PREFIX, LTI_NA, LTI_NB, LTI_NK};
use deploy::{Arch, Layout, ModelFile, Param, Params};

struct Linear {
    w: Tensor,
    b: Tensor,
}

impl Linear {
    fn forward(&self, x: &Tensor) -> CResult<Tensor> {
        if x.rank() == 2 {
            return x.matmul(&self.w.t()?)?.broadcast_add(&self.b);
        }
        let dims = x.dims().to_vec();
        let rows: usize = dims[..dims.len() - 1].iter().product();
        let y = self.forward(&x.reshape((rows, dims[dims.len() - 1]))?)?;
        let mut out = dims;
        *out.last_mut().expect("rank >= 1") = self.b.dim(0)?;
        y.reshape(out)
    }
}

/// Linear layers with ReLU between them (none after the last).
struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    fn forward(&self, x: &Tensor) -> CResult<Tensor> {
        let mut h = x.clone();
        for (k, l) in self.layers.iter().enumerate() {
            h = l.forward(&h)?;
            if k + 1 < self.layers.len() {
                h = h.relu()?;
            }
        }
        Ok(h)
    }
}

struct Lti {
    b: Tensor,
    a: Tensor,
}

impl Lti {
    fn forward(&self, u: &Tensor) -> CResult<Tensor> {
        LtiOp {
            nb: LTI_NB,
            na: LTI_NA,
            nk: LTI_NK,
        }
        .apply(u, &self.b, &self.a)
    }
}

/// One Wiener–Hammerstein branch: G2(F(G1(u))).
struct Branch {
    g1: Lti,
    f: Mlp,
    g2: Lti,
}

struct Dwh {
    branches: [Branch; 2],
}

impl Dwh {
    fn forward(&self, u: &Tensor) -> CResult<Tensor> {
        let ys = self
            .branches
            .iter()
            .map(|b| b.g2.forward(&b.f.forward(&b.g1.forward(u)?)?))
            .collect::<CResult<Vec<_>>>()?;
        Tensor::cat(&ys, D::Minus1)
    }
}

struct Rnn {
    out: Mlp,
    hidden: Mlp,
    h: usize,
}

impl Rnn {
    fn forward(&self, x: &Tensor) -> CResult<Tensor> {
        let (b, t, _) = x.dims3()?;
        let mut h = Tensor::zeros((b, self.h), x.dtype(), x.device())?;
        let mut ys = Vec::with_capacity(t);
        for k in 0..t {
            let z = Tensor::cat(&[&x.narrow(1, k, 1)?.squeeze(1)?, &h], 1)?;
            ys.push(self.out.forward(&z)?);
            h = self.hidden.forward(&z)?;
        }
        Tensor::stack(&ys, 1)
    }
}

enum Body {
    Mlp(Mlp),
    Rnn(Rnn),
    Dwh(Dwh),
    FinDwh {
        fin: Mlp,
        /// One per FIN run (`ModelFile::fin_runs`): the first value of x it reads and the map
        /// x·scale + shift of the FIN's window width from there into FIN's standardised input.
        runs: Vec<(usize, Tensor, Tensor)>,
        dwh: Dwh,
    },
}

/// A model as a candle graph (training and reference forward), with its trainable variables.
pub struct Graph {
    arch: Arch,
    body: Body,
    vars: Vec<(String, Var)>,
}

/// Builds layers from named tensors, recording the trainable ones as variables.
struct Builder<'a> {
    params: &'a Params,
    prefix: &'a str,
    dtype: DType,
    trainable: bool,
    vars: &'a mut Vec<(String, Var)>,
}

impl Builder<'_> {
    fn tensor(&mut self, name: &str) -> Result<Tensor, LearnError> {
        let p = self.params.find(name)?;
        let t =
            Tensor::from_slice(&p.data, p.shape.as_slice(), &Device::Cpu)?.to_dtype(self.dtype)?;
        if !self.trainable {
            return Ok(t);
        }
        let v = Var::from_tensor(&t)?;
        let t = v.as_tensor().clone();
        self.vars.push((format!("{}{name}", self.prefix), v));
        Ok(t)
    }

    /// An MLP with the widths `widths` (one Linear per consecutive pair).
    fn mlp(&mut self, prefix: &str, widths: &[usize]) -> Result<Mlp, LearnError> {
        let layers = (0..widths.len() - 1)
            .map(|k| {
                Ok(Linear {
                    w: self.tensor(&format!("{prefix}.{}.weight", 2 * k))?,
                    b: self.tensor(&format!("{prefix}.{}.bias", 2 * k))?,
                })
            })
            .collect::<Result<_, LearnError>>()?;
        Ok(Mlp { layers })
    }

    fn lti(&mut self, prefix: &str) -> Result<Lti, LearnError> {
        Ok(Lti {
            b: self.tensor(&format!("{prefix}.b_coeff"))?,
            a: self.tensor(&format!("{prefix}.a_coeff"))?,
        })
    }

    fn dwh(&mut self, f: &[usize]) -> Result<Dwh, LearnError> {
        let mut branch = |k: usize| -> Result<Branch, LearnError> {
            let b = branch(k);
            Ok(Branch {
                g1: self.lti(&format!("{b}.G1"))?,
                f: self.mlp(&format!("{b}.F.net"), f)?,
                g2: self.lti(&format!("{b}.G2"))?,
            })
        };
        Ok(Dwh {
            branches: [branch(1)?, branch(2)?],
        })
    }
}

impl Graph {
    /// The graph of `model` in `dtype`. Its own tensors become trainable variables; the FIN
    /// inside a FIN-DWH does too only when `train_fin` (the unfrozen ablation).
    pub fn new(model: &ModelFile, dtype: DType, train_fin: bool) -> Result<Graph, LearnError> {
        model.params.check(&model.specs())?;
        let mut vars = Vec::new();
        let mut b = Builder {
            params: &model.params,
            prefix: "",
            dtype,
            trainable: true,
            vars: &mut vars,
        };
        let body = match (model.arch, model.layout()) {
            (_, Layout::Mlp { net }) => Body::Mlp(b.mlp("net", &net)?),
            (_, Layout::Rnn { out, hidden }) => Body::Rnn(Rnn {
                out: b.mlp("out.net", &out)?,
                hidden: b.mlp("hidden.net", &hidden)?,
                h: hidden[hidden.len() - 1],
            }),
            (Arch::FinDwh, Layout::Dwh { f, .. }) => {
                let dwh = b.dwh(&f)?;
                let fin = model
                    .fin
                    .as_deref()
                    .ok_or_else(|| deploy::DeployError::Param {
                        name: FIN_PREFIX.into(),
                        what: "a FIN-DWH model needs its FIN".into(),
                    })?;
                let fin_layout = fin.layout();
                let mut fb = Builder {
                    params: &fin.params,
                    prefix: FIN_PREFIX,
                    dtype,
                    trainable: train_fin,
                    vars: &mut vars,
                };
                let (prefix, widths) = fin_layout.mlps().swap_remove(0);
                let fin_mlp = fb.mlp(&prefix, widths)?;
                let tensor = |v: Vec<f64>| -> CResult<Tensor> {
                    let len = v.len();
                    Tensor::from_vec(v, len, &Device::Cpu)?.to_dtype(dtype)
                };
                let runs = model
                    .fin_runs()
                    .into_iter()
                    .map(|(from, a, b)| Ok((from, tensor(a)?, tensor(b)?)))
                    .collect::<CResult<_>>()?;
                Body::FinDwh {
                    fin: fin_mlp,
                    runs,
                    dwh,
                }
            }
            (_, Layout::Dwh { f, .. }) => Body::Dwh(b.dwh(&f)?),
        };
        Ok(Graph {
            arch: model.arch,
            body,
            vars,
        })
    }

    /// Standardised output for a standardised input.
    pub fn forward(&self, x: &Tensor) -> CResult<Tensor> {
        match &self.body {
            Body::Mlp(m) => m.forward(x),
            Body::Rnn(r) => r.forward(x),
            Body::Dwh(d) => d.forward(x),
            Body::FinDwh { dwh, .. } => dwh.forward(&self.augment(x)?),
        }
    }

    /// FIN-DWH: concat(x, FIN(x₀), …, FIN(x_{s−1})), the DWH's input, run j of the FIN
    /// reading its own window from point j of x (`deploy::ModelFile` documents the wiring).
    /// Other models: `x` unchanged.
    pub fn augment(&self, x: &Tensor) -> CResult<Tensor> {
        match &self.body {
            Body::FinDwh { fin, runs, .. } => {
                let mut parts = vec![x.clone()];
                for (from, scale, shift) in runs {
                    let xf = x
                        .narrow(D::Minus1, *from, scale.dim(0)?)?
                        .broadcast_mul(scale)?
                        .broadcast_add(shift)?;
                    parts.push(fin.forward(&xf)?);
                }
                Tensor::cat(&parts, D::Minus1)
            }
            _ => Ok(x.clone()),
        }
    }

    /// FIN-DWH: the DWH part alone, on an input already augmented by [`Graph::augment`].
    pub fn forward_augmented(&self, xa: &Tensor) -> CResult<Tensor> {
        match &self.body {
            Body::FinDwh { dwh, .. } => dwh.forward(xa),
            _ => self.forward(xa),
        }
    }

    /// The architecture.
    pub fn arch(&self) -> Arch {
        self.arch
    }

    /// Trainable variables with their file names (a trained FIN's carry the `fin.` prefix).
    pub fn vars(&self) -> &[(String, Var)] {
        &self.vars
    }

    /// Current values of the trainable variables as f32 parameters.
    pub fn export(&self) -> Result<Vec<Param>, LearnError> {
        self.vars
            .iter()
            .map(|(name, v)| {
                Ok(Param {
                    name: name.clone(),
                    shape: v.dims().to_vec(),
                    data: v.flatten_all()?.to_dtype(DType::F32)?.to_vec1::<f32>()?,
                })
            })
            .collect()
    }
}
