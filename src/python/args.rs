//! Python arguments to the call's Rust types, with errors that name the
//! argument (`set.mass.iyy`, `designs[3]`) as the server's do.

use super::py_err;
use crate::api::CallError;
use crate::evaluate::split_top_level;
use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// Outputs: a list of names, or one string in the CLI's comma syntax
/// (`"short_period.zeta, A[q,alpha]"`).
pub(super) fn outputs_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(split_top_level(s.to_str()?));
    }
    obj.extract::<Vec<String>>()
}

/// `{name: value}` in the dict's order; a value that is not a real
/// number is a `bad_request` naming `field.name`.
pub(super) fn set_arg(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    field: &str,
) -> PyResult<Vec<(String, f64)>> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        py_err(
            py,
            &CallError::bad_request(
                format!("`{field}`: expected a dict of parameter names and numbers"),
                field,
            ),
        )
    })?;
    dict.iter()
        .map(|(k, v)| {
            let name: String = k.extract().map_err(|_| {
                py_err(
                    py,
                    &CallError::bad_request(
                        format!("`{field}`: parameter names must be strings, found {k}"),
                        field,
                    ),
                )
            })?;
            let value: f64 = v.extract().map_err(|_| {
                py_err(
                    py,
                    &CallError::bad_request(
                        format!(
                            "`{field}.{name}`: expected a number, found {}",
                            v.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                        ),
                        format!("{field}.{name}"),
                    ),
                )
            })?;
            Ok((name, value))
        })
        .collect()
}

/// Designs: a sequence of dicts, or with `names` a 2-D array (one row per
/// design, one column per name).
pub(super) fn designs_arg(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    names: Option<&[String]>,
) -> PyResult<Vec<Vec<(String, f64)>>> {
    let Some(names) = names else {
        let items: Vec<Bound<'_, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
        return items
            .iter()
            .enumerate()
            .map(|(k, d)| set_arg(py, d, &format!("designs[{k}]")))
            .collect();
    };
    let rows: Vec<Vec<f64>> = match obj.extract::<PyReadonlyArray2<f64>>() {
        Ok(a) => a
            .as_array()
            .rows()
            .into_iter()
            .map(|r| r.to_vec())
            .collect(),
        Err(_) => obj.extract::<Vec<Vec<f64>>>().map_err(|_| {
            py_err(
                py,
                &CallError::bad_request(
                    "`designs`: with `names`, expected a 2-D float array (one row per design)",
                    "designs",
                ),
            )
        })?,
    };
    rows.into_iter()
        .enumerate()
        .map(|(k, row)| {
            if row.len() != names.len() {
                return Err(py_err(
                    py,
                    &CallError::bad_request(
                        format!(
                            "`designs[{k}]`: expected {} values (one per name), found {}",
                            names.len(),
                            row.len()
                        ),
                        format!("designs[{k}]"),
                    ),
                ));
            }
            Ok(names.iter().cloned().zip(row).collect())
        })
        .collect()
}
