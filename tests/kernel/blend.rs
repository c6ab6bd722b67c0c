//! Flap blending (issue 14 parts 3 and 5): the cone-programming optimum
//! against an exhaustive grid and against the general SQP (with its
//! gradients checked by finite differences), and the blended input's
//! response against superposition.

use flexdyn::model::{assemble, ModelKind};
use flexdyn::optimize::{
    minimize_sqp, Constraint, Derivatives, EvalError, NlpProblem, SqpOptions, Values, Variable,
};
use flexdyn::trim::blend::{optimal_blend, with_blended_input, BlendData};
use nalgebra::{Complex, DMatrix};

fn data(file: &str, inputs: &[&str]) -> (flexdyn::model::StateSpace<f64>, BlendData) {
    let v = flexdyn::load(format!("{}/studies/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let m = assemble(&v, ModelKind::Elastic).unwrap();
    let inputs: Vec<String> = inputs.iter().map(|s| s.to_string()).collect();
    let d = BlendData::of(&m, "q_cb", &inputs, "short_period", "aeroelastic_1").unwrap();
    (m, d)
}

fn lin(r: &[Complex<f64>], w: &[f64]) -> Complex<f64> {
    r.iter().zip(w).map(|(a, x)| a * *x).sum()
}

/// Two flaps: every point of a polar grid over the unit disc that meets the
/// isolated-mode bound has no larger target residue than the optimum; and
/// the exhaustive search reduced exactly to one variable (along each ray
/// `w = r u(theta)` the residue grows with `r`, so the best point of a ray is
/// where it leaves the feasible set, `r = min(1, beta / |b^T u|)`), on 10^6
/// directions (step 6e-6 rad: the residue moves by about 1e-5 relative per
/// step at the optimum's kink), reaches it to 1e-5.
#[test]
fn blend_optimum_beats_a_grid() {
    for (file, inputs) in [
        ("maewing2_calibrated.toml", ["delta_4", "delta_5"]),
        ("geri.toml", ["delta_1", "delta_4"]),
    ] {
        let (_, d) = data(file, &inputs);
        let beta = 0.25 * d.b[0].norm().min(d.b[1].norm());
        let b = optimal_blend(&d, beta).unwrap();
        let (t, i) = d.magnitudes(&b.weights);
        let norm = b.weights.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(i <= beta * (1.0 + 1e-6) + 1e-12, "{file}: {i} > {beta}");
        assert!(norm <= 1.0 + 1e-7);
        assert!((t - b.target_residue).abs() <= 1e-9 * t);
        let mut best: f64 = 0.0;
        for ir in 0..=200 {
            let r = ir as f64 / 200.0;
            for it in 0..1440 {
                let th = std::f64::consts::PI * 2.0 * it as f64 / 1440.0;
                let w = [r * th.cos(), r * th.sin()];
                if lin(&d.b, &w).norm() <= beta {
                    best = best.max(lin(&d.a, &w).norm());
                }
            }
        }
        assert!(
            best <= t * (1.0 + 1e-9),
            "{file}: grid {best} > optimum {t}"
        );
        let mut ray_best: f64 = 0.0;
        for it in 0..1_000_000 {
            let th = std::f64::consts::PI * 2.0 * it as f64 / 1e6;
            let u = [th.cos(), th.sin()];
            let r = (beta / lin(&d.b, &u).norm()).min(1.0);
            ray_best = ray_best.max(r * lin(&d.a, &u).norm());
        }
        assert!(
            ray_best <= t * (1.0 + 1e-9),
            "{file}: rays {ray_best} > optimum {t}"
        );
        assert!(
            ray_best >= t * (1.0 - 1e-5),
            "{file}: rays {ray_best} vs optimum {t}"
        );
        // the bound binds (else the blend is just the best unconstrained direction)
        assert!(i >= beta * (1.0 - 1e-4), "{file}: {i} vs {beta}");
    }
}

/// `max |a^T w|^2` s.t. `|b^T w|^2 <= beta^2`, `|w|^2 <= 1`, for the SQP.
struct BlendNlp<'a> {
    d: &'a BlendData,
    beta: f64,
}

impl NlpProblem for BlendNlp<'_> {
    fn variables(&self) -> Vec<Variable> {
        self.d
            .inputs
            .iter()
            .map(|n| Variable::new(n.clone(), -1.0, 1.0))
            .collect()
    }
    fn constraints(&self) -> Vec<Constraint> {
        vec![
            Constraint::at_most("isolated residue^2", self.beta * self.beta),
            Constraint::at_most("|w|^2", 1.0),
        ]
    }
    fn values(&self, w: &[f64]) -> Result<Values, EvalError> {
        Ok(Values {
            objective: -lin(&self.d.a, w).norm_sqr(),
            constraints: vec![lin(&self.d.b, w).norm_sqr(), w.iter().map(|x| x * x).sum()],
        })
    }
    fn derivatives(&self, w: &[f64]) -> Result<Derivatives, EvalError> {
        let n = w.len();
        let (ra, rb) = (lin(&self.d.a, w), lin(&self.d.b, w));
        // d|r|^2/dw_j = 2 Re(conj(r) r_j)
        let gradient = (0..n)
            .map(|j| -2.0 * (ra.conj() * self.d.a[j]).re)
            .collect();
        let mut jacobian = DMatrix::zeros(2, n);
        for j in 0..n {
            jacobian[(0, j)] = 2.0 * (rb.conj() * self.d.b[j]).re;
            jacobian[(1, j)] = 2.0 * w[j];
        }
        Ok(Derivatives {
            values: self.values(w)?,
            gradient,
            jacobian,
        })
    }
}

/// Four flaps: the SQP (from each single flap, scaled to feasibility)
/// never exceeds the cone-programming optimum (it is global) and its best
/// run reaches it to 1e-6 relative; the SQP's gradients match central
/// differences (step 1e-6: quadratic functions, round-off only).
#[test]
fn blend_agrees_with_the_sqp() {
    let flaps = ["delta_2", "delta_3", "delta_4", "delta_5"];
    let (_, d) = data("maewing2_calibrated.toml", &flaps);
    let best_single = (0..4)
        .max_by(|&i, &j| d.a[i].norm().total_cmp(&d.a[j].norm()))
        .unwrap();
    let beta = 0.25 * d.b[best_single].norm();
    let b = optimal_blend(&d, beta).unwrap();
    let nlp = BlendNlp { d: &d, beta };
    let x = [0.3, -0.2, 0.5, 0.1];
    let der = nlp.derivatives(&x).unwrap();
    for k in 0..4 {
        let (mut xp, mut xm) = (x, x);
        xp[k] += 1e-6;
        xm[k] -= 1e-6;
        let (fp, fm) = (nlp.values(&xp).unwrap(), nlp.values(&xm).unwrap());
        let g = (fp.objective - fm.objective) / 2e-6;
        assert!((g - der.gradient[k]).abs() < 1e-6 * (1.0 + g.abs()));
        for i in 0..2 {
            let gc = (fp.constraints[i] - fm.constraints[i]) / 2e-6;
            assert!((gc - der.jacobian[(i, k)]).abs() < 1e-6 * (1.0 + gc.abs()));
        }
    }
    let mut options = SqpOptions::default();
    options.settings.tolerance = 1e-10;
    options.max_iterations = 300;
    let mut best: f64 = 0.0;
    for j in 0..4 {
        let mut w0 = vec![0.0; 4];
        w0[j] = 0.9 * (beta / d.b[j].norm()).min(1.0);
        let sol = minimize_sqp(&nlp, &w0, &options, vec![]).unwrap();
        let (t, i) = d.magnitudes(&sol.x);
        if i <= beta * (1.0 + 1e-6) {
            assert!(
                t <= b.target_residue * (1.0 + 1e-8),
                "SQP {t} > {}",
                b.target_residue
            );
            best = best.max(t);
        }
    }
    assert!(
        (best - b.target_residue).abs() <= 1e-6 * b.target_residue,
        "SQP {best} vs SOCP {}",
        b.target_residue
    );
}

/// The blended input's step response is the weighted sum of the single
/// flaps' (superposition, to round-off), so the chart compares like with like.
#[test]
fn blended_input_is_the_weighted_sum() {
    let flaps = ["delta_2", "delta_3", "delta_4", "delta_5"];
    let (m, d) = data("maewing2_calibrated.toml", &flaps);
    let b = optimal_blend(&d, 0.5 * d.b[2].norm()).unwrap();
    let inputs: Vec<String> = flaps.iter().map(|s| s.to_string()).collect();
    let mb = with_blended_input(&m, &inputs, &b.weights, "blend").unwrap();
    let step = |name: &str| {
        flexdyn::analysis::response::step(&mb, name, -0.01745, 1.0, 1e-3)
            .unwrap()
            .output("q_cb")
            .unwrap()
            .to_vec()
    };
    let yb = step("blend");
    let singles: Vec<Vec<f64>> = flaps.iter().map(|f| step(f)).collect();
    let scale = yb.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    for (k, y) in yb.iter().enumerate() {
        let s: f64 = singles.iter().zip(&b.weights).map(|(s, w)| s[k] * w).sum();
        assert!((y - s).abs() <= 1e-10 * scale, "sample {k}: {y} vs {s}");
    }
}

/// The isolated mode's residue at a fixed target residue
/// (`isolated_at_fixed_target`), mAEWing2's four trailing-edge flaps:
/// the optimum meets `|R_sp(w)| = gamma` (1e-6 relative) and `||w|| <= 1`,
/// and 200,000 sampled blends (directions `u` on the unit sphere, scaled to
/// the fixed target residue, `w = gamma u / |a^T u|`, kept where `||w|| <=
/// 1`: every feasible blend is such a point) never beat it by more than
/// 1e-6 relative, for the least and the largest first-aeroelastic residue.
/// The paper's finding: the largest leans on the outboard flap `delta_5`,
/// the least beats every single flap scaled to the same short-period
/// residue.
#[test]
fn isolated_residue_at_a_fixed_target_beats_sampling() {
    use flexdyn::trim::blend::isolated_at_fixed_target;
    let (_, d) = data(
        "maewing2_calibrated.toml",
        &["delta_2", "delta_3", "delta_4", "delta_5"],
    );
    let strongest = d.a.iter().map(|a| a.norm()).fold(0.0, f64::max);
    let gamma = 0.5 * strongest;
    let lo = isolated_at_fixed_target(&d, gamma, false).unwrap();
    let hi = isolated_at_fixed_target(&d, gamma, true).unwrap();
    for b in [&lo, &hi] {
        let (t, _) = d.magnitudes(&b.weights);
        assert!((t / gamma - 1.0).abs() < 1e-6, "{t} vs {gamma}");
        assert!(b.weights.iter().map(|x| x * x).sum::<f64>().sqrt() <= 1.0 + 1e-7);
    }
    // deterministic samples (xorshift), Gaussian-ish by summing uniforms
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uni = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let (mut smin, mut smax) = (f64::INFINITY, 0.0f64);
    for _ in 0..200_000 {
        let u: Vec<f64> = (0..4).map(|_| (0..4).map(|_| uni()).sum()).collect();
        let n = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        let au = lin(&d.a, &u).norm();
        let scale = gamma / au;
        if scale * n > 1.0 {
            continue;
        }
        let bi = lin(&d.b, &u).norm() * scale;
        smin = smin.min(bi);
        smax = smax.max(bi);
    }
    assert!(
        lo.isolated_residue <= smin * (1.0 + 1e-6),
        "{} vs {smin}",
        lo.isolated_residue
    );
    assert!(
        hi.isolated_residue >= smax * (1.0 - 1e-6),
        "{} vs {smax}",
        hi.isolated_residue
    );
    let outboard = hi
        .weights
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
        .unwrap()
        .0;
    assert_eq!(hi.inputs[outboard], "delta_5");
    for j in 0..4 {
        let single = gamma * d.b[j].norm() / d.a[j].norm();
        assert!(lo.isolated_residue < single, "{}: {single}", d.inputs[j]);
    }
    println!(
        "least {:.4} (weights {:?}), largest {:.4} (weights {:?}); sampled {smin:.4} .. {smax:.4}",
        lo.isolated_residue, lo.weights, hi.isolated_residue, hi.weights
    );
}
