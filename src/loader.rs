//! Loading an aircraft: the file read and checked by [`crate::vehicle`]
//! (schema, units, presence rules), then, for a file whose derivative
//! tables come from its geometry (`geometry.derivatives = "geometry"`),
//! completed with the aero layer's tables ([`crate::aero::derive`]) and
//! validated again. It sits above both layers, so `vehicle` never calls
//! `aero`; every consumer sees a complete vehicle.

use crate::vehicle::file::validate;
use crate::vehicle::{load_tabulated, parse_tabulated, FileFormat, InputError, Vehicle};
use std::path::Path;

/// Read, validate and (for a geometry-only file) complete an aircraft file
/// (TOML or JSON, by its extension). The read is bounded
/// ([`crate::vehicle::input::read_bounded`]).
pub fn load(path: impl AsRef<Path>) -> Result<Vehicle<f64>, InputError> {
    let path = path.as_ref();
    complete(&path.display().to_string(), load_tabulated(path)?.vehicle)
}

/// [`load`] on text; `file` names it in errors.
pub fn parse(
    file: &str,
    text: &str,
    format: Option<FileFormat>,
) -> Result<Vehicle<f64>, InputError> {
    complete(file, parse_tabulated(file, text, format)?.vehicle)
}

/// A vehicle as its file gives it, with the derivative tables derived
/// from its geometry when the file asks for that (unchanged otherwise).
pub fn complete(file: &str, vehicle: Vehicle<f64>) -> Result<Vehicle<f64>, InputError> {
    if !vehicle.derives_from_geometry() {
        return Ok(vehicle);
    }
    let v = crate::aero::derive(&vehicle).map_err(|e| InputError::Field {
        file: file.into(),
        path: e.path(),
        message: e.to_string(),
    })?;
    validate(&v).map_err(|(path, message)| InputError::Field {
        file: file.into(),
        path,
        message: format!("{message} (derived from the geometry)"),
    })?;
    Ok(v)
}
