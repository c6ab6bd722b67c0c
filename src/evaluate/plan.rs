//! The f64 half of an evaluation: one model, one eigendecomposition, at
//! most one sweep, and per output a resolved `Plan` (indices, weights,
//! the crossing it refers to) with every check that does not need duals.

use super::output::{CrossingKind, CrossingQuantity, MatrixName, Output};
use super::range::SpeedRange;
use crate::analysis::flutter::{
    flutter, Direction, FlutterSweep, InstabilityPoint, KsGrid, KsOptions, PointKind, SweepOptions,
};
use crate::analysis::{modes, AnalysisError, Modal, PoleQuantity};
use crate::linalg::{Eigen, FirstOrder};
use crate::model::{assemble, ModelKind, StateSpace};
use crate::vehicle::Vehicle;
use nalgebra::{Complex, DMatrix};

/// Relative eigenvalue separation (to `max(||A||_F, 1)`) at or below which
/// an eigenvalue is treated as repeated: no derivative (the spike measured
/// round-off separations of exact repeats at ~1e-15).
const SEPARATION_TOL: f64 = 1e-8;
/// Largest accepted eigenvalue condition number `|w| |v| / |w v|`.
const CONDITION_TOL: f64 = 1e10;

/// What an output resolves to at the f64 design.
#[derive(Debug, Clone)]
pub(crate) enum Plan {
    Pole {
        index: usize,
        quantity: PoleQuantity,
        weights: FirstOrder,
    },
    Matrix {
        matrix: MatrixName,
        i: usize,
        j: usize,
    },
    /// Key into [`crate::model::NondimDerivatives::named`].
    Derivative(String),
    Residue {
        k: usize,
        j: usize,
        index: usize,
    },
    Zero {
        k: usize,
        j: usize,
        quantity: PoleQuantity,
        weights: FirstOrder,
    },
    DcGain {
        k: usize,
        j: usize,
    },
    Crossing {
        point: Box<InstabilityPoint>,
        quantity: CrossingQuantity,
    },
    Ks {
        opts: KsOptions,
        grid: KsGrid,
        /// The grid speeds (file units), for the reverse pass.
        speeds: Vec<f64>,
    },
    /// Steady roll power of control `j`.
    RollPower {
        j: usize,
    },
    /// The reversal of a control, found at the f64 design.
    Reversal(crate::analysis::reversal::Reversal),
    /// Peak response to the critical 1-cos gust.
    GustPeak {
        output: String,
        /// The (critical) gradient distance, file length.
        h: f64,
        velocity: GustVelocity,
    },
    /// RMS or zero-crossing rate of an output in continuous turbulence.
    Turbulence {
        output: String,
        turbulence: crate::analysis::turbulence::Turbulence,
        zero_crossings: bool,
    },
}

/// The design velocity of a gust output.
#[derive(Debug, Clone, Copy)]
pub(crate) enum GustVelocity {
    /// Given, file speed unit.
    Given(f64),
    /// 14 CFR 25.341 at the file's altitude: in `T` through the density
    /// ([`crate::analysis::gust::rule_velocity`]).
    Rule { f_g: f64 },
}

impl GustVelocity {
    /// The velocity for gradient distance `h` (file length) at `v`'s
    /// altitude and density (a file with a density never plans `Rule`).
    pub fn at<T: crate::Scalar>(&self, h: f64, v: &Vehicle<T>) -> T {
        match *self {
            GustVelocity::Given(u) => T::cst(u),
            GustVelocity::Rule { f_g } => {
                crate::analysis::gust::rule_velocity(v, h, f_g).unwrap_or_else(T::zero)
            }
        }
    }
}

/// Shared f64 work of one evaluation.
pub(crate) struct Base {
    pub kind: ModelKind,
    /// The request's sweep step (file units), if it gives one.
    pub step: Option<f64>,
    pub model: StateSpace<f64>,
    pub modal: Modal,
    pub sweep: Option<Result<FlutterSweep, AnalysisError>>,
}

fn unknown(what: &'static str, name: &str, valid: &[String]) -> AnalysisError {
    AnalysisError::UnknownName {
        what,
        name: name.to_string(),
        expected: format!("valid: {}", valid.join(", ")),
    }
}

/// Default sweep step: 0.5 kt in the file's speed unit (the `flutter`
/// command's default).
pub(crate) fn default_step(v: &Vehicle<f64>) -> f64 {
    0.5 * v.units.speed_per_kt()
}

/// The sweep of the crossing outputs over `range`: `step` (default
/// [`default_step`]), at most half the range.
pub(crate) fn sweep_options(
    v: &Vehicle<f64>,
    range: &SpeedRange,
    step: Option<f64>,
) -> SweepOptions {
    let step = step.unwrap_or_else(|| default_step(v));
    SweepOptions::new(
        range.from,
        range.to,
        step.min((range.to - range.from) / 2.0),
    )
}

impl Base {
    pub fn new(
        v: &Vehicle<f64>,
        kind: ModelKind,
        outputs: &[Output],
        range: Option<&SpeedRange>,
        step: Option<f64>,
    ) -> Result<Self, AnalysisError> {
        let model = assemble(v, kind)?;
        let modal = modes(&model)?;
        let sweep = outputs
            .iter()
            .any(|o| matches!(o, Output::Crossing { .. }))
            .then(|| {
                let r = range.ok_or_else(|| missing_range("flutter/divergence outputs"))?;
                Ok(flutter(
                    v,
                    kind,
                    &sweep_options(v, r, step),
                    &mut |_, _| {},
                )?)
            });
        Ok(Base {
            kind,
            step,
            model,
            modal,
            sweep,
        })
    }

    /// Resolve one output. `derivatives`: the caller wants derivatives
    /// (so repeated eigenvalues are errors, not just values).
    pub fn plan(
        &self,
        v: &Vehicle<f64>,
        out: &Output,
        range: Option<&SpeedRange>,
        derivatives: bool,
    ) -> Result<Plan, AnalysisError> {
        let m = &self.model;
        let name = out.to_string();
        let output_idx = |o: &str| {
            m.output_index(o)
                .ok_or_else(|| unknown("output", o, &m.outputs))
        };
        let input_idx = |i: &str| {
            m.input_index(i)
                .ok_or_else(|| unknown("input", i, &m.inputs))
        };
        Ok(match out {
            Output::Pole { mode, quantity } => {
                let index = self.pole_index(mode)?;
                if derivatives {
                    check_simple(&self.modal.eigen, &m.a, index, &name)?;
                    if *quantity == PoleQuantity::Zeta
                        && self.modal.eigen.values[index].norm() == 0.0
                    {
                        return Err(AnalysisError::NoDerivative {
                            output: name,
                            reason: "the damping ratio of a pole at the origin has no derivative"
                                .into(),
                        });
                    }
                }
                Plan::Pole {
                    index,
                    quantity: *quantity,
                    weights: FirstOrder::eigenvalue(&self.modal.eigen, index),
                }
            }
            Output::Matrix { matrix, row, col } => {
                let (rows, cols) = match matrix {
                    MatrixName::A => (&m.states, &m.states),
                    MatrixName::B => (&m.states, &m.inputs),
                    MatrixName::C => (&m.outputs, &m.states),
                    MatrixName::D => (&m.outputs, &m.inputs),
                };
                let what = |names: &Vec<String>| {
                    if std::ptr::eq(names, &m.states) {
                        "state"
                    } else if std::ptr::eq(names, &m.inputs) {
                        "input"
                    } else {
                        "output"
                    }
                };
                let i = rows
                    .iter()
                    .position(|x| x == row)
                    .ok_or_else(|| unknown(what(rows), row, rows))?;
                let j = cols
                    .iter()
                    .position(|x| x == col)
                    .ok_or_else(|| unknown(what(cols), col, cols))?;
                Plan::Matrix {
                    matrix: *matrix,
                    i,
                    j,
                }
            }
            Output::Derivative(d) => {
                if self.kind == ModelKind::Elastic {
                    return Err(AnalysisError::InvalidArgument(format!(
                        "output `{d}`: non-dimensional derivative outputs exist for the rigid and SEA models only"
                    )));
                }
                let key = match d.as_str() {
                    k if crate::vehicle::names::recovered_rigid()
                        .iter()
                        .any(|c| c.key == k) =>
                    {
                        d.clone()
                    }
                    other => {
                        let (coef, control) = other.split_at(3);
                        let j =
                            v.control_index(control)
                                .ok_or_else(|| AnalysisError::UnknownName {
                                    what: "derivative",
                                    name: d.clone(),
                                    expected: format!(
                                        "expected {}",
                                        crate::vehicle::names::derivative_outputs()
                                    ),
                                })?;
                        format!("{coef}delta[{j}]")
                    }
                };
                Plan::Derivative(key)
            }
            Output::Residue {
                output,
                input,
                mode,
            } => Plan::Residue {
                k: output_idx(output)?,
                j: input_idx(input)?,
                index: self.pole_index(mode)?,
            },
            Output::Zero {
                output,
                input,
                index,
                quantity,
            } => {
                let (k, j) = (output_idx(output)?, input_idx(input)?);
                let weights = zero_weights(m, k, j, *index, &name)?;
                if derivatives && *quantity == PoleQuantity::Zeta && weights.value.norm() == 0.0 {
                    return Err(AnalysisError::NoDerivative {
                        output: name,
                        reason: "the damping ratio of a zero at the origin has no derivative"
                            .into(),
                    });
                }
                Plan::Zero {
                    k,
                    j,
                    quantity: *quantity,
                    weights,
                }
            }
            Output::DcGain { output, input } => {
                let (k, j) = (output_idx(output)?, input_idx(input)?);
                if crate::linalg::relative_min_singular_value(&m.a, 1.0) < 1e-12 {
                    return Err(AnalysisError::Unavailable {
                        output: name,
                        reason: "the state matrix is singular (a pole at the origin): no DC gain"
                            .into(),
                    });
                }
                Plan::DcGain { k, j }
            }
            Output::Crossing {
                kind,
                index,
                quantity,
            } => {
                let r = range.ok_or_else(|| missing_range(&name))?;
                let sweep = match &self.sweep {
                    Some(Ok(s)) => s,
                    Some(Err(e)) => return Err(e.clone()),
                    None => return Err(missing_range(&name)),
                };
                let point = crossing(sweep, *kind, *index).ok_or_else(|| {
                    let found = count(sweep, *kind);
                    AnalysisError::Unavailable {
                        output: name.clone(),
                        reason: format!(
                            "no destabilizing {} crossing number {index} (0-based) in {} ({found} found)",
                            match kind {
                                CrossingKind::Flutter => "flutter",
                                CrossingKind::Divergence => "divergence",
                            },
                            r.text
                        ),
                    }
                })?;
                Plan::Crossing {
                    point: Box::new(point.clone()),
                    quantity: *quantity,
                }
            }
            Output::RollPower { control } => {
                let j = input_idx(control)?;
                let rm = crate::model::six_dof::roll_moments(v, self.kind)?;
                if rm.l_p == 0.0 {
                    return Err(AnalysisError::Unavailable {
                        output: name,
                        reason: "the adjusted roll damping L_p is zero: no steady roll".into(),
                    });
                }
                Plan::RollPower { j }
            }
            Output::Reversal { control } => {
                let j = input_idx(control)?;
                let r = range.ok_or_else(|| missing_range(&name))?;
                let o = sweep_options(v, r, self.step);
                Plan::Reversal(crate::analysis::reversal::reversal(
                    v,
                    self.kind,
                    j,
                    control,
                    (o.from, o.to, o.step),
                )?)
            }
            Output::GustPeak { output, h, u, f_g } => {
                let k = output_idx(output)?;
                let velocity = match (u, &v.flight.air) {
                    (Some(u), _) => GustVelocity::Given(*u),
                    (None, crate::vehicle::Air::Altitude(_)) => GustVelocity::Rule { f_g: *f_g },
                    (None, crate::vehicle::Air::Density(_)) => {
                        return Err(AnalysisError::Unavailable {
                            output: name,
                            reason: "no design velocity: give U=<speed> (the rule's velocity \
                                     needs an altitude, and the file gives a density)"
                                .into(),
                        })
                    }
                };
                // the gradient distance: given, or the critical one of the
                // tuning sweep (21 values, 30 to 350 ft)
                let h = match h {
                    Some(h) => *h,
                    None => {
                        let mut best = (f64::NEG_INFINITY, 0.0);
                        for hh in crate::analysis::gust::tuning_distances(v.units.length_to_m()) {
                            let uu = velocity.at(hh, v);
                            let p = crate::analysis::gust::peak(m, k, hh, &uu).map_err(|e| {
                                AnalysisError::Unavailable {
                                    output: name.clone(),
                                    reason: e.to_string(),
                                }
                            })?;
                            if p > best.0 {
                                best = (p, hh);
                            }
                        }
                        best.1
                    }
                };
                Plan::GustPeak {
                    output: output.clone(),
                    h,
                    velocity,
                }
            }
            Output::Turbulence {
                output,
                zero_crossings,
                spectrum,
                sigma,
                scale,
            } => {
                output_idx(output)?;
                let default =
                    crate::analysis::turbulence::DEFAULT_SCALE_FT * 0.3048 / v.units.length_to_m();
                Plan::Turbulence {
                    output: output.clone(),
                    turbulence: crate::analysis::turbulence::Turbulence {
                        spectrum: *spectrum,
                        sigma: *sigma,
                        scale: scale.unwrap_or(default),
                    },
                    zero_crossings: *zero_crossings,
                }
            }
            Output::KsDamping(spec) => {
                let r = range.ok_or_else(|| missing_range(&name))?;
                let speeds = r.grid(spec.points);
                Plan::Ks {
                    opts: KsOptions {
                        rho: spec.rho,
                        zeta_min: spec.zeta_min,
                    },
                    grid: KsGrid::new(v, self.kind, &speeds)?,
                    speeds,
                }
            }
        })
    }

    fn pole_index(&self, mode: &str) -> Result<usize, AnalysisError> {
        self.modal.pole(mode).map(|p| p.index).ok_or_else(|| {
            let known: Vec<String> = self.modal.poles.iter().map(|p| p.mode.clone()).collect();
            AnalysisError::UnknownName {
                what: "mode",
                name: mode.to_string(),
                expected: format!("the {} model has: {}", self.kind.name(), known.join(", ")),
            }
        })
    }
}

fn missing_range(what: &str) -> AnalysisError {
    AnalysisError::InvalidArgument(format!(
        "{what}: needs a speed range (`--range 30kt..150kt`, or `range = \"30kt..150kt\"` in a study)"
    ))
}

/// The `index`-th destabilizing, converged crossing of `kind`, by speed.
pub(crate) fn crossing(
    s: &FlutterSweep,
    kind: CrossingKind,
    index: usize,
) -> Option<&InstabilityPoint> {
    let want = match kind {
        CrossingKind::Flutter => PointKind::Flutter,
        CrossingKind::Divergence => PointKind::Divergence,
    };
    let mut pts: Vec<&InstabilityPoint> = s
        .points
        .iter()
        .filter(|p| p.kind == want && p.direction == Direction::Destabilizing && p.converged)
        .collect();
    pts.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    pts.get(index).copied()
}

fn count(s: &FlutterSweep, kind: CrossingKind) -> usize {
    (0..)
        .take_while(|&k| crossing(s, kind, k).is_some())
        .count()
}

/// A simple, well-conditioned eigenvalue, or a typed error.
fn check_simple(e: &Eigen, a: &DMatrix<f64>, i: usize, output: &str) -> Result<(), AnalysisError> {
    let z = e.values[i];
    let scale = a.norm().max(1.0);
    if let Some((j, sep)) = (0..e.len())
        .filter(|&j| j != i)
        .map(|j| (j, (e.values[j] - z).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
    {
        if sep <= SEPARATION_TOL * scale {
            return Err(AnalysisError::NoDerivative {
                output: output.to_string(),
                reason: format!(
                    "eigenvalue {z:.6} is repeated (eigenvalue {j} lies {sep:.2e} away): a repeated eigenvalue has no derivative"
                ),
            });
        }
    }
    let n = e.len();
    let (mut wn, mut vn) = (0.0, 0.0);
    let mut wv = Complex::new(0.0, 0.0);
    for k in 0..n {
        wn += e.left[(i, k)].norm_sqr();
        vn += e.right[(k, i)].norm_sqr();
        wv += e.left[(i, k)] * e.right[(k, i)];
    }
    let cond = (wn * vn).sqrt() / wv.norm();
    if cond.is_nan() || cond > CONDITION_TOL {
        return Err(AnalysisError::NoDerivative {
            output: output.to_string(),
            reason: format!(
                "eigenvalue {z:.6} is ill-conditioned (condition number {cond:.2e} > {CONDITION_TOL:.0e}): nearly defective, its derivative is not computable"
            ),
        });
    }
    Ok(())
}

/// The system pencil `[[A, b], [c, d]]` of one SISO pair, `(n+1) x (n+1)`.
pub(crate) fn pencil<T: crate::Scalar>(m: &StateSpace<T>, k: usize, j: usize) -> DMatrix<T> {
    let n = m.n_states();
    DMatrix::from_fn(n + 1, n + 1, |r, s| match (r < n, s < n) {
        (true, true) => m.a[(r, s)].clone(),
        (true, false) => m.b[(r, j)].clone(),
        (false, true) => m.c[(k, s)].clone(),
        (false, false) => m.d[(k, j)].clone(),
    })
}

/// First-order weights of transmission zero `index` of the pair (k, j):
/// with right and left null vectors `x`, `y` of `M - z E` (smallest
/// singular vectors), `dz = y^H dM x / (y^H E x)`, `E = diag(I, 0)`.
fn zero_weights(
    m: &StateSpace<f64>,
    k: usize,
    j: usize,
    index: usize,
    output: &str,
) -> Result<FirstOrder, AnalysisError> {
    let tf = crate::analysis::transfer_function(m, &m.outputs[k], &m.inputs[j]).map_err(|e| {
        AnalysisError::Unavailable {
            output: output.to_string(),
            reason: e.to_string(),
        }
    })?;
    let zeros: Vec<Complex<f64>> = tf.zeros.iter().map(|f| Complex::new(f.re, f.im)).collect();
    let z = *zeros.get(index).ok_or_else(|| AnalysisError::Unavailable {
        output: output.to_string(),
        reason: format!(
            "the transfer function has {} finite zeros (0-based index {index})",
            zeros.len()
        ),
    })?;
    let n = m.n_states();
    let p0 = pencil(m, k, j);
    let p = DMatrix::<Complex<f64>>::from_fn(n + 1, n + 1, |r, s| {
        let e = if r == s && r < n {
            z
        } else {
            Complex::new(0.0, 0.0)
        };
        Complex::new(p0[(r, s)], 0.0) - e
    });
    let svd = p.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return Err(AnalysisError::NoDerivative {
            output: output.to_string(),
            reason: "the pencil SVD did not converge".into(),
        });
    };
    let imin = (0..n + 1)
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .unwrap_or(0);
    let x: Vec<Complex<f64>> = (0..n + 1).map(|r| vt[(imin, r)].conj()).collect();
    let y: Vec<Complex<f64>> = (0..n + 1).map(|r| u[(r, imin)].conj()).collect();
    let yex: Complex<f64> = (0..n).map(|r| y[r] * x[r]).sum();
    if yex.norm() < 1e-12 {
        return Err(AnalysisError::NoDerivative {
            output: output.to_string(),
            reason: format!("zero {z:.6} is not simple (y^H E x = 0)"),
        });
    }
    Ok(FirstOrder::from_vectors(z, &y, &x, yex))
}

/// Whether an output's need is at most `A` (for seeding).
pub(crate) fn a_only(outputs: &[Output]) -> bool {
    outputs.iter().all(|o| o.depends_on_a_only())
}
