use deploy::window::window;
use deploy::{testing, Arch, Net};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let m = testing::model(Arch::FinDwh, 7, 1);
    let net = Net::new(&m).unwrap();
    let t_len = 80;
    let mut w = vec![0.0; (t_len - 1) * 42];
    let pos = nalgebra::DMatrix::from_fn(t_len, 7, |t, j| (0.1 * t as f64 + j as f64).sin());
    let vel = nalgebra::DMatrix::from_fn(t_len, 7, |t, j| (0.1 * t as f64 + j as f64).cos());
    let acc = -pos.clone();
    for t in 0..t_len - 1 {
        window(&pos, &vel, &acc, t, &mut w[t * 42..(t + 1) * 42]);
    }
    let mut y = vec![0.0; (t_len - 1) * 14];
    let mut ws = net.workspace();
    for _ in 0..3 {
        let times = (0..5000)
            .map(|_| {
                let t0 = Instant::now();
                net.run(&mut ws, &w, &mut y).unwrap();
                t0.elapsed().as_secs_f64()
            })
            .collect();
        println!("run median {:.1} us", 1e6 * median(times));
        let times = (0..5000)
            .map(|_| {
                let t0 = Instant::now();
                net.reset(&mut ws);
                for (a, b) in w.chunks_exact(42).zip(y.chunks_exact_mut(14)) {
                    net.step(&mut ws, a, b).unwrap();
                }
                t0.elapsed().as_secs_f64()
            })
            .collect();
        println!("steps median {:.1} us", 1e6 * median(times));
    }
}
