//! `fs_stepper_step`, `fs_stepper_step_points`, `fs_stepper_set_end` and `fs_stepper_reset`
//! make no allocation, on success and on every failure (a NaN, a short window, a NULL stepper,
//! an end set too late), counted per thread by
//! `allocation-counter`'s global allocator; the
//! failure's message is put into words only when `fs_last_error` asks.

use foresight_c::{
    fs_last_error, fs_model_free, fs_model_load, fs_stepper_free, fs_stepper_new, fs_stepper_reset,
    fs_stepper_set_end, fs_stepper_step, fs_stepper_step_points, FsModel, FsStepper,
    FS_ERR_INVALID, FS_ERR_NON_FINITE, FS_ERR_NULL, FS_ERR_SIZE, FS_OK,
};
use std::ffi::{CStr, CString};

/// Allocations (reallocations included) made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    allocation_counter::measure(f).count_total
}

fn last_error() -> String {
    let p = fs_last_error();
    assert!(!p.is_null());
    // SAFETY: a NUL-terminated message valid until the next call.
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

#[test]
fn a_step_makes_no_allocator_call_even_when_it_fails() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.safetensors");
    deploy::testing::model(deploy::Arch::FinDwh, 7, 4)
        .save(&path)
        .unwrap();
    let c_path = CString::new(path.to_str().unwrap()).unwrap();
    let (mut model, mut stepper): (*mut FsModel, *mut FsStepper) =
        (std::ptr::null_mut(), std::ptr::null_mut());
    // SAFETY: valid pointers throughout; the handles are freed at the end.
    unsafe {
        assert_eq!(fs_model_load(c_path.as_ptr(), &mut model), FS_OK);
        assert_eq!(fs_stepper_new(model, &mut stepper), FS_OK);
    }
    // No lead: three points a window (t, t + 1 for the model, t + 2 for the acceleration).
    let window: Vec<f64> = (0..63).map(|k| (k as f64 * 0.3).sin()).collect();
    let mut nan = window.clone();
    nan[9] = f64::NAN;
    let rows: Vec<f64> = (0..63).map(|k| (k as f64 * 0.2).cos()).collect();
    let mut cmd = [0.0; 21];
    let mut clamped = 0usize;
    let mut codes = [0; 8];
    let n = allocations(|| {
        // SAFETY: live handles, buffers of the lengths given.
        unsafe {
            fs_stepper_reset(stepper);
            codes[5] = fs_stepper_set_end(stepper, 150, 0.5);
            for _ in 0..100 {
                codes[0] = fs_stepper_step(
                    stepper,
                    window.as_ptr(),
                    63,
                    cmd.as_mut_ptr(),
                    21,
                    &mut clamped,
                );
                codes[6] = fs_stepper_step_points(
                    stepper,
                    3,
                    7,
                    rows.as_ptr(),
                    rows[21..].as_ptr(),
                    rows[42..].as_ptr(),
                    cmd.as_mut_ptr(),
                    21,
                    &mut clamped,
                );
            }
            codes[1] = fs_stepper_step(
                stepper,
                nan.as_ptr(),
                63,
                cmd.as_mut_ptr(),
                21,
                &mut clamped,
            );
            codes[2] = fs_stepper_step(
                stepper,
                window.as_ptr(),
                62,
                cmd.as_mut_ptr(),
                21,
                &mut clamped,
            );
            codes[3] = fs_stepper_step(
                stepper,
                window.as_ptr(),
                63,
                cmd.as_mut_ptr(),
                20,
                std::ptr::null_mut(),
            );
            codes[7] = fs_stepper_set_end(stepper, 150, 0.5);
            codes[4] = fs_stepper_step(
                std::ptr::null_mut(),
                window.as_ptr(),
                63,
                cmd.as_mut_ptr(),
                21,
                &mut clamped,
            );
        }
    });
    assert_eq!(n, 0, "allocator calls in the step");
    assert!(allocations(|| drop(std::hint::black_box(vec![0u8; 8]))) >= 1);
    assert_eq!(
        codes,
        [
            FS_OK,
            FS_ERR_NON_FINITE,
            FS_ERR_SIZE,
            FS_ERR_SIZE,
            FS_ERR_NULL,
            FS_OK,
            FS_OK,
            FS_ERR_INVALID
        ]
    );
    assert_eq!(last_error(), "argument `stepper` is NULL");
    // SAFETY: live handles, then freed once.
    unsafe {
        fs_stepper_step(
            stepper,
            nan.as_ptr(),
            63,
            cmd.as_mut_ptr(),
            21,
            &mut clamped,
        );
        assert_eq!(
            last_error(),
            "non-finite value in input window at row 0, column 9"
        );
        assert_eq!(
            last_error(),
            "non-finite value in input window at row 0, column 9"
        );
        fs_stepper_free(stepper);
        fs_model_free(model);
    }
}
