//! The Python extension module `flexdyn._flexdyn` (cargo feature `python`,
//! built by maturin from `python/`): `Aircraft` with `load`, `params`,
//! `evaluate` and `evaluate_batch` over the same checked call as the
//! server ([`crate::api::Call`]), numpy arrays out, errors raised as
//! `flexdyn.FlexdynError` with the server's `kind`, `message` and `field`,
//! within the server's work bounds ([`crate::api::limits`]). Files are
//! read by the one bounded reader; there is no root here (the caller's
//! own process reads the caller's own files).

mod args;

use crate::api::limits;
use crate::api::{Call, CallError, CallSpec, Outcome, SetLayer};
use crate::evaluate::output_names;
use crate::model::ModelKind;
use crate::vehicle::{self, Vehicle};
use args::{designs_arg, outputs_arg, set_arg};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyTuple, PyType};
use rayon::prelude::*;

static ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// A `flexdyn.FlexdynError(message, kind, field)`.
pub(crate) fn py_err(py: Python<'_>, e: &CallError) -> PyErr {
    let made = ERROR
        .import(py, "flexdyn._errors", "FlexdynError")
        .and_then(|t| t.call1((e.message.clone(), e.kind.clone(), e.field.clone())));
    match made {
        Ok(obj) => PyErr::from_value(obj),
        Err(err) => err,
    }
}

/// A loaded aircraft (immutable: `set` applies per call).
#[pyclass(module = "flexdyn._flexdyn", frozen)]
pub struct Aircraft {
    vehicle: Vehicle<f64>,
    /// The file text and the name it was loaded under (for pickling:
    /// Dask and multiprocessing send an aircraft as its document).
    text: String,
    file: String,
}

fn kind_arg(py: Python<'_>, model: &str) -> PyResult<ModelKind> {
    model
        .parse::<ModelKind>()
        .map_err(|e| py_err(py, &CallError::model_kind(&e, "model")))
}

/// One design's outcome, or why the design could not be evaluated.
type DesignResult = Result<Outcome, CallError>;

impl Aircraft {
    fn call(&self, py: Python<'_>, spec: &CallSpec) -> PyResult<Call> {
        limits::call(&self.vehicle, spec).map_err(|e| py_err(py, &e))
    }
}

#[pymethods]
impl Aircraft {
    /// Load an aircraft file (TOML or JSON).
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let file = path.display().to_string();
        let text = bounded_text(py, &path, Some("path"))?;
        let vehicle = crate::parse(&file, &text, vehicle::file::format_of(&path))
            .map_err(|e| py_err(py, &CallError::input(&e, "path", false)))?;
        Ok(Aircraft {
            vehicle,
            text,
            file,
        })
    }

    /// Parse an aircraft document (TOML or JSON text); `name` names it in
    /// error messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn loads(py: Python<'_>, text: String, name: &str) -> PyResult<Self> {
        let vehicle = crate::parse(name, &text, None)
            .map_err(|e| py_err(py, &CallError::input(&e, "text", true)))?;
        Ok(Aircraft {
            vehicle,
            text,
            file: name.to_string(),
        })
    }

    /// The aircraft's name (from the file).
    #[getter]
    fn name(&self) -> String {
        self.vehicle.name.clone()
    }

    /// `"us"` (ft, slug, lbf, s) or `"si"`.
    #[getter]
    fn units(&self) -> &'static str {
        self.vehicle.units.name()
    }

    /// The file (or name) it was loaded from.
    #[getter]
    fn file(&self) -> String {
        self.file.clone()
    }

    /// The document (TOML or JSON text) it was loaded from.
    #[getter]
    fn text(&self) -> String {
        self.text.clone()
    }

    /// The registry: every differentiable parameter's dotted name, in order.
    fn params(&self) -> Vec<String> {
        self.vehicle.params().into_iter().map(|p| p.name).collect()
    }

    /// Current values of `names` (default: every parameter).
    #[pyo3(signature = (names = None))]
    fn values<'py>(
        &self,
        py: Python<'py>,
        names: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let all = self.vehicle.params();
        let out = match names {
            None => all.iter().map(|p| p.value).collect(),
            Some(names) => names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    all.iter()
                        .find(|p| p.name == *n)
                        .map(|p| p.value)
                        .ok_or_else(|| {
                            let d = crate::evaluate::Design::new(self.vehicle.clone());
                            match d.registry_index(n) {
                                Err(e) => py_err(
                                    py,
                                    &CallError::analysis(&e, Some(format!("names[{i}]"))),
                                ),
                                Ok(_) => py_err(
                                    py,
                                    &CallError::new("internal", format!("`{n}` not found"), None),
                                ),
                            }
                        })
                })
                .collect::<PyResult<Vec<f64>>>()?,
        };
        Ok(out.into_pyarray(py))
    }

    /// Units of `names` (default: every parameter), as `flexdyn params` prints them.
    #[pyo3(signature = (names = None))]
    fn param_units(&self, names: Option<Vec<String>>) -> Vec<String> {
        let all = self.vehicle.params();
        match names {
            None => all.into_iter().map(|p| p.unit).collect(),
            Some(names) => names
                .iter()
                .map(|n| {
                    all.iter()
                        .find(|p| p.name == *n)
                        .map_or_else(String::new, |p| p.unit.clone())
                })
                .collect(),
        }
    }

    /// Output names valid for `model` (pole quantities of every identified
    /// mode; derivatives for rigid and SEA). Crossing, KS, matrix, residue
    /// and zero outputs take arguments: see the README's output syntax.
    #[pyo3(signature = (model = "elastic"))]
    fn outputs(&self, py: Python<'_>, model: &str) -> PyResult<Vec<String>> {
        let kind = kind_arg(py, model)?;
        output_names(&self.vehicle, kind).map_err(|e| py_err(py, &CallError::analysis(&e, None)))
    }

    /// Values and exact derivatives: `(values, jacobian)` (jacobian
    /// `None` without `wrt`; rows = outputs, columns = `wrt`), plus a list
    /// of per-output Hessians (`None` where they do not exist) when
    /// `hessian=True`. Any failing output raises `FlexdynError`.
    #[pyo3(signature = (outputs, wrt = None, set = None, model = "elastic", range = None, hessian = false, step = None))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        outputs: &Bound<'py, PyAny>,
        wrt: Option<Vec<String>>,
        set: Option<&Bound<'py, PyAny>>,
        model: &str,
        range: Option<&str>,
        hessian: bool,
        step: Option<&str>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let outputs = outputs_arg(outputs)?;
        let wrt = wrt.unwrap_or_default();
        let call = self.call(
            py,
            &CallSpec {
                outputs: &outputs,
                wrt: &wrt,
                model: Some(model),
                range,
                step,
                hessian,
            },
        )?;
        let set = set
            .map(|s| set_arg(py, s, "set"))
            .transpose()?
            .unwrap_or_default();
        limits::set(set.len()).map_err(|e| py_err(py, &e))?;
        let vehicle = &self.vehicle;
        let outcome = py.detach(|| {
            let layers = [SetLayer {
                field: "set".into(),
                values: &set,
            }];
            call.design(vehicle, &layers).and_then(|d| call.run(&d))
        });
        let outcome = outcome.map_err(|e| py_err(py, &e))?;
        let entries = outcome.strict().map_err(|e| py_err(py, &e))?;
        let values: Vec<f64> = entries.iter().map(|o| o.value).collect();
        let values = values.into_pyarray(py).into_any();
        let jac = if wrt.is_empty() {
            py.None().into_bound(py)
        } else {
            let flat: Vec<f64> = entries
                .iter()
                .flat_map(|o| o.gradient.iter().copied())
                .collect();
            let a = Array2::from_shape_vec((entries.len(), wrt.len()), flat)
                .map_err(|e| py_err(py, &CallError::new("internal", e.to_string(), None)))?;
            a.into_pyarray(py).into_any()
        };
        if !hessian {
            return PyTuple::new(py, [values, jac]);
        }
        let k = wrt.len();
        let hs: Vec<Bound<'py, PyAny>> = entries
            .iter()
            .map(|o| match &o.hessian {
                Some(h) => Array2::from_shape_fn((k, k), |(r, c)| h[(r, c)])
                    .into_pyarray(py)
                    .into_any(),
                None => py.None().into_bound(py),
            })
            .collect();
        PyTuple::new(
            py,
            [values, jac, pyo3::types::PyList::new(py, hs)?.into_any()],
        )
    }

    /// Evaluate many designs in parallel (rayon; the GIL is released):
    /// `designs` is a list of `{param: value}` dicts, or with `names` a
    /// 2-D array whose columns are those parameters; `set` applies to every
    /// design first. Returns `(values, jacobian)` of shapes `(n, m)` and
    /// `(n, m, len(wrt))` (jacobian `None` without `wrt`). With
    /// `errors="raise"` (default) the first failing design raises; with
    /// `errors="return"` the result is `(values, jacobian, failures)`:
    /// `failures` lists `(design, output, FlexdynError)` (`output` `None`
    /// when the whole design failed) and exactly those entries are NaN.
    #[pyo3(signature = (designs, outputs, wrt = None, set = None, model = "elastic", range = None, names = None, errors = "raise", threads = None, step = None))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate_batch<'py>(
        &self,
        py: Python<'py>,
        designs: &Bound<'py, PyAny>,
        outputs: &Bound<'py, PyAny>,
        wrt: Option<Vec<String>>,
        set: Option<&Bound<'py, PyAny>>,
        model: &str,
        range: Option<&str>,
        names: Option<Vec<String>>,
        errors: &str,
        threads: Option<usize>,
        step: Option<&str>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let raise = match errors {
            "raise" => true,
            "return" => false,
            other => {
                return Err(py_err(
                    py,
                    &CallError::new(
                        "invalid_argument",
                        format!("errors=`{other}`: expected \"raise\" or \"return\""),
                        Some("errors".into()),
                    ),
                ))
            }
        };
        let outputs = outputs_arg(outputs)?;
        let wrt = wrt.unwrap_or_default();
        let call = self.call(
            py,
            &CallSpec {
                outputs: &outputs,
                wrt: &wrt,
                model: Some(model),
                range,
                step,
                hessian: false,
            },
        )?;
        let common = set
            .map(|s| set_arg(py, s, "set"))
            .transpose()?
            .unwrap_or_default();
        call.design(
            &self.vehicle,
            &[SetLayer {
                field: "set".into(),
                values: &common,
            }],
        )
        .map_err(|e| py_err(py, &e))?;
        let designs = designs_arg(py, designs, names.as_deref())?;
        limits::batch(common.len(), designs.iter().map(Vec::len)).map_err(|e| py_err(py, &e))?;
        let vehicle = &self.vehicle;
        let run = || -> Vec<DesignResult> {
            designs
                .par_iter()
                .enumerate()
                .map(|(k, d)| {
                    let layers = [
                        SetLayer {
                            field: "set".into(),
                            values: &common,
                        },
                        SetLayer {
                            field: format!("designs[{k}]"),
                            values: d,
                        },
                    ];
                    call.design(vehicle, &layers).and_then(|d| call.run(&d))
                })
                .collect()
        };
        let results = py.detach(|| match threads {
            None => Ok(run()),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map(|pool| pool.install(run))
                .map_err(|e| {
                    CallError::new(
                        "invalid_argument",
                        format!("threads: {e}"),
                        Some("threads".into()),
                    )
                }),
        });
        let results = results.map_err(|e| py_err(py, &e))?;
        let (n, m, k) = (results.len(), call.n_outputs(), wrt.len());
        let mut values = Array2::from_elem((n, m), f64::NAN);
        let mut jac = Array3::from_elem((n, m, k), f64::NAN);
        let mut failures: Vec<Bound<'py, PyAny>> = Vec::new();
        for (d, r) in results.iter().enumerate() {
            let fail = |e: &CallError, out: Option<usize>| -> PyResult<Bound<'py, PyAny>> {
                let e = CallError {
                    message: format!("design {d}: {}", e.message),
                    ..e.clone()
                };
                if raise {
                    return Err(py_err(py, &e));
                }
                let err = py_err(py, &e).into_value(py).into_bound(py).into_any();
                Ok(PyTuple::new(
                    py,
                    [
                        d.into_pyobject(py)?.into_any(),
                        out.into_pyobject(py)?.into_any(),
                        err,
                    ],
                )?
                .into_any())
            };
            match r {
                Err(e) => failures.push(fail(e, None)?),
                Ok(outcome) => {
                    for (i, entry) in outcome.entries.iter().enumerate() {
                        match entry {
                            Ok(o) => {
                                values[(d, i)] = o.value;
                                for (j, g) in o.gradient.iter().enumerate() {
                                    jac[(d, i, j)] = *g;
                                }
                            }
                            Err(e) => failures.push(fail(e, Some(i))?),
                        }
                    }
                }
            }
        }
        let values = values.into_pyarray(py).into_any();
        let jac = if k == 0 {
            py.None().into_bound(py)
        } else {
            jac.into_pyarray(py).into_any()
        };
        if raise {
            PyTuple::new(py, [values, jac])
        } else {
            PyTuple::new(
                py,
                [
                    values,
                    jac,
                    pyo3::types::PyList::new(py, failures)?.into_any(),
                ],
            )
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let me = slf.get();
        Ok((
            slf.get_type().getattr("loads")?,
            (me.text.clone(), me.file.clone()),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Aircraft(name={:?}, file={:?}, units={:?}, params={})",
            self.vehicle.name,
            self.file,
            self.vehicle.units.name(),
            self.vehicle.params().len()
        )
    }
}

/// The text of an input file through the one bounded reader
/// ([`crate::vehicle::input::read_bounded`]: regular files only, at most
/// [`crate::vehicle::input::FILE_LIMIT`]); an `input` error naming it.
fn bounded_text(py: Python<'_>, path: &std::path::Path, field: Option<&str>) -> PyResult<String> {
    crate::vehicle::input::read_bounded(
        path,
        crate::vehicle::input::FILE_LIMIT,
        "aircraft and study files",
    )
    .map_err(|e| {
        let file = path.display();
        let message = match e {
            // the Io message says "cannot read the file" itself
            crate::vehicle::input::ReadError::Io(m) => format!("{file}: cannot read the file: {m}"),
            other => format!("{file}: cannot read the file: {other}"),
        };
        py_err(
            py,
            &CallError::new("input", message, field.map(String::from)),
        )
    })
}

/// The text of an input file (a study file of `flexdyn.uq`), read as
/// flexdyn reads its own: regular files only, at most 64 MiB, UTF-8.
#[pyfunction]
fn read_text(py: Python<'_>, path: std::path::PathBuf) -> PyResult<String> {
    bounded_text(py, &path, None)
}

/// The native module.
#[pymodule]
fn _flexdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Aircraft>()?;
    m.add_function(wrap_pyfunction!(read_text, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
