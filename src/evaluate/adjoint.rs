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
//!   ([`crate::analysis::flutter::point_cotangents`]).
//!
//! Every other output (residues, zeros, DC gains, `B`/`C`/`D` entries, SEA
//! derivatives, the KS aggregate), and every output of a feedback or
//! geometry-derived vehicle, keeps the forward dual path of
//! [`super::evaluate`]; so does any output whose reverse pass fails (the
//! dual path then reports the error).

use super::output::{CrossingQuantity, MatrixName};
use super::plan::{Base, Plan};
use super::{Design, OutputValue};
use crate::analysis::flutter::point_cotangents;
use crate::analysis::AnalysisError;
use crate::model::adjoint::{
    applies, contract, is_local, local_cotangent, open_cotangent, open_kind, registry_vector,
};
use crate::model::state_matrix;
use crate::Scalar;
use nalgebra::{Complex, Const, DMatrix, U1};
use num_dual::DualSVec64;

/// Forward block size for the few non-local parameters (speed, density,
/// mass, `Iyy`, area, chord: 6 on a table aircraft, so one block).
const BLOCK: usize = 8;

/// One output handled here: its cotangent on the model's `A` at a speed.
struct Job {
    output: usize,
    /// `None`: the design's flight speed; `Some(V0)`: a crossing's speed.
    speed: Option<f64>,
    g: DMatrix<f64>,
    /// The cotangent carried to the open-loop `A` (filled by the pass).
    g_open: DMatrix<f64>,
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
        if let Some((speed, g)) = cotangent(base, plan) {
            jobs.push(Job {
                output: i,
                speed,
                g,
                g_open: DMatrix::zeros(0, 0),
            });
        }
    }
    if jobs.is_empty() {
        return covered;
    }
    let kind = base.kind;
    let paths = v.param_paths();
    let vars = design.variables();
    // Reverse pass: the local coefficients of every job.
    let mut grads: Vec<Option<Vec<f64>>> = Vec::with_capacity(jobs.len());
    let speeds = distinct_speeds(&jobs);
    let mut failed = vec![false; speeds.len()];
    for (s_idx, speed) in speeds.iter().enumerate() {
        let veh = match speed {
            Some(s) => v.at_speed(*s),
            None => v.clone(),
        };
        let Ok(a_open) = state_matrix(&veh, open_kind(kind)) else {
            failed[s_idx] = true;
            continue;
        };
        for job in jobs.iter_mut().filter(|j| same(j.speed, *speed)) {
            if let Ok(g_open) = open_cotangent(&veh, kind, &a_open, &job.g) {
                job.g_open = g_open;
            }
        }
    }
    for job in &jobs {
        let s_idx = speeds.iter().position(|s| same(*s, job.speed));
        if s_idx.is_none_or(|k| failed[k]) || job.g_open.is_empty() {
            grads.push(None);
            continue;
        }
        let veh = match job.speed {
            Some(s) => v.at_speed(s),
            None => v.clone(),
        };
        let grad = local_cotangent(&veh, &job.g_open).ok().map(|bar| {
            let reg = registry_vector(v, &bar);
            let mut g = vec![0.0; vars.len()];
            for (k, var) in vars.iter().enumerate() {
                if is_local(paths[var.registry_index].0) {
                    g[k] = reg[var.registry_index];
                }
            }
            g
        });
        grads.push(grad);
    }
    // Forward pass: the other parameters that reach A, through the
    // dimensional factors only (a few, whatever the number of modes).
    let others: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, var)| var.enters_state_matrix && !is_local(paths[var.registry_index].0))
        .map(|(k, _)| k)
        .collect();
    for block in others.chunks(BLOCK) {
        let vd = design.lift(&mut |i, x| match block.iter().position(|&b| b == i) {
            Some(pos) => DualSVec64::<BLOCK>::from_re(x).derivative(pos),
            None => DualSVec64::from_re(x),
        });
        for speed in &speeds {
            let vd_at = match speed {
                Some(s) => vd.at_speed(DualSVec64::from_re(*s)),
                None => vd.clone(),
            };
            let a_t = state_matrix(&vd_at, open_kind(kind));
            for (job, grad) in jobs.iter().zip(grads.iter_mut()) {
                if !same(job.speed, *speed) {
                    continue;
                }
                let Ok(a_t) = &a_t else {
                    *grad = None;
                    continue;
                };
                let Some(g) = grad.as_mut() else {
                    continue;
                };
                let y = contract(&job.g_open, a_t);
                let d = y.eps.unwrap_generic(Const::<BLOCK>, U1);
                for (pos, &k) in block.iter().enumerate() {
                    g[k] = d[pos];
                }
            }
        }
    }
    for (job, grad) in jobs.iter().zip(grads) {
        if let (Some(g), Ok(out)) = (grad, results[job.output].as_mut()) {
            out.gradient = g;
            covered[job.output] = true;
        }
    }
    covered
}

/// The cotangent of a plan's value on the model's `A` (and the speed of
/// that `A`), or `None` if the plan is not of that form.
fn cotangent(base: &Base, plan: &Plan) -> Option<(Option<f64>, DMatrix<f64>)> {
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

fn distinct_speeds(jobs: &[Job]) -> Vec<Option<f64>> {
    let mut out: Vec<Option<f64>> = Vec::new();
    for j in jobs {
        if !out.iter().any(|s| same(*s, j.speed)) {
            out.push(j.speed);
        }
    }
    out
}
