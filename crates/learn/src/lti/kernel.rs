//! Plain-Rust forward and backward passes of dynoNet's MIMO transfer-function operator.
//!
//! Every (output o, input i) pair has its own rational transfer function
//!
//! ```text
//! y_oi(t) = Σ_{j=0}^{n_b−1} b[o,i,j] u_i(t − n_k − j) − Σ_{j=1}^{n_a} a[o,i,j−1] y_oi(t − j)
//! y_o(t)  = Σ_i y_oi(t)                      (zero initial conditions)
//! ```
//!
//! Signals are (batch, time, channel), row-major and contiguous; `b` is (out, in, n_b) and `a` is
//! (out, in, n_a) as in dynoNet. The kernels transpose the coefficients to (n, out·in) so the
//! innermost loop runs over the input channel with unit stride and vectorises.
//!
//! The backward pass is itself IIR filtering, run backward in time. With the upstream gradient
//! g_o = ∂L/∂y_o, the adjoint signal of each pair is
//! `z_oi(t) = g_o(t) − Σ_{j=1}^{n_a} a[o,i,j−1] z_oi(t + j)` (filtering the time-reversed
//! gradient through 1/A). Then
//! `∂L/∂u_i(t) = Σ_o Σ_j b[o,i,j] z_oi(t + n_k + j)`,
//! `∂L/∂b[o,i,j] = Σ_t z_oi(t) u_i(t − n_k − j)` and
//! `∂L/∂a[o,i,j−1] = −Σ_t z_oi(t) y_oi(t − j)`.
//! The per-pair outputs y_oi are recomputed in the backward pass rather than stored by the
//! forward pass, one batch element at a time.

use std::cell::RefCell;
use std::ops::{AddAssign, Mul, SubAssign};
use std::thread::LocalKey;

/// The floating-point types the kernels run in (f32 for training, f64 for reference checks).
pub trait Real: Copy + Default + AddAssign + SubAssign + Mul<Output = Self> + 'static {
    /// This thread's pool of scratch buffers (see `take`).
    fn pool() -> &'static LocalKey<RefCell<Vec<Vec<Self>>>>;
}

thread_local! {
    static POOL_F32: RefCell<Vec<Vec<f32>>> = const { RefCell::new(Vec::new()) };
    static POOL_F64: RefCell<Vec<Vec<f64>>> = const { RefCell::new(Vec::new()) };
}

impl Real for f32 {
    fn pool() -> &'static LocalKey<RefCell<Vec<Vec<f32>>>> {
        &POOL_F32
    }
}

impl Real for f64 {
    fn pool() -> &'static LocalKey<RefCell<Vec<Vec<f64>>>> {
        &POOL_F64
    }
}

/// A zeroed scratch buffer of `n` values, reusing this thread's earlier ones: the kernels run
/// many times per training step, and fresh large allocations would page-fault every time.
fn take<R: Real>(n: usize) -> Vec<R> {
    let mut v = R::pool().with(|p| p.borrow_mut().pop()).unwrap_or_default();
    v.clear();
    v.resize(n, R::default());
    v
}

/// Returns a buffer from [`take`] to the pool.
fn give<R: Real>(v: Vec<R>) {
    R::pool().with(|p| p.borrow_mut().push(v));
}

/// Sizes of one LTI application.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dims {
    /// Number of sequences.
    pub batch: usize,
    /// Number of time steps per sequence.
    pub time: usize,
    /// Input channels.
    pub inp: usize,
    /// Output channels.
    pub out: usize,
    /// Numerator coefficients per pair (dynoNet's n_b counts coefficients).
    pub nb: usize,
    /// Denominator coefficients per pair (a_1 … a_{n_a}).
    pub na: usize,
    /// Input delay in steps.
    pub nk: usize,
}

impl Dims {
    fn pairs(&self) -> usize {
        self.out * self.inp
    }
}

/// Σ x with eight independent partial sums, so the reduction vectorises instead of waiting on
/// one accumulator (the rounding differs from a left-to-right sum only in the last bits).
pub fn sum_lanes<R: Real>(x: &[R]) -> R {
    let mut acc = [R::default(); 8];
    let chunks = x.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    let mut total = R::default();
    for (a, &v) in acc.iter_mut().zip(rest) {
        *a += v;
    }
    for a in acc {
        total += a;
    }
    total
}

/// `c` of shape (pairs, n) into shape (n, pairs).
fn transpose<R: Real>(c: &[R], pairs: usize, n: usize) -> Vec<R> {
    let mut t = vec![R::default(); c.len()];
    for p in 0..pairs {
        for j in 0..n {
            t[j * pairs + p] = c[p * n + j];
        }
    }
    t
}

/// Largest n_b and n_a the kernels are compiled for (they are const parameters, so the loops
/// over coefficients unroll and the loop over inputs vectorises in one fused pass).
pub const MAX_ORDER: usize = 4;

/// Calls `$f::<_, NB, NA>(args)` for the run-time orders of `$d` (1 ≤ n_b, n_a ≤ MAX_ORDER).
macro_rules! with_orders {
    ($d:expr, $f:ident $args:tt) => {
        with_orders!(@arms $d, $f $args;
            (1,1) (1,2) (1,3) (1,4) (2,1) (2,2) (2,3) (2,4)
            (3,1) (3,2) (3,3) (3,4) (4,1) (4,2) (4,3) (4,4))
    };
    (@arms $d:expr, $f:ident $args:tt; $(($nb:literal, $na:literal))*) => {
        match ($d.nb, $d.na) {
            $(($nb, $na) => $f::<_, $nb, $na> $args,)*
            (nb, na) => panic!("LTI orders n_b={nb}, n_a={na} outside 1..={MAX_ORDER}"),
        }
    };
}

impl Dims {
    /// Whether the kernels support these orders.
    pub fn supported(&self) -> bool {
        (1..=MAX_ORDER).contains(&self.nb) && (1..=MAX_ORDER).contains(&self.na)
    }
}

/// `u` of one sequence (time × in) behind `lead` rows of zeros, so u(t − n_k − j) needs no
/// bounds test.
fn padded_input<R: Real>(u: &[R], lead: usize, ni: usize, buf: &mut Vec<R>) {
    buf.clear();
    buf.resize(lead * ni, R::default());
    buf.extend_from_slice(u);
}

/// Per-pair outputs of one sequence: `ys` is (NA + time) × pairs, its first NA rows zero, row
/// NA + t holding y_oi(t); `up` is the padded input ([`padded_input`], NB − 1 + n_k leading rows);
/// `y` (time × out) receives y_o(t) = Σ_i y_oi(t).
fn filter_seq<R: Real, const NB: usize, const NA: usize>(
    d: &Dims,
    up: &[R],
    bt: &[R],
    at: &[R],
    ys: &mut [R],
    y: &mut [R],
) {
    let (ni, pairs) = (d.inp, d.pairs());
    for t in 0..d.time {
        let (past, now) = ys.split_at_mut((NA + t) * pairs);
        // u(t − n_k − j) sits at padded row t + NB − 1 − j.
        let ub: [&[R]; NB] = std::array::from_fn(|j| &up[(t + NB - 1 - j) * ni..][..ni]);
        for (o, yo) in y[t * d.out..(t + 1) * d.out].iter_mut().enumerate() {
            let p = o * ni;
            let bj: [&[R]; NB] = std::array::from_fn(|j| &bt[j * pairs + p..][..ni]);
            let aj: [&[R]; NA] = std::array::from_fn(|j| &at[j * pairs + p..][..ni]);
            // y_oi(t − 1 − j) sits at row NA + t − 1 − j of `ys`.
            let yj: [&[R]; NA] =
                std::array::from_fn(|j| &past[(NA + t - 1 - j) * pairs + p..][..ni]);
            let row = &mut now[p..p + ni];
            for (i, r) in row.iter_mut().enumerate() {
                let mut v = R::default();
                for j in 0..NB {
                    v += bj[j][i] * ub[j][i];
                }
                for j in 0..NA {
                    v -= aj[j][i] * yj[j][i];
                }
                *r = v;
            }
            *yo = sum_lanes(row);
        }
    }
}

fn forward_with<R: Real, const NB: usize, const NA: usize>(
    d: &Dims,
    u: &[R],
    bt: &[R],
    at: &[R],
    y: &mut [R],
) {
    let pairs = d.pairs();
    let mut ys = vec![R::default(); (NA + d.time) * pairs];
    let mut up = Vec::new();
    for s in 0..d.batch {
        padded_input(
            &u[s * d.time * d.inp..(s + 1) * d.time * d.inp],
            NB - 1 + d.nk,
            d.inp,
            &mut up,
        );
        let yo = &mut y[s * d.time * d.out..(s + 1) * d.time * d.out];
        filter_seq::<R, NB, NA>(d, &up, bt, at, &mut ys, yo);
    }
}

/// Forward pass: `y` (batch × time × out) from `u` (batch × time × in).
/// Panics unless `d.supported()` (the candle op checks it first).
pub fn forward<R: Real>(d: &Dims, u: &[R], b: &[R], a: &[R], y: &mut [R]) {
    let pairs = d.pairs();
    let (bt, at) = (transpose(b, pairs, d.nb), transpose(a, pairs, d.na));
    with_orders!(d, forward_with(d, u, &bt, &at, y))
}

/// Gradients of the loss with respect to the input, `b` and `a`.
pub struct Grads<R> {
    /// ∂L/∂u, (batch × time × in); empty when not requested.
    pub u: Vec<R>,
    /// ∂L/∂b, (out × in × n_b).
    pub b: Vec<R>,
    /// ∂L/∂a, (out × in × n_a).
    pub a: Vec<R>,
}

#[allow(clippy::too_many_arguments)]
fn backward_with<R: Real, const NB: usize, const NA: usize>(
    d: &Dims,
    u: &[R],
    bt: &[R],
    at: &[R],
    gy: &[R],
    want_u: bool,
    gbt: &mut [R],
    gat: &mut [R],
) -> Vec<R> {
    let (ni, pairs, lead) = (d.inp, d.pairs(), NB - 1 + d.nk);
    let mut ys = take((NA + d.time) * pairs);
    // z_oi(t) at row t; NA zero rows after the end stand for z(t ≥ T) = 0.
    let mut zs = take((d.time + NA) * pairs);
    let mut yscratch = take(d.time * d.out);
    let mut up = take(0);
    // ∂L/∂u of one sequence behind `lead` rows that collect the (discarded) t < 0 terms.
    let mut gup = take((lead + d.time) * ni);
    let mut gu = vec![R::default(); if want_u { u.len() } else { 0 }];
    for s in 0..d.batch {
        padded_input(
            &u[s * d.time * ni..(s + 1) * d.time * ni],
            lead,
            ni,
            &mut up,
        );
        filter_seq::<R, NB, NA>(d, &up, bt, at, &mut ys, &mut yscratch);
        gup.fill(R::default());
        let gys = &gy[s * d.time * d.out..(s + 1) * d.time * d.out];
        for t in (0..d.time).rev() {
            let (now, future) = zs.split_at_mut((t + 1) * pairs);
            let now = &mut now[t * pairs..];
            // ∂L/∂u(t − n_k − j) sits at padded row t + NB − 1 − j: row NB − 1 − j from t.
            let mut gurows = gup[t * ni..].chunks_exact_mut(ni);
            let gur: [&mut [R]; NB] = std::array::from_fn(|_| gurows.next().expect("NB rows"));
            let ub: [&[R]; NB] = std::array::from_fn(|j| &up[(t + NB - 1 - j) * ni..][..ni]);
            for (o, &g) in gys[t * d.out..(t + 1) * d.out].iter().enumerate() {
                let p = o * ni;
                let bj: [&[R]; NB] = std::array::from_fn(|j| &bt[j * pairs + p..][..ni]);
                let aj: [&[R]; NA] = std::array::from_fn(|j| &at[j * pairs + p..][..ni]);
                let zf: [&[R]; NA] = std::array::from_fn(|j| &future[j * pairs + p..][..ni]);
                let yj: [&[R]; NA] =
                    std::array::from_fn(|j| &ys[(NA + t - 1 - j) * pairs + p..][..ni]);
                let mut gbrows = gbt.chunks_exact_mut(pairs);
                let gb: [&mut [R]; NB] =
                    std::array::from_fn(|_| &mut gbrows.next().expect("NB")[p..p + ni]);
                let mut garows = gat.chunks_exact_mut(pairs);
                let ga: [&mut [R]; NA] =
                    std::array::from_fn(|_| &mut garows.next().expect("NA")[p..p + ni]);
                let z = &mut now[p..p + ni];
                for i in 0..ni {
                    // Adjoint recursion: z(t) = g(t) − Σ_j a_j z(t + j).
                    let mut zi = g;
                    for j in 0..NA {
                        zi -= aj[j][i] * zf[j][i];
                    }
                    z[i] = zi;
                    for j in 0..NA {
                        ga[j][i] -= zi * yj[j][i];
                    }
                    for j in 0..NB {
                        gb[j][i] += zi * ub[j][i];
                    }
                }
                if want_u {
                    for j in 0..NB {
                        for ((gv, &bv), &zv) in gur[NB - 1 - j].iter_mut().zip(bj[j]).zip(&*z) {
                            *gv += bv * zv;
                        }
                    }
                }
            }
        }
        if want_u {
            gu[s * d.time * ni..(s + 1) * d.time * ni].copy_from_slice(&gup[lead * ni..]);
        }
    }
    for v in [ys, zs, yscratch, up, gup] {
        give(v);
    }
    gu
}

/// Backward pass from the upstream gradient `gy` (batch × time × out). With `want_u` false the
/// input gradient is left empty (the input is data, e.g. the first block of a model).
/// Panics unless `d.supported()` (the candle op checks it first).
pub fn backward<R: Real>(d: &Dims, u: &[R], b: &[R], a: &[R], gy: &[R], want_u: bool) -> Grads<R> {
    let pairs = d.pairs();
    let (bt, at) = (transpose(b, pairs, d.nb), transpose(a, pairs, d.na));
    let mut gbt = vec![R::default(); pairs * d.nb];
    let mut gat = vec![R::default(); pairs * d.na];
    let gu = with_orders!(
        d,
        backward_with(d, u, &bt, &at, gy, want_u, &mut gbt, &mut gat)
    );
    Grads {
        u: gu,
        b: transpose(&gbt, d.nb, pairs),
        a: transpose(&gat, d.na, pairs),
    }
}
