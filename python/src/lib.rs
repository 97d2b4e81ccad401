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
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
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
    /// The window at t (`window_len` values; 6N for the paper's lookahead 1) → the command for t + 1 (2N values: positions (rad), then
    /// velocities (rad/s)), clamped into the model's joint limits.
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

    /// Back to rest for a new trajectory (zero filter and hidden state, zero clamp counts).
    fn reset(&mut self) {
        self.stepper.reset();
    }

    /// The clamps since the last reset (`filter_window` 0: streaming does not filter).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        report_dict(py, &self.stepper.report())
    }

    /// Values in one window: 3N(k + 1) for a model looking k points ahead (6N for the
    /// paper's k = 1).
    #[getter]
    fn window_len(&self) -> usize {
        self.stepper.window_len()
    }

    /// Future desired points k in the window: the command for t + 1 needs the point t + k.
    #[getter]
    fn lookahead(&self) -> usize {
        self.stepper.lookahead()
    }

    /// Values in one command (2N).
    #[getter]
    fn command_len(&self) -> usize {
        self.stepper.command_len()
    }
}

/// The 6N-element window from the desired samples at t and t + 1 (N values each; a
/// `ValueError` when their lengths differ).
#[pyfunction]
fn window<'py>(
    py: Python<'py>,
    pos: PyReadonlyArray1<'py, f64>,
    vel: PyReadonlyArray1<'py, f64>,
    acc: PyReadonlyArray1<'py, f64>,
    pos_next: PyReadonlyArray1<'py, f64>,
    vel_next: PyReadonlyArray1<'py, f64>,
    acc_next: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let [p, v, a, p1, v1, a1] =
        [&pos, &vel, &acc, &pos_next, &vel_next, &acc_next].map(|x| x.as_array().to_vec());
    let names = ["vel", "acc", "pos_next", "vel_next", "acc_next"];
    if let Some((name, x)) = names
        .iter()
        .zip([&v, &a, &p1, &v1, &a1])
        .find(|(_, x)| x.len() != p.len())
    {
        return Err(PyValueError::new_err(format!(
            "{name} has {} values, pos has {}",
            x.len(),
            p.len()
        )));
    }
    let mut w = vec![0.0; 6 * p.len()];
    let now = Sample {
        pos: &p,
        vel: &v,
        acc: &a,
    };
    let next = Sample {
        pos: &p1,
        vel: &v1,
        acc: &a1,
    };
    fill_window(&[now, next], &mut w).map_err(fault_err)?;
    Ok(w.into_pyarray(py))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Stream>()?;
    m.add_function(wrap_pyfunction!(window, m)?)?;
    Ok(())
}
