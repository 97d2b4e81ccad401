//! Deployment: the models' forward pass in plain Rust, without candle or autodiff.
//!
//! [`Net`] is immutable and built once from a [`ModelFile`]; [`Workspace`] holds every buffer and
//! every filter/hidden state, so [`Net::step`] and [`Net::run`] never allocate. Weights are the
//! file's f32 values; the arithmetic is f32 (as in training); standardisation and the physical
//! in/outputs are f64 (rad, rad/s, rad/s²).
//!
//! Streaming: [`Net::reset`] puts a workspace at rest (zero LTI state and RNN hidden state, as
//! at the start of every training sequence), then each [`Net::step`] consumes the window
//! `[θ(t), θ̇(t), θ̈(t), θ(t+1), θ̇(t+1), θ̈(t+1)]` and returns `[θ(t+1), θ̇(t+1)]`, so a
//! control loop can feed one window per tick. [`Net::run`] is reset + one step per window.

use crate::arch::{branch, Arch, Layout, LTI_NA, LTI_NB, LTI_NK};
use crate::error::DeployError;
use crate::model_file::ModelFile;
use crate::norm::Norm;
use crate::params::Params;
use crate::window::NEXT;

/// Outputs computed together in registers.
const LANES: usize = 16;

/// A Linear layer with its weight stored transposed (in × out), the out dimension padded with
/// zeros to a multiple of [`LANES`], so each block of outputs accumulates in registers.
#[derive(Clone, Debug)]
struct Dense {
    /// Weights, `ni` rows of `np` (padded outputs).
    wt: Vec<f32>,
    /// Bias, `np` (padded).
    b: Vec<f32>,
    ni: usize,
    no: usize,
}

impl Dense {
    fn new(p: &Params, prefix: &str, ni: usize, no: usize) -> Result<Dense, DeployError> {
        let w = p.get(&format!("{prefix}.weight"), &[no, ni])?;
        let b = p.get(&format!("{prefix}.bias"), &[no])?;
        let np = no.div_ceil(LANES) * LANES;
        let mut wt = vec![0f32; ni * np];
        for o in 0..no {
            for i in 0..ni {
                wt[i * np + o] = w.data[o * ni + i];
            }
        }
        let mut bp = vec![0f32; np];
        bp[..no].copy_from_slice(&b.data);
        Ok(Dense { wt, b: bp, ni, no })
    }

    #[inline(always)]
    fn apply(&self, x: &[f32], y: &mut [f32]) {
        let np = self.b.len();
        let x = &x[..self.ni];
        for o0 in (0..np).step_by(LANES) {
            let mut acc = [0f32; LANES];
            acc.copy_from_slice(&self.b[o0..o0 + LANES]);
            for (row, &xi) in self.wt.chunks_exact(np).zip(x) {
                let w = &row[o0..o0 + LANES];
                for k in 0..LANES {
                    acc[k] += w[k] * xi;
                }
            }
            y[o0..o0 + LANES].copy_from_slice(&acc);
        }
    }
}

/// Linear layers with ReLU between them.
#[derive(Clone, Debug)]
struct Mlp {
    layers: Vec<Dense>,
}

impl Mlp {
    fn new(p: &Params, prefix: &str, sizes: &[usize]) -> Result<Mlp, DeployError> {
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(k, w)| Dense::new(p, &format!("{prefix}.{}", 2 * k), w[0], w[1]))
            .collect::<Result<_, _>>()?;
        Ok(Mlp { layers })
    }

    fn workspace(&self) -> Vec<Vec<f32>> {
        self.layers.iter().map(|l| vec![0f32; l.b.len()]).collect()
    }

    /// Output of the last layer, left in the last buffer of `bufs` (each padded to [`LANES`]).
    #[inline(always)]
    fn apply<'w>(&self, x: &[f32], bufs: &'w mut [Vec<f32>]) -> &'w [f32] {
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            let (done, rest) = bufs.split_at_mut(k);
            let input = if k == 0 { x } else { &done[k - 1] };
            l.apply(input, &mut rest[0]);
            if k < last {
                rest[0].iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
        &bufs[last][..self.layers[last].no]
    }
}

/// One LTI block (n_b = n_a = 2, n_k = 0). Each coefficient is stored input-major,
/// `ni` rows of `np` outputs padded with zeros to a multiple of [`LANES`], so a block of outputs
/// is filtered and summed over the inputs in registers.
#[derive(Clone, Debug)]
struct Lti {
    ni: usize,
    no: usize,
    /// b_0, b_1, a_1, a_2, each (ni × np).
    c: [Vec<f32>; 4],
}

/// Filter state of one LTI block.
#[derive(Clone, Debug)]
struct LtiState {
    /// u(t − 1), one per input.
    u1: Vec<f32>,
    /// y_oi at two past steps, (ni × np) each; `flip` says which holds t − 1.
    y1: Vec<f32>,
    y2: Vec<f32>,
    /// True when `y2` holds y_oi(t − 1).
    flip: bool,
    /// y_o(t), padded to a multiple of [`LANES`].
    out: Vec<f32>,
}

// The fused step below is written for the paper's block orders.
const _: () = assert!(LTI_NB == 2 && LTI_NA == 2 && LTI_NK == 0);

impl Lti {
    fn padded(&self) -> usize {
        self.no.div_ceil(LANES) * LANES
    }

    fn new(p: &Params, prefix: &str, ni: usize, no: usize) -> Result<Lti, DeployError> {
        let np = no.div_ceil(LANES) * LANES;
        let b = p.get(&format!("{prefix}.b_coeff"), &[no, ni, LTI_NB])?;
        let a = p.get(&format!("{prefix}.a_coeff"), &[no, ni, LTI_NA])?;
        let take = |src: &[f32], n: usize, j: usize| -> Vec<f32> {
            let mut t = vec![0f32; ni * np];
            for o in 0..no {
                for i in 0..ni {
                    t[i * np + o] = src[(o * ni + i) * n + j];
                }
            }
            t
        };
        Ok(Lti {
            ni,
            no,
            c: [
                take(&b.data, LTI_NB, 0),
                take(&b.data, LTI_NB, 1),
                take(&a.data, LTI_NA, 0),
                take(&a.data, LTI_NA, 1),
            ],
        })
    }

    fn state(&self) -> LtiState {
        let n = self.ni * self.padded();
        LtiState {
            u1: vec![0f32; self.ni],
            y1: vec![0f32; n],
            y2: vec![0f32; n],
            flip: false,
            out: vec![0f32; self.padded()],
        }
    }

    /// y_oi(t) = b0 u_i(t) + b1 u_i(t−1) − a1 y_oi(t−1) − a2 y_oi(t−2); y_o(t) = Σ_i y_oi(t).
    #[inline(always)]
    fn step<'s>(&self, u: &[f32], s: &'s mut LtiState) -> &'s [f32] {
        let (ni, np) = (self.ni, self.padded());
        let [b0, b1, a1, a2] = &self.c;
        // y_oi(t − 1) is in `prev`; y_oi(t) overwrites y_oi(t − 2) in `older`, then they swap.
        let (prev, older) = if s.flip {
            (&s.y2, &mut s.y1)
        } else {
            (&s.y1, &mut s.y2)
        };
        for o0 in (0..np).step_by(LANES) {
            let mut acc = [0f32; LANES];
            for (i, (&ui, &u1i)) in u[..ni].iter().zip(&s.u1).enumerate() {
                let r = i * np + o0..i * np + o0 + LANES;
                let lane = |v: &[f32]| -> [f32; LANES] { v[r.clone()].try_into().expect("LANES") };
                let (b0, b1, a1, a2, y1) = (lane(b0), lane(b1), lane(a1), lane(a2), lane(prev));
                let y2: &mut [f32; LANES] = (&mut older[r.clone()]).try_into().expect("LANES");
                for k in 0..LANES {
                    let v = b0[k] * ui + b1[k] * u1i - a1[k] * y1[k] - a2[k] * y2[k];
                    y2[k] = v;
                    acc[k] += v;
                }
            }
            s.out[o0..o0 + LANES].copy_from_slice(&acc);
        }
        s.flip = !s.flip;
        s.u1.copy_from_slice(&u[..ni]);
        &s.out[..self.no]
    }
}

#[derive(Clone, Debug)]
struct Branch {
    g1: Lti,
    f: Mlp,
    g2: Lti,
}

#[derive(Clone, Debug)]
enum Body {
    Mlp(Mlp),
    Rnn {
        out: Mlp,
        hidden: Mlp,
    },
    Dwh {
        /// FIN-DWH only: the FIN and the map from this model's standardised input to FIN's.
        fin: Option<(Mlp, Vec<f32>, Vec<f32>)>,
        branches: Box<[Branch; 2]>,
    },
}

/// A model ready for inference.
#[derive(Clone, Debug)]
pub struct Net {
    arch: Arch,
    n: usize,
    dt: f64,
    joints: Vec<String>,
    norm: Norm,
    body: Body,
    simd: Simd,
}

#[derive(Clone, Debug)]
struct BranchWs {
    g1: LtiState,
    f: Vec<Vec<f32>>,
    g2: LtiState,
}

/// Buffers and state for one stream of inference through a [`Net`].
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Standardised input (and, for FIN-DWH / RNN, the appended FIN output / hidden state).
    x: Vec<f32>,
    /// FIN-DWH: the input mapped into FIN's standardisation.
    xf: Vec<f32>,
    /// Standardised output.
    y: Vec<f32>,
    mlp: Vec<Vec<f32>>,
    hidden: Vec<Vec<f32>>,
    branches: Vec<BranchWs>,
}

fn dwh(p: &Params, inputs: usize, f: &[usize], n: usize) -> Result<[Branch; 2], DeployError> {
    let branch = |k: usize| -> Result<Branch, DeployError> {
        let b = branch(k);
        Ok(Branch {
            g1: Lti::new(p, &format!("{b}.G1"), inputs, f[0])?,
            f: Mlp::new(p, &format!("{b}.F.net"), f)?,
            g2: Lti::new(p, &format!("{b}.G2"), f[f.len() - 1], n)?,
        })
    };
    Ok([branch(1)?, branch(2)?])
}

/// The widest vector unit this CPU has, detected once when a [`Net`] is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Simd {
    #[cfg(target_arch = "x86_64")]
    Avx512,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    Portable,
}

impl Simd {
    fn detect() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Simd::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::Portable
    }
}

impl Net {
    /// Builds the inference network from a model file (checked first, without copying it).
    pub fn new(m: &ModelFile) -> Result<Net, DeployError> {
        m.check()?;
        let n = m.joints.len();
        let mlp = |p: &Params, l: &Layout| -> Result<Vec<Mlp>, DeployError> {
            l.mlps()
                .into_iter()
                .map(|(prefix, w)| Mlp::new(p, &prefix, w))
                .collect()
        };
        let layout = m.arch.layout(n);
        let body = match &layout {
            Layout::Mlp { .. } => Body::Mlp(mlp(&m.params, &layout)?.remove(0)),
            Layout::Rnn { .. } => {
                let mut v = mlp(&m.params, &layout)?;
                let hidden = v.remove(1);
                Body::Rnn {
                    out: v.remove(0),
                    hidden,
                }
            }
            Layout::Dwh { inputs, f } => {
                let fin = match m.fin.as_deref() {
                    Some(fm) => {
                        let (scale, shift) = m.norm.input_map_into(&fm.norm);
                        let fl = fm.arch.layout(n);
                        Some((
                            mlp(&fm.params, &fl)?.remove(0),
                            scale.iter().map(|&v| v as f32).collect(),
                            shift.iter().map(|&v| v as f32).collect(),
                        ))
                    }
                    None => None,
                };
                Body::Dwh {
                    fin,
                    branches: Box::new(dwh(&m.params, *inputs, f, n)?),
                }
            }
        };
        Ok(Net {
            arch: m.arch,
            n,
            dt: m.dt,
            joints: m.joints.clone(),
            norm: m.norm.clone(),
            body,
            simd: Simd::detect(),
        })
    }

    /// The architecture.
    pub fn arch(&self) -> Arch {
        self.arch
    }

    /// Joint names, in column order.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// Sample period the model was trained at (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// A workspace at rest for this network.
    pub fn workspace(&self) -> Workspace {
        let (i, o) = (6 * self.n, 2 * self.n);
        let mut ws = Workspace {
            x: vec![0f32; i + o],
            xf: vec![0f32; i],
            y: vec![0f32; o],
            mlp: Vec::new(),
            hidden: Vec::new(),
            branches: Vec::new(),
        };
        match &self.body {
            Body::Mlp(m) => ws.mlp = m.workspace(),
            Body::Rnn { out, hidden } => {
                ws.mlp = out.workspace();
                ws.hidden = hidden.workspace();
            }
            Body::Dwh { fin, branches } => {
                if let Some((f, _, _)) = fin {
                    ws.mlp = f.workspace();
                }
                ws.branches = branches
                    .iter()
                    .map(|b| BranchWs {
                        g1: b.g1.state(),
                        f: b.f.workspace(),
                        g2: b.g2.state(),
                    })
                    .collect();
            }
        }
        ws
    }

    /// Puts `ws` at rest: zero filter states and hidden state.
    pub fn reset(&self, ws: &mut Workspace) {
        ws.x.fill(0.0);
        for b in &mut ws.branches {
            for s in [&mut b.g1, &mut b.g2] {
                s.u1.fill(0.0);
                s.y1.fill(0.0);
                s.y2.fill(0.0);
                s.flip = false;
            }
        }
    }

    /// One step: the 6N-element window (physical units) → [θ(t+1), θ̇(t+1)] into `out` (2N):
    /// the window's own next point plus the model's residual (see [`crate::data`]).
    /// Errors on wrong lengths or a non-finite input or output; never allocates.
    pub fn step(
        &self,
        ws: &mut Workspace,
        window: &[f64],
        out: &mut [f64],
    ) -> Result<(), DeployError> {
        let (i, o) = (6 * self.n, 2 * self.n);
        if window.len() != i || out.len() != o {
            return Err(DeployError::Data(format!(
                "step: window of {} and output of {} values; the model needs {i} and {o}",
                window.len(),
                out.len()
            )));
        }
        if let Some(c) = window.iter().position(|v| !v.is_finite()) {
            return Err(DeployError::NonFinite {
                what: "input window".into(),
                row: 0,
                col: c,
            });
        }
        for ((x, w), (m, s)) in
            ws.x.iter_mut()
                .zip(window)
                .zip(self.norm.in_mean.iter().zip(&self.norm.in_std))
        {
            *x = ((w - m) / s) as f32;
        }
        self.forward(ws);
        // Residual output: the window's own next point plus the learned, destandardised offset.
        let base = &window[NEXT * self.n..(NEXT + 2) * self.n];
        for (((v, y), (m, s)), b) in out
            .iter_mut()
            .zip(&ws.y)
            .zip(self.norm.out_mean.iter().zip(&self.norm.out_std))
            .zip(base)
        {
            *v = b + *y as f64 * s + m;
        }
        if let Some(c) = out.iter().position(|v| !v.is_finite()) {
            return Err(DeployError::NonFinite {
                what: "model output".into(),
                row: 0,
                col: c,
            });
        }
        Ok(())
    }

    /// The network on the standardised input in `ws.x`, leaving the standardised output in
    /// `ws.y`. On x86-64 it runs a copy compiled for the widest vector unit the CPU has
    /// (detected once, in [`Net::new`]): AVX-512 holds a block of [`LANES`] outputs in one
    /// register, AVX2 in two. Every copy does the same f32 operations in the same order (no
    /// fused multiply-adds), so they agree bit for bit.
    fn forward(&self, ws: &mut Workspace) {
        match self.simd {
            // SAFETY: `Simd::detect` found AVX-512F on this CPU.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => unsafe { self.forward_avx512(ws) },
            // SAFETY: `Simd::detect` found AVX2 on this CPU.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => unsafe { self.forward_avx2(ws) },
            Simd::Portable => self.forward_portable(ws),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn forward_avx512(&self, ws: &mut Workspace) {
        self.forward_portable(ws)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_avx2(&self, ws: &mut Workspace) {
        self.forward_portable(ws)
    }

    #[inline(always)]
    fn forward_portable(&self, ws: &mut Workspace) {
        let (i, o) = (6 * self.n, 2 * self.n);
        match &self.body {
            Body::Mlp(m) => {
                let y = m.apply(&ws.x[..i], &mut ws.mlp);
                ws.y.copy_from_slice(y);
            }
            Body::Rnn { out, hidden } => {
                ws.y.copy_from_slice(out.apply(&ws.x, &mut ws.mlp));
                let h = hidden.apply(&ws.x, &mut ws.hidden);
                ws.x[i..].copy_from_slice(h);
            }
            Body::Dwh { fin, branches } => {
                let width = if let Some((f, scale, shift)) = fin {
                    for (((xf, x), s), c) in ws.xf.iter_mut().zip(&ws.x[..i]).zip(scale).zip(shift)
                    {
                        *xf = x * s + c;
                    }
                    let y = f.apply(&ws.xf, &mut ws.mlp);
                    ws.x[i..].copy_from_slice(y);
                    i + o
                } else {
                    i
                };
                for (k, (b, s)) in branches.iter().zip(&mut ws.branches).enumerate() {
                    let g1 = b.g1.step(&ws.x[..width], &mut s.g1);
                    let h = b.f.apply(g1, &mut s.f);
                    let y = b.g2.step(h, &mut s.g2);
                    ws.y[k * self.n..(k + 1) * self.n].copy_from_slice(y);
                }
            }
        }
    }

    /// A whole sequence from rest: `windows` (T × 6N, row-major) → `out` (T × 2N).
    pub fn run(
        &self,
        ws: &mut Workspace,
        windows: &[f64],
        out: &mut [f64],
    ) -> Result<(), DeployError> {
        let (i, o) = (6 * self.n, 2 * self.n);
        if !windows.len().is_multiple_of(i) || out.len() != windows.len() / i * o {
            return Err(DeployError::Data(format!(
                "run: {} window values and {} output values do not make rows of {i} and {o}",
                windows.len(),
                out.len()
            )));
        }
        self.reset(ws);
        for (t, (w, y)) in windows
            .chunks_exact(i)
            .zip(out.chunks_exact_mut(o))
            .enumerate()
        {
            self.step(ws, w, y).map_err(|e| match e {
                DeployError::NonFinite { what, col, .. } => {
                    DeployError::NonFinite { what, row: t, col }
                }
                e => e,
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(arch: Arch, seed: u64) -> ModelFile {
        crate::testing::model(arch, 7, seed)
    }

    /// The copy this CPU runs (AVX-512, AVX2 or portable) against the portable one, over 30
    /// steps so the LTI and RNN states are exercised too.
    #[test]
    fn every_vector_width_gives_the_same_bits() {
        for arch in Arch::ALL {
            let net = Net::new(&model(arch, 3)).unwrap();
            let (mut fast, mut portable) = (net.workspace(), net.workspace());
            for t in 0..30 {
                for (k, (a, b)) in fast.x[..42].iter_mut().zip(&mut portable.x).enumerate() {
                    *a = ((t * 42 + k) as f32 * 0.37).sin();
                    *b = *a;
                }
                net.forward(&mut fast);
                net.forward_portable(&mut portable);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast.y), bits(&portable.y), "{arch}, step {t}");
                assert!(fast.y.iter().any(|v| *v != 0.0), "{arch}: zero output");
            }
        }
    }
}
