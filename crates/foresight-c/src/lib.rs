//! The C ABI of `deploy`, for C and C++ control stacks (a ros2_control controller, a robot's
//! own real-time loop). The header is `include/foresight.h`, generated from this file by
//! cbindgen and checked to be current by this crate's `header` test.
//!
//! - A model: [`fs_model_load`] (a `.safetensors` model file) gives an opaque handle;
//!   [`fs_model_joint_count`], [`fs_model_joint_name`], [`fs_model_dt`] and
//!   [`fs_model_limit`] describe it; [`fs_model_free`] releases it.
//! - Batch feed-forward: [`fs_feedforward`] turns a desired trajectory (T × N row-major
//!   buffers of positions (rad), velocities (rad/s) and accelerations (rad/s²), sampled at the
//!   model's dt) into command positions and velocities, with the same filter, goal blend and
//!   joint limits as the `foresight feedforward` command, or raw; T + [`fs_model_tail`] of
//!   them for a model with a command tail.
//! - Streaming: [`fs_stepper_new`] gives a stepper owning a copy of the network;
//!   [`fs_stepper_step`] (a window of [`fs_stepper_points`] desired points, 3N values each) or
//!   [`fs_stepper_step_points`] (the same points as row-major arrays) writes the clamped
//!   command for t + 1 (positions, velocities, accelerations), feed-forward's without its
//!   filter; [`fs_stepper_reset`] starts a new trajectory and [`fs_stepper_set_end`] (or
//!   [`fs_stepper_set_end_for`], from its velocities) says where it ends (for the goal blend); [`fs_stepper_free`] releases it. A step allocates nothing, takes no lock and
//!   does not unwind into C, on success and on failure alike (tested with a counting
//!   allocator), so it may run in a real-time thread.
//!
//! Every function returns an `FS_*` status (0 = `FS_OK`) or a plain value; on failure
//! [`fs_last_error`] gives the message, the one the `foresight` command prints for the same
//! error. Every entry point catches panics (`FS_ERR_PANIC`) so none crosses into C.
//! Threads: a model may be used from several threads at once (it is read-only); a stepper
//! by one thread at a time.
//!
//! A crate of its own rather than a module of `deploy`: the `cdylib` and `staticlib` targets
//! would otherwise be built for every crate that links `deploy` (the trainer, the evaluation,
//! the CLI), and `deploy` itself stays free of `unsafe`.

use deploy::{feedforward, feedforward_raw, DeployError, ModelFile, Net, StepFault, Stepper};
use nalgebra::DMatrix;
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use traj::Trajectory;

/// Success.
pub const FS_OK: i32 = 0;
/// A pointer argument that must not be NULL is NULL.
pub const FS_ERR_NULL: i32 = 1;
/// A file could not be read (missing, not readable).
pub const FS_ERR_IO: i32 = 2;
/// The file is not a valid Foresight model (wrong format, version, tensors or metadata).
pub const FS_ERR_MODEL: i32 = 3;
/// The model is a forward model (FIN): it predicts arm states, it gives no commands.
pub const FS_ERR_FORWARD_MODEL: i32 = 4;
/// A buffer or count does not fit the model (wrong length, joint index out of range).
pub const FS_ERR_SIZE: i32 = 5;
/// A non-finite value in the input or the model's output.
pub const FS_ERR_NON_FINITE: i32 = 6;
/// Any other invalid input (a path that is not valid text, a trajectory the filter refuses).
pub const FS_ERR_INVALID: i32 = 7;
/// An internal error: a panic, caught at the boundary.
pub const FS_ERR_PANIC: i32 = 8;

/// A loaded model (opaque).
pub struct FsModel {
    file: ModelFile,
    net: Net,
    names: Vec<CString>,
}

/// A streaming stepper (opaque): its own copy of the network, its state and the joint limits.
pub struct FsStepper {
    stepper: Stepper,
}

/// One joint's limits, as the model file records them.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FsJointLimit {
    /// Lower position bound (rad); -infinity when unbounded.
    pub lower: f64,
    /// Upper position bound (rad); +infinity when unbounded.
    pub upper: f64,
    /// Speed limit (rad/s).
    pub velocity: f64,
    /// Torque limit (N m).
    pub effort: f64,
    /// Acceleration limit (rad/s²); NaN when the robot's documentation gives none.
    pub acceleration: f64,
}

/// Why a call failed, before it is turned into a status and a message.
enum Failure {
    /// A NULL argument, by name.
    Null(&'static str),
    /// A step's fault (no allocation).
    Fault(StepFault),
    /// Anything else, with its status.
    Error(i32, String),
}

impl From<DeployError> for Failure {
    fn from(e: DeployError) -> Failure {
        let code = match &e {
            DeployError::Record(record::RecordError::Io { .. }) => FS_ERR_IO,
            DeployError::Record(_)
            | DeployError::BadFile { .. }
            | DeployError::Version { .. }
            | DeployError::Param { .. } => FS_ERR_MODEL,
            DeployError::ForwardModel { .. } => FS_ERR_FORWARD_MODEL,
            DeployError::Data(_) => FS_ERR_SIZE,
            DeployError::NonFinite { .. }
            | DeployError::Traj(traj::TrajError::NonFiniteSample { .. }) => FS_ERR_NON_FINITE,
            DeployError::Traj(_)
            | DeployError::OutsideLimits { .. }
            | DeployError::NotStreamable => FS_ERR_INVALID,
        };
        Failure::Error(code, e.to_string())
    }
}

fn fault_code(f: StepFault) -> i32 {
    match f {
        StepFault::Length { .. } | StepFault::Points { .. } | StepFault::Joints { .. } => {
            FS_ERR_SIZE
        }
        StepFault::NonFinite { .. } => FS_ERR_NON_FINITE,
        StepFault::End { .. } => FS_ERR_INVALID,
    }
}

/// The last failure on this thread that has not been put into words yet. Plain values, so a
/// failing step records its failure without allocating.
#[derive(Clone, Copy)]
enum Pending {
    Null(&'static str),
    Fault(StepFault),
}

thread_local! {
    static PENDING: Cell<Option<Pending>> = const { Cell::new(None) };
    static MESSAGE: RefCell<Option<CString>> = const { RefCell::new(None) };
}

fn set_message(text: String) {
    PENDING.with(|p| p.set(None));
    let text = CString::new(text.replace('\0', " ")).unwrap_or_default();
    MESSAGE.with(|m| *m.borrow_mut() = Some(text));
}

/// Runs one entry point's body: catches a panic, records the failure, returns the status.
fn boundary(f: impl FnOnce() -> Result<(), Failure>) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => FS_OK,
        Ok(Err(Failure::Null(what))) => {
            PENDING.with(|p| p.set(Some(Pending::Null(what))));
            FS_ERR_NULL
        }
        Ok(Err(Failure::Fault(fault))) => {
            PENDING.with(|p| p.set(Some(Pending::Fault(fault))));
            fault_code(fault)
        }
        Ok(Err(Failure::Error(code, text))) => {
            set_message(text);
            code
        }
        Err(_) => {
            set_message("internal error: a panic was caught at the C boundary".into());
            FS_ERR_PANIC
        }
    }
}

/// A reference from a pointer that must not be NULL.
///
/// # Safety
/// `p` is NULL or points to a live `T` not mutated elsewhere for `'a`.
unsafe fn get<'a, T>(p: *const T, what: &'static str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { p.as_ref() }.ok_or(Failure::Null(what))
}

/// A mutable reference from a pointer that must not be NULL.
///
/// # Safety
/// `p` is NULL or points to a live `T` used by no one else for `'a`.
unsafe fn get_mut<'a, T>(p: *mut T, what: &'static str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract.
    unsafe { p.as_mut() }.ok_or(Failure::Null(what))
}

/// A slice of `len` values from a pointer that must not be NULL.
///
/// # Safety
/// `p` is NULL or points to `len` readable values.
unsafe fn slice<'a>(p: *const f64, len: usize, what: &'static str) -> Result<&'a [f64], Failure> {
    if p.is_null() {
        return Err(Failure::Null(what));
    }
    // SAFETY: non-NULL, and the caller's contract gives `len` values.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// A mutable slice of `len` values from a pointer that must not be NULL.
///
/// # Safety
/// `p` is NULL or points to `len` writable values no one else uses.
unsafe fn slice_mut<'a>(
    p: *mut f64,
    len: usize,
    what: &'static str,
) -> Result<&'a mut [f64], Failure> {
    if p.is_null() {
        return Err(Failure::Null(what));
    }
    // SAFETY: non-NULL, and the caller's contract gives `len` values.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

fn path_of(path: &CStr) -> Result<PathBuf, Failure> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        Ok(PathBuf::from(std::ffi::OsStr::from_bytes(path.to_bytes())))
    }
    #[cfg(not(unix))]
    {
        path.to_str()
            .map(PathBuf::from)
            .map_err(|_| Failure::Error(FS_ERR_INVALID, "model path is not valid UTF-8".into()))
    }
}

/// The message of the last failed call on this thread, or NULL if none failed yet. The text
/// stays valid until the next Foresight call on this thread.
#[no_mangle]
pub extern "C" fn fs_last_error() -> *const c_char {
    let pending = PENDING.with(|p| p.take());
    match pending {
        Some(Pending::Null(what)) => set_message(format!("argument `{what}` is NULL")),
        Some(Pending::Fault(f)) => set_message(f.to_string()),
        None => {}
    }
    MESSAGE.with(|m| m.borrow().as_ref().map_or(std::ptr::null(), |s| s.as_ptr()))
}

/// Loads the model file at `path` (NUL-terminated) into `*out`.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `out` is NULL or writable. On success `*out`
/// owns the model: release it with `fs_model_free`.
#[no_mangle]
pub unsafe extern "C" fn fs_model_load(path: *const c_char, out: *mut *mut FsModel) -> i32 {
    boundary(|| {
        if path.is_null() {
            return Err(Failure::Null("path"));
        }
        // SAFETY: non-NULL, and NUL-terminated by the contract.
        let path = path_of(unsafe { CStr::from_ptr(path) })?;
        // SAFETY: the contract.
        let out = unsafe { get_mut(out, "out") }?;
        let file = ModelFile::load(&path)?;
        let net = Net::new(&file)?;
        let names = file
            .joints
            .iter()
            .map(|j| CString::new(j.as_str()).unwrap_or_default())
            .collect();
        *out = Box::into_raw(Box::new(FsModel { file, net, names }));
        Ok(())
    })
}

/// Releases a model (NULL is ignored). Steppers made from it stay usable.
///
/// # Safety
/// `model` is NULL or came from `fs_model_load` and is not used again.
#[no_mangle]
pub unsafe extern "C" fn fs_model_free(model: *mut FsModel) {
    let _ = catch_unwind(|| {
        if !model.is_null() {
            // SAFETY: the contract: it came from `Box::into_raw` in `fs_model_load`.
            drop(unsafe { Box::from_raw(model) });
        }
    });
}

/// Number of joints N (0 for NULL).
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn fs_model_joint_count(model: *const FsModel) -> usize {
    // SAFETY: the contract.
    unsafe { model.as_ref() }.map_or(0, |m| m.names.len())
}

/// Name of joint `joint` (0-based, in the model's column order), valid as long as the model,
/// or NULL when `model` is NULL or `joint` ≥ N.
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn fs_model_joint_name(model: *const FsModel, joint: usize) -> *const c_char {
    // SAFETY: the contract.
    let name = unsafe { model.as_ref() }.and_then(|m| m.names.get(joint));
    name.map_or(std::ptr::null(), |n| n.as_ptr())
}

/// Sample period the model was trained at (s); NaN for NULL. Buffers given to
/// `fs_feedforward` and windows given to a stepper are sampled at this period.
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn fs_model_dt(model: *const FsModel) -> f64 {
    // SAFETY: the contract.
    unsafe { model.as_ref() }.map_or(f64::NAN, |m| m.file.dt)
}

/// Samples of the model's command tail, H (0 for NULL and for a model without one): for T
/// desired points `fs_feedforward` writes T + H commands, the desired trajectory held H points
/// at its goal, and a stepper with its end set sends as many (`GoalBlend::tail_s` in the
/// model file).
///
/// # Safety
/// `model` is NULL or a live model.
#[no_mangle]
pub unsafe extern "C" fn fs_model_tail(model: *const FsModel) -> usize {
    // SAFETY: the contract.
    unsafe { model.as_ref() }.map_or(0, |m| m.net.tail())
}

/// Writes the limits of joint `joint` recorded in the model file into `*out`.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn fs_model_limit(
    model: *const FsModel,
    joint: usize,
    out: *mut FsJointLimit,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let (m, out) = unsafe { (get(model, "model")?, get_mut(out, "out")?) };
        let n = m.names.len();
        let l = m.file.robot.limits.get(joint).ok_or_else(|| {
            Failure::Error(
                FS_ERR_SIZE,
                format!("joint {joint} of a model with {n} joints"),
            )
        })?;
        *out = FsJointLimit {
            lower: l.lower,
            upper: l.upper,
            velocity: l.velocity,
            effort: l.effort,
            acceleration: l.acceleration.unwrap_or(f64::NAN),
        };
        Ok(())
    })
}

/// Feed-forward commands for a desired trajectory of `samples` points, as `foresight
/// feedforward` computes them: `pos`, `vel`, `acc` are `samples` × N row-major (rad, rad/s,
/// rad/s²; sample t, joint j at `[t * N + j]`), sampled at the model's dt; `cmd_pos`,
/// `cmd_vel` and `cmd_acc` receive the commands in the same layout, `samples` + H of them for
/// a model with a command tail of H samples (`fs_model_tail`; raw output has none). Unless
/// `raw`, the learned correction is advanced by the model's lead (`lead_s`), the commands are
/// smoothed
/// (Savitzky–Golay), blended onto the goal, given the acceleration that matches
/// the velocity command (θ̈d + d/dt(θ̇f − θ̇d), for the controller's inverse dynamics), given
/// the model's payload head's offsets when it has one, and clamped into the model's joint
/// limits, and
/// `*clamped` (when not NULL) receives the number of clamped values; `raw` gives the network's
/// output alone (`*clamped` = 0, `cmd_acc` = `acc`), not clamped but refused with `FS_ERR_INVALID` when a value
/// lies outside the joint limits. Allocates: call it outside a real-time loop.
///
/// # Safety
/// `model` is NULL or a live model; each input buffer is NULL or holds `samples` × N values,
/// each output buffer (`samples` + `fs_model_tail(model)`) × N (`samples` × N when `raw`);
/// `clamped` is NULL or writable.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fs_feedforward(
    model: *const FsModel,
    samples: usize,
    pos: *const f64,
    vel: *const f64,
    acc: *const f64,
    raw: bool,
    cmd_pos: *mut f64,
    cmd_vel: *mut f64,
    cmd_acc: *mut f64,
    clamped: *mut usize,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let m = unsafe { get(model, "model") }?;
        let n = m.names.len();
        let len = samples.checked_mul(n).ok_or_else(|| {
            Failure::Error(FS_ERR_SIZE, format!("{samples} samples of {n} joints"))
        })?;
        // SAFETY: the contract: `samples` × N values each.
        let (p, v, a) = unsafe {
            (
                slice(pos, len, "pos")?,
                slice(vel, len, "vel")?,
                slice(acc, len, "acc")?,
            )
        };
        let tail = if raw { 0 } else { m.net.tail() };
        let out = samples
            .checked_add(tail)
            .and_then(|t| t.checked_mul(n))
            .ok_or_else(|| {
                Failure::Error(
                    FS_ERR_SIZE,
                    format!("{samples} + {tail} samples of {n} joints"),
                )
            })?;
        // SAFETY: the contract: (`samples` + tail) × N values each.
        let (cp, cv, ca) = unsafe {
            (
                slice_mut(cmd_pos, out, "cmd_pos")?,
                slice_mut(cmd_vel, out, "cmd_vel")?,
                slice_mut(cmd_acc, out, "cmd_acc")?,
            )
        };
        let matrix = |x: &[f64]| DMatrix::from_row_slice(samples, n, x);
        let desired = Trajectory {
            dt: m.file.dt,
            joints: m.file.joints.clone(),
            pos: matrix(p),
            vel: matrix(v),
            acc: matrix(a),
        };
        let (cmd, total) = if raw {
            (feedforward_raw(&m.net, &desired, &m.file.robot.limits)?, 0)
        } else {
            let (cmd, report) = feedforward(&m.net, &desired, &m.file.robot.limits)?;
            (cmd, report.total())
        };
        for (dst, src) in [(cp, &cmd.pos), (cv, &cmd.vel), (ca, &cmd.acc)] {
            for (t, row) in dst.chunks_exact_mut(n.max(1)).enumerate() {
                for (j, d) in row.iter_mut().enumerate() {
                    *d = src[(t, j)];
                }
            }
        }
        // SAFETY: the contract.
        if let Some(c) = unsafe { clamped.as_mut() } {
            *c = total;
        }
        Ok(())
    })
}

/// A stepper at rest for `model` into `*out`, clamping into the model's joint limits. Refuses
/// a forward model (`FS_ERR_FORWARD_MODEL`) and a model with a payload head, whose features
/// need the whole trajectory (`FS_ERR_INVALID`: use `fs_feedforward`).
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or writable. On success `*out` owns the
/// stepper: release it with `fs_stepper_free`.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_new(model: *const FsModel, out: *mut *mut FsStepper) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let (m, out) = unsafe { (get(model, "model")?, get_mut(out, "out")?) };
        let stepper = Stepper::new(m.net.clone(), m.file.robot.limits.clone())?;
        *out = Box::into_raw(Box::new(FsStepper { stepper }));
        Ok(())
    })
}

/// Desired points one stepper window holds (0 for NULL): t … t + k + D, where k is the model's
/// lookahead and D = ceil(lead / dt) + 1 the samples the stream runs behind its newest point
/// (for the correction lead and the matching acceleration). A window is 3N values per point.
///
/// # Safety
/// `stepper` is NULL or a live stepper.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_points(stepper: *const FsStepper) -> usize {
    // SAFETY: the contract.
    unsafe { stepper.as_ref() }.map_or(0, |s| s.stepper.points())
}

/// One tick: the window at t (`window_len` = 3N · `fs_stepper_points` values: θ, θ̇, θ̈ of
/// the desired points t, t + 1, …, N joints each, a point past the trajectory's end
/// repeating its final point; rad, rad/s, rad/s²; a caller that keeps each desired point as
/// 3N contiguous values passes a slice of its buffer) → the command for t + 1 in `cmd`
/// (`cmd_len` = 3N values: positions (rad), velocities (rad/s), accelerations (rad/s²)),
/// clamped into the joint limits; `*clamped` (when not NULL) receives the number of values
/// clamped. The command is feed-forward's without its Savitzky–Golay filter: the correction
/// led, the acceleration matched and, once `fs_stepper_set_end` has told where the trajectory
/// ends, blended onto the goal (without it, hold the desired goal after the last point).
/// Real-time safe: no allocation, no lock, no panic.
///
/// # Safety
/// `stepper` is NULL or a live stepper used by this thread alone; `window` is NULL or holds
/// `window_len` values; `cmd` is NULL or holds `cmd_len` writable values; `clamped` is NULL
/// or writable.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_step(
    stepper: *mut FsStepper,
    window: *const f64,
    window_len: usize,
    cmd: *mut f64,
    cmd_len: usize,
    clamped: *mut usize,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let s = unsafe { get_mut(stepper, "stepper") }?;
        // SAFETY: the contract.
        let (w, c) = unsafe {
            (
                slice(window, window_len, "window")?,
                slice_mut(cmd, cmd_len, "cmd")?,
            )
        };
        let n = s.stepper.step(w, c).map_err(Failure::Fault)?;
        // SAFETY: the contract.
        if let Some(out) = unsafe { clamped.as_mut() } {
            *out = n.total();
        }
        Ok(())
    })
}

/// `fs_stepper_step` from the desired points t … t + `points` − 1 (`points` =
/// `fs_stepper_points`) given as three row-major `points` × `joints` buffers of positions,
/// velocities and accelerations (a wrong count is `FS_ERR_SIZE`). Real-time safe.
///
/// # Safety
/// As `fs_stepper_step`; `pos`, `vel` and `acc` are NULL or hold `points` × `joints` values.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fs_stepper_step_points(
    stepper: *mut FsStepper,
    points: usize,
    joints: usize,
    pos: *const f64,
    vel: *const f64,
    acc: *const f64,
    cmd: *mut f64,
    cmd_len: usize,
    clamped: *mut usize,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let s = unsafe { get_mut(stepper, "stepper") }?;
        if joints != s.stepper.limits().len() {
            return Err(Failure::Fault(StepFault::Joints {
                got: joints,
                need: s.stepper.limits().len(),
            }));
        }
        if points != s.stepper.points() {
            return Err(Failure::Fault(StepFault::Points {
                got: points,
                values: s.stepper.window_len(),
            }));
        }
        let values = points * joints;
        // SAFETY: the contract: `points` × `joints` values each.
        let (p, v, a) = unsafe {
            (
                slice(pos, values, "pos")?,
                slice(vel, values, "vel")?,
                slice(acc, values, "acc")?,
            )
        };
        // SAFETY: the contract.
        let c = unsafe { slice_mut(cmd, cmd_len, "cmd") }?;
        let n = s.stepper.step_rows(p, v, a, c).map_err(Failure::Fault)?;
        // SAFETY: the contract.
        if let Some(out) = unsafe { clamped.as_mut() } {
            *out = n.total();
        }
        Ok(())
    })
}

/// Tells the stepper where its trajectory ends: `t_len` points (at least 2), whose final
/// deceleration lasts `decel_s` seconds (from the last point where the joint speed stops
/// falling towards the end). The commands are then blended onto the goal by the model file's
/// rule, as `fs_feedforward` does; with a command tail (`fs_model_tail`: H) that is H points
/// past the end, so keep stepping, the final point repeated, until T + H − 1 commands have
/// followed the first. Call it after `fs_stepper_reset` and before the blend would
/// start; a late call, a `t_len` below 2 or a `decel_s` that is not finite and ≥ 0 is
/// `FS_ERR_INVALID` and leaves the stepper as it was. Real-time safe.
///
/// # Safety
/// `stepper` is NULL or a live stepper used by this thread alone.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_set_end(
    stepper: *mut FsStepper,
    t_len: usize,
    decel_s: f64,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let s = unsafe { get_mut(stepper, "stepper") }?;
        s.stepper.set_end(t_len, decel_s).map_err(Failure::Fault)
    })
}

/// `fs_stepper_set_end` for a trajectory given by its desired velocities (rad/s): `vel` holds
/// `t_len` × `joints` values, row-major, at the model's dt; the final deceleration is measured
/// from them by the rule `fs_feedforward` applies. `FS_ERR_SIZE` when `joints` is not the
/// model's; otherwise as `fs_stepper_set_end`. Real-time safe.
///
/// # Safety
/// `stepper` is NULL or a live stepper used by this thread alone; `vel` is NULL or holds
/// `t_len` × `joints` values.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_set_end_for(
    stepper: *mut FsStepper,
    t_len: usize,
    joints: usize,
    vel: *const f64,
) -> i32 {
    boundary(|| {
        // SAFETY: the contract.
        let s = unsafe { get_mut(stepper, "stepper") }?;
        let need = s.stepper.limits().len();
        let values = match t_len.checked_mul(joints) {
            Some(v) if joints == need => v,
            _ => return Err(Failure::Fault(StepFault::Joints { got: joints, need })),
        };
        // SAFETY: the contract: `t_len` × `joints` values.
        let v = unsafe { slice(vel, values, "vel") }?;
        s.stepper.set_end_for(v).map_err(Failure::Fault)
    })
}

/// Back to rest for a new trajectory (zero filter and hidden state). NULL is ignored.
/// Real-time safe.
///
/// # Safety
/// `stepper` is NULL or a live stepper used by this thread alone.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_reset(stepper: *mut FsStepper) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the contract.
        if let Some(s) = unsafe { stepper.as_mut() } {
            s.stepper.reset();
        }
    }));
}

/// Releases a stepper (NULL is ignored).
///
/// # Safety
/// `stepper` is NULL or came from `fs_stepper_new` and is not used again.
#[no_mangle]
pub unsafe extern "C" fn fs_stepper_free(stepper: *mut FsStepper) {
    let _ = catch_unwind(|| {
        if !stepper.is_null() {
            // SAFETY: the contract: it came from `Box::into_raw` in `fs_stepper_new`.
            drop(unsafe { Box::from_raw(stepper) });
        }
    });
}
