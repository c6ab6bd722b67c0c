//! The design -> vehicle step: named design variables (registry
//! parameters with values, bounds and scales) and the vehicle they make,
//! in f64 or lifted to any [`Scalar`] with chosen variables seeded.

use crate::analysis::AnalysisError;
use crate::model::enters_state_matrix;
use crate::vehicle::{ParamPath, Vehicle};
use crate::Scalar;
use serde::Serialize;

/// One design variable: a registry parameter with its current value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variable {
    /// Dotted registry name (`modes[0].frequency_hz`).
    pub name: String,
    /// Position in the registry ([`Vehicle::params`] order).
    pub registry_index: usize,
    pub value: f64,
    /// Bounds (infinite when unbounded).
    pub lower: f64,
    pub upper: f64,
    /// Typical magnitude for scaling (default `|initial value|`, or 1 at 0).
    pub scale: f64,
    /// Whether the parameter can reach the state matrix `A`
    /// ([`enters_state_matrix`]): eigenvalue-only outputs have exactly zero
    /// derivatives with respect to the others, which are then not seeded.
    pub enters_state_matrix: bool,
}

/// A vehicle with named design variables.
#[derive(Debug, Clone)]
pub struct Design {
    current: Vehicle<f64>,
    paths: Vec<ParamPath>,
    variables: Vec<Variable>,
    /// Registry index -> variable index.
    slot: Vec<Option<usize>>,
}

impl Design {
    /// A design with no variables (values only).
    pub fn new(base: Vehicle<f64>) -> Self {
        let paths: Vec<ParamPath> = base.param_paths().into_iter().map(|(p, _)| p).collect();
        Design {
            slot: vec![None; paths.len()],
            current: base,
            paths,
            variables: Vec::new(),
        }
    }

    /// Every registry parameter as an (unbounded) variable, in registry order.
    pub fn all_parameters(base: Vehicle<f64>) -> Self {
        let mut d = Design::new(base);
        for (k, (path, value)) in d.current.param_paths().into_iter().enumerate() {
            d.push(k, path, value, f64::NEG_INFINITY, f64::INFINITY, None);
        }
        d
    }

    /// The named registry parameters as (unbounded) variables.
    pub fn with_variables<S: AsRef<str>>(
        base: Vehicle<f64>,
        names: &[S],
    ) -> Result<Self, AnalysisError> {
        let mut d = Design::new(base);
        for n in names {
            d.add(n.as_ref(), f64::NEG_INFINITY, f64::INFINITY, None)?;
        }
        Ok(d)
    }

    fn push(
        &mut self,
        k: usize,
        path: ParamPath,
        value: f64,
        lower: f64,
        upper: f64,
        scale: Option<f64>,
    ) {
        self.slot[k] = Some(self.variables.len());
        self.variables.push(Variable {
            name: path.name(),
            registry_index: k,
            value,
            lower,
            upper,
            scale: scale.unwrap_or(if value != 0.0 { value.abs() } else { 1.0 }),
            // closed loops: B and C reach A (model::feedback)
            enters_state_matrix: enters_state_matrix(path) || !self.current.feedback.is_empty(),
        });
    }

    /// Registry index of a parameter name, or an error with the nearest name.
    pub fn registry_index(&self, name: &str) -> Result<usize, AnalysisError> {
        self.paths.iter().position(|p| *p == name).ok_or_else(|| {
            let nearest = self
                .paths
                .iter()
                .map(|p| p.name())
                .min_by(|a, b| strsim::levenshtein(a, name).cmp(&strsim::levenshtein(b, name)))
                .filter(|n| strsim::levenshtein(n, name) <= 3.max(name.len() / 4));
            AnalysisError::UnknownName {
                what: "parameter",
                name: name.to_string(),
                expected: match nearest {
                    Some(n) => {
                        format!("did you mean `{n}`? (`flexdyn params FILE` lists them all)")
                    }
                    None => "`flexdyn params FILE` lists the parameter names".to_string(),
                },
            }
        })
    }

    /// Add a variable (a registry parameter, once) with bounds and an
    /// optional scale.
    pub fn add(
        &mut self,
        name: &str,
        lower: f64,
        upper: f64,
        scale: Option<f64>,
    ) -> Result<&Variable, AnalysisError> {
        let k = self.registry_index(name)?;
        if self.slot[k].is_some() {
            return Err(AnalysisError::InvalidArgument(format!(
                "design variable `{name}` given twice"
            )));
        }
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(AnalysisError::InvalidArgument(format!(
                "design variable `{name}`: expected lower <= upper, found {lower} and {upper}"
            )));
        }
        if let Some(s) = scale {
            if !(s.is_finite() && s > 0.0) {
                return Err(AnalysisError::InvalidArgument(format!(
                    "design variable `{name}`: scale must be positive and finite, found {s}"
                )));
            }
        }
        let value = self.current.param_paths()[k].1;
        self.push(k, self.paths[k], value, lower, upper, scale);
        Ok(&self.variables[self.variables.len() - 1])
    }

    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Variable names, in order.
    pub fn names(&self) -> Vec<String> {
        self.variables.iter().map(|v| v.name.clone()).collect()
    }

    /// Variable values, in order.
    pub fn values(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.value).collect()
    }

    /// Set all variable values (in order).
    pub fn set_values(&mut self, x: &[f64]) -> Result<(), AnalysisError> {
        if x.len() != self.variables.len() {
            return Err(AnalysisError::InvalidArgument(format!(
                "expected {} design values, found {}",
                self.variables.len(),
                x.len()
            )));
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(AnalysisError::InvalidArgument(format!(
                "design variable `{}`: value {} is not finite",
                self.variables[k].name, x[k]
            )));
        }
        for (var, &v) in self.variables.iter_mut().zip(x) {
            var.value = v;
        }
        self.apply()
    }

    /// Set one parameter by name: a variable, or any other registry
    /// parameter of the base vehicle.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), AnalysisError> {
        let k = self.registry_index(name)?;
        if !value.is_finite() {
            return Err(AnalysisError::InvalidArgument(format!(
                "parameter `{name}`: value {value} is not finite"
            )));
        }
        match self.slot[k] {
            Some(i) => {
                self.variables[i].value = value;
                self.apply()
            }
            None => {
                let path = self.paths[k];
                self.current =
                    self.current
                        .map_fields(&mut |p, x| if p == path { value } else { *x });
                self.rederive()
            }
        }
    }

    fn apply(&mut self) -> Result<(), AnalysisError> {
        let (slot, vars) = (&self.slot, &self.variables);
        // registry indices count the free parameters only (derived tables
        // of a geometry aircraft are not in the registry)
        let mask = self.current.derived_mask();
        let mut k = 0;
        self.current = self.current.map_fields(&mut |p, x| {
            if mask.is_derived(p) {
                return *x;
            }
            let v = slot[k].map_or(*x, |i| vars[i].value);
            k += 1;
            v
        });
        self.rederive()
    }

    /// AERO HOOK (issue 11): a vehicle whose tables are derived from its
    /// geometry re-derives them after a parameter change (identity
    /// otherwise); an invalid geometry (a flap past the tip, ...) is an
    /// error naming the field.
    fn rederive(&mut self) -> Result<(), AnalysisError> {
        if self.current.derives_from_geometry() {
            self.current = crate::aero::derive(&self.current)
                .map_err(|e| AnalysisError::InvalidArgument(format!("geometry: {e}")))?;
        }
        Ok(())
    }

    /// The same design whose vehicle carries these accelerometers (they
    /// are outputs, not parameters: the registry is unchanged).
    pub(crate) fn with_accelerometers(&self, acc: Vec<crate::vehicle::Accelerometer>) -> Design {
        let mut d = self.clone();
        d.current.accelerometers = acc;
        d
    }

    /// The vehicle at the current design.
    pub fn vehicle(&self) -> &Vehicle<f64> {
        &self.current
    }

    /// The vehicle lifted to `T`: variable `i` through `seed(i, value)`,
    /// every other parameter a constant.
    ///
    /// AERO HOOK (issue 11): a geometry-derived vehicle recomputes its
    /// tables from the lifted geometry ([`crate::aero::derive`]), so
    /// derivatives with respect to flap layout, planform and mode shapes
    /// reach the model. It cannot fail here: the f64 vehicle was derived
    /// from the same geometry values (on load or in `apply`); should it
    /// fail, the tables stay constant in `T`.
    pub fn lift<T: Scalar>(&self, seed: &mut impl FnMut(usize, f64) -> T) -> Vehicle<T> {
        let vd = self.current.lift(&mut |k, _, x| match self.slot[k] {
            Some(i) => seed(i, x),
            None => T::cst(x),
        });
        if vd.derives_from_geometry() {
            if let Ok(v) = crate::aero::derive(&vd) {
                return v;
            }
        }
        vd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn maewing1() -> Vehicle<f64> {
        crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing1.toml"
        ))
        .unwrap()
    }

    #[test]
    fn variables_set_the_vehicle_and_seed_only_themselves() {
        let mut d = Design::with_variables(maewing1(), &["mass.iyy", "controls[0].CL"]).unwrap();
        assert_eq!(d.names(), vec!["mass.iyy", "controls[0].CL"]);
        assert!(d.variables()[0].enters_state_matrix);
        assert!(!d.variables()[1].enters_state_matrix);
        d.set_values(&[0.5, 0.9]).unwrap();
        assert_eq!(d.vehicle().mass.iyy, 0.5);
        assert_eq!(d.vehicle().controls[0].cl, 0.9);
        d.set("flight.speed", 80.0).unwrap();
        assert_eq!(d.vehicle().flight.speed, 80.0);
        assert_eq!(d.values(), vec![0.5, 0.9]);
        let vd: Vehicle<num_dual::Dual64> = d.lift(&mut |i, x| {
            let t = num_dual::Dual64::from(x);
            if i == 0 {
                t.derivative()
            } else {
                t
            }
        });
        assert_eq!(vd.mass.iyy.eps, 1.0);
        assert_eq!(vd.controls[0].cl.eps, 0.0);
        assert_eq!(vd.flight.speed.re, 80.0);
        let e = Design::with_variables(maewing1(), &["mass.iyyy"]).unwrap_err();
        assert!(e.to_string().contains("did you mean `mass.iyy`"), "{e}");
        assert!(d.add("mass.iyy", 0.0, 1.0, None).is_err());
        assert!(d.set_values(&[1.0]).is_err());
        assert!(d.set_values(&[f64::NAN, 1.0]).is_err());
    }
}
