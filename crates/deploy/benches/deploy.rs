//! Speed of deployment inference (`cargo bench -p deploy`), FIN-DWH over 7 joints:
//! - one 80-point trajectory (79 windows) through `Net::run` (blocks of windows), against the
//!   same windows through `Net::step` one at a time, in the same run;
//! - one streaming step (`Stepper::step`: one window in, one clamped command out): median and
//!   p99.9 over 200,000 steps timed one by one, and the allocator calls made by all of them;
//! - `feedforward()` on the 80-point trajectory (model, filter, goal blend, limits), the native
//!   side of the Python call-overhead comparison (`python/benches/overhead.py`).
//!
//! The model is seeded (`deploy::testing`) unless `FORESIGHT_BENCH_MODEL` names a model file
//! (the Python comparison uses a trained one). Plain bench binary: medians of many runs.

use deploy::window::window;
use deploy::{feedforward, testing, Arch, ModelFile, Net, Stepper};
use nalgebra::DMatrix;
use std::hint::black_box;
use std::time::Instant;
use traj::Trajectory;

/// The q-quantile of `v` (sorted in place).
fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Microseconds per call of `f`, one timing per call, `n` calls.
fn times(n: usize, mut f: impl FnMut()) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            f();
            1e6 * t0.elapsed().as_secs_f64()
        })
        .collect()
}

/// An 80-point motion of Baxter's left arm around a reachable pose, every 0.05 s.
fn desired(joints: Vec<String>) -> Trajectory {
    let q0 = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0];
    let s = |t: usize, j: usize| (1.0 + 0.2 * j as f64) * 0.05 * t as f64 + 0.4 * j as f64;
    let w = |j: usize| 1.0 + 0.2 * j as f64;
    Trajectory {
        dt: 0.05,
        joints,
        pos: DMatrix::from_fn(80, 7, |t, j| q0[j] + 0.3 * s(t, j).sin()),
        vel: DMatrix::from_fn(80, 7, |t, j| 0.3 * w(j) * s(t, j).cos()),
        acc: DMatrix::from_fn(80, 7, |t, j| -0.3 * w(j) * w(j) * s(t, j).sin()),
    }
}

fn main() {
    let model = match std::env::var_os("FORESIGHT_BENCH_MODEL") {
        Some(p) => ModelFile::load(std::path::Path::new(&p)).expect("FORESIGHT_BENCH_MODEL"),
        None => testing::model(Arch::FinDwh, 7, 1),
    };
    assert_eq!(model.arch, Arch::FinDwh, "the bench times FIN-DWH");
    let net = Net::new(&model).expect("model");
    let d = desired(model.joints.clone());
    let mut w = vec![0.0; 79 * 42];
    for (t, row) in w.chunks_exact_mut(42).enumerate() {
        window(&d.pos, &d.vel, &d.acc, d.len(), t, 1, row);
    }
    let mut y = vec![0.0; 79 * 14];
    let mut ws = net.workspace();

    // Alternate the two forms so machine drift hits both alike.
    let (mut run, mut steps) = (Vec::new(), Vec::new());
    for _ in 0..10 {
        run.extend(times(1000, || {
            net.run(&mut ws, black_box(&w), &mut y).expect("run")
        }));
        steps.extend(times(1000, || {
            net.reset(&mut ws);
            for (a, b) in w.chunks_exact(42).zip(y.chunks_exact_mut(14)) {
                net.step(&mut ws, black_box(a), b).expect("step");
            }
        }));
    }
    let (run_med, steps_med) = (quantile(&mut run, 0.5), quantile(&mut steps, 0.5));
    println!(
        "fin_dwh, one 80-point trajectory (79 windows): Net::run median {run_med:.1} µs \
         (p10 {:.1}, p90 {:.1}); one Net::step per window {steps_med:.1} µs; ratio {:.2}",
        quantile(&mut run, 0.1),
        quantile(&mut run, 0.9),
        run_med / steps_med
    );

    let mut stepper = Stepper::from_model(&model).expect("stepper");
    let wl = stepper.window_len();
    let mut sw = vec![0.0; 79 * wl];
    for (t, row) in sw.chunks_exact_mut(wl).enumerate() {
        stepper.window_of(&d, t, row).expect("window");
    }
    let decel = deploy::GoalBlend::decel_s(&d);
    let mut cmd = vec![0.0; stepper.command_len()];
    let mut clamped = 0;
    let mut step = Vec::with_capacity(200_000);
    let counted = allocation_counter::measure(|| {
        for k in 0..step.capacity() {
            let t0 = Instant::now();
            if k % 79 == 0 {
                stepper.reset();
                stepper.set_end(80, decel).expect("end");
            }
            let win = &sw[(k % 79) * wl..(k % 79 + 1) * wl];
            clamped += stepper
                .step(black_box(win), &mut cmd)
                .expect("step")
                .total();
            step.push(1e6 * t0.elapsed().as_secs_f64());
        }
    });
    let calls = counted.count_total;
    println!(
        "fin_dwh, one streaming step (Stepper::step, lead {} s, end set, clamped): median {:.2} \
         µs, p99 {:.2} µs, p99.9 {:.2} µs, max {:.1} µs over {} steps; allocations {calls}; \
         {clamped} clamps",
        model.lead_s,
        quantile(&mut step, 0.5),
        quantile(&mut step, 0.99),
        quantile(&mut step, 0.999),
        quantile(&mut step, 1.0),
        step.len()
    );

    let mut ff = times(3000, || {
        black_box(feedforward(&net, black_box(&d), &model.robot.limits).expect("feedforward"));
    });
    println!(
        "fin_dwh, feedforward() of one 80-point trajectory (model, filter, blend, limits): \
         median {:.1} µs",
        quantile(&mut ff, 0.5)
    );
}
