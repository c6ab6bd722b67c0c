//! The reverse-pass cotangents of the KS damping aggregate
//! ([`crate::analysis::flutter::ks`]): `KS = m + (1/rho) ln sum_ki
//! exp(rho (g_ki - m))`, `g_ki = zeta_min - zeta_i(V_k)`, so
//! `dKS = sum_ki p_ki dg_ki` with the softmax weights
//! `p_ki = exp(rho (g_ki - m)) / sum exp(rho (g - m))`, and
//! `dg_ki = -<G_ki, dA(V_k)>` with `G_ki` the cotangent of the damping ratio
//! at pole `i` ([`FirstOrder::cotangent`]). One real cotangent per grid
//! speed, `G_k = -sum_i p_ki G_ki`, on the model's `A(V_k)`: the
//! reverse pass then runs once per grid speed, whatever the number of
//! parameters.

use crate::analysis::flutter::KsOptions;
use crate::analysis::PoleQuantity;
use crate::linalg::{eigen, FirstOrder};
use crate::model::{state_matrix, ModelKind};
use crate::vehicle::{Air, Vehicle};
use crate::Scalar;
use nalgebra::{Complex, Const, DMatrix, U1};
use num_dual::DualSVec64;

/// Partials `(dy/d Re z, dy/d Im z)` of a pole quantity at `z0`.
pub(crate) fn partials(q: PoleQuantity, z0: Complex<f64>) -> (f64, f64) {
    let z = Complex::new(
        DualSVec64::<2>::from_re(z0.re).derivative(0),
        DualSVec64::<2>::from_re(z0.im).derivative(1),
    );
    let y = q.of(&z);
    if !y.has_derivative() {
        return (0.0, 0.0);
    }
    let c = y.eps.unwrap_generic(Const::<2>, U1);
    (c[0], c[1])
}

/// One KS term: the pole's first-order weights, `g_ki` and the partials
/// of `g_ki` w.r.t. `(Re lambda, Im lambda)`.
type Term = (FirstOrder, f64, (f64, f64));

/// `(V_k, G_k)` per grid speed for the KS aggregate of `veh`'s model (the
/// terms chosen as [`crate::analysis::flutter::KsGrid::new`] does: the
/// oscillatory poles, `Im lambda > 1e-9 max(1, max |lambda|)`); `None` if a
/// decomposition fails (the dual path then reports it).
pub(crate) fn ks_cotangents(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    speeds: &[f64],
    opts: &KsOptions,
) -> Option<Vec<(f64, DMatrix<f64>)>> {
    let mut v = veh.clone();
    v.flight.air = Air::Density(veh.density());
    // per speed: the poles' weights, terms g and partials of g
    let mut grid: Vec<(f64, Vec<Term>)> = Vec::new();
    for &speed in speeds {
        let a0 = state_matrix(&v.at_speed(speed), kind).ok()?;
        let e = eigen(&a0).ok()?;
        let scale = e.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
        let mut terms = Vec::new();
        for j in 0..e.len() {
            let lam = e.values[j];
            if lam.im <= 1e-9 * scale {
                continue;
            }
            let w = FirstOrder::eigenvalue(&e, j);
            let zeta = PoleQuantity::Zeta.of(&lam);
            let (cr, ci) = partials(PoleQuantity::Zeta, lam);
            terms.push((w, opts.zeta_min - zeta, (-cr, -ci)));
        }
        grid.push((speed, terms));
    }
    let m = grid
        .iter()
        .flat_map(|(_, t)| t.iter().map(|x| x.1))
        .fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return None;
    }
    let total: f64 = grid
        .iter()
        .flat_map(|(_, t)| t.iter().map(|x| (opts.rho * (x.1 - m)).exp()))
        .sum();
    let out = grid
        .into_iter()
        .filter(|(_, t)| !t.is_empty())
        .map(|(speed, terms)| {
            let mut g: Option<DMatrix<f64>> = None;
            for (w, gk, (cr, ci)) in terms {
                let p = (opts.rho * (gk - m)).exp() / total;
                let gi = w.cotangent(p * cr, p * ci);
                g = Some(match g {
                    Some(acc) => acc + gi,
                    None => gi,
                });
            }
            (speed, g.unwrap_or_else(|| DMatrix::zeros(0, 0)))
        })
        .collect();
    Some(out)
}
