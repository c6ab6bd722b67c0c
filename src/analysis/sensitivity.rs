//! Exact first derivatives of modal outputs with respect to registry
//! parameters.
//!
//! The vehicle is lifted to `DualDVec64` with one derivative direction per
//! chosen parameter ([`Vehicle::lift`]); the model is assembled in duals, so
//! the dual parts of `A` carry `dA/dp`; each pole's f64 eigenpair is lifted
//! by the bordered-system iteration of [`crate::linalg::lift`]. No finite
//! differences anywhere: derivatives are exact to round-off.
//!
//! Outputs are impulse-residue magnitudes `residue(q_cb,delta_4,aeroelastic_1)`
//! (paper Eq. 46), model-matrix entries by name (`A[alpha,q]`, `B[q,delta_4]`,
//! `C[q_cb,etadot_1]`, `D[...]`), or `<mode>.<quantity>` with quantity `re`, `im`, `wn`,
//! `zeta` or `frequency_hz` (e.g. `short_period.zeta`,
//! `aeroelastic_1.wn`), or, for the rigid and SEA models, a non-dimensional
//! derivative `CL_alpha`, `CL_q`, `CM_alpha`, `CM_q`, `CL_<control>`,
//! `CM_<control>` (paper Tables 6 and 12).

use crate::analysis::{modes, Modal};
use crate::linalg::lift_pair;
use crate::model::{assemble, sea_derivatives, ModelKind};
use crate::vehicle::Vehicle;
use crate::{Error, Scalar};
use nalgebra::{Complex, DMatrix, DVector, Dyn, U1};
use num_dual::{Derivative, DualDVec64, HyperDual64};
use serde::Serialize;

/// Values and exact Jacobian of named outputs with respect to named parameters.
#[derive(Debug, Clone)]
pub struct Jacobian {
    pub outputs: Vec<String>,
    pub params: Vec<String>,
    /// Parameter values.
    pub param_values: Vec<f64>,
    /// Output values.
    pub values: Vec<f64>,
    /// `d output_i / d param_j`.
    pub jac: DMatrix<f64>,
}

/// One parameter's effect on one output.
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityEntry {
    pub param: String,
    /// Parameter value.
    pub value: f64,
    /// `dy/dp`.
    pub derivative: f64,
    /// `(p / y) dy/dp`: the relative change of y per relative change of p
    /// (0 when y = 0).
    pub normalized: f64,
}

/// All parameters' effects on one output, largest `|normalized|` first
/// (then largest `|derivative|`).
#[derive(Debug, Clone, Serialize)]
pub struct OutputSensitivity {
    pub name: String,
    pub value: f64,
    pub sensitivities: Vec<SensitivityEntry>,
}

impl Jacobian {
    /// Per output, the parameters sorted by the size of their normalized
    /// sensitivity.
    pub fn ranked(&self) -> Vec<OutputSensitivity> {
        self.outputs
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let y = self.values[i];
                let mut s: Vec<SensitivityEntry> = self
                    .params
                    .iter()
                    .enumerate()
                    .map(|(j, p)| {
                        let d = self.jac[(i, j)];
                        let pv = self.param_values[j];
                        SensitivityEntry {
                            param: p.clone(),
                            value: pv,
                            derivative: d,
                            normalized: if y != 0.0 { pv / y * d } else { 0.0 },
                        }
                    })
                    .collect();
                s.sort_by(|a, b| {
                    b.normalized
                        .abs()
                        .total_cmp(&a.normalized.abs())
                        .then(b.derivative.abs().total_cmp(&a.derivative.abs()))
                });
                OutputSensitivity {
                    name: name.clone(),
                    value: y,
                    sensitivities: s,
                }
            })
            .collect()
    }
}

/// A pole quantity of a complex eigenvalue, generic in the scalar.
fn pole_quantity<T: Scalar>(z: &Complex<T>, q: &str) -> Option<T> {
    let wn = (z.re.clone() * z.re.clone() + z.im.clone() * z.im.clone()).sqrt();
    Some(match q {
        "re" => z.re.clone(),
        "im" => z.im.clone(),
        "wn" => wn,
        "zeta" => -z.re.clone() / wn,
        "frequency_hz" => z.im.clone() / (2.0 * std::f64::consts::PI),
        _ => return None,
    })
}

/// The outputs that [`jacobian`] accepts for this vehicle and model.
pub fn output_names(v: &Vehicle<f64>, kind: ModelKind) -> Result<Vec<String>, Error> {
    let m = assemble(v, kind)?;
    let modal = modes(&m)?;
    let mut out = Vec::new();
    for p in &modal.poles {
        for q in ["re", "im", "wn", "zeta", "frequency_hz"] {
            out.push(format!("{}.{q}", p.mode));
        }
    }
    if kind != ModelKind::Elastic {
        out.extend(["CL_alpha", "CL_q", "CM_alpha", "CM_q"].map(String::from));
        for c in &v.controls {
            out.push(format!("CL_{}", c.name));
            out.push(format!("CM_{}", c.name));
        }
    }
    Ok(out)
}

/// Exact Jacobian of `outputs` with respect to `params` (all registry
/// parameters when `None`) for one model of a vehicle.
///
/// ```
/// use flexdyn::analysis::sensitivity::jacobian;
/// use flexdyn::model::ModelKind;
/// let v = flexdyn::vehicle::load("studies/maewing1.toml")?;
/// let j = jacobian(&v, ModelKind::Elastic, &["short_period.zeta".into()], Some(&["mass.iyy".into()]))?;
/// // d zeta / d Iyy agrees with a central difference of two f64 analyses
/// let zeta = |iyy: f64| -> f64 {
///     let m = flexdyn::model::assemble(&v.with_param("mass.iyy", iyy).unwrap(), ModelKind::Elastic).unwrap();
///     flexdyn::analysis::modes(&m).unwrap().pole("short_period").unwrap().zeta
/// };
/// let h = 1e-4;
/// let fd = (zeta(0.3983 + h) - zeta(0.3983 - h)) / (2.0 * h);
/// assert!((j.jac[(0, 0)] - fd).abs() < 1e-5 * fd.abs());
/// # Ok::<(), flexdyn::Error>(())
/// ```
pub fn jacobian(
    v: &Vehicle<f64>,
    kind: ModelKind,
    outputs: &[String],
    params: Option<&[String]>,
) -> Result<Jacobian, Error> {
    let registry = v.params();
    let chosen: Vec<usize> = match params {
        None => (0..registry.len()).collect(),
        Some(list) => list
            .iter()
            .map(|name| {
                registry
                    .iter()
                    .position(|p| &p.name == name)
                    .ok_or_else(|| {
                        Error::usage(format!(
                            "unknown parameter `{name}` (see `flexdyn params FILE` for the names)"
                        ))
                    })
            })
            .collect::<Result<_, _>>()?,
    };
    let np = chosen.len();
    let m0 = assemble(v, kind)?;
    let modal = modes(&m0)?;
    // One derivative direction per chosen parameter, one dual assembly, one
    // lift per pole. (Blocks of DualSVec64<16> were measured slower: each
    // block repeats the f64 bordered factorizations of every pole.)
    let mut slot = vec![None; registry.len()];
    for (pos, &k) in chosen.iter().enumerate() {
        slot[k] = Some(pos);
    }
    let vd: Vehicle<DualDVec64> = v.lift(&mut |k, _, x| match slot[k] {
        Some(pos) => DualDVec64::from_re(x).derivative(np, pos),
        None => DualDVec64::from_re(x),
    });
    // First order: dlambda/dp = sum_kl P_kl dA_kl/dp with P = v w / (w v)
    // (the classical w dA v / (w v), linalg::eig_derivative, accumulated
    // over all parameters at once). Exact, and equal to round-off to the
    // bordered lift of linalg::lift (tests/gradients.rs checks both), which
    // costs far more in 89-direction duals.
    let eig = &modal.eigen;
    // dA/dp entries, extracted once for all poles
    let mut da: Option<Vec<DVector<f64>>> = None;
    let mut first_order =
        |a: &DMatrix<DualDVec64>, i: usize| -> Result<Complex<DualDVec64>, Error> {
            let n = eig.len();
            let wv: Complex<f64> = (0..n).map(|k| eig.left[(i, k)] * eig.right[(k, i)]).sum();
            let mut dre = DVector::<f64>::zeros(np);
            let mut dim = DVector::<f64>::zeros(np);
            let da = da.get_or_insert_with(|| {
                // column-major: entry (k, l) at k + n l
                a.iter()
                    .map(|x| x.eps.clone().unwrap_generic(Dyn(np), U1))
                    .collect()
            });
            for l in 0..n {
                for k in 0..n {
                    let p = eig.left[(i, k)] * eig.right[(l, i)] / wv;
                    let g = &da[k + n * l];
                    dre.axpy(p.re, g, 1.0);
                    dim.axpy(p.im, g, 1.0);
                }
            }
            let z = eig.values[i];
            Ok(Complex::new(
                DualDVec64::new(z.re, Derivative::some(dre)),
                DualDVec64::new(z.im, Derivative::some(dim)),
            ))
        };
    let ys = eval_outputs(v, &vd, kind, &modal, outputs, &mut first_order)?;
    let values: Vec<f64> = ys.iter().map(|y| y.re).collect();
    let mut jac = DMatrix::<f64>::zeros(outputs.len(), np);
    for (i, y) in ys.iter().enumerate() {
        let g = y.eps.clone().unwrap_generic(Dyn(np), U1);
        for (j, gj) in g.iter().enumerate() {
            jac[(i, j)] = *gj;
        }
    }
    Ok(Jacobian {
        outputs: outputs.to_vec(),
        params: chosen.iter().map(|&k| registry[k].name.clone()).collect(),
        param_values: chosen.iter().map(|&k| registry[k].value).collect(),
        values,
        jac,
    })
}

/// Eigenvalue `index` of a dual model matrix.
type PoleFn<'a, T> = dyn FnMut(&DMatrix<T>, usize) -> Result<Complex<T>, Error> + 'a;

/// Evaluate the named outputs on a vehicle lifted to `T`, using the f64
/// modal data `modal` of the same vehicle (each pole lifted once).
///
/// `pole(a, index)` gives eigenvalue `index` of the dual model matrix `a`.
fn eval_outputs<T: Scalar>(
    v: &Vehicle<f64>,
    vd: &Vehicle<T>,
    kind: ModelKind,
    modal: &Modal,
    outputs: &[String],
    pole: &mut PoleFn<'_, T>,
) -> Result<Vec<T>, Error> {
    let md = assemble(vd, kind)?;
    let derivs = (kind != ModelKind::Elastic).then(|| sea_derivatives(vd, &md));
    let mut lifted: Vec<Option<Complex<T>>> = vec![None; modal.eigen.len()];
    let mut out = Vec::with_capacity(outputs.len());
    for name in outputs {
        let x: T = if let Some(x) = matrix_entry(&md, name)? {
            x
        } else if let Some(spec) = name.strip_prefix("residue(") {
            residue_magnitude(&md, modal, kind, name, spec)?
        } else if let Some((mode, q)) = name.rsplit_once('.') {
            let p = modal.pole(mode).ok_or_else(|| {
                let known: Vec<&str> = modal.poles.iter().map(|p| p.mode.as_str()).collect();
                Error::usage(format!(
                    "output `{name}`: no mode `{mode}` in the {} model (modes: {})",
                    kind.name(),
                    known.join(", ")
                ))
            })?;
            let lambda = match &mut lifted[p.index] {
                Some(z) => z,
                slot => slot.insert(pole(&md.a, p.index)?),
            };
            pole_quantity(lambda, q).ok_or_else(|| {
                Error::usage(format!(
                    "output `{name}`: unknown quantity `{q}` (expected re, im, wn, zeta or frequency_hz)"
                ))
            })?
        } else {
            let d = derivs.as_ref().ok_or_else(|| {
                Error::usage(format!(
                    "output `{name}`: derivative outputs exist for the rigid and SEA models only"
                ))
            })?;
            let key = match name.as_str() {
                "CL_alpha" | "CL_q" | "CM_alpha" | "CM_q" => name.clone(),
                other => {
                    let (coef, control) = other.split_at(other.len().min(3));
                    let j = v.control_index(control).ok_or_else(|| {
                        Error::usage(format!(
                            "output `{name}`: expected CL_alpha, CL_q, CM_alpha, CM_q, CL_<control> or CM_<control>"
                        ))
                    })?;
                    format!("{coef}delta[{j}]")
                }
            };
            d.named()
                .into_iter()
                .find(|(n, _)| n == &key)
                .map(|(_, x)| x)
                .ok_or_else(|| Error::usage(format!("output `{name}`: unknown derivative")))?
        };
        out.push(x);
    }
    Ok(out)
}

/// `A[row,col]`, `B[state,input]`, `C[output,state]`, `D[output,input]` of
/// the model, by state, input and output names (`None`: not a matrix name).
fn matrix_entry<T: Scalar>(
    m: &crate::model::StateSpace<T>,
    name: &str,
) -> Result<Option<T>, Error> {
    let Some((mat, rest)) = name.split_once('[') else {
        return Ok(None);
    };
    let (matrix, rows, cols) = match mat {
        "A" => (&m.a, &m.states, &m.states),
        "B" => (&m.b, &m.states, &m.inputs),
        "C" => (&m.c, &m.outputs, &m.states),
        "D" => (&m.d, &m.outputs, &m.inputs),
        _ => return Ok(None),
    };
    let inner = rest.strip_suffix(']').unwrap_or(rest);
    let bad = || {
        Error::usage(format!(
            "output `{name}`: expected {mat}[row,column] with row in ({}) and column in ({})",
            rows.join(", "),
            cols.join(", ")
        ))
    };
    let (r, c) = inner.split_once(',').ok_or_else(bad)?;
    let i = rows.iter().position(|x| x == r.trim()).ok_or_else(bad)?;
    let j = cols.iter().position(|x| x == c.trim()).ok_or_else(bad)?;
    Ok(Some(matrix[(i, j)].clone()))
}

/// Exact Hessians `d2 y / dp_j dp_k` of `outputs` w.r.t. `params`, one
/// matrix per output: each pair of parameters is seeded in a `HyperDual64`
/// and every pole lifted with two bordered-system passes
/// ([`crate::linalg::lift`]), which gives exact second derivatives. Costs
/// `p (p + 1) / 2` analyses: pick the parameters.
///
/// ```
/// use flexdyn::analysis::sensitivity::{hessian, jacobian};
/// use flexdyn::model::ModelKind;
/// let v = flexdyn::vehicle::load("studies/maewing1.toml")?;
/// let out = vec!["aeroelastic_1.zeta".to_string()];
/// let ps = vec!["flight.speed".to_string(), "modes[0].frequency_hz".to_string()];
/// let h = hessian(&v, ModelKind::Elastic, &out, &ps)?;
/// assert_eq!(h[0].shape(), (2, 2));
/// assert_eq!(h[0][(0, 1)], h[0][(1, 0)]); // symmetric
/// // d2 zeta / dV2 agrees with a difference of exact gradients
/// let g = |s: f64| jacobian(&v.with_param("flight.speed", s).unwrap(), ModelKind::Elastic, &out, Some(&ps[..1])).unwrap().jac[(0, 0)];
/// let fd = (g(85.3 + 0.01) - g(85.3 - 0.01)) / 0.02;
/// assert!((h[0][(0, 0)] - fd).abs() < 1e-6 * fd.abs());
/// # Ok::<(), flexdyn::Error>(())
/// ```
pub fn hessian(
    v: &Vehicle<f64>,
    kind: ModelKind,
    outputs: &[String],
    params: &[String],
) -> Result<Vec<DMatrix<f64>>, Error> {
    let registry = v.params();
    let idx: Vec<usize> = params
        .iter()
        .map(|name| {
            registry
                .iter()
                .position(|p| &p.name == name)
                .ok_or_else(|| Error::usage(format!("unknown parameter `{name}`")))
        })
        .collect::<Result<_, _>>()?;
    let modal = modes(&assemble(v, kind)?)?;
    let np = idx.len();
    let mut out = vec![DMatrix::<f64>::zeros(np, np); outputs.len()];
    let mut lift = |a: &DMatrix<HyperDual64>, i: usize| -> Result<Complex<HyperDual64>, Error> {
        Ok(lift_pair(a, &modal.eigen, i)?.value)
    };
    for j in 0..np {
        for k in j..np {
            let vd: Vehicle<HyperDual64> = v.lift(&mut |q, _, x| {
                let mut h = HyperDual64::from_re(x);
                if q == idx[j] {
                    h = h.derivative1();
                }
                if q == idx[k] {
                    h = h.derivative2();
                }
                h
            });
            let ys = eval_outputs(v, &vd, kind, &modal, outputs, &mut lift)?;
            for (o, y) in ys.iter().enumerate() {
                out[o][(j, k)] = y.eps1eps2;
                out[o][(k, j)] = y.eps1eps2;
            }
        }
    }
    Ok(out)
}

/// `|R_kij| = |(c_k v_i)(w_i b_j)|` (paper Eq. 46) in `T`, for an output
/// named `residue(<output>,<input>,<mode>)`: the eigenpair is lifted to `T`
/// by [`lift_pair`], so the derivatives include the eigenvector
/// sensitivities (the product is independent of the eigenvector scaling).
fn residue_magnitude<T: Scalar>(
    md: &crate::model::StateSpace<T>,
    modal: &Modal,
    kind: ModelKind,
    name: &str,
    spec: &str,
) -> Result<T, Error> {
    let bad = |what: String| Error::usage(format!("output `{name}`: {what}"));
    let inner = spec
        .strip_suffix(')')
        .ok_or_else(|| bad("expected residue(<output>,<input>,<mode>)".into()))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    let [out, inp, mode] = parts[..] else {
        return Err(bad("expected residue(<output>,<input>,<mode>)".into()));
    };
    let k = md.output_index(out).ok_or_else(|| {
        bad(format!(
            "unknown output `{out}` (valid: {})",
            md.outputs.join(", ")
        ))
    })?;
    let j = md.input_index(inp).ok_or_else(|| {
        bad(format!(
            "unknown input `{inp}` (valid: {})",
            md.inputs.join(", ")
        ))
    })?;
    let p = modal
        .pole(mode)
        .ok_or_else(|| bad(format!("no mode `{mode}` in the {} model", kind.name())))?;
    let pair = lift_pair(&md.a, &modal.eigen, p.index)?;
    let n = md.n_states();
    let zero = Complex::new(T::zero(), T::zero());
    let (mut cv, mut wb) = (zero.clone(), zero);
    for l in 0..n {
        cv += pair.right[l].clone() * md.c[(k, l)].clone();
        wb += pair.left[l].clone() * md.b[(l, j)].clone();
    }
    let r = cv * wb;
    Ok((r.re.clone() * r.re.clone() + r.im.clone() * r.im.clone()).sqrt())
}

/// A transmission zero with its exact gradient.
#[derive(Debug, Clone)]
pub struct ZeroGradient {
    pub zero: Complex<f64>,
    /// `dz/dp` per parameter, in [`Vehicle::params`] order.
    pub gradient: Vec<Complex<f64>>,
}

/// Exact first derivatives of the finite transmission zeros of one SISO
/// pair with respect to every registry parameter.
///
/// A simple zero `z` makes the system pencil `M - z E` singular, with
/// `M = [[A, b], [c, d]]`, `E = [[I, 0], [0, 0]]`; with right and left null
/// vectors `x`, `y` (smallest singular vectors), differentiating
/// `(M - z E) x = 0` gives `dz = y^H dM x / (y^H E x)`. `dM` comes from the
/// model assembled in `DualDVec64`.
pub fn zero_gradients(
    v: &Vehicle<f64>,
    kind: ModelKind,
    output: &str,
    input: &str,
) -> Result<Vec<ZeroGradient>, Error> {
    let m0 = assemble(v, kind)?;
    let tf = crate::analysis::transfer_function(&m0, output, input)?;
    let (k, j) = (
        m0.output_index(output).unwrap_or(0),
        m0.input_index(input).unwrap_or(0),
    );
    let np = v.params().len();
    let vd: Vehicle<DualDVec64> = v.lift(&mut |q, _, x| DualDVec64::from_re(x).derivative(np, q));
    let md = assemble(&vd, kind)?;
    let n = m0.n_states();
    // pencil entries (f64 part and dual part) of [[A, b], [c, d]]
    let entry = |r: usize, s: usize| -> &DualDVec64 {
        match (r < n, s < n) {
            (true, true) => &md.a[(r, s)],
            (true, false) => &md.b[(r, j)],
            (false, true) => &md.c[(k, s)],
            (false, false) => &md.d[(k, j)],
        }
    };
    let dm: Vec<DVector<f64>> = (0..(n + 1) * (n + 1))
        .map(|idx| {
            entry(idx % (n + 1), idx / (n + 1))
                .eps
                .clone()
                .unwrap_generic(Dyn(np), U1)
        })
        .collect();
    let mut out = Vec::new();
    for f in &tf.zeros {
        let z = Complex::new(f.re, f.im);
        let p = DMatrix::<Complex<f64>>::from_fn(n + 1, n + 1, |r, s| {
            let e = if r == s && r < n {
                z
            } else {
                Complex::new(0.0, 0.0)
            };
            Complex::new(entry(r, s).re, 0.0) - e
        });
        let svd = p.svd(true, true);
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            return Err(Error::usage("zero gradients: SVD failed".to_string()));
        };
        let imin = (0..n + 1)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .unwrap_or(0);
        let x: Vec<Complex<f64>> = (0..n + 1).map(|r| vt[(imin, r)].conj()).collect();
        let y: Vec<Complex<f64>> = (0..n + 1).map(|r| u[(r, imin)]).collect();
        let yex: Complex<f64> = (0..n).map(|r| y[r].conj() * x[r]).sum();
        if yex.norm() < 1e-12 {
            return Err(Error::usage(format!(
                "zero {z}: not simple (y^H E x = 0), no derivative"
            )));
        }
        let mut g = vec![Complex::new(0.0, 0.0); np];
        for s in 0..n + 1 {
            for r in 0..n + 1 {
                let w = y[r].conj() * x[s] / yex;
                for (q, gq) in g.iter_mut().enumerate() {
                    *gq += w * dm[r + (n + 1) * s][q];
                }
            }
        }
        out.push(ZeroGradient {
            zero: z,
            gradient: g,
        });
    }
    Ok(out)
}
