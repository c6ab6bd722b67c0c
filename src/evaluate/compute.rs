//! The scalar-generic half of an evaluation: each `Plan` computed on a
//! vehicle lifted to `T`, with the model built only as far as needed.

use super::output::{CrossingQuantity, MatrixName};
use super::plan::{pencil, Base, Plan};
use crate::analysis::flutter::lift_point;
use crate::analysis::quantity::modulus;
use crate::analysis::AnalysisError;
use crate::linalg::{lift_pair, LiftFirstOrder};
use crate::model::{
    assemble, sea_derivatives, state_matrix, ModelKind, NondimDerivatives, StateSpace,
};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::{Complex, DMatrix};

/// How the eigenvalue parts are differentiated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Order {
    /// Values and exact first derivatives (first-order formula).
    First,
    /// Exact second derivatives (bordered-system lift, two passes).
    Second,
}

/// A lifted vehicle and its model, built lazily: `A` alone for poles and
/// `A[..]` entries, the full model for the rest.
pub(crate) struct Lifted<T: Scalar> {
    pub vd: Vehicle<T>,
    kind: ModelKind,
    a: Option<DMatrix<T>>,
    full: Option<StateSpace<T>>,
    derivs: Option<NondimDerivatives<T>>,
}

impl<T: Scalar> Lifted<T> {
    pub fn new(vd: Vehicle<T>, kind: ModelKind) -> Self {
        Lifted {
            vd,
            kind,
            a: None,
            full: None,
            derivs: None,
        }
    }

    fn a(&mut self) -> Result<&DMatrix<T>, AnalysisError> {
        let a = match self.a.take() {
            Some(a) => a,
            // the SEA residualization gives A and the rest together
            None if self.kind == ModelKind::Sea || self.full.is_some() => self.full()?.a.clone(),
            None => state_matrix(&self.vd, self.kind)?,
        };
        Ok(self.a.insert(a))
    }

    fn full(&mut self) -> Result<&StateSpace<T>, AnalysisError> {
        let full = match self.full.take() {
            Some(f) => f,
            None => assemble(&self.vd, self.kind)?,
        };
        Ok(self.full.insert(full))
    }
}

/// The value of one resolved output in `T`.
pub(crate) fn compute<T: LiftFirstOrder>(
    base: &Base,
    plan: &Plan,
    lifted: &mut Lifted<T>,
    order: Order,
    output: &str,
) -> Result<T, AnalysisError> {
    let no_second = |what: &str| AnalysisError::NoDerivative {
        output: output.to_string(),
        reason: format!(
            "second derivatives of {what} are not available (first-order formula only)"
        ),
    };
    Ok(match plan {
        Plan::Pole {
            index,
            quantity,
            weights,
        } => {
            let z = match order {
                Order::First => T::lift_first_order(weights, lifted.a()?),
                Order::Second => lift_pair(lifted.a()?, &base.modal.eigen, *index)?.value,
            };
            quantity.of(&z)
        }
        Plan::Matrix { matrix, i, j } => match matrix {
            MatrixName::A => lifted.a()?[(*i, *j)].clone(),
            MatrixName::B => lifted.full()?.b[(*i, *j)].clone(),
            MatrixName::C => lifted.full()?.c[(*i, *j)].clone(),
            MatrixName::D => lifted.full()?.d[(*i, *j)].clone(),
        },
        Plan::Derivative(key) => {
            if lifted.derivs.is_none() {
                let full = lifted.full()?.clone();
                lifted.derivs = Some(sea_derivatives(&lifted.vd, &full));
            }
            lifted
                .derivs
                .as_ref()
                .map(|d| d.named())
                .into_iter()
                .flatten()
                .find(|(n, _)| n == key)
                .map(|(_, x)| x)
                .ok_or_else(|| AnalysisError::UnknownName {
                    what: "derivative",
                    name: output.to_string(),
                    expected: crate::vehicle::names::derivative_outputs(),
                })?
        }
        Plan::Residue { k, j, index } => {
            let m = lifted.full()?;
            residue_magnitude(m, &base.modal.eigen, *k, *j, *index)?
        }
        Plan::Zero {
            k,
            j,
            quantity,
            weights,
        } => {
            if order == Order::Second {
                return Err(no_second("transmission zeros"));
            }
            let m = lifted.full()?;
            let z = weights.lift(&pencil(m, *k, *j));
            quantity.of(&z)
        }
        Plan::DcGain { k, j } => {
            let m = lifted.full()?;
            dc_gain(m, *k, *j).ok_or_else(|| AnalysisError::Unavailable {
                output: output.to_string(),
                reason: "the state matrix is singular: no DC gain".into(),
            })?
        }
        Plan::Crossing { point, quantity } => {
            if order == Order::Second {
                return Err(no_second("crossing speeds"));
            }
            let (speed, freq) = lift_point(&lifted.vd, base.kind, point)?;
            match quantity {
                CrossingQuantity::Speed => speed,
                CrossingQuantity::FrequencyHz => freq,
            }
        }
        Plan::RollPower { j } => crate::model::six_dof::roll_power(&lifted.vd, base.kind, *j)?,
        Plan::Reversal(point) => {
            if order == Order::Second {
                return Err(no_second("reversal speeds"));
            }
            crate::analysis::reversal::lift_reversal(&lifted.vd, base.kind, point)?
        }
        Plan::GustPeak {
            output: signal,
            h,
            velocity,
        } => {
            if order == Order::Second {
                return Err(no_second("gust peaks"));
            }
            let u = velocity.at(*h, &lifted.vd);
            let m = lifted.full()?;
            let k = signal_index(&m.outputs, signal)?;
            crate::analysis::gust::peak(m, k, *h, &u).map_err(|e| AnalysisError::Unavailable {
                output: output.to_string(),
                reason: e.to_string(),
            })?
        }
        Plan::Turbulence {
            output: signal,
            turbulence,
            zero_crossings,
        } => {
            if order == Order::Second {
                return Err(no_second("turbulence responses"));
            }
            // without the altitude and heading integrators (their zero
            // eigenvalues leave the variance undefined)
            let m = if lifted.vd.six_dof.is_some() {
                let mut v = lifted.vd.clone();
                v.drop_neutral_states();
                assemble(&v, base.kind)?
            } else {
                lifted.full()?.clone()
            };
            let k = signal_index(&m.outputs, signal)?;
            crate::analysis::turbulence::rms(&m, k, turbulence, *zero_crossings).map_err(|e| {
                AnalysisError::Unavailable {
                    output: output.to_string(),
                    reason: e.to_string(),
                }
            })?
        }
        Plan::Ks { opts, grid, .. } => {
            if order == Order::Second {
                return Err(no_second("the KS aggregate"));
            }
            grid.value(&lifted.vd, opts)?
        }
    })
}

/// The index of model output `signal` in `outputs`.
fn signal_index(outputs: &[String], signal: &str) -> Result<usize, AnalysisError> {
    outputs
        .iter()
        .position(|o| o == signal)
        .ok_or_else(|| AnalysisError::UnknownSignal {
            what: "output",
            name: signal.to_string(),
            message: format!("the model has no output `{signal}`"),
        })
}

/// `|R_kij| = |(c_k v_i)(w_i b_j)|` (paper Eq. 46) with the eigenpair lifted
/// to `T` ([`lift_pair`]: the eigenvector derivatives are included; the
/// product does not depend on the eigenvector scaling).
pub(crate) fn residue_magnitude<T: Scalar>(
    m: &StateSpace<T>,
    eig: &crate::linalg::Eigen,
    k: usize,
    j: usize,
    index: usize,
) -> Result<T, AnalysisError> {
    let pair = lift_pair(&m.a, eig, index)?;
    let zero = Complex::new(T::zero(), T::zero());
    let (mut cv, mut wb) = (zero.clone(), zero);
    for l in 0..m.n_states() {
        cv += pair.right[l].clone() * m.c[(k, l)].clone();
        wb += pair.left[l].clone() * m.b[(l, j)].clone();
    }
    Ok(modulus(&(cv * wb)))
}

/// `G(0) = D - C A^-1 B` for one pair, by LU in `T` (None if singular).
fn dc_gain<T: Scalar>(m: &StateSpace<T>, k: usize, j: usize) -> Option<T> {
    let b = m.b.column(j).into_owned();
    let x = m.a.clone().lu().solve(&b)?;
    let cx = (0..m.n_states()).fold(T::zero(), |acc, l| acc + m.c[(k, l)].clone() * x[l].clone());
    Some(m.d[(k, j)].clone() - cx)
}
