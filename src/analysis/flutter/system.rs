//! The matrix families a sweep runs over: a vehicle model at fixed air
//! density, or any function of a (dual) speed.

use super::FlutterError;
use crate::model::{assemble, state_matrix, ModelKind};
use crate::vehicle::{Air, Vehicle};
use nalgebra::DMatrix;
use num_dual::Dual64;

/// A family of state matrices `A(V)`: what the sweep needs from a model.
pub trait SpeedSystem {
    /// State names (for mode identification).
    fn states(&self) -> &[String];
    /// `A(V)`.
    fn matrix(&self, speed: f64) -> Result<DMatrix<f64>, FlutterError>;
    /// `A(V)` with the speed as a dual number (its eps part is `dA/dV`).
    fn matrix_dual(&self, speed: Dual64) -> Result<DMatrix<Dual64>, FlutterError>;
}

/// A vehicle model swept over speed at the vehicle's air density.
pub struct VehicleSystem {
    veh: Vehicle<f64>,
    kind: ModelKind,
    states: Vec<String>,
}

impl VehicleSystem {
    /// The sweep system of `veh` (density evaluated once and fixed; a
    /// six-DOF model without its altitude and heading states,
    /// [`Vehicle::drop_neutral_states`]).
    pub fn new(veh: &Vehicle<f64>, kind: ModelKind) -> Result<Self, FlutterError> {
        let mut v = veh.clone();
        v.flight.air = Air::Density(veh.density());
        // (six-DOF: without the altitude and heading integrators)
        v.drop_neutral_states();
        let states = assemble(&v, kind)?.states;
        Ok(VehicleSystem {
            veh: v,
            kind,
            states,
        })
    }
}

impl SpeedSystem for VehicleSystem {
    fn states(&self) -> &[String] {
        &self.states
    }
    fn matrix(&self, speed: f64) -> Result<DMatrix<f64>, FlutterError> {
        Ok(state_matrix(&self.veh.at_speed(speed), self.kind)?)
    }
    fn matrix_dual(&self, speed: Dual64) -> Result<DMatrix<Dual64>, FlutterError> {
        let v: Vehicle<Dual64> = self.veh.constant();
        Ok(state_matrix(&v.at_speed(speed), self.kind)?)
    }
}

/// A matrix family given by a function of a dual speed (tests, examples).
pub struct MatrixFamily<F: Fn(Dual64) -> DMatrix<Dual64>> {
    pub states: Vec<String>,
    pub f: F,
}

impl<F: Fn(Dual64) -> DMatrix<Dual64>> SpeedSystem for MatrixFamily<F> {
    fn states(&self) -> &[String] {
        &self.states
    }
    fn matrix(&self, speed: f64) -> Result<DMatrix<f64>, FlutterError> {
        Ok((self.f)(Dual64::from(speed)).map(|x| x.re))
    }
    fn matrix_dual(&self, speed: Dual64) -> Result<DMatrix<Dual64>, FlutterError> {
        Ok((self.f)(speed))
    }
}
