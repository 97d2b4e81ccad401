//! A model with a payload head through the C ABI: `fs_feedforward` gives `deploy::feedforward`'s
//! commands, head included, bit for bit, and `fs_stepper_new` refuses it with `FS_ERR_INVALID`.

use deploy::payload::FEATURES;
use deploy::{Arch, PayloadHead};
use foresight_c::{
    fs_feedforward, fs_model_free, fs_model_load, fs_stepper_new, FsModel, FsStepper,
    FS_ERR_INVALID, FS_OK,
};
use std::ffi::CString;

#[test]
fn feedforward_applies_the_head_and_the_stepper_refuses_it() {
    let arm = robot::Model::baxter_left();
    let mut m = deploy::testing::model(Arch::Dwh, arm.nq(), 5);
    m.joints = arm.joint_names().to_vec();
    m.robot.limits = arm.limits().to_vec();
    // The constant feature (the last) only: every position command 0.02 rad up.
    let weights = (0..7 * FEATURES)
        .map(|i| {
            if i % FEATURES == FEATURES - 1 {
                0.02
            } else {
                0.0
            }
        })
        .collect();
    m.robot.payload_head = Some(PayloadHead {
        arm: arm.spec(),
        com: [0.0, 0.0, 0.05],
        radius: 0.04,
        weights,
    });
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.safetensors");
    m.save(&path).unwrap();

    let (t_len, n) = (40, 7);
    let mut d = traj::Trajectory::zeros(0.05, m.joints.clone(), t_len);
    for t in 0..t_len {
        for j in 0..n {
            let w = 0.5 + 0.1 * j as f64;
            d.pos[(t, j)] = 0.3 * (w * t as f64 * 0.05).sin() + 0.2;
            d.vel[(t, j)] = 0.3 * w * (w * t as f64 * 0.05).cos();
            d.acc[(t, j)] = -0.3 * w * w * (w * t as f64 * 0.05).sin();
        }
    }
    let rows = |x: &nalgebra::DMatrix<f64>| -> Vec<f64> {
        (0..t_len)
            .flat_map(|t| (0..n).map(move |j| x[(t, j)]))
            .collect()
    };
    let (pos, vel, acc) = (rows(&d.pos), rows(&d.vel), rows(&d.acc));
    let (mut cp, mut cv, mut ca) = (
        vec![0.0; t_len * n],
        vec![0.0; t_len * n],
        vec![0.0; t_len * n],
    );
    let mut clamped = 0usize;
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let (mut model, mut stepper): (*mut FsModel, *mut FsStepper) =
        (std::ptr::null_mut(), std::ptr::null_mut());
    // SAFETY: valid pointers and buffers of t_len × n values; the model is freed at the end.
    let (ff, st) = unsafe {
        assert_eq!(fs_model_load(c_path.as_ptr(), &mut model), FS_OK);
        let ff = fs_feedforward(
            model,
            t_len,
            pos.as_ptr(),
            vel.as_ptr(),
            acc.as_ptr(),
            false,
            cp.as_mut_ptr(),
            cv.as_mut_ptr(),
            ca.as_mut_ptr(),
            &mut clamped,
        );
        let st = fs_stepper_new(model, &mut stepper);
        fs_model_free(model);
        (ff, st)
    };
    assert_eq!(ff, FS_OK);
    assert_eq!(st, FS_ERR_INVALID);
    assert!(stepper.is_null());
    let net = deploy::Net::new(&m).unwrap();
    let (want, _) = deploy::feedforward(&net, &d, arm.limits()).unwrap();
    assert_eq!(
        (cp, cv, ca),
        (rows(&want.pos), rows(&want.vel), rows(&want.acc))
    );
    m.robot.payload_head = None;
    let (plain, _) = deploy::feedforward(&deploy::Net::new(&m).unwrap(), &d, arm.limits()).unwrap();
    assert!((want.pos[(10, 3)] - plain.pos[(10, 3)] - 0.02).abs() < 1e-12);
}
