//! Reverse-mode (adjoint) gradients on the evaluation path: outputs whose
//! first derivative is a contraction `<G, dA/dp>` of the state matrix's
//! derivative with one real cotangent `G` get their whole gradient from one
//! reverse pass over the assembly ([`crate::model::adjoint`]) instead of
//! one dual assembly per block of 16 parameters.
//!
//! Covered (first derivatives, vehicles with no `[[feedback]]` loops and
//! tables not derived from a geometry: [`crate::model::adjoint::applies`]):
//!
//! - poles (`<mode>.re, .im, .wn, .zeta, .frequency_hz`):
//!   `G = c_re Re P + c_im Im P`, `P = w^T v^T / (w v)`, `c` the partials of
//!   the quantity at the pole ([`crate::linalg::FirstOrder::cotangent`]);
//! - `A[i,j]`: `G = e_i e_j^T`;
//! - crossings (`flutter.speed`, `flutter.frequency_hz`, `divergence.speed`):
//!   the implicit-function-theorem cotangents on `A(V0)`
//!   ([`crate::analysis::flutter::point_cotangents`]);
//! - `ks_damping`: one cotangent on `A(V_k)` per grid speed (softmax
//!   weights of the damping-ratio cotangents, `evaluate::adjoint_ks`);
//! - residue magnitudes `|R_kij|`: cotangents on `A`, `B` and `C`
//!   (`evaluate::adjoint_residue`, `model::adjoint_io`);
//! - `rms(..)` and `n0(..)` of outputs without gust feedthrough: the
//!   adjoint Lyapunov cotangents on `A`, `B` and `C` plus the filter's
//!   speed derivative, a scalar times the speed's forward derivative
//!   (`evaluate::adjoint_turbulence`).
//!
//! Every other output (zeros, DC gains, `B`/`C`/`D` entries, SEA
//! derivatives), and every output of a feedback or geometry-derived
//! vehicle, keeps the forward dual path of [`super::evaluate`]; so does any
//! output whose reverse pass fails (the dual path then reports the error).
//! [`super::Derivatives::Jacobian`] runs this pass only above a measured
//! number of forward blocks (`prefer_reverse` in `evaluate/mod.rs`).

use super::output::{CrossingQuantity, MatrixName};
use super::plan::{Base, Plan};
use super::{Design, OutputValue};
use crate::analysis::flutter::point_cotangents;
use crate::analysis::AnalysisError;
use crate::model::adjoint::{
    applies, contract, is_local, local_bars, open_cotangent, open_kind, LocalBars, Slot,
};
use crate::model::adjoint_io::{
    contract_model, is_local_io, local_bars_io, open_cotangent_io, Cotangent,
};
use crate::model::{assemble, state_matrix, StateSpace};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::{Complex, Const, DMatrix, U1};
use num_dual::DualSVec64;

/// Forward block size for the few non-local parameters (speed, density,
/// mass, `Iyy`, area, chord: 6 on a table aircraft, so one block).
const BLOCK: usize = 8;

/// A plan's cotangent: on `A` alone (poles, `A` entries, crossings) or on
/// `A`, `B` and `C` (residues).
enum Cot {
    A(DMatrix<f64>),
    Full(Cotangent),
}

/// One output handled here: its cotangent on the model at a speed.
struct Job {
    output: usize,
    /// `None`: the design's flight speed; `Some(V0)`: a crossing's speed.
    speed: Option<f64>,
    g: Cot,
    /// The value's derivative in the flight speed besides the model's
    /// (the turbulence filter's), times `dV/dp` in the forward blocks.
    dv: f64,
    /// The cotangent carried to the open-loop model (filled by the pass;
    /// `None` if that failed).
    g_open: Option<Cot>,
}

/// The f64 vehicle and open-loop model at one speed of the pass.
struct AtSpeed {
    speed: Option<f64>,
    veh: Vehicle<f64>,
    /// The full open-loop model when a job at this speed reads `B` / `C`.
    open: Option<StateSpace<f64>>,
    a_open: DMatrix<f64>,
}

/// Fill the gradients of the outputs this pass covers; returns, per plan,
/// whether it was filled (the dual path does the others).
pub(crate) fn fill(
    design: &Design,
    base: &Base,
    plans: &[Result<Plan, AnalysisError>],
    results: &mut [Result<OutputValue, AnalysisError>],
) -> Vec<bool> {
    let mut covered = vec![false; plans.len()];
    let v = design.vehicle();
    if !applies(v) {
        return covered;
    }
    let mut jobs: Vec<Job> = Vec::new();
    for (i, (plan, res)) in plans.iter().zip(results.iter()).enumerate() {
        let (Ok(plan), Ok(_)) = (plan, res) else {
            continue;
        };
        for (speed, g, dv) in cotangents(v, base, plan) {
            jobs.push(Job {
                output: i,
                speed,
                g,
                dv,
                g_open: None,
            });
        }
    }
    if jobs.is_empty() {
        return covered;
    }
    let kind = base.kind;
    let okind = open_kind(kind);
    let paths = v.param_paths();
    let vars = design.variables();
    let any_full = jobs.iter().any(|j| matches!(j.g, Cot::Full(_)));
    // The f64 vehicle and open-loop model once per distinct speed.
    let mut at: Vec<AtSpeed> = Vec::new();
    for job in &jobs {
        if at.iter().any(|s| same(s.speed, job.speed)) {
            continue;
        }
        let veh = match job.speed {
            Some(s) => v.at_speed(s),
            None => v.clone(),
        };
        let full = jobs
            .iter()
            .any(|j| same(j.speed, job.speed) && matches!(j.g, Cot::Full(_)));
        let (open, a_open) = if full {
            match assemble(&veh, okind) {
                Ok(m) => {
                    let a = m.a.clone();
                    (Some(m), a)
                }
                Err(_) => continue,
            }
        } else {
            match state_matrix(&veh, okind) {
                Ok(a) => (None, a),
                Err(_) => continue,
            }
        };
        at.push(AtSpeed {
            speed: job.speed,
            veh,
            open,
            a_open,
        });
    }
    // Reverse pass: the local coefficients of every job (their slots
    // resolved once).
    let slots: Vec<Option<Slot>> = vars
        .iter()
        .map(|var| LocalBars::slot(paths[var.registry_index].0))
        .collect();
    let mut grads: Vec<Option<Vec<f64>>> = Vec::with_capacity(jobs.len());
    for job in jobs.iter_mut() {
        let Some(s) = at.iter().find(|s| same(s.speed, job.speed)) else {
            grads.push(None);
            continue;
        };
        let n = s.veh.n_modes();
        let bars = match (&job.g, &s.open) {
            (Cot::A(g), _) => open_cotangent(&s.veh, kind, &s.a_open, g)
                .ok()
                .and_then(|g_open| {
                    let bars = local_bars(&s.veh, &g_open).ok();
                    job.g_open = Some(Cot::A(g_open));
                    bars
                }),
            (Cot::Full(g), Some(open)) => {
                open_cotangent_io(open, kind, n, g).ok().and_then(|g_open| {
                    let bars = local_bars_io(&s.veh, open, &g_open).ok();
                    job.g_open = Some(Cot::Full(g_open));
                    bars
                })
            }
            (Cot::Full(_), None) => None,
        };
        grads.push(bars.map(|bars| {
            slots
                .iter()
                .map(|s| s.map_or(0.0, |s| bars.at(s)))
                .collect()
        }));
    }
    // Forward pass: the other parameters that reach the model, through the
    // dimensional factors only (a few, whatever the number of modes).
    let others: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, var)| {
            let p = paths[var.registry_index].0;
            if any_full {
                !is_local_io(p)
            } else {
                var.enters_state_matrix && !is_local(p)
            }
        })
        .map(|(k, _)| k)
        .collect();
    for block in others.chunks(BLOCK) {
        let vd = design.lift(&mut |i, x| match block.iter().position(|&b| b == i) {
            Some(pos) => DualSVec64::<BLOCK>::from_re(x).derivative(pos),
            None => DualSVec64::from_re(x),
        });
        for s in &at {
            let vd_at = match s.speed {
                Some(sp) => vd.at_speed(DualSVec64::from_re(sp)),
                None => vd.clone(),
            };
            // the full model only if a job here reads B / C
            let model = if s.open.is_some() {
                assemble(&vd_at, okind).map(Either::Full)
            } else {
                state_matrix(&vd_at, okind).map(Either::A)
            };
            for (job, grad) in jobs.iter().zip(grads.iter_mut()) {
                if !same(job.speed, s.speed) {
                    continue;
                }
                let (Ok(model), Some(g_open)) = (&model, &job.g_open) else {
                    *grad = None;
                    continue;
                };
                let Some(g) = grad.as_mut() else {
                    continue;
                };
                let y = match (g_open, model) {
                    (Cot::A(ga), Either::A(a)) => contract(ga, a),
                    (Cot::A(ga), Either::Full(m)) => contract(ga, &m.a),
                    (Cot::Full(gf), Either::Full(m)) => contract_model(gf, m),
                    (Cot::Full(_), Either::A(_)) => {
                        *grad = None;
                        continue;
                    }
                };
                let d = y.eps.unwrap_generic(Const::<BLOCK>, U1);
                let dv = match job.dv {
                    0.0 => None,
                    _ => Some(vd_at.flight.speed.eps.unwrap_generic(Const::<BLOCK>, U1)),
                };
                for (pos, &k) in block.iter().enumerate() {
                    g[k] = d[pos] + dv.as_ref().map_or(0.0, |s| job.dv * s[pos]);
                }
            }
        }
    }
    // Sum the jobs of each output (KS: one per grid speed); an output is
    // covered only if all its jobs succeeded.
    let mut sums: Vec<Option<Vec<f64>>> = vec![None; plans.len()];
    let mut failed = vec![false; plans.len()];
    for (job, grad) in jobs.iter().zip(grads) {
        let Some(g) = grad else {
            failed[job.output] = true;
            continue;
        };
        match sums[job.output].as_mut() {
            Some(acc) => acc.iter_mut().zip(&g).for_each(|(a, x)| *a += x),
            None => sums[job.output] = Some(g),
        }
    }
    for (k, sum) in sums.into_iter().enumerate() {
        if let (Some(g), false, Ok(out)) = (sum, failed[k], results[k].as_mut()) {
            out.gradient = g;
            covered[k] = true;
        }
    }
    covered
}

/// A lifted open-loop `A` alone or the full model.
enum Either<T: Scalar> {
    A(DMatrix<T>),
    Full(StateSpace<T>),
}

/// The cotangent of a plan's value on the model's `A` (and the speed of
/// that `A`), or `None` if the plan is not of that form.
/// The cotangents of a plan's value (one per speed of the model they live
/// on), empty if the plan is not of that form.
fn cotangents(v: &Vehicle<f64>, base: &Base, plan: &Plan) -> Vec<(Option<f64>, Cot, f64)> {
    match plan {
        Plan::Ks { opts, speeds, .. } => {
            super::adjoint_ks::ks_cotangents(v, base.kind, speeds, opts)
                .map(|list| {
                    list.into_iter()
                        .map(|(s, g)| (Some(s), Cot::A(g), 0.0))
                        .collect()
                })
                .unwrap_or_default()
        }
        Plan::Turbulence {
            output,
            turbulence,
            zero_crossings,
        } => base
            .model
            .output_index(output)
            .and_then(|k| {
                super::adjoint_turbulence::turbulence_cotangent(
                    &base.model,
                    k,
                    turbulence,
                    *zero_crossings,
                )
            })
            .map(|(g, dv)| (None, Cot::Full(g), dv))
            .into_iter()
            .collect(),
        _ => cotangent(base, plan)
            .map(|(s, g)| (s, g, 0.0))
            .into_iter()
            .collect(),
    }
}

fn cotangent(base: &Base, plan: &Plan) -> Option<(Option<f64>, Cot)> {
    if let Plan::Residue { k, j, index } = plan {
        return super::adjoint_residue::residue_cotangent(
            &base.model,
            &base.modal.eigen,
            *k,
            *j,
            *index,
        )
        .map(|g| (None, Cot::Full(g)));
    }
    cotangent_a(base, plan).map(|(s, g)| (s, Cot::A(g)))
}

/// The cotangent on `A` of a plan of that form.
fn cotangent_a(base: &Base, plan: &Plan) -> Option<(Option<f64>, DMatrix<f64>)> {
    match plan {
        Plan::Pole {
            quantity, weights, ..
        } => {
            // partials of the quantity at the pole: one 2-seed dual
            let z0 = weights.value;
            let z = Complex::new(
                DualSVec64::<2>::from_re(z0.re).derivative(0),
                DualSVec64::<2>::from_re(z0.im).derivative(1),
            );
            let y = quantity.of(&z);
            if !y.has_derivative() {
                return Some((None, weights.cotangent(0.0, 0.0)));
            }
            let c = y.eps.unwrap_generic(Const::<2>, U1);
            Some((None, weights.cotangent(c[0], c[1])))
        }
        Plan::Matrix {
            matrix: MatrixName::A,
            i,
            j,
        } => {
            let (r, c) = base.model.a.shape();
            let mut g = DMatrix::zeros(r, c);
            g[(*i, *j)] = 1.0;
            Some((None, g))
        }
        Plan::Crossing { point, quantity } => {
            let (gv, gf) = point_cotangents(point).ok()?;
            let g = match quantity {
                CrossingQuantity::Speed => gv,
                CrossingQuantity::FrequencyHz => gf,
            };
            Some((Some(point.speed), g))
        }
        _ => None,
    }
}

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
        _ => false,
    }
}
