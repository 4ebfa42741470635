//! Python bindings of ferrovia (`import ferrovia`), built by maturin as one
//! abi3 wheel for every CPython >= 3.10.
//!
//! A thin layer over the library API: [`ferrovia::load_model`] (its located
//! diagnostics become `ferrovia.ModelError.diagnostics`), [`System`] with a
//! [`Workspace`] kept per model (so a call allocates only the arrays it
//! returns), `System::linearize`, and [`ferrovia::run::run_recorded`] for
//! runs (the CLI's `simulate`, with the time series kept in memory). The
//! GIL is released while a batch of states is assembled and while a run
//! integrates; a run polls Python's signal handlers between waits, so Ctrl-C
//! stops it cleanly (outputs written) and then raises `KeyboardInterrupt`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use ferrovia::model::scenario::IntegratorKind;
use ferrovia::run::{Backend, RunOptions};
use ferrovia::{Report, System, Workspace};
use ferrovia_eom::{EomError, LinearWorkspace};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

pyo3::create_exception!(
    ferrovia,
    ModelError,
    PyException,
    "A model file that cannot be loaded: `.diagnostics` lists every problem (file, line, column, document path, message, expected, hint)."
);
pyo3::create_exception!(
    ferrovia,
    EvaluationError,
    PyException,
    "M and F cannot be evaluated or M q'' = F solved at this state (singular M, a value not finite, ...)."
);
pyo3::create_exception!(
    ferrovia,
    SimulationError,
    PyException,
    "A run that cannot start or write its outputs (budget exceeded, output folder in use, ...)."
);

/// One problem of a model file, located.
#[pyclass(module = "ferrovia", frozen, get_all)]
#[derive(Debug, Clone)]
struct Diagnostic {
    /// `"error"` or `"warning"`.
    severity: String,
    /// The file it is in.
    file: String,
    /// 1-based line and column, when known (None for a whole-file problem).
    line: Option<u32>,
    column: Option<u32>,
    /// Document path of the offending value, e.g. `bodies[2].inertia`.
    path: String,
    message: String,
    expected: Option<String>,
    hint: Option<String>,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        let at = match (self.line, self.column) {
            (Some(l), Some(c)) => format!("{}:{l}:{c}", self.file),
            _ => self.file.clone(),
        };
        format!(
            "Diagnostic({} at {at}, path={:?}: {})",
            self.severity, self.path, self.message
        )
    }
}

fn diagnostics(report: &Report, file: &Path) -> Vec<Diagnostic> {
    let file = report
        .source
        .as_ref()
        .map_or_else(|| file.display().to_string(), |s| s.name.clone());
    report
        .diagnostics
        .iter()
        .map(|d| Diagnostic {
            severity: if d.is_error() { "error" } else { "warning" }.into(),
            file: file.clone(),
            line: d.loc.map(|l| l.line),
            column: d.loc.map(|l| l.column),
            path: d.path.clone(),
            message: d.message.clone(),
            expected: d.expected.clone(),
            hint: d.hint.clone(),
        })
        .collect()
}

/// `ModelError(rendered report)` with `.diagnostics`.
fn model_error(py: Python<'_>, report: &Report, file: &Path) -> PyErr {
    let err = ModelError::new_err(report.render());
    let list: Vec<Diagnostic> = diagnostics(report, file);
    match PyList::new(py, list).and_then(|l| err.value(py).setattr("diagnostics", l)) {
        Ok(()) => err,
        Err(e) => e,
    }
}

fn eval_error(e: EomError) -> PyErr {
    EvaluationError::new_err(e.to_string())
}

/// A float64 array of `obj` without a copy when it already is one
/// (C-contiguous), else `numpy.ascontiguousarray(obj, "float64")`.
fn f64_array<'py>(obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>()
        && a.is_c_contiguous()
    {
        return Ok(a.readonly());
    }
    let a = obj
        .py()
        .import("numpy")?
        .call_method1("ascontiguousarray", (obj, "float64"))?;
    Ok(a.cast_into::<PyArrayDyn<f64>>()?.readonly())
}

/// States given to a call: one (q, q' of n) or a batch (k x n).
struct States<'py> {
    /// Number of states; None for a single state (1-D q).
    batch: Option<usize>,
    t: Vec<f64>,
    q: PyReadonlyArrayDyn<'py, f64>,
    qd: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> States<'py> {
    fn parse(
        n: usize,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<States<'py>> {
        let q = f64_array(q)?;
        let qd = f64_array(qd)?;
        let batch = match q.shape() {
            [m] if *m == n => None,
            [k, m] if *m == n => Some(*k),
            s => {
                return Err(PyValueError::new_err(format!(
                    "q has shape {s:?}: expected ({n},) or (k, {n}) for the model's {n} coordinates"
                )));
            }
        };
        if qd.shape() != q.shape() {
            return Err(PyValueError::new_err(format!(
                "qd has shape {:?}, q has shape {:?}: they must match",
                qd.shape(),
                q.shape()
            )));
        }
        let k = batch.unwrap_or(1);
        let t = match t.extract::<f64>() {
            Ok(t) => vec![t; k],
            Err(_) => {
                let a = f64_array(t)?;
                let v = a.as_slice()?.to_vec();
                if batch.is_none() || v.len() != k {
                    return Err(PyValueError::new_err(format!(
                        "t has {} values for {k} state(s): give one time, or one per row of q",
                        v.len()
                    )));
                }
                v
            }
        };
        Ok(States { batch, t, q, qd })
    }
}

/// A value reached only through `&mut` (never locked): a `Mutex` only to
/// make the class `Sync` without `unsafe` (a tree model's workspace holds a
/// `RefCell`); `Mutex::get_mut` costs nothing.
struct Exclusive<T>(std::sync::Mutex<T>);

impl<T> Exclusive<T> {
    fn new(t: T) -> Self {
        Exclusive(std::sync::Mutex::new(t))
    }
    fn get_mut(&mut self) -> &mut T {
        // Never locked, so never poisoned.
        self.0
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// A loaded model: its equations of motion M(q, q', t) q'' = F(q, q', t),
/// element outputs, linearisation and scenario runs.
#[pyclass(module = "ferrovia")]
struct Model {
    /// The file as given (diagnostics name it so).
    path: PathBuf,
    /// The same file made absolute at load: runs read it again, whatever
    /// the working directory is by then.
    file: PathBuf,
    set: BTreeMap<String, f64>,
    model: ferrovia::Model,
    system: System,
    /// Dense workspace, allocated once. The workspaces are in `Exclusive`
    /// cells only to make the class `Sync` (a tree model's workspace holds a
    /// `RefCell`); `&mut self` reaches them without locking.
    ws: Exclusive<Workspace>,
    /// Sparse workspace, on first use.
    sparse_ws: Exclusive<Option<Workspace>>,
    /// Linearisation workspace (records the evaluation once), on first use.
    linear: Exclusive<Option<LinearWorkspace>>,
    warnings: Vec<Diagnostic>,
}

/// One sparse evaluation's CSR arrays: indptr, indices (int64) and the values.
fn csr<'py>(py: Python<'py>, m: &sprs::CsMat<f64>, data: &[f64]) -> PyResult<Bound<'py, PyAny>> {
    let n = m.rows();
    let indptr: Vec<i64> = m.indptr().to_proper().iter().map(|&i| i as i64).collect();
    let indices: Vec<i64> = m.indices().iter().map(|&i| i as i64).collect();
    let sparse = py.import("scipy.sparse")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("shape", (n, m.cols()))?;
    sparse.getattr("csr_array")?.call(
        ((
            PyArray1::from_slice(py, data),
            PyArray1::from_vec(py, indices),
            PyArray1::from_vec(py, indptr),
        ),),
        Some(&kwargs),
    )
}

#[pymethods]
impl Model {
    /// Loads a model file: YAML, or URDF by its `.urdf` extension.
    ///
    /// `set` overrides parameters (`{"zeta_amp": 0.002}`), as `--set` on the
    /// command line. Raises `ModelError` with every located diagnostic.
    #[staticmethod]
    #[pyo3(signature = (path, set = None))]
    fn load(py: Python<'_>, path: PathBuf, set: Option<BTreeMap<String, f64>>) -> PyResult<Model> {
        let set = set.unwrap_or_default();
        let overrides: Vec<(String, f64)> = set.iter().map(|(k, v)| (k.clone(), *v)).collect();
        let loaded = py.detach(|| {
            let (model, report) = ferrovia::load_model(&path, &overrides)?;
            Ok::<_, Report>((System::new(&model), model, report))
        });
        let (system, model, report) = loaded.map_err(|r| model_error(py, &r, &path))?;
        let system = system.map_err(|e| {
            ModelError::new_err(format!(
                "cannot build the equations of motion of `{}`: {e}",
                path.display()
            ))
        })?;
        let ws = system.workspace();
        Ok(Model {
            warnings: diagnostics(&report, &path),
            file: std::path::absolute(&path).unwrap_or_else(|_| path.clone()),
            path,
            set,
            model,
            ws: Exclusive::new(ws),
            system,
            sparse_ws: Exclusive::new(None),
            linear: Exclusive::new(None),
        })
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.model.name
    }

    /// The file it was loaded from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Warnings of loading (located like errors).
    #[getter]
    fn warnings(&self) -> Vec<Diagnostic> {
        self.warnings.clone()
    }

    /// Generalised coordinates, in the order of q.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.system.coordinates().to_vec()
    }

    /// Number of coordinates.
    #[getter]
    fn n(&self) -> usize {
        self.system.n()
    }

    /// Every parameter after expressions and `set`: name -> value.
    #[getter]
    fn parameters(&self) -> BTreeMap<String, f64> {
        self.model.parameters.clone()
    }

    /// Force elements in evaluation order: name -> the quantities it reports
    /// (the keys of `outputs`).
    #[getter]
    fn elements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for e in self.system.elements() {
            d.set_item(e.name(), e.quantities().to_vec())?;
        }
        Ok(d)
    }

    /// M(q, q', t) and F(q, q', t): `(M, F)` as numpy arrays (n x n, n), or
    /// with `sparse=True` M as a `scipy.sparse.csr_array` of the system's
    /// pattern. With q and qd of shape (k, n) (t a number or k times) a
    /// batch: M (k, n, n) or a list of k CSR arrays, F (k, n), assembled
    /// with the GIL released.
    #[pyo3(signature = (t, q, qd, sparse = false))]
    fn assemble<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        sparse: bool,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let n = self.system.n();
        let s = States::parse(n, t, q, qd)?;
        let (qs, qds) = (s.q.as_slice()?, s.qd.as_slice()?);
        match (s.batch, sparse) {
            (None, false) => {
                let ws = self.ws.get_mut();
                self.system
                    .evaluate(ws, s.t[0], qs, qds)
                    .map_err(eval_error)?;
                // nalgebra is column-major: a Fortran-ordered array, one copy.
                let m = unsafe { PyArray2::<f64>::new(py, [n, n], true) };
                unsafe { m.as_slice_mut()? }.copy_from_slice(ws.m.as_slice());
                let f = PyArray1::from_slice(py, ws.f.as_slice());
                Ok((m.into_any(), f.into_any()))
            }
            (None, true) => {
                let system = &self.system;
                let ws = self
                    .sparse_ws
                    .get_mut()
                    .get_or_insert_with(|| system.sparse_workspace());
                system
                    .evaluate_sparse(ws, s.t[0], qs, qds)
                    .map_err(eval_error)?;
                let m = csr(py, &ws.m_sparse, ws.m_sparse.data())?;
                Ok((m, PyArray1::from_slice(py, ws.f.as_slice()).into_any()))
            }
            (Some(k), false) => {
                let m = PyArray3::<f64>::zeros(py, [k, n, n], false);
                let f = PyArray2::<f64>::zeros(py, [k, n], false);
                let (ms, fs) = unsafe { (m.as_slice_mut()?, f.as_slice_mut()?) };
                let (system, ws, t) = (&self.system, self.ws.get_mut(), &s.t);
                py.detach(|| {
                    for i in 0..k {
                        let (a, b) = (i * n, (i + 1) * n);
                        system.evaluate(ws, t[i], &qs[a..b], &qds[a..b])?;
                        let mi = &mut ms[i * n * n..(i + 1) * n * n];
                        for r in 0..n {
                            for c in 0..n {
                                mi[r * n + c] = ws.m[(r, c)];
                            }
                        }
                        fs[a..b].copy_from_slice(ws.f.as_slice());
                    }
                    Ok(())
                })
                .map_err(eval_error)?;
                Ok((m.into_any(), f.into_any()))
            }
            (Some(k), true) => {
                let nnz = self.system.nnz();
                let mut data = vec![0.0; k * nnz];
                let f = PyArray2::<f64>::zeros(py, [k, n], false);
                let fs = unsafe { f.as_slice_mut()? };
                let t = &s.t;
                let system = &self.system;
                let ws = self
                    .sparse_ws
                    .get_mut()
                    .get_or_insert_with(|| system.sparse_workspace());
                py.detach(|| {
                    for i in 0..k {
                        let (a, b) = (i * n, (i + 1) * n);
                        system.evaluate_sparse(ws, t[i], &qs[a..b], &qds[a..b])?;
                        data[i * nnz..(i + 1) * nnz].copy_from_slice(ws.m_sparse.data());
                        fs[a..b].copy_from_slice(ws.f.as_slice());
                    }
                    Ok(())
                })
                .map_err(eval_error)?;
                let ms = (0..k)
                    .map(|i| csr(py, &ws.m_sparse, &data[i * nnz..(i + 1) * nnz]))
                    .collect::<PyResult<Vec<_>>>()?;
                Ok((PyList::new(py, ms)?.into_any(), f.into_any()))
            }
        }
    }

    /// q'' solving M q'' = F at one state (n) or a batch (k, n); with
    /// `sparse=True` by the sparse LU.
    #[pyo3(signature = (t, q, qd, sparse = false))]
    fn accelerations<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        sparse: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.system.n();
        let s = States::parse(n, t, q, qd)?;
        let (qs, qds) = (s.q.as_slice()?, s.qd.as_slice()?);
        let k = s.batch.unwrap_or(1);
        let out = PyArray2::<f64>::zeros(py, [k, n], false);
        let os = unsafe { out.as_slice_mut()? };
        let t = &s.t;
        let system = &self.system;
        let ws = if sparse {
            self.sparse_ws
                .get_mut()
                .get_or_insert_with(|| system.sparse_workspace())
        } else {
            self.ws.get_mut()
        };
        let mut solve = || -> Result<(), EomError> {
            for (i, &ti) in t.iter().enumerate() {
                let (a, b) = (i * n, (i + 1) * n);
                if sparse {
                    system.evaluate_sparse(ws, ti, &qs[a..b], &qds[a..b])?;
                    system.solve_sparse(ws)?;
                } else {
                    system.accelerations(ws, ti, &qs[a..b], &qds[a..b])?;
                }
                os[a..b].copy_from_slice(ws.qdd.as_slice());
            }
            Ok(())
        };
        if k > 1 { py.detach(solve) } else { solve() }.map_err(eval_error)?;
        match s.batch {
            Some(_) => Ok(out.into_any()),
            None => Ok(out.reshape([n])?.into_any()),
        }
    }

    /// The element quantities at one state (q'' solved first, as reaction
    /// forces need it): `{element: {quantity: value}}`, elements in
    /// evaluation order, as `ferrovia assemble`'s `forces`.
    fn outputs<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.system.n();
        let s = States::parse(n, t, q, qd)?;
        if s.batch.is_some() {
            return Err(PyValueError::new_err(
                "outputs takes one state: q and qd of shape (n,)",
            ));
        }
        let ws = self.ws.get_mut();
        self.system
            .accelerations(ws, s.t[0], s.q.as_slice()?, s.qd.as_slice()?)
            .map_err(eval_error)?;
        let d = PyDict::new(py);
        for (element, quantities) in self.system.forces(ws) {
            let e = PyDict::new(py);
            for (k, v) in quantities {
                e.set_item(k, v)?;
            }
            d.set_item(element, e)?;
        }
        Ok(d)
    }

    /// The exact linearisation about a state: M dq'' + C dq' + K dq = 0
    /// (dual numbers over the model's recorded evaluation; URDF trees are
    /// refused). Returns a `Linearization`.
    fn linearize(
        &mut self,
        t: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<Linearization> {
        let n = self.system.n();
        let s = States::parse(n, t, q, qd)?;
        if s.batch.is_some() {
            return Err(PyValueError::new_err(
                "linearize takes one state: q and qd of shape (n,)",
            ));
        }
        let linear = self.linear.get_mut();
        if linear.is_none() {
            let lw = self
                .system
                .linear_workspace()
                .map_err(|e| EvaluationError::new_err(e.to_string()))?;
            *linear = Some(lw);
        }
        let Some(lw) = linear.as_mut() else {
            unreachable!("set above")
        };
        let lin = self
            .system
            .linearize(lw, s.t[0], s.q.as_slice()?, s.qd.as_slice()?)
            .map_err(|e| EvaluationError::new_err(e.to_string()))?;
        Ok(Linearization {
            m: lin.m.clone(),
            c: lin.c.clone(),
            k: lin.k.clone(),
            qdd: lin.qdd.as_slice().to_vec(),
            kinks: lin
                .kinks
                .iter()
                .map(|k| (k.element.clone(), k.operation.to_string(), k.argument))
                .collect(),
        })
    }

    /// Runs a scenario of the model (YAML models: the file's `scenarios:`;
    /// None: its default one) as `ferrovia simulate` does and returns a
    /// `SimulationResult`. `integrator`, `dt`, `t_end` override the
    /// scenario's; `set` parameters over the model's `set`. `out` keeps the
    /// outputs (CSV, summary.json, plots with `plots=True`) in that folder;
    /// without it they go to a temporary folder that is removed. The GIL is
    /// released while it runs; Ctrl-C stops the run cleanly (outputs
    /// written) and raises KeyboardInterrupt.
    #[pyo3(signature = (scenario = None, integrator = None, dt = None, t_end = None, set = None,
                        progress = true, out = None, plots = false, backend = "auto", sparse = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        py: Python<'_>,
        scenario: Option<String>,
        integrator: Option<&str>,
        dt: Option<f64>,
        t_end: Option<f64>,
        set: Option<BTreeMap<String, f64>>,
        progress: bool,
        out: Option<PathBuf>,
        plots: bool,
        backend: &str,
        sparse: Option<bool>,
    ) -> PyResult<SimulationResult> {
        let integrator = integrator.map(integrator_kind).transpose()?;
        let backend = match backend {
            "auto" => Backend::Auto,
            "interpreted" => Backend::Interpreted,
            "compiled" => Backend::Compiled,
            other => {
                return Err(PyValueError::new_err(format!(
                    "backend `{other}`: expected \"auto\", \"interpreted\" or \"compiled\""
                )));
            }
        };
        for (what, v) in [("dt", dt), ("t_end", t_end)] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(PyValueError::new_err(format!(
                    "{what} must be a positive number of seconds, found {v}"
                )));
            }
        }
        let mut overrides = self.set.clone();
        overrides.extend(set.unwrap_or_default());
        let overrides: Vec<(String, f64)> = overrides.into_iter().collect();
        let loaded =
            ferrovia::load_file(&self.file).map_err(|r| model_error(py, &r, &self.path))?;
        let (model, sc, _warnings) =
            ferrovia::model::compile_scenario(&loaded, &overrides, scenario.as_deref())
                .map_err(|r| model_error(py, &r, &self.path))?;
        let keep = out.is_some();
        let out_dir = out.unwrap_or_else(temporary_dir);
        let interrupt = Arc::new(AtomicBool::new(false));
        let track = track_interrupt();
        track.store(false, Ordering::Relaxed);
        let opts = RunOptions {
            out_dir: out_dir.clone(),
            integrator,
            dt,
            t_end,
            progress: progress && std::io::IsTerminal::is_terminal(&std::io::stderr()),
            plots,
            interrupt: Some(interrupt.clone()),
            sparse,
            backend,
        };
        let main = std::thread::current();
        let (ran, stopped) = std::thread::scope(|s| {
            let run = s.spawn(|| {
                let r = ferrovia::run::run_recorded(&model, &sc, &opts);
                main.unpark();
                r
            });
            let mut stopped = None;
            while !run.is_finished() {
                py.detach(|| std::thread::park_timeout(Duration::from_millis(50)));
                if stopped.is_none()
                    && let Err(e) = py.check_signals()
                {
                    interrupt.store(true, Ordering::Relaxed);
                    track.store(true, Ordering::Relaxed);
                    stopped = Some(e);
                }
            }
            (run.join(), stopped)
        });
        let result = match ran {
            Ok(r) => r,
            Err(_) => {
                return Err(PyRuntimeError::new_err(
                    "the run panicked (a bug: please report it with the model)",
                ));
            }
        };
        if !keep {
            let _ = std::fs::remove_dir_all(&out_dir);
        }
        if let Some(e) = stopped {
            return Err(e);
        }
        let (summary, series) = result.map_err(|e| {
            SimulationError::new_err(format!("running scenario `{}`: {e}", sc.name))
        })?;
        let json = serde_json::to_string(&summary)
            .map_err(|e| PyRuntimeError::new_err(format!("summary: {e}")))?;
        let summary = py.import("json")?.call_method1("loads", (json,))?.unbind();
        let channels = PyDict::new(py);
        for (j, name) in series.names.iter().enumerate() {
            let column: Vec<f64> = series.rows.iter().map(|r| r[j]).collect();
            channels.set_item(name, PyArray1::from_vec(py, column))?;
        }
        Ok(SimulationResult {
            channels: channels.unbind(),
            summary,
            out: keep.then_some(out_dir),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "ferrovia.Model({:?}, {} coordinates, {} elements)",
            self.model.name,
            self.system.n(),
            self.system.elements().len()
        )
    }
}

fn integrator_kind(name: &str) -> PyResult<IntegratorKind> {
    Ok(match name {
        "rk4" => IntegratorKind::Rk4,
        "dopri5" => IntegratorKind::Dopri5,
        "zhai" => IntegratorKind::Zhai,
        "implicit" => IntegratorKind::Implicit,
        "implicit-sparse" | "implicit_sparse" => IntegratorKind::ImplicitSparse,
        other => {
            return Err(PyValueError::new_err(format!(
                "integrator `{other}`: expected \"rk4\", \"dopri5\", \"zhai\", \"implicit\" or \"implicit-sparse\""
            )));
        }
    })
}

/// The flag that stops the sampling of an unevenness during a run's set-up
/// (`ferrovia_track` takes one per process).
fn track_interrupt() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let f = Arc::new(AtomicBool::new(false));
        ferrovia::track::set_interrupt(f.clone());
        f
    })
    .clone()
}

/// A fresh folder for a run whose outputs are not kept.
fn temporary_dir() -> PathBuf {
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    std::env::temp_dir().join(format!(
        "ferrovia-py-{}-{}",
        std::process::id(),
        COUNT.fetch_add(1, Ordering::Relaxed)
    ))
}

/// M dq'' + C dq' + K dq = 0 about a state.
#[pyclass(module = "ferrovia", frozen)]
struct Linearization {
    m: nalgebra::DMatrix<f64>,
    c: nalgebra::DMatrix<f64>,
    k: nalgebra::DMatrix<f64>,
    qdd: Vec<f64>,
    kinks: Vec<(Option<String>, String, f64)>,
}

fn matrix<'py>(py: Python<'py>, m: &nalgebra::DMatrix<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = unsafe { PyArray2::<f64>::new(py, [m.nrows(), m.ncols()], true) };
    unsafe { a.as_slice_mut()? }.copy_from_slice(m.as_slice());
    Ok(a)
}

#[pymethods]
impl Linearization {
    /// Mass matrix M (n x n).
    #[getter(M)]
    fn m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.m)
    }
    /// Damping C = d(M q0'')/dq' - dF/dq' (n x n).
    #[getter(C)]
    fn c<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.c)
    }
    /// Stiffness K = d(M q0'')/dq - dF/dq (n x n).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.k)
    }
    /// q0'' = M^-1 F at the state (n).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.qdd)
    }
    /// The first-order system matrix A = [[0, I], [-M^-1 K, -M^-1 C]] over [q, q'].
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.m.nrows();
        let lu = self.m.clone().lu();
        let (Some(mk), Some(mc)) = (lu.solve(&self.k), lu.solve(&self.c)) else {
            return Err(EvaluationError::new_err("M is singular: A is not defined"));
        };
        let mut a = nalgebra::DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n))
            .copy_from(&nalgebra::DMatrix::identity(n, n));
        a.view_mut((n, 0), (n, n)).copy_from(&(-mk));
        a.view_mut((n, n), (n, n)).copy_from(&(-mc));
        matrix(py, &a)
    }
    /// Non-smooth operations at their switch: (element or None, operation, argument).
    #[getter]
    fn kinks(&self) -> Vec<(Option<String>, String, f64)> {
        self.kinks.clone()
    }
}

/// A run's outputs.
#[pyclass(module = "ferrovia", frozen)]
struct SimulationResult {
    channels: Py<PyDict>,
    summary: Py<PyAny>,
    out: Option<PathBuf>,
}

#[pymethods]
impl SimulationResult {
    /// Time series by channel name (the CSV's header: `t`, each coordinate,
    /// `NAME'`, `element.quantity`, ...), numpy arrays at full precision.
    #[getter]
    fn channels(&self, py: Python<'_>) -> Py<PyDict> {
        self.channels.clone_ref(py)
    }
    /// `summary.json` as a dict.
    #[getter]
    fn summary(&self, py: Python<'_>) -> Py<PyAny> {
        self.summary.clone_ref(py)
    }
    /// The output folder when `simulate(out=...)` asked for one, else None.
    #[getter]
    fn out(&self) -> Option<PathBuf> {
        self.out.clone()
    }
    /// The channels as a pandas DataFrame (pandas must be installed).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err("to_pandas needs pandas: pip install pandas")
        })?;
        pandas
            .getattr("DataFrame")?
            .call1((self.channels.bind(py),))
    }
    fn __repr__(&self, py: Python<'_>) -> String {
        let n = self.channels.bind(py).len();
        format!(
            "ferrovia.SimulationResult({n} channels, out={:?})",
            self.out
        )
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Model>()?;
    m.add_class::<Diagnostic>()?;
    m.add_class::<Linearization>()?;
    m.add_class::<SimulationResult>()?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("EvaluationError", py.get_type::<EvaluationError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
