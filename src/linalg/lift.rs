//! Lift f64 eigenpairs of a real matrix to any [`Scalar`] `T` (dual numbers),
//! so that eigenvalues and eigenvectors carry exact derivatives.
//!
//! # Problem
//!
//! `a: &DMatrix<T>` is a real matrix whose dual parts carry `dA/dp` (and
//! higher derivatives); `eig` is the f64 [`Eigen`] decomposition of
//! `a.map(re)`. For a *simple* eigenvalue `lambda_i` we want `lambda_i`, its
//! right eigenvector `v` and left eigenvector `w` as `Complex<T>`, with every
//! derivative component exact (to f64 rounding).
//!
//! # Method
//!
//! The right eigenpair, normalized by `v_k = 1` at the entry `k` of largest
//! modulus of the f64 vector, is the root of
//!
//! ```text
//! r(v, lambda) = [ (A - lambda I) v ]      J = dr/d(v, lambda) = [ A - lambda I   -v ]
//!                [  v_k - 1         ]                            [ e_k^T           0 ]
//! ```
//!
//! `J` is nonsingular exactly when `lambda` is simple. Its f64 part `J0` (at
//! the f64 eigenpair) is LU-factored **once**, in f64 complex arithmetic, and
//! the chord (frozen-Jacobian Newton) iteration
//! `[v; lambda] <- [v; lambda] - J0^-1 r(v, lambda)` is run with the residual
//! evaluated in `Complex<T>`. Starting from the f64 pair (whose derivative
//! parts are zero), the error consists of terms of order at least 1 in the
//! infinitesimals. One pass maps an error `e` to
//! `J0^-1 (J0 - J(T)) e + O(e^2)`, and `J0 - J(T)` has only terms of order at
//! least 1, so **each pass makes one more derivative order exact**. We do
//! exactly `T::NDERIV` passes (`num_dual::DualNum::NDERIV`: 1 for `Dual64`,
//! `DualVec`; 2 for `HyperDual64`, `Dual2_64`; 3 for `Dual3_64`; 0 for f64).
//! The f64 path therefore returns the f64 eigenpair unchanged (only
//! renormalized); for dual types the real part also receives `NDERIV`
//! f64 refinement steps, which change it at rounding level.
//!
//! The solves use the f64 factors on `Complex<T>` right-hand sides by plain
//! forward/back substitution, so they only form `f64 x T` products.
//!
//! The left eigenvector (row `w` with `w A = lambda w`) is lifted with the
//! **transposed** system, so no second factorization is needed: with
//! `lambda` and `v` already exact in `T`,
//!
//! ```text
//! g(w, sigma) = [ (A^T - lambda I) w + e_k sigma ]    dg/d(w, sigma) = J0^T (f64 part)
//!               [ 1 - v^T w                      ]
//! ```
//!
//! has the root `sigma = 0` (multiply the first block by `v^T`) and `w` with
//! `w v = 1`; the same `T::NDERIV` chord passes with `J0^T` make it exact.
//! Finally `w` is divided by `w v` (computed in `T`), so the residue
//! normalization `w v = sum_j w_j v_j = 1` (no complex conjugation) holds in
//! every derivative component.
//!
//! # Normalizations returned
//!
//! A [`LiftedPair`] carries both normalizations at once (they fix different
//! things, so they are compatible):
//!
//! 1. **right vector**: `right[norm_index] = 1` exactly (in all derivative
//!    components), where `norm_index` is the entry of largest modulus of the
//!    f64 eigenvector. This is the normalization to differentiate mode shapes
//!    with; finite differences of f64 vectors must be normalized the same way
//!    (same index) to be comparable.
//! 2. **residue pair**: `left` is scaled so that `w v = 1`, hence `v w` (see
//!    [`LiftedPair::residue`]) is the residue of `(sI - A)^-1` at `lambda`,
//!    which is independent of how `v` is scaled.
//!
//! # Conjugate pairs
//!
//! `A` is real in every derivative component, so the eigenpair of
//! `conj(lambda)` is the conjugate of that of `lambda` (with the same
//! `norm_index`). [`lift_each`] / [`lift_all`] lift the member with
//! `Im >= 0` and conjugate it for its partner.
//!
//! # Repeated and ill-conditioned eigenvalues
//!
//! A repeated (or defective) eigenvalue is not differentiable, and near one the
//! derivatives are huge and inaccurate. Rather than return such numbers, a
//! typed error is returned. The tests, in this order (thresholds in
//! [`LiftOptions`]):
//!
//! 1. **separation**: `sep_i = min_{j != i} |lambda_i - lambda_j|`. If
//!    `sep_i <= separation_tol * ||A0||_F` (default `1e-8`), the result is
//!    [`LinalgError::RepeatedEigenvalue`] `{ index, other, separation }`. A
//!    semisimple double eigenvalue is split by rounding to about
//!    `1e-16 ||A||`, a 2x2 Jordan block to about `sqrt(eps) ||A|| ~ 1.5e-8
//!    ||A||`: below `1e-8` two eigenvalues cannot be told apart from one
//!    double eigenvalue. Test 3 catches what is distinct but too close.
//! 2. **consistency**: the relative residual of the f64 pair must be below
//!    `1e-8`, else [`LinalgError::MismatchedDecomposition`] (the
//!    decomposition belongs to another matrix, or is wrong: faer 0.24 returns
//!    wrong eigenvectors for a repeated complex pair, which test 1 reports
//!    first).
//! 3. **conditioning**: the *derivative condition number*
//!    `kappa_i * cond_1(J_s)`, where `kappa_i = ||w|| ||v|| / |w v|` is the
//!    eigenvalue condition number and `cond_1(J_s)` a Hager–Higham estimate
//!    (a few f64 solves) of the condition number of the border-scaled
//!    bordered matrix. The lifted derivatives are exact for the matrix whose
//!    eigenpair the f64 decomposition is (backward error `~1e-16 ||A||`), and
//!    this product estimates how much that backward error is amplified in the
//!    first derivatives: their relative error is about
//!    `kappa_i cond_1(J_s) 1.1e-16`. On near-Jordan 2x2 blocks
//!    (eigenvalues `1`, `1 + 2^-e`, exact analytic derivatives) the measured
//!    error stayed between 0.02 and 0.3 times this estimate for
//!    `e = 8..26`, whereas `cond_1(J_s)` alone grows only like `kappa_i`
//!    there and misses the loss. Above `condition_tol` (default `1e10`, i.e.
//!    first derivatives no better than ~`1e-6` relative; the same limit
//!    [`eigen`](super::eigen()) puts on `cond(V)`), or for an exactly zero
//!    pivot, the result is [`LinalgError::IllConditionedEigenpair`]
//!    `{ index, condition }`.
//!
//! The border of `J0` is scaled by `s = ||A0||_F / sqrt(n)` (1 if `A0 = 0`),
//! i.e. `J_s = [[A0 - lambda0 I, -s v0], [s e_k^T, 0]]`, so that the
//! condition number does not depend on the units of `A`. [`pair_conditioning`]
//! reports all these numbers without applying the thresholds.
//!
//! # Cost
//!
//! Per independent pair: one `(n+1)^2` complex f64 LU (`O(n^3)`), a handful of
//! f64 solves for the condition estimate, and `2 NDERIV` passes of `O(n^2)`
//! operations in `T`.

mod factors;

use super::eigen::{Eigen, LinalgError};
use crate::Scalar;
use factors::{dot, lift_c, norm1, scale_f, Factors};
use nalgebra::{Complex, DMatrix, DVector};
use num_dual::DualNum;

/// Default relative separation threshold, see [`LiftOptions::separation_tol`].
pub const DEFAULT_SEPARATION_TOL: f64 = 1e-8;
/// Default condition-number threshold, see [`LiftOptions::condition_tol`].
pub const DEFAULT_CONDITION_TOL: f64 = 1e10;
/// Relative residual `||(A0 - lambda0 I) v0|| / (max(||A0||_F, |lambda0|) ||v0||)`
/// above which the decomposition is taken not to belong to the matrix.
const MISMATCH_TOL: f64 = 1e-8;

/// Thresholds for refusing to differentiate an eigenpair (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOptions {
    /// An eigenvalue within `separation_tol * ||A0||_F` of another one is
    /// treated as repeated ([`LinalgError::RepeatedEigenvalue`]).
    pub separation_tol: f64,
    /// Largest accepted derivative condition number
    /// `kappa_i * cond_1(J_s)` ([`PairConditioning::derivative_condition`];
    /// [`LinalgError::IllConditionedEigenpair`] above it).
    pub condition_tol: f64,
}

impl Default for LiftOptions {
    fn default() -> Self {
        Self {
            separation_tol: DEFAULT_SEPARATION_TOL,
            condition_tol: DEFAULT_CONDITION_TOL,
        }
    }
}

/// An eigenvalue with its right and left eigenvectors, all in `Complex<T>`.
///
/// Invariants (in every derivative component, to rounding):
/// `A right = value right`, `left^T A = value left^T`,
/// `right[norm_index] = 1`, `left^T right = sum_j left_j right_j = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftedPair<T> {
    /// The eigenvalue `lambda`.
    pub value: Complex<T>,
    /// Right eigenvector `v`, normalized by `v[norm_index] = 1`.
    pub right: DVector<Complex<T>>,
    /// Left eigenvector `w` (a row, stored as a column vector), normalized
    /// by `w v = 1` (no complex conjugation).
    pub left: DVector<Complex<T>>,
    /// Index `k` of the largest-modulus entry of the f64 right eigenvector,
    /// where `right[k] = 1`.
    pub norm_index: usize,
}

impl<T: Scalar> LiftedPair<T> {
    /// The pair of the conjugate eigenvalue (valid because `A` is real).
    pub fn conj(&self) -> Self {
        Self {
            value: self.value.conj(),
            right: self.right.map(|z| z.conj()),
            left: self.left.map(|z| z.conj()),
            norm_index: self.norm_index,
        }
    }

    /// The residue `v w` (outer product, `n x n`) of `(sI - A)^-1` at
    /// `s = lambda`; it does not depend on the scaling of `v`.
    pub fn residue(&self) -> DMatrix<Complex<T>> {
        let n = self.right.len();
        DMatrix::from_fn(n, n, |i, j| self.right[i].clone() * self.left[j].clone())
    }
}

/// Conditioning diagnostics of one eigenpair (all from f64 data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairConditioning {
    /// The eigenpair index.
    pub index: usize,
    /// The nearest other eigenvalue (`None` for a 1x1 matrix).
    pub nearest: Option<usize>,
    /// `min_{j != i} |lambda_i - lambda_j|` (infinite for a 1x1 matrix).
    pub separation: f64,
    /// `separation / ||A0||_F`.
    pub relative_separation: f64,
    /// Eigenvalue condition number `||w|| ||v|| / |w v|` (>= 1).
    pub eigenvalue_condition: f64,
    /// 1-norm condition estimate of the border-scaled bordered matrix
    /// (infinite if it is exactly singular).
    pub bordered_condition: f64,
    /// `eigenvalue_condition * bordered_condition`: the relative error of
    /// the lifted first derivatives is about `derivative_condition * 1.1e-16`
    /// (measured within a factor 4 below it on near-Jordan test matrices).
    pub derivative_condition: f64,
    /// `||(A0 - lambda0 I) v0|| / (max(||A0||_F, |lambda0|) ||v0||)` of the
    /// f64 pair: rounding level for a decomposition of this matrix.
    pub relative_residual: f64,
}

impl PairConditioning {
    fn check(&self, opts: &LiftOptions, a_norm: f64) -> Result<(), LinalgError> {
        if let Some(other) = self.nearest {
            if self.separation <= opts.separation_tol * a_norm {
                return Err(LinalgError::RepeatedEigenvalue {
                    index: self.index,
                    other,
                    separation: self.separation,
                });
            }
        }
        if !within(self.relative_residual, MISMATCH_TOL) {
            return Err(LinalgError::MismatchedDecomposition {
                index: self.index,
                residual: self.relative_residual,
            });
        }
        if !within(self.derivative_condition, opts.condition_tol) {
            return Err(LinalgError::IllConditionedEigenpair {
                index: self.index,
                condition: self.derivative_condition,
            });
        }
        Ok(())
    }
}

/// Lift eigenpair `i` with the default thresholds; see [`lift_pair_with`].
pub fn lift_pair<T: Scalar>(
    a: &DMatrix<T>,
    eig: &Eigen,
    i: usize,
) -> Result<LiftedPair<T>, LinalgError> {
    lift_pair_with(a, eig, i, &LiftOptions::default())
}

/// Lift eigenpair `i` of `eig` (the f64 decomposition of `a.map(re)`) to `T`.
///
/// Errors: [`LinalgError::DimensionMismatch`], [`LinalgError::IndexOutOfRange`],
/// [`LinalgError::NonFinite`], [`LinalgError::MismatchedDecomposition`] for
/// bad input; [`LinalgError::RepeatedEigenvalue`] and
/// [`LinalgError::IllConditionedEigenpair`] when the eigenpair has no
/// (accurately computable) derivative.
pub fn lift_pair_with<T: Scalar>(
    a: &DMatrix<T>,
    eig: &Eigen,
    i: usize,
    opts: &LiftOptions,
) -> Result<LiftedPair<T>, LinalgError> {
    let ctx = Context::new(a, eig)?;
    ctx.lift(i, opts)
}

/// Lift every eigenpair with the default thresholds; see [`lift_each_with`].
pub fn lift_each<T: Scalar>(
    a: &DMatrix<T>,
    eig: &Eigen,
) -> Result<Vec<Result<LiftedPair<T>, LinalgError>>, LinalgError> {
    lift_each_with(a, eig, &LiftOptions::default())
}

/// Lift every eigenpair, one result per eigenvalue (in `eig` order).
///
/// The outer error is for invalid input as a whole (shape, non-finite
/// entries); the inner ones are per eigenpair (e.g. a repeated eigenvalue
/// fails for its indices only). Members with `Im < 0` whose exact conjugate
/// is in `eig` are obtained by conjugating the partner's lifted pair.
pub fn lift_each_with<T: Scalar>(
    a: &DMatrix<T>,
    eig: &Eigen,
    opts: &LiftOptions,
) -> Result<Vec<Result<LiftedPair<T>, LinalgError>>, LinalgError> {
    let ctx = Context::new(a, eig)?;
    let n = eig.len();
    let direct: Vec<Option<Result<LiftedPair<T>, LinalgError>>> = (0..n)
        .map(|i| (eig.values[i].im >= 0.0).then(|| ctx.lift(i, opts)))
        .collect();
    let out = (0..n)
        .map(|i| {
            if let Some(r) = &direct[i] {
                return r.clone();
            }
            let target = eig.values[i].conj();
            let partner = (0..n).find(|&j| eig.values[j].im > 0.0 && eig.values[j] == target);
            match partner.and_then(|j| direct[j].as_ref()) {
                Some(Ok(p)) => Ok(p.conj()),
                _ => ctx.lift(i, opts),
            }
        })
        .collect();
    Ok(out)
}

/// Lift every eigenpair with the default thresholds; see [`lift_all_with`].
pub fn lift_all<T: Scalar>(a: &DMatrix<T>, eig: &Eigen) -> Result<Vec<LiftedPair<T>>, LinalgError> {
    lift_all_with(a, eig, &LiftOptions::default())
}

/// Lift every eigenpair; the first failing one (in `eig` order) is the error.
/// Use [`lift_each_with`] to keep the pairs that do succeed.
pub fn lift_all_with<T: Scalar>(
    a: &DMatrix<T>,
    eig: &Eigen,
    opts: &LiftOptions,
) -> Result<Vec<LiftedPair<T>>, LinalgError> {
    lift_each_with(a, eig, opts)?.into_iter().collect()
}

/// Conditioning diagnostics of eigenpair `i` of `eig`, the f64 decomposition
/// of `a0`, without applying any threshold.
pub fn pair_conditioning(
    a0: &DMatrix<f64>,
    eig: &Eigen,
    i: usize,
) -> Result<PairConditioning, LinalgError> {
    let ctx = Context::new(a0, eig)?;
    Ok(ctx.prepare(i)?.conditioning)
}

/// Validated input shared by all pairs.
struct Context<'a, T> {
    a: &'a DMatrix<T>,
    a0: DMatrix<f64>,
    a_norm: f64,
    eig: &'a Eigen,
}

/// The f64 data of one eigenpair and its factored bordered matrix.
struct Prepared {
    k: usize,
    /// Border scale `s`.
    s: f64,
    lambda0: Complex<f64>,
    v0: DVector<Complex<f64>>,
    w0: DVector<Complex<f64>>,
    /// `None` if `J_s` is exactly singular (then the condition is infinite).
    factors: Option<Factors>,
    conditioning: PairConditioning,
}

impl<'a, T: Scalar> Context<'a, T> {
    fn new(a: &'a DMatrix<T>, eig: &'a Eigen) -> Result<Self, LinalgError> {
        let n = eig.len();
        if a.nrows() != n || a.ncols() != n {
            return Err(LinalgError::DimensionMismatch {
                expected: n,
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
        if eig.right.shape() != (n, n) || eig.left.shape() != (n, n) {
            return Err(LinalgError::DimensionMismatch {
                expected: n,
                rows: eig.right.nrows().max(eig.left.nrows()),
                cols: eig.right.ncols().max(eig.left.ncols()),
            });
        }
        let a0 = a.map(|x| x.re());
        let finite = |z: &Complex<f64>| z.re.is_finite() && z.im.is_finite();
        if a0.iter().any(|x| !x.is_finite())
            || !eig.values.iter().all(finite)
            || !eig.right.iter().all(finite)
            || !eig.left.iter().all(finite)
        {
            return Err(LinalgError::NonFinite);
        }
        let a_norm = a0.norm();
        Ok(Self { a, a0, a_norm, eig })
    }

    /// f64 analysis of pair `i`: normalization, diagnostics, factorization.
    fn prepare(&self, i: usize) -> Result<Prepared, LinalgError> {
        let eig = self.eig;
        let n = eig.len();
        if i >= n {
            return Err(LinalgError::IndexOutOfRange { index: i, len: n });
        }
        let lambda0 = eig.values[i];

        // Separation from the other eigenvalues.
        let mut nearest = None;
        let mut separation = f64::INFINITY;
        for (j, lj) in eig.values.iter().enumerate() {
            let d = (lambda0 - lj).norm();
            if j != i && (nearest.is_none() || d < separation) {
                nearest = Some(j);
                separation = d;
            }
        }

        // Right vector normalized by v_k = 1 at its largest-modulus entry.
        let u = eig.right.column(i);
        let mut k = 0;
        let mut umax = -1.0;
        for (j, z) in u.iter().enumerate() {
            if z.norm() > umax {
                umax = z.norm();
                k = j;
            }
        }
        let uk = u[k];
        if uk.norm() == 0.0 {
            return Err(LinalgError::IllConditionedEigenpair {
                index: i,
                condition: f64::INFINITY,
            });
        }
        let mut v0: DVector<Complex<f64>> = u.map(|z| z / uk);
        v0[k] = Complex::new(1.0, 0.0);
        // Left vector with w0 v0 = 1 (rows of V^-1 satisfy w u = 1).
        let w0: DVector<Complex<f64>> = eig.left.row(i).transpose().map(|z| z * uk);

        // The decomposition must belong to this matrix (checked with the
        // thresholds, after the separation: a repeated eigenvalue is the more
        // basic reason, and faer's vectors for repeated pairs can be wrong).
        let ac = self.a0.map(|x| Complex::new(x, 0.0));
        let res = (&ac * &v0 - &v0 * lambda0).norm();
        let denom = self.a_norm.max(lambda0.norm()) * v0.norm();
        let relative_residual = if res == 0.0 { 0.0 } else { res / denom };

        let wv: Complex<f64> = w0.iter().zip(v0.iter()).map(|(w, v)| w * v).sum();
        let eigenvalue_condition = w0.norm() * v0.norm() / wv.norm();

        // Border-scaled bordered matrix J_s = [[A0 - lambda0 I, -s v0], [s e_k^T, 0]].
        let s = if self.a_norm > 0.0 {
            self.a_norm / (n as f64).sqrt()
        } else {
            1.0
        };
        let m = n + 1;
        let mut js = DMatrix::<Complex<f64>>::zeros(m, m);
        for r in 0..n {
            for c in 0..n {
                js[(r, c)] = ac[(r, c)];
            }
            js[(r, r)] -= lambda0;
            js[(r, n)] = -v0[r] * s;
        }
        js[(n, k)] = Complex::new(s, 0.0);
        let factors = Factors::new(&js);
        let bordered_condition = match &factors {
            Some(f) => norm1(&js) * f.inverse_norm1_estimate(),
            None => f64::INFINITY,
        };
        let bordered_condition = if bordered_condition.is_finite() {
            bordered_condition
        } else {
            f64::INFINITY
        };
        let conditioning = PairConditioning {
            index: i,
            nearest,
            separation,
            relative_separation: if self.a_norm > 0.0 {
                separation / self.a_norm
            } else {
                f64::INFINITY
            },
            eigenvalue_condition,
            bordered_condition,
            derivative_condition: eigenvalue_condition * bordered_condition,
            relative_residual,
        };
        Ok(Prepared {
            k,
            s,
            lambda0,
            v0,
            w0,
            factors,
            conditioning,
        })
    }

    fn lift(&self, i: usize, opts: &LiftOptions) -> Result<LiftedPair<T>, LinalgError> {
        let p = self.prepare(i)?;
        p.conditioning.check(opts, self.a_norm)?;
        let factors = p
            .factors
            .as_ref()
            .ok_or(LinalgError::IllConditionedEigenpair {
                index: i,
                condition: f64::INFINITY,
            })?;
        let a = self.a;
        let n = a.nrows();
        let (k, s) = (p.k, p.s);
        let passes = <T as DualNum<f64>>::NDERIV;
        let zero = || Complex::new(T::zero(), T::zero());
        let one = Complex::new(T::one(), T::zero());

        // Right pair: [v; lambda] <- [v; lambda] - J0^-1 r.
        let mut v: DVector<Complex<T>> = p.v0.map(lift_c);
        let mut lambda: Complex<T> = lift_c(p.lambda0);
        let mut r: DVector<Complex<T>> = DVector::from_fn(n + 1, |_, _| zero());
        for _ in 0..passes {
            for row in 0..n {
                let mut acc = zero();
                for col in 0..n {
                    acc += v[col].clone() * a[(row, col)].clone();
                }
                r[row] = acc - lambda.clone() * v[row].clone();
            }
            r[n] = scale_f(&(v[k].clone() - one.clone()), s);
            factors.solve(&mut r);
            r[n] = scale_f(&r[n], s);
            for j in 0..n {
                v[j] -= r[j].clone();
            }
            // The exact update keeps v_k = 1; remove its rounding.
            v[k] = one.clone();
            lambda -= r[n].clone();
        }

        // Left vector: [w; sigma] <- [w; sigma] - J0^-T g.
        let mut w: DVector<Complex<T>> = p.w0.map(lift_c);
        let mut sigma = zero();
        for _ in 0..passes {
            for row in 0..n {
                let mut acc = zero();
                for col in 0..n {
                    acc += w[col].clone() * a[(col, row)].clone();
                }
                r[row] = acc - lambda.clone() * w[row].clone();
            }
            r[k] += sigma.clone();
            r[n] = scale_f(&(one.clone() - dot(&w, &v)), s);
            factors.solve_transpose(&mut r);
            r[n] = scale_f(&r[n], s);
            for j in 0..n {
                w[j] -= r[j].clone();
            }
            sigma -= r[n].clone();
        }
        let inv_wv = one / dot(&w, &v);
        let w = w.map(|z| z * inv_wv.clone());

        Ok(LiftedPair {
            value: lambda,
            right: v,
            left: w,
            norm_index: k,
        })
    }
}

/// `x <= limit`; false if `x` is NaN.
fn within(x: f64, limit: f64) -> bool {
    x <= limit
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_errors;
