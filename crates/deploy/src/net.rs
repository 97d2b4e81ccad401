//! Deployment: the models' forward pass in plain Rust, without candle or autodiff.
//!
//! [`Net`] is immutable and built once from a [`ModelFile`]; [`Workspace`] holds every buffer and
//! every filter/hidden state, so [`Net::step`] and [`Net::run`] never allocate. Weights are the
//! file's f32 values; the arithmetic is f32 (as in training); standardisation and the physical
//! in/outputs are f64 (rad, rad/s, rad/s²).
//!
//! Streaming: [`Net::reset`] puts a workspace at rest (zero LTI state and RNN hidden state, as
//! at the start of every training sequence), then each [`Net::step`] consumes the window
//! `[x(t), x(t+1), …, x(t+k)]`, x = `[θ, θ̇, θ̈]` ([`crate::window`]; k = [`Net::lookahead`], 1
//! for the paper's models) and returns `[θ(t+1), θ̇(t+1)]`, so a control loop can feed one
//! window per tick. [`Net::run`] is reset + the same computation over
//! the whole sequence.
//!
//! Speed: [`Net::run`] takes the windows `BLOCK` (32) at a time. The layers without state (the
//! MLPs, FIN-DWH's FIN, the DWH static blocks) then run as matrix-matrix products over the
//! block, each weight loaded once for `ROWS` windows while it sits in L1 cache, and each LTI
//! block runs its recursion through the whole block with `CHAINS` independent filters
//! interleaved in registers. Only the LTI recursion is sequential in time. Every output is the
//! same f32 expression summed in the same order whatever the block size, so a whole run and
//! one [`Net::step`] per window agree bit for bit (tested).

use crate::arch::{branch, Arch, Layout, LTI_NA, LTI_NB, LTI_NK};
use crate::error::DeployError;
use crate::model_file::ModelFile;
use crate::norm::Norm;
use crate::params::Params;
use crate::payload::HeadArm;
use crate::window::{width, NEXT};
use record::GoalBlend;

/// Outputs computed together in registers.
const LANES: usize = 16;

/// Windows [`Net::run`] processes together (the block size of every buffer in [`Workspace`]).
const BLOCK: usize = 32;

/// Windows a [`Dense`] layer computes together, sharing each load of a weight block
/// ([`Dense::four`]).
const ROWS: usize = 4;

/// LTI filters (one input into one block of outputs each) run together through a block of
/// windows ([`Lti::block`]): enough independent recursions to hide each one's latency.
const CHAINS: usize = 4;

// The kernels below are written out for four rows and four chains.
const _: () = assert!(ROWS == 4 && CHAINS == 4);

/// A Linear layer with its weight stored transposed (in × out), the out dimension padded with
/// zeros to a multiple of [`LANES`], so each block of outputs accumulates in registers.
#[derive(Clone, Debug)]
struct Dense {
    /// Weights, `ni` rows of `np` (padded outputs).
    wt: Vec<f32>,
    /// Bias, `np` (padded).
    b: Vec<f32>,
    ni: usize,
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
        Ok(Dense { wt, b: bp, ni })
    }

    /// Padded output width: the row stride of this layer's outputs.
    fn np(&self) -> usize {
        self.b.len()
    }

    /// `rows` inputs (row r at `x[r · xs ..]`, its first `ni` values used) → `rows` outputs,
    /// [`Dense::np`] apart in `y`, through a ReLU when `relu`.
    #[inline(always)]
    fn apply(&self, x: &[f32], xs: usize, rows: usize, y: &mut [f32], relu: bool) {
        let np = self.np();
        let mut r = 0;
        while r + ROWS <= rows {
            let row = |k: usize| &x[(r + k) * xs..][..self.ni];
            let yr = &mut y[r * np..(r + ROWS) * np];
            self.four([row(0), row(1), row(2), row(3)], yr, relu);
            r += ROWS;
        }
        for r in r..rows {
            self.one(&x[r * xs..][..self.ni], &mut y[r * np..][..np], relu);
        }
    }

    /// One row: each block of outputs accumulates over the inputs in registers.
    #[inline(always)]
    fn one(&self, x: &[f32], y: &mut [f32], relu: bool) {
        let np = self.np();
        for o0 in (0..np).step_by(LANES) {
            let mut acc = [0f32; LANES];
            acc.copy_from_slice(&self.b[o0..o0 + LANES]);
            for (row, &xi) in self.wt.chunks_exact(np).zip(x) {
                let w = &row[o0..o0 + LANES];
                axpy(&mut acc, w, xi);
            }
            store(&acc, &mut y[o0..o0 + LANES], relu);
        }
    }

    /// Four rows at once, each weight block loaded once for all four; the same sums in the
    /// same order as [`Dense::one`].
    #[inline(always)]
    fn four(&self, x: [&[f32]; ROWS], y: &mut [f32], relu: bool) {
        let np = self.np();
        for o0 in (0..np).step_by(LANES) {
            let mut a0 = [0f32; LANES];
            a0.copy_from_slice(&self.b[o0..o0 + LANES]);
            let (mut a1, mut a2, mut a3) = (a0, a0, a0);
            let xs = x[0].iter().zip(x[1]).zip(x[2]).zip(x[3]);
            for (row, (((&x0, &x1), &x2), &x3)) in self.wt.chunks_exact(np).zip(xs) {
                let w = &row[o0..o0 + LANES];
                axpy(&mut a0, w, x0);
                axpy(&mut a1, w, x1);
                axpy(&mut a2, w, x2);
                axpy(&mut a3, w, x3);
            }
            for (r, a) in [a0, a1, a2, a3].iter().enumerate() {
                store(a, &mut y[r * np + o0..r * np + o0 + LANES], relu);
            }
        }
    }
}

/// acc += w · x, lane by lane (a multiply, then an add: no fused multiply-add).
#[inline(always)]
fn axpy(acc: &mut [f32; LANES], w: &[f32], x: f32) {
    for k in 0..LANES {
        acc[k] += w[k] * x;
    }
}

/// Writes a block of outputs, through a ReLU when `relu`.
#[inline(always)]
fn store(acc: &[f32; LANES], y: &mut [f32], relu: bool) {
    for (o, v) in y.iter_mut().zip(acc) {
        *o = if relu { v.max(0.0) } else { *v };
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

    /// One output buffer per layer, for [`BLOCK`] rows.
    fn workspace(&self) -> Vec<Vec<f32>> {
        self.layers
            .iter()
            .map(|l| vec![0f32; BLOCK * l.np()])
            .collect()
    }

    /// Row stride of the outputs [`Mlp::apply`] returns.
    fn np(&self) -> usize {
        self.layers[self.layers.len() - 1].np()
    }

    /// `rows` inputs (stride `xs`) through every layer; the outputs are left in the last buffer
    /// of `bufs`, [`Mlp::np`] apart.
    #[inline(always)]
    fn apply<'w>(&self, x: &[f32], xs: usize, rows: usize, bufs: &'w mut [Vec<f32>]) -> &'w [f32] {
        let last = self.layers.len() - 1;
        for (k, l) in self.layers.iter().enumerate() {
            let (done, rest) = bufs.split_at_mut(k);
            let (input, stride) = match k {
                0 => (x, xs),
                _ => (done[k - 1].as_slice(), self.layers[k - 1].np()),
            };
            l.apply(input, stride, rows, &mut rest[0], k < last);
        }
        &bufs[last]
    }
}

/// Copies the first `width` values of each of `rows` rows of `src` (stride `ss`) into `dst`
/// (stride `ds`).
#[inline(always)]
fn copy_rows(src: &[f32], ss: usize, dst: &mut [f32], ds: usize, width: usize, rows: usize) {
    for (d, s) in dst.chunks_mut(ds).zip(src.chunks(ss)).take(rows) {
        d[..width].copy_from_slice(&s[..width]);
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
    /// y_oi(t − 1), (ni × np).
    y1: Vec<f32>,
    /// y_oi(t − 2), (ni × np).
    y2: Vec<f32>,
    /// True when `y2` holds y_oi(t − 1) and `y1` y_oi(t − 2) (after an odd number of single
    /// steps, which swap the two instead of copying).
    flip: bool,
}

// The recursion below is written for the paper's block orders.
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
        }
    }

    /// The filter over `rows` time steps: inputs u (row t at `u[t · us ..]`) → outputs
    /// y_o(t) = Σ_i y_oi(t) into `y` (rows of [`Lti::padded`]), where
    /// y_oi(t) = b0 u_i(t) + b1 u_i(t−1) − a1 y_oi(t−1) − a2 y_oi(t−2), evaluated left to right
    /// and summed in input order. One step sums over the inputs in registers; a block runs
    /// [`CHAINS`] inputs' recursions through all its steps at once, their states in registers.
    #[inline(always)]
    fn run(&self, u: &[f32], us: usize, rows: usize, s: &mut LtiState, y: &mut [f32]) {
        match rows {
            0 => return,
            1 => self.step(&u[..self.ni], s, y),
            _ => self.block(u, us, rows, s, y),
        }
        s.u1.copy_from_slice(&u[(rows - 1) * us..][..self.ni]);
    }

    /// One step: y_oi(t) overwrites y_oi(t − 2), then the two swap roles (`flip`).
    #[inline(always)]
    fn step(&self, u: &[f32], s: &mut LtiState, y: &mut [f32]) {
        let np = self.padded();
        let [b0, b1, a1, a2] = &self.c;
        let (prev, older) = if s.flip {
            (&s.y2, &mut s.y1)
        } else {
            (&s.y1, &mut s.y2)
        };
        for o0 in (0..np).step_by(LANES) {
            let mut acc = [0f32; LANES];
            for (i, (&ui, &u1i)) in u.iter().zip(&s.u1).enumerate() {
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
            y[o0..o0 + LANES].copy_from_slice(&acc);
        }
        s.flip = !s.flip;
    }

    /// Several steps, [`CHAINS`] inputs at a time, each output block at a time.
    #[inline(always)]
    fn block(&self, u: &[f32], us: usize, rows: usize, s: &mut LtiState, y: &mut [f32]) {
        let np = self.padded();
        y[..rows * np].fill(0.0);
        for o0 in (0..np).step_by(LANES) {
            let mut i = 0;
            while i + CHAINS <= self.ni {
                let mut c = [i, i + 1, i + 2, i + 3].map(|i| Chain::load(self, s, i, o0));
                for (ut, out) in u.chunks(us).zip(y.chunks_exact_mut(np)).take(rows) {
                    let (ut, out) = (&ut[i..i + CHAINS], &mut out[o0..o0 + LANES]);
                    let mut acc: [f32; LANES] = (&*out).try_into().expect("LANES");
                    c[0].step(ut[0], &mut acc);
                    c[1].step(ut[1], &mut acc);
                    c[2].step(ut[2], &mut acc);
                    c[3].step(ut[3], &mut acc);
                    out.copy_from_slice(&acc);
                }
                c.iter().for_each(|c| c.save(s));
                i += CHAINS;
            }
            for i in i..self.ni {
                let mut c = Chain::load(self, s, i, o0);
                for (ut, out) in u.chunks(us).zip(y.chunks_exact_mut(np)).take(rows) {
                    let out = &mut out[o0..o0 + LANES];
                    let mut acc: [f32; LANES] = (&*out).try_into().expect("LANES");
                    c.step(ut[i], &mut acc);
                    out.copy_from_slice(&acc);
                }
                c.save(s);
            }
        }
        s.flip = false;
    }
}

/// One input's filters into one block of [`LANES`] outputs, with their coefficients and state.
#[derive(Clone, Copy)]
struct Chain {
    /// Where its lanes sit in the (ni × np) tables.
    at: usize,
    /// b0, b1, a1, a2.
    c: [[f32; LANES]; 4],
    /// y(t − 1), y(t − 2).
    y1: [f32; LANES],
    y2: [f32; LANES],
    /// u(t − 1).
    u1: f32,
}

impl Chain {
    #[inline(always)]
    fn load(l: &Lti, s: &LtiState, i: usize, o0: usize) -> Chain {
        let at = i * l.padded() + o0;
        let lane = |v: &[f32]| -> [f32; LANES] { v[at..at + LANES].try_into().expect("LANES") };
        let (y1, y2) = if s.flip {
            (&s.y2, &s.y1)
        } else {
            (&s.y1, &s.y2)
        };
        Chain {
            at,
            c: [lane(&l.c[0]), lane(&l.c[1]), lane(&l.c[2]), lane(&l.c[3])],
            y1: lane(y1),
            y2: lane(y2),
            u1: s.u1[i],
        }
    }

    /// Writes the state back, unflipped (`y1` holds y(t − 1)).
    #[inline(always)]
    fn save(&self, s: &mut LtiState) {
        s.y1[self.at..self.at + LANES].copy_from_slice(&self.y1);
        s.y2[self.at..self.at + LANES].copy_from_slice(&self.y2);
    }

    /// y(t) = b0 u(t) + b1 u(t − 1) − a1 y(t − 1) − a2 y(t − 2), added to `acc`.
    #[inline(always)]
    fn step(&mut self, u: f32, acc: &mut [f32; LANES]) {
        let [b0, b1, a1, a2] = &self.c;
        for k in 0..LANES {
            let v = b0[k] * u + b1[k] * self.u1 - a1[k] * self.y1[k] - a2[k] * self.y2[k];
            self.y2[k] = self.y1[k];
            self.y1[k] = v;
            acc[k] += v;
        }
        self.u1 = u;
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
        /// FIN-DWH only: the FIN and its input map.
        fin: Option<Fin>,
        branches: Box<[Branch; 2]>,
    },
}

/// The FIN inside a FIN-DWH, run [`ModelFile::fin_steps`] times per window.
#[derive(Clone, Debug)]
struct Fin {
    mlp: Mlp,
    /// Values in the FIN's own window (W_f).
    width: usize,
    /// Per run: the first window value it reads, and (scale, shift) from there into the FIN's
    /// standardised input, W_f values each ([`ModelFile::fin_runs`]).
    runs: Vec<(usize, Vec<f32>, Vec<f32>)>,
}

/// A model ready for inference.
#[derive(Clone, Debug)]
pub struct Net {
    arch: Arch,
    n: usize,
    /// Future points in the window (k).
    lookahead: usize,
    /// Row stride of the workspace's inputs: the window, then the RNN's hidden state or the
    /// FIN-DWH's FIN predictions.
    stride: usize,
    dt: f64,
    joints: Vec<String>,
    goal_blend: GoalBlend,
    lead_s: f64,
    /// The payload head, built ([`crate::payload`]).
    head: Option<HeadArm>,
    norm: Norm,
    body: Body,
    simd: Simd,
}

#[derive(Clone, Debug)]
struct BranchWs {
    g1: LtiState,
    /// G1's outputs, [`BLOCK`] rows.
    g1_out: Vec<f32>,
    f: Vec<Vec<f32>>,
    g2: LtiState,
    /// G2's outputs, [`BLOCK`] rows.
    g2_out: Vec<f32>,
}

/// Buffers and state for one stream of inference through a [`Net`], each buffer `BLOCK`
/// windows deep.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Standardised inputs, rows of the [`Net`]'s stride: a window of W values, then the RNN's
    /// hidden state (2N) or the FIN-DWH's FIN predictions (2N each).
    x: Vec<f32>,
    /// FIN-DWH: one FIN run's inputs mapped into FIN's standardisation, rows of the FIN's
    /// window width.
    xf: Vec<f32>,
    /// Standardised outputs, rows of 2N.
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
        let head = m.check_built()?;
        let n = m.joints.len();
        let mlp = |p: &Params, l: &Layout| -> Result<Vec<Mlp>, DeployError> {
            l.mlps()
                .into_iter()
                .map(|(prefix, w)| Mlp::new(p, &prefix, w))
                .collect()
        };
        let layout = m.layout();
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
                let f32s = |v: Vec<f64>| v.into_iter().map(|v| v as f32).collect();
                let fin = match m.fin.as_deref() {
                    Some(fm) => Some(Fin {
                        mlp: mlp(&fm.params, &fm.layout())?.remove(0),
                        width: width(n, fm.lookahead),
                        runs: m
                            .fin_runs()
                            .into_iter()
                            .map(|(from, scale, shift)| (from, f32s(scale), f32s(shift)))
                            .collect(),
                    }),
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
            lookahead: m.lookahead,
            stride: width(n, m.lookahead) + 2 * n * m.fin_steps,
            dt: m.dt,
            joints: m.joints.clone(),
            goal_blend: m.robot.goal_blend.clone(),
            lead_s: m.lead_s,
            head,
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

    /// How feed-forward commands for the model's arm end ([`GoalBlend`], from the model file).
    pub fn goal_blend(&self) -> &GoalBlend {
        &self.goal_blend
    }

    /// Samples of the model's command tail, H ([`GoalBlend::tail_samples`] at the model's dt):
    /// feed-forward gives T + H commands for T desired points.
    pub fn tail(&self) -> usize {
        self.goal_blend.tail_samples(self.dt)
    }

    /// How far feed-forward advances the correction (s; the model file's `lead_s`).
    pub fn lead_s(&self) -> f64 {
        self.lead_s
    }

    /// The model file's payload head, built, if it has one ([`crate::payload`]).
    pub fn payload_head(&self) -> Option<&HeadArm> {
        self.head.as_ref()
    }

    /// Future points k in the window: the command for t + 1 needs the desired points up to
    /// t + k ([`crate::window`]).
    pub fn lookahead(&self) -> usize {
        self.lookahead
    }

    /// Values in one window, 3N(k + 1) ([`crate::window::width`]).
    pub fn window_len(&self) -> usize {
        width(self.n, self.lookahead)
    }

    /// A workspace at rest for this network.
    pub fn workspace(&self) -> Workspace {
        let o = 2 * self.n;
        let fi = match &self.body {
            Body::Dwh { fin: Some(f), .. } => f.width,
            _ => 0,
        };
        let mut ws = Workspace {
            x: vec![0f32; BLOCK * self.stride],
            xf: vec![0f32; BLOCK * fi],
            y: vec![0f32; BLOCK * o],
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
                if let Some(f) = fin {
                    ws.mlp = f.mlp.workspace();
                }
                ws.branches = branches
                    .iter()
                    .map(|b| BranchWs {
                        g1: b.g1.state(),
                        g1_out: vec![0f32; BLOCK * b.g1.padded()],
                        f: b.f.workspace(),
                        g2: b.g2.state(),
                        g2_out: vec![0f32; BLOCK * b.g2.padded()],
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

    /// One step: the window of [`Net::window_len`] values (physical units) → [θ(t+1), θ̇(t+1)] into `out` (2N):
    /// the window's own next point plus the model's residual (see [`crate::window`]).
    /// Errors on wrong lengths or a non-finite input or output; never allocates, except for
    /// the message of an error ([`Net::step_rt`] does not even then).
    pub fn step(
        &self,
        ws: &mut Workspace,
        window: &[f64],
        out: &mut [f64],
    ) -> Result<(), DeployError> {
        Ok(self.step_rt(ws, window, out)?)
    }

    /// [`Net::step`] for a real-time loop: the error is a plain value ([`StepFault`]), so no
    /// path allocates, locks or panics. On a non-finite input nothing is computed and the state
    /// is left as it was.
    pub fn step_rt(
        &self,
        ws: &mut Workspace,
        window: &[f64],
        out: &mut [f64],
    ) -> Result<(), StepFault> {
        let (i, o) = (self.window_len(), 2 * self.n);
        if window.len() != i || out.len() != o {
            return Err(StepFault::Length {
                window: window.len(),
                out: out.len(),
                need_window: i,
                need_out: o,
            });
        }
        self.block(ws, window, out)
    }

    /// Up to [`BLOCK`] whole windows (row-major, [`Net::window_len`] each; one at a time for the RNN, whose
    /// hidden state is the input of its next step) → their outputs (2N each), continuing from
    /// the state in `ws`. As if stepped one by one: the windows before a non-finite one are
    /// computed, and the first fault in time order is returned (row = window in the block).
    fn block(&self, ws: &mut Workspace, windows: &[f64], out: &mut [f64]) -> Result<(), StepFault> {
        let (n, i, o) = (self.n, self.window_len(), 2 * self.n);
        let bad_input = windows.iter().position(|v| !v.is_finite());
        let rows = bad_input.map_or(windows.len(), |k| k - k % i) / i;
        for (x, w) in
            ws.x.chunks_exact_mut(self.stride)
                .zip(windows.chunks_exact(i))
                .take(rows)
        {
            for ((x, w), (m, s)) in x
                .iter_mut()
                .zip(w)
                .zip(self.norm.in_mean.iter().zip(&self.norm.in_std))
            {
                *x = ((w - m) / s) as f32;
            }
        }
        if rows > 0 {
            self.forward(ws, rows);
        }
        // Residual output: the window's own next point plus the learned, destandardised offset.
        for ((v, y), w) in out
            .chunks_exact_mut(o)
            .zip(ws.y.chunks_exact(o))
            .zip(windows.chunks_exact(i))
            .take(rows)
        {
            let base = &w[NEXT * n..(NEXT + 2) * n];
            for (((v, y), (m, s)), b) in v
                .iter_mut()
                .zip(y)
                .zip(self.norm.out_mean.iter().zip(&self.norm.out_std))
                .zip(base)
            {
                *v = b + *y as f64 * s + m;
            }
        }
        let fault = |output: bool, k: usize, width: usize| StepFault::NonFinite {
            output,
            row: k / width,
            col: k % width,
        };
        if let Some(k) = out[..rows * o].iter().position(|v| !v.is_finite()) {
            return Err(fault(true, k, o));
        }
        match bad_input {
            Some(k) => Err(fault(false, k, i)),
            None => Ok(()),
        }
    }

    /// The network on the `rows` standardised inputs in `ws.x`, leaving the standardised
    /// outputs in `ws.y`. On x86-64 it runs a copy compiled for the widest vector unit the CPU
    /// has (detected once, in [`Net::new`]): AVX-512 holds a block of [`LANES`] outputs in one
    /// register, AVX2 in two. Every copy does the same f32 operations in the same order (no
    /// fused multiply-adds), so they agree bit for bit.
    fn forward(&self, ws: &mut Workspace, rows: usize) {
        match self.simd {
            // SAFETY: `Simd::detect` found AVX-512F on this CPU.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => unsafe { self.forward_avx512(ws, rows) },
            // SAFETY: `Simd::detect` found AVX2 on this CPU.
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => unsafe { self.forward_avx2(ws, rows) },
            Simd::Portable => self.forward_portable(ws, rows),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn forward_avx512(&self, ws: &mut Workspace, rows: usize) {
        self.forward_portable(ws, rows)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn forward_avx2(&self, ws: &mut Workspace, rows: usize) {
        self.forward_portable(ws, rows)
    }

    #[inline(always)]
    fn forward_portable(&self, ws: &mut Workspace, rows: usize) {
        let (n, i, o) = (self.n, self.window_len(), 2 * self.n);
        let xs = self.stride;
        match &self.body {
            Body::Mlp(m) => {
                let y = m.apply(&ws.x, xs, rows, &mut ws.mlp);
                copy_rows(y, m.np(), &mut ws.y, o, o, rows);
            }
            Body::Rnn { out, hidden } => {
                debug_assert_eq!(rows, 1, "the RNN steps one window at a time");
                let y = out.apply(&ws.x, xs, 1, &mut ws.mlp);
                ws.y[..o].copy_from_slice(&y[..o]);
                let h = hidden.apply(&ws.x, xs, 1, &mut ws.hidden);
                ws.x[i..i + o].copy_from_slice(&h[..o]);
            }
            Body::Dwh { fin, branches } => {
                if let Some(f) = fin {
                    let fi = f.width;
                    // Run j reads the window from its point j on and writes its prediction
                    // after the window and the runs before it.
                    for (j, (from, scale, shift)) in f.runs.iter().enumerate() {
                        let from = *from;
                        for (xf, x) in ws
                            .xf
                            .chunks_exact_mut(fi)
                            .zip(ws.x.chunks_exact(xs))
                            .take(rows)
                        {
                            let x = &x[from..from + fi];
                            for (((xf, x), s), c) in xf.iter_mut().zip(x).zip(scale).zip(shift) {
                                *xf = x * s + c;
                            }
                        }
                        let y = f.mlp.apply(&ws.xf, fi, rows, &mut ws.mlp);
                        copy_rows(y, f.mlp.np(), &mut ws.x[i + o * j..], xs, o, rows);
                    }
                }
                let width = if fin.is_some() { xs } else { i };
                debug_assert!(branches.iter().all(|b| b.g1.ni == width));
                for (k, (b, s)) in branches.iter().zip(&mut ws.branches).enumerate() {
                    b.g1.run(&ws.x, xs, rows, &mut s.g1, &mut s.g1_out);
                    let h = b.f.apply(&s.g1_out, b.g1.padded(), rows, &mut s.f);
                    b.g2.run(h, b.f.np(), rows, &mut s.g2, &mut s.g2_out);
                    copy_rows(&s.g2_out, b.g2.padded(), &mut ws.y[k * n..], o, n, rows);
                }
            }
        }
    }

    /// A whole sequence from rest: `windows` (T × [`Net::window_len`], row-major) → `out` (T × 2N), the same
    /// numbers as [`Net::reset`] and one [`Net::step`] per window, computed `BLOCK` windows
    /// at a time.
    pub fn run(
        &self,
        ws: &mut Workspace,
        windows: &[f64],
        out: &mut [f64],
    ) -> Result<(), DeployError> {
        let (i, o) = (self.window_len(), 2 * self.n);
        if !windows.len().is_multiple_of(i) || out.len() != windows.len() / i * o {
            return Err(DeployError::Data(format!(
                "run: {} window values and {} output values do not make rows of {i} and {o}",
                windows.len(),
                out.len()
            )));
        }
        self.reset(ws);
        let rows = match self.body {
            Body::Rnn { .. } => 1,
            _ => BLOCK,
        };
        for (b, (w, y)) in windows
            .chunks(rows * i)
            .zip(out.chunks_mut(rows * o))
            .enumerate()
        {
            self.block(ws, w, y).map_err(|f| match f {
                StepFault::NonFinite { output, row, col } => StepFault::NonFinite {
                    output,
                    row: b * rows + row,
                    col,
                },
                f => f,
            })?;
        }
        Ok(())
    }
}

/// Why a step failed, as a plain value: building it allocates nothing, so a real-time caller
/// can inspect it ([`Net::step_rt`]). It converts into the matching [`DeployError`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StepFault {
    /// The window or the output buffer has the wrong length.
    #[error(
        "step: window of {window} and output of {out} values; the model needs {need_window} \
         and {need_out}"
    )]
    Length {
        /// Window values given.
        window: usize,
        /// Output values given.
        out: usize,
        /// Window values needed: 3N(k + 1) for a network step ([`crate::window::width`]),
        /// 3N · [`crate::Stepper::points`] for a stream step.
        need_window: usize,
        /// Output values given: 2N for a network step, 3N for a stream step.
        need_out: usize,
    },
    /// [`crate::stream::fill_window`] (or a stream step) was handed a number of desired points
    /// that does not fill the window (a model's window holds the point t and its k future
    /// points; a stream's also its delay, [`crate::Stepper::points`]).
    #[error(
        "step: {got} desired points do not fill a window of {values} values (3N per point: t \
         and the lookahead after it)"
    )]
    Points {
        /// Points given.
        got: usize,
        /// Values in the window (3N per point).
        values: usize,
    },
    /// A sample handed to [`crate::stream::fill_window`] has the wrong number of joints.
    #[error("step: a sample of {got} values; the model has {need} joints")]
    Joints {
        /// Values given.
        got: usize,
        /// Joints of the model (N).
        need: usize,
    },
    /// A value that must be finite is not.
    #[error(
        "non-finite value in {} at row {row}, column {col}",
        if *output { "model output" } else { "input window" }
    )]
    NonFinite {
        /// True for the model output, false for the input window.
        output: bool,
        /// Time step (0 for a single step).
        row: usize,
        /// Channel.
        col: usize,
    },
    /// [`crate::Stepper::set_end`] was refused.
    #[error("stream end refused: {why}")]
    End {
        /// Why.
        why: &'static str,
    },
}

impl From<StepFault> for DeployError {
    fn from(f: StepFault) -> DeployError {
        match f {
            StepFault::Length { .. }
            | StepFault::Points { .. }
            | StepFault::Joints { .. }
            | StepFault::End { .. } => DeployError::Data(f.to_string()),
            StepFault::NonFinite { output, row, col } => DeployError::NonFinite {
                what: if output {
                    "model output"
                } else {
                    "input window"
                }
                .into(),
                row,
                col,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(arch: Arch, seed: u64) -> ModelFile {
        crate::testing::model(arch, 7, seed)
    }

    /// Rows of standardised input one forward pass takes for `arch`.
    fn rows(arch: Arch) -> usize {
        if arch == Arch::Rnn {
            1
        } else {
            BLOCK
        }
    }

    /// The copy this CPU runs (AVX-512, AVX2 or portable) against the portable one, over 30
    /// passes so the LTI and RNN states are exercised too.
    #[test]
    fn every_vector_width_gives_the_same_bits() {
        for arch in Arch::ALL {
            let net = Net::new(&model(arch, 3)).unwrap();
            let (mut fast, mut portable) = (net.workspace(), net.workspace());
            let rows = rows(arch);
            for t in 0..30 {
                for r in 0..rows {
                    let (a, b) = (&mut fast.x[r * 56..], &mut portable.x[r * 56..]);
                    for (k, (a, b)) in a[..42].iter_mut().zip(&mut b[..42]).enumerate() {
                        *a = (((t * rows + r) * 42 + k) as f32 * 0.37).sin();
                        *b = *a;
                    }
                }
                net.forward(&mut fast, rows);
                net.forward_portable(&mut portable, rows);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fast.y), bits(&portable.y), "{arch}, pass {t}");
                assert!(fast.y.iter().any(|v| *v != 0.0), "{arch}: zero output");
            }
        }
    }

    /// 79 windows (two whole blocks and a part), smooth but not constant.
    fn windows() -> Vec<f64> {
        (0..79 * 42)
            .map(|k| ((k / 42) as f64 * 0.1 + (k % 42) as f64).sin())
            .collect()
    }

    #[test]
    fn a_run_equals_one_step_per_window_bit_for_bit() {
        let w = windows();
        for arch in Arch::ALL {
            let net = Net::new(&model(arch, 4)).unwrap();
            let mut ws = net.workspace();
            let mut whole = vec![0.0; 79 * 14];
            net.run(&mut ws, &w, &mut whole).unwrap();
            let mut again = vec![0.0; 79 * 14];
            net.run(&mut ws, &w, &mut again).unwrap();
            assert_eq!(whole, again, "{arch}: a second run starts from rest");
            net.reset(&mut ws);
            for (t, (win, want)) in w.chunks_exact(42).zip(whole.chunks_exact(14)).enumerate() {
                let mut y = [0.0; 14];
                net.step(&mut ws, win, &mut y).unwrap();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&y), bits(want), "{arch}, window {t}");
            }
        }
    }

    /// A non-finite input and a finite one whose output overflows (its next position, 1e308,
    /// plus an output mean of 1e308): whichever comes first in time is reported, in whichever
    /// block it falls.
    #[test]
    fn a_run_reports_the_first_fault_in_time_order() {
        let mut m = model(Arch::FinDwh, 5);
        m.norm.out_mean[0] = 1e308;
        let net = Net::new(&m).unwrap();
        let mut ws = net.workspace();
        let mut y = vec![0.0; 79 * 14];
        let mut fault = |nan_row: usize, huge_row: usize| {
            let mut w = windows();
            w[nan_row * 42 + 3] = f64::NAN;
            w[huge_row * 42 + NEXT * 7] = 1e308;
            match net.run(&mut ws, &w, &mut y).unwrap_err() {
                DeployError::NonFinite { what, row, col } => (what, row, col),
                e => panic!("{e}"),
            }
        };
        let input = |row| ("input window".to_string(), row, 3);
        let output = |row| ("model output".to_string(), row, 0);
        assert_eq!(fault(40, 70), input(40));
        assert_eq!(fault(33, 35), input(33));
        assert_eq!(fault(40, 35), output(35));
        assert_eq!(fault(78, 3), output(3));
        assert_eq!(fault(31, 31), input(31));
    }

    /// A bad window changes nothing: the next good one gives what it gives from the same state.
    #[test]
    fn a_refused_step_leaves_the_state_as_it_was() {
        let net = Net::new(&model(Arch::FinDwh, 6)).unwrap();
        let w = windows();
        let (mut a, mut b) = (net.workspace(), net.workspace());
        let (mut ya, mut yb) = ([0.0; 14], [0.0; 14]);
        let mut bad = w[..42].to_vec();
        bad[7] = f64::INFINITY;
        for win in w.chunks_exact(42).take(5) {
            assert_eq!(
                net.step_rt(&mut a, &bad, &mut ya),
                Err(StepFault::NonFinite {
                    output: false,
                    row: 0,
                    col: 7
                })
            );
            assert!(matches!(
                net.step_rt(&mut a, &bad[..41], &mut ya),
                Err(StepFault::Length { window: 41, .. })
            ));
            net.step(&mut a, win, &mut ya).unwrap();
            net.step(&mut b, win, &mut yb).unwrap();
            assert_eq!(ya, yb);
        }
    }
}
