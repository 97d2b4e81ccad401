//! A model with a command tail through the C ABI: `fs_model_tail` gives its samples H, and
//! `fs_feedforward` writes `deploy::feedforward`'s T + H commands bit for bit (raw output, which
//! has no tail, T).

use deploy::Arch;
use foresight_c::{fs_feedforward, fs_model_free, fs_model_load, fs_model_tail, FsModel, FS_OK};
use std::ffi::CString;

#[test]
fn feedforward_writes_the_tail_that_fs_model_tail_names() {
    let mut m = deploy::testing::model(Arch::FinDwh, 7, 2);
    m.robot.goal_blend = m.robot.goal_blend.with_tail(0.25);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tail.safetensors");
    m.save(&path).unwrap();

    let (t_len, n, h) = (40, 7, 5);
    let mut d = traj::Trajectory::zeros(0.05, m.joints.clone(), t_len);
    for t in 0..t_len {
        for j in 0..n {
            let (w, s) = (0.5 + 0.1 * j as f64, t as f64 * 0.05);
            d.pos[(t, j)] = 0.1 * (w * s).sin();
            d.vel[(t, j)] = 0.1 * w * (w * s).cos();
            d.acc[(t, j)] = -0.1 * w * w * (w * s).sin();
        }
    }
    let rows = |x: &nalgebra::DMatrix<f64>| -> Vec<f64> {
        (0..x.nrows())
            .flat_map(|t| (0..n).map(move |j| x[(t, j)]))
            .collect()
    };
    let (pos, vel, acc) = (rows(&d.pos), rows(&d.vel), rows(&d.acc));
    let out = || vec![f64::NAN; (t_len + h) * n];
    let (mut cp, mut cv, mut ca) = (out(), out(), out());
    let (mut rp, mut rv, mut ra) = (out(), out(), out());
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let mut model: *mut FsModel = std::ptr::null_mut();
    // SAFETY: valid pointers; inputs of t_len × n values, outputs of (t_len + h) × n; the model
    // is freed at the end.
    let (tail, ff, raw) = unsafe {
        assert_eq!(fs_model_load(c_path.as_ptr(), &mut model), FS_OK);
        let call = |raw: bool, p: &mut [f64], v: &mut [f64], a: &mut [f64]| {
            fs_feedforward(
                model,
                t_len,
                pos.as_ptr(),
                vel.as_ptr(),
                acc.as_ptr(),
                raw,
                p.as_mut_ptr(),
                v.as_mut_ptr(),
                a.as_mut_ptr(),
                std::ptr::null_mut(),
            )
        };
        let ff = call(false, &mut cp, &mut cv, &mut ca);
        let raw = call(true, &mut rp, &mut rv, &mut ra);
        let tail = fs_model_tail(model);
        fs_model_free(model);
        (tail, ff, raw)
    };
    assert_eq!((tail, ff, raw), (h, FS_OK, FS_OK));
    let net = deploy::Net::new(&m).unwrap();
    let (want, _) = deploy::feedforward(&net, &d, &m.robot.limits).unwrap();
    assert_eq!(want.len(), t_len + h);
    assert_eq!(
        (cp, cv, ca),
        (rows(&want.pos), rows(&want.vel), rows(&want.acc))
    );
    // Raw output has no tail: the last h rows are left as they were.
    assert!(rp[..t_len * n].iter().all(|v| v.is_finite()));
    assert!(rp[t_len * n..].iter().all(|v| v.is_nan()));
    // SAFETY: NULL is allowed.
    assert_eq!(unsafe { fs_model_tail(std::ptr::null()) }, 0);
}
