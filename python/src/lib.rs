//! `foresight._native`: the `deploy` crate for Python (pyo3, numpy). The Python package
//! `foresight` re-exports [`Model`], [`Stream`] and [`window`] and adds the ROS helper in
//! pure Python (`foresight/ros.py`); the stubs are in `foresight/_native.pyi`.
//!
//! [`Model::feedforward`] calls `deploy::feedforward` (or `deploy::feedforward_raw` for
//! `raw=True`, which refuses a command outside the joint limits), the functions `foresight
//! feedforward` calls, so it gives the command's numbers bit for bit. [`Model::clamp`] and
//! [`Model::check_limits`] apply the same limit rule to commands reshaped afterwards (the ROS
//! helper's resampling). Errors become Python exceptions with the command's message: a
//! missing file `FileNotFoundError`, an unreadable one `PermissionError` or `OSError`, anything else
//! `ValueError`. The numerical work runs with the interpreter released (`Python::detach`).

use deploy::{
    check_limits, clamp, feedforward, feedforward_raw, fill_window, ClampReport, DeployError,
    ModelFile, Net, Sample, StepFault, Stepper,
};
use nalgebra::DMatrix;
use numpy::ndarray::ArrayView2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArrayDyn,
};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::io::ErrorKind;
use std::path::PathBuf;
use traj::Trajectory;

/// The exception for a deploy error, with the message `foresight` prints for it.
fn py_err(e: DeployError) -> PyErr {
    let text = e.to_string();
    match &e {
        DeployError::Record(record::RecordError::Io { source, .. }) => match source.kind() {
            ErrorKind::NotFound => PyFileNotFoundError::new_err(text),
            ErrorKind::PermissionDenied => PyPermissionError::new_err(text),
            _ => PyOSError::new_err(text),
        },
        _ => PyValueError::new_err(text),
    }
}

fn fault_err(f: StepFault) -> PyErr {
    py_err(f.into())
}

/// The clamp report as a dict (see `ClampReport` in the stubs).
fn report_dict<'py>(py: Python<'py>, r: &ClampReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("joints", r.joints.clone())?;
    d.set_item("pos_clamped", r.pos_clamped.clone())?;
    d.set_item("vel_clamped", r.vel_clamped.clone())?;
    d.set_item("acc_clamped", r.acc_clamped.clone())?;
    d.set_item("filter_window", r.filter_window)?;
    d.set_item("checked", r.checked)?;
    d.set_item("total", r.total())?;
    Ok(d)
}

/// A trained Foresight model (a `.safetensors` model file).
#[pyclass(frozen, module = "foresight._native")]
struct Model {
    file: ModelFile,
    net: Net,
}

impl Model {
    /// `pos`, `vel`, `acc` of equal shape (T, N) as a trajectory on the model's joints and dt.
    fn trajectory(
        &self,
        pos: &PyReadonlyArray2<'_, f64>,
        vel: &PyReadonlyArray2<'_, f64>,
        acc: &PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Trajectory> {
        let n = self.file.joints.len();
        let (p, v, a) = (pos.as_array(), vel.as_array(), acc.as_array());
        if v.dim() != p.dim() || a.dim() != p.dim() {
            return Err(PyValueError::new_err(format!(
                "pos, vel and acc have shapes {:?}, {:?} and {:?}; they must be equal",
                p.dim(),
                v.dim(),
                a.dim()
            )));
        }
        Ok(Trajectory {
            dt: self.file.dt,
            joints: self.file.joints.clone(),
            pos: matrix("pos", p, n)?,
            vel: matrix("vel", v, n)?,
            acc: matrix("acc", a, n)?,
        })
    }
}

/// A matrix as a (rows, columns) numpy array.
fn rows(m: &DMatrix<f64>) -> numpy::ndarray::Array2<f64> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(t, j)| m[(t, j)])
}

/// A (T, N) array as a matrix, or a `ValueError` naming the argument and the shapes.
fn matrix(name: &str, a: ArrayView2<f64>, n: usize) -> PyResult<DMatrix<f64>> {
    let (t, cols) = a.dim();
    if cols != n {
        return Err(PyValueError::new_err(format!(
            "{name} has shape ({t}, {cols}); the model has {n} joints, so it needs shape (T, {n})"
        )));
    }
    Ok(DMatrix::from_fn(t, n, |r, c| a[[r, c]]))
}

#[pymethods]
impl Model {
    /// Loads the model file at `path` (str or os.PathLike).
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        py.detach(|| {
            let file = ModelFile::load(&path)?;
            let net = Net::new(&file)?;
            Ok(Model { file, net })
        })
        .map_err(py_err)
    }

    /// Joint names, in column order.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.file.joints.clone()
    }

    /// Sample period the model was trained at (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.file.dt
    }

    /// Per joint: `{"joint", "lower", "upper"}` (rad; ±inf when unbounded), `"velocity"`
    /// (rad/s), `"effort"` (N m), `"acceleration"` (rad/s², or None).
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.file
            .joints
            .iter()
            .zip(&self.file.robot.limits)
            .map(|(j, l)| {
                let d = PyDict::new(py);
                d.set_item("joint", j)?;
                d.set_item("lower", l.lower)?;
                d.set_item("upper", l.upper)?;
                d.set_item("velocity", l.velocity)?;
                d.set_item("effort", l.effort)?;
                d.set_item("acceleration", l.acceleration)?;
                Ok(d)
            })
            .collect()
    }

    /// The architecture: `fc`, `rnn`, `dwh`, `fin` or `fin_dwh`.
    #[getter]
    fn architecture(&self) -> &'static str {
        self.file.arch.name()
    }

    /// The robot the model was trained for, e.g. `baxter_left`.
    #[getter]
    fn robot(&self) -> String {
        self.file.robot.name.clone()
    }

    /// How far feed-forward advances the learned correction (s; `foresight tune` sets it).
    #[getter]
    fn lead_s(&self) -> f64 {
        self.file.lead_s
    }

    /// How feed-forward blends the commands onto the goal (the model file's rule, `foresight
    /// tune` may set it): `{"decel_share", "decel_offset_s" (s), "min_s" (s), "max_s" (s),
    /// "tail_s" (s)}`; the blend spans `decel_share` × (final deceleration − `decel_offset_s`),
    /// within [`min_s`, `max_s`], and ends `tail_s` after the desired end (the command tail:
    /// `feedforward` returns round(`tail_s` / dt) more commands than desired points).
    #[getter]
    fn goal_blend<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let b = &self.file.robot.goal_blend;
        let d = PyDict::new(py);
        d.set_item("decel_share", b.decel_share)?;
        d.set_item("decel_offset_s", b.decel_offset_s)?;
        d.set_item("min_s", b.min_s)?;
        d.set_item("max_s", b.max_s)?;
        d.set_item("tail_s", b.tail_s)?;
        Ok(d)
    }

    /// `inverse` (outputs are commands) or `forward` (FIN: outputs are predicted states).
    #[getter]
    fn kind(&self) -> &'static str {
        self.file.arch.kind()
    }

    /// Commands for a desired trajectory (`foresight feedforward`'s numbers).
    #[pyo3(signature = (pos, vel, acc, raw = false))]
    #[allow(clippy::type_complexity)]
    fn feedforward<'py>(
        &self,
        py: Python<'py>,
        pos: PyReadonlyArray2<'py, f64>,
        vel: PyReadonlyArray2<'py, f64>,
        acc: PyReadonlyArray2<'py, f64>,
        raw: bool,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyDict>,
    )> {
        let n = self.file.joints.len();
        let desired = self.trajectory(&pos, &vel, &acc)?;
        let (cmd, report) = py
            .detach(|| {
                if raw {
                    let cmd = feedforward_raw(&self.net, &desired, &self.file.robot.limits)?;
                    let zeros = vec![0; n];
                    let report = ClampReport {
                        joints: self.file.joints.clone(),
                        pos_clamped: zeros.clone(),
                        vel_clamped: zeros.clone(),
                        acc_clamped: zeros,
                        filter_window: 0,
                        checked: false,
                    };
                    Ok((cmd, report))
                } else {
                    feedforward(&self.net, &desired, &self.file.robot.limits)
                }
            })
            .map_err(py_err)?;
        Ok((
            rows(&cmd.pos).into_pyarray(py),
            rows(&cmd.vel).into_pyarray(py),
            rows(&cmd.acc).into_pyarray(py),
            report_dict(py, &report)?,
        ))
    }

    /// Commands clamped into the model's joint limits by `feedforward`'s own rule, for
    /// commands reshaped afterwards (e.g. resampled onto other times).
    #[allow(clippy::type_complexity)]
    fn clamp<'py>(
        &self,
        py: Python<'py>,
        pos: PyReadonlyArray2<'py, f64>,
        vel: PyReadonlyArray2<'py, f64>,
        acc: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyDict>,
    )> {
        let mut cmd = self.trajectory(&pos, &vel, &acc)?;
        let report = py
            .detach(|| clamp(&mut cmd, &self.file.robot.limits))
            .map_err(py_err)?;
        Ok((
            rows(&cmd.pos).into_pyarray(py),
            rows(&cmd.vel).into_pyarray(py),
            rows(&cmd.acc).into_pyarray(py),
            report_dict(py, &report)?,
        ))
    }

    /// Refuses commands outside the model's joint limits (`deploy::check_limits`: the error
    /// names the joint, the sample, the quantity, the value and the bounds), for commands that
    /// are to be sent unclamped.
    fn check_limits(
        &self,
        py: Python<'_>,
        pos: PyReadonlyArray2<'_, f64>,
        vel: PyReadonlyArray2<'_, f64>,
        acc: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let cmd = self.trajectory(&pos, &vel, &acc)?;
        py.detach(|| check_limits(&cmd, &self.file.robot.limits))
            .map_err(py_err)
    }

    /// A stepper at rest that streams commands one window at a time.
    fn stream(&self) -> PyResult<Stream> {
        let stepper =
            Stepper::new(self.net.clone(), self.file.robot.limits.clone()).map_err(py_err)?;
        let cmd = vec![0.0; stepper.command_len()];
        Ok(Stream { stepper, cmd })
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(architecture={:?}, robot={:?}, joints={}, dt={})",
            self.file.arch.name(),
            self.file.robot.name,
            self.file.joints.len(),
            self.file.dt
        )
    }
}

/// A streaming stepper: one window in, one clamped command out.
#[pyclass(module = "foresight._native")]
struct Stream {
    stepper: Stepper,
    cmd: Vec<f64>,
}

#[pymethods]
impl Stream {
    /// The window at t (`window_len` values: the desired points t … t + k + D, each
    /// `[θ (rad) ×N, θ̇ (rad/s) ×N, θ̈ (rad/s²) ×N]`; past the trajectory's end, the final point
    /// repeated) → the command for t + 1 (3N values: positions (rad), velocities (rad/s),
    /// accelerations (rad/s²)), clamped into the model's joint limits.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        window: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = window.as_array();
        let clamped = match w.as_slice() {
            Some(w) => self.stepper.step(w, &mut self.cmd),
            None => self.stepper.step(&w.to_vec(), &mut self.cmd),
        };
        clamped.map_err(fault_err)?;
        Ok(PyArray1::from_slice(py, &self.cmd))
    }

    /// Tells the stream where its trajectory ends: `t_len` points, whose final deceleration
    /// lasts `decel_s` seconds; the commands are then blended onto the goal by the model's
    /// `goal_blend`, as feed-forward does. Call it before the blend would start (right after
    /// `reset`); a `ValueError` for `t_len` < 2, a `decel_s` not finite and ≥ 0, or too late.
    fn set_end(&mut self, t_len: usize, decel_s: f64) -> PyResult<()> {
        self.stepper.set_end(t_len, decel_s).map_err(fault_err)
    }

    /// `set_end` for the trajectory whose desired velocities (rad/s, a (T, N) array at the
    /// model's dt) are `vel`: T points, the final deceleration measured from them by the rule
    /// feed-forward applies. A `ValueError` for another shape, or as `set_end`.
    fn set_end_for(&mut self, vel: PyReadonlyArrayDyn<'_, f64>) -> PyResult<()> {
        let (shape, values) = points_of("vel", &vel)?;
        let n = self.stepper.limits().len();
        if shape[1] != n {
            return Err(PyValueError::new_err(format!(
                "vel has shape {}; the model has {n} joints",
                shape_text(&shape)
            )));
        }
        self.stepper.set_end_for(&values).map_err(fault_err)
    }

    /// Back to rest for a new trajectory (zero hidden state, no end, zero clamp counts).
    fn reset(&mut self) {
        self.stepper.reset();
    }

    /// The clamps since the last reset (`filter_window` 0: streaming does not filter).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        report_dict(py, &self.stepper.report())
    }

    /// Values in one window: 3N · `points`.
    #[getter]
    fn window_len(&self) -> usize {
        self.stepper.window_len()
    }

    /// Desired points in one window: t … t + k + D, k + D + 1 of them.
    #[getter]
    fn points(&self) -> usize {
        self.stepper.points()
    }

    /// The model's lookahead k: future points each of its own windows holds after t.
    #[getter]
    fn lookahead(&self) -> usize {
        self.stepper.lookahead()
    }

    /// Samples D the stream runs behind the newest point it is given: ⌈lead_s / dt⌉ + 1.
    #[getter]
    fn delay(&self) -> usize {
        self.stepper.delay()
    }

    /// Values in one command (3N).
    #[getter]
    fn command_len(&self) -> usize {
        self.stepper.command_len()
    }

    /// Samples of the model's command tail, H: with the end set for T points, step until
    /// T + H − 1 commands have followed the first (past the end, repeat the final point).
    #[getter]
    fn tail(&self) -> usize {
        self.stepper.tail()
    }
}

/// A numpy shape as Python prints it: `(3, 7)`, `(7,)`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => {
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", dims.join(", "))
        }
    }
}

/// A (P, N) array's shape and values (row-major), or a `ValueError` naming it and its shape
/// when it is not 2-D.
fn points_of(name: &str, a: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let a = a.as_array();
    if a.ndim() != 2 {
        return Err(PyValueError::new_err(format!(
            "{name} has shape {}; it must be 2-D (P points, N joints)",
            shape_text(a.shape())
        )));
    }
    Ok((a.shape().to_vec(), a.iter().copied().collect()))
}

/// The window of P desired points from `pos`, `vel` and `acc`, each (P, N): point-major, for
/// each point `[θ ×N, θ̇ ×N, θ̈ ×N]`, 3N · P values (a `ValueError` when the shapes differ or
/// are not 2-D).
#[pyfunction]
fn window<'py>(
    py: Python<'py>,
    pos: PyReadonlyArrayDyn<'py, f64>,
    vel: PyReadonlyArrayDyn<'py, f64>,
    acc: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (shape, p) = points_of("pos", &pos)?;
    let (vel_shape, v) = points_of("vel", &vel)?;
    let (acc_shape, a) = points_of("acc", &acc)?;
    for (name, other) in [("vel", &vel_shape), ("acc", &acc_shape)] {
        if *other != shape {
            return Err(PyValueError::new_err(format!(
                "{name} has shape {}, pos has {}; they must be equal",
                shape_text(other),
                shape_text(&shape)
            )));
        }
    }
    let n = shape[1];
    let samples: Vec<Sample> = (0..shape[0])
        .map(|i| {
            let rows = i * n..(i + 1) * n;
            Sample {
                pos: &p[rows.clone()],
                vel: &v[rows.clone()],
                acc: &a[rows],
            }
        })
        .collect();
    let mut w = vec![0.0; 3 * p.len()];
    fill_window(&samples, &mut w).map_err(fault_err)?;
    Ok(w.into_pyarray(py))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Stream>()?;
    m.add_function(wrap_pyfunction!(window, m)?)?;
    Ok(())
}
