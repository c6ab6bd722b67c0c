//! The reverse-pass cotangent of `rms(..)` and `n0(..)`
//! ([`crate::analysis::turbulence`]): the cotangents of the value on the
//! filter-augmented matrices (`cost_cotangent`: the adjoint Lyapunov
//! solution) carried to the model's `A`, `B` (gust column) and `C` (the
//! output's row), and the filter's own speed derivative as a scalar.
//!
//! The augmented system is `[[A, b_g c_f], [0, A_f]]`, `[0; b_f]`,
//! `[C_k, D_kg c_f]`, so `G_A` is the top-left block of the augmented
//! cotangent, `G_B[:, g] = G_aug[0..n, n..] c_f^T`, `G_C[k, :]` the first
//! `n` entries of the row cotangent. The filter (`A_f`, `b_f`, `c_f`)
//! depends on the speed alone (`tau = L / V`): its share of the value's
//! derivative is `dy/dV` with the model held fixed, added to the speed's
//! own forward derivative.

use crate::analysis::turbulence::{augment, check_stable, cost_cotangent, Turbulence};
use crate::model::adjoint::contract;
use crate::model::adjoint_io::Cotangent;
use crate::model::StateSpace;
use nalgebra::DMatrix;
use num_dual::Dual64;

/// `(G on the model, dy/dV through the filter)` of output `k`'s RMS (or
/// `N0`) on `m`; `None` when the output has a gust feedthrough (its `D`
/// entry, whose cotangent the reverse pass does not carry), the condition
/// is unstable or a solve fails (the dual path then reports the error).
pub(crate) fn turbulence_cotangent(
    m: &StateSpace<f64>,
    k: usize,
    turb: &Turbulence,
    zero_crossings: bool,
) -> Option<(Cotangent, f64)> {
    let g = m.input_index("w_gust")?;
    if k >= m.c.nrows() || m.d[(k, g)] != 0.0 {
        return None;
    }
    let aug = augment(m, turb).ok()?;
    check_stable(&aug.a).ok()?;
    let ck = aug.c.rows(k, 1).into_owned();
    let cot = cost_cotangent(&aug.a, &aug.b, &ck, zero_crossings).ok()?;
    let n = m.n_states();
    let mut gb = DMatrix::zeros(m.b.nrows(), m.b.ncols());
    for i in 0..n {
        gb[(i, g)] = aug
            .cf
            .iter()
            .enumerate()
            .map(|(l, cf)| cot.a[(i, n + l)] * cf)
            .sum();
    }
    let mut gc = DMatrix::zeros(m.c.nrows(), m.c.ncols());
    for i in 0..n {
        gc[(k, i)] = cot.c[(0, i)];
    }
    let model = Cotangent {
        a: cot.a.view((0, 0), (n, n)).into_owned(),
        b: gb,
        c: gc,
    };
    // the filter's speed derivative: the model's matrices held fixed
    let mv = StateSpace {
        kind: m.kind,
        a: m.a.map(Dual64::from_re),
        b: m.b.map(Dual64::from_re),
        c: m.c.map(Dual64::from_re),
        d: m.d.map(Dual64::from_re),
        states: m.states.clone(),
        inputs: m.inputs.clone(),
        outputs: m.outputs.clone(),
        speed: Dual64::from_re(m.speed).derivative(),
        density: Dual64::from_re(m.density),
    };
    let av = augment(&mv, turb).ok()?;
    let dv = contract(&cot.a, &av.a)
        + contract(&cot.b, &av.b)
        + contract(&cot.c, &av.c.rows(k, 1).into_owned());
    Some((model, dv.eps))
}

#[cfg(test)]
mod tests {
    use crate::evaluate::plan::Base;
    use crate::evaluate::{evaluate, Design, Output, OutputValue, Request};
    use crate::model::ModelKind;
    use crate::Vehicle;

    /// A random aircraft with profile drag (stable: its phugoid damped),
    /// the first stable seed.
    fn stable_random(n: usize) -> Vehicle<f64> {
        (1..50)
            .filter_map(|seed| {
                let text = crate::testing::random_aircraft_toml(n, seed)
                    .replace("CD_0 = 0.0", "CD_0 = 0.03");
                crate::parse("random.toml", &text, None).ok()
            })
            .find(|v| {
                let m = crate::model::assemble(v, ModelKind::Elastic).unwrap();
                crate::analysis::turbulence::check_stable(&m.a).is_ok()
            })
            .unwrap()
    }

    /// The reverse pass covers `rms(..)` and `n0(..)` of outputs without
    /// gust feedthrough (both spectra; `q_cb` reads the modes through
    /// `C`), for all three models, on mAEWing2 with its centerbody slopes
    /// and a 10-mode random aircraft, and its gradients over every registry
    /// parameter equal the forward dual path's to 1e-9 of the gradient's
    /// largest entry: both are the same first-order formula (the forward
    /// path differentiates `tr(Q (A P + P A^T + B B^T))` through the dual
    /// assembly); they differ by the order of rounding and by the
    /// Lyapunov solves' residuals (~1e-12 relative). A wrong term (the
    /// filter's speed share, a missing factor of 2) is an O(1) error in
    /// some entry. An output with a gust feedthrough (`theta_cb` of the SEA
    /// model) is left to the forward path.
    #[test]
    fn turbulence_gradients_by_the_reverse_pass_equal_the_forward_path() {
        let m2 = crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing2_calibrated.toml"
        ))
        .unwrap();
        let outs = "rms(q),n0(alpha,spectrum=dryden,sigma=2,L=300),rms(q_cb,L=800),n0(theta)";
        for (name, v) in [("maewing2", m2), ("random-10", stable_random(10))] {
            let design = Design::all_parameters(v.clone());
            let nv = design.variables().len();
            for kind in ModelKind::ALL {
                let list = match (kind, name) {
                    (ModelKind::Rigid, _) | (_, "random-10") => {
                        outs.replace(",rms(q_cb,L=800)", "")
                    }
                    _ => outs.to_string(),
                };
                let outputs = Output::parse_list(&list).unwrap();
                let base = Base::new(&v, kind, &outputs, None, None).unwrap();
                let plans: Vec<_> = outputs
                    .iter()
                    .map(|o| base.plan(&v, o, None, true))
                    .collect();
                let mut results: Vec<_> = plans
                    .iter()
                    .map(|_| {
                        Ok(OutputValue {
                            value: 0.0,
                            gradient: vec![0.0; nv],
                            hessian: None,
                        })
                    })
                    .collect();
                let covered = super::super::adjoint::fill(&design, &base, &plans, &mut results);
                assert!(covered.iter().all(|&c| c), "{name} {kind}: {covered:?}");
                let fwd = evaluate(
                    &design,
                    &Request::new(kind, outputs.clone()).forward_jacobian(),
                )
                .unwrap();
                for (i, o) in outputs.iter().enumerate() {
                    let want = &fwd.result(i).unwrap().gradient;
                    let got = &results[i].as_ref().unwrap().gradient;
                    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                    assert!(scale > 0.0);
                    for (k, (x, y)) in got.iter().zip(want).enumerate() {
                        assert!(
                            (x - y).abs() <= 1e-9 * scale,
                            "{name} {kind} {o} d/d{}: reverse {x:e}, forward {y:e}",
                            fwd.variables[k]
                        );
                    }
                }
            }
        }
        // gust feedthrough: not covered
        let v = crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing2_calibrated.toml"
        ))
        .unwrap();
        let design = Design::all_parameters(v.clone());
        let outputs = Output::parse_list("rms(theta_cb)").unwrap();
        let base = Base::new(&v, ModelKind::Sea, &outputs, None, None).unwrap();
        let plans = vec![base.plan(&v, &outputs[0], None, true)];
        let mut results = vec![Ok(OutputValue {
            value: 0.0,
            gradient: vec![0.0; design.variables().len()],
            hessian: None,
        })];
        assert_eq!(
            super::super::adjoint::fill(&design, &base, &plans, &mut results),
            vec![false]
        );
    }
}
