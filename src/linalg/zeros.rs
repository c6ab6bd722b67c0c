//! Transmission (invariant) zeros of square state-space systems (the
//! zero-pole-gain constant and polynomials are in [`super::zpk`]).
//!
//! The zeros of `x' = A x + B u, y = C x + D u` (p = m) are the finite
//! generalized eigenvalues of the Rosenbrock system pencil
//! `[[A, B], [C, D]] - s [[I, 0], [0, 0]]`. Computing them by QZ on that
//! pencil directly is unreliable when the relative degree is high: the
//! infinite eigenvalues then form Jordan blocks of size up to the relative
//! degree, which rounding splits into spurious *finite* eigenvalues of size
//! `~ eps^(-1/k)` that no threshold on `beta` separates from genuine large
//! zeros. So, as MATLAB's `tzero` and SLICOT's `AB08ND` do, the pencil is
//! first deflated of its infinite structure with orthogonal transformations
//! and rank decisions (A. Emami-Naeini and P. Van Dooren, "Computation of
//! zeros of linear multivariable systems", Automatica 18(4):415-430, 1982),
//! leaving a regular pencil `Af - s Bf` with `Bf` nonsingular whose
//! generalized eigenvalues (faer's real QZ) are the zeros. Before that the
//! system is balanced by a diagonal state similarity (Parlett-Reinsch on the
//! system matrix, as SLICOT `TB01ID`) and its inputs and outputs are scaled to
//! the norm of `A`, so that one absolute rank tolerance fits every block.
//! None of these scalings moves the zeros.

use faer::dyn_stack::{MemBuffer, MemStack};
use nalgebra::{Complex, DMatrix};

use super::LinalgError;

/// Transmission zeros of the square system `(A, B, C, D)` (`p = m >= 1`),
/// counted with multiplicity, including input/output decoupling zeros
/// (uncontrollable or unobservable modes) as invariant zeros.
///
/// Sorted by modulus (then real part); complex conjugate pairs are adjacent,
/// exactly conjugate, with `Im > 0` first. Zeros at infinity (relative degree)
/// are not returned, so a SISO system of order `n` and relative degree `r`
/// gives `n - r` zeros.
///
/// Errors: [`LinalgError::InvalidInput`] for inconsistent or non-square
/// shapes, [`LinalgError::NonFinite`], [`LinalgError::Degenerate`] when the
/// transfer matrix is singular for every `s` (e.g. `G = 0`, or a zero row in
/// `[C D]`), so that the zeros are not isolated, and
/// [`LinalgError::NoConvergence`] from the SVD or QZ iterations.
pub fn transmission_zeros(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<Vec<Complex<f64>>, LinalgError> {
    transmission_zeros_with_tol(a, b, c, d, 0.0)
}

/// [`transmission_zeros`] with a user rank tolerance: singular values below
/// `max(rtol, 10 (n+m) eps) ||S||_F` count as zero in the deflation, with
/// `S = [[A, B], [C, D]]` after balancing and input/output scaling.
///
/// A larger `rtol` treats zeros beyond about `||S|| / rtol` as infinite. This
/// helps when the relative degree is high *and* the realization is not
/// structurally exact (e.g. a chain of 10 lags in a rotated/modal basis):
/// rounding in `A` (`~ eps ||A||`) makes the Markov parameters `C A^k B`
/// that should vanish nonzero, so the rounded system genuinely has finite
/// zeros far outside the spectrum (`|z| >> ||A||`), which the default
/// tolerance returns. `rtol` must be finite and in `[0, 1)`.
pub fn transmission_zeros_with_tol(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    rtol: f64,
) -> Result<Vec<Complex<f64>>, LinalgError> {
    if !(rtol.is_finite() && (0.0..1.0).contains(&rtol)) {
        return Err(LinalgError::InvalidInput {
            what: format!("transmission_zeros: rtol must be finite and in [0, 1), got {rtol}"),
        });
    }
    check_shapes("transmission_zeros", a, b, c, d)?;
    let m = b.ncols();
    if c.nrows() != m {
        return Err(LinalgError::InvalidInput {
            what: format!(
                "transmission_zeros: the system must be square (outputs = inputs), got {} outputs and {} inputs",
                c.nrows(),
                m
            ),
        });
    }
    if m == 0 {
        return Err(LinalgError::InvalidInput {
            what: "transmission_zeros: the system has no inputs or outputs".into(),
        });
    }
    let (mut a, mut b, mut c, mut d) = (a.clone(), b.clone(), c.clone(), d.clone());
    balance_states(&mut a, &mut b, &mut c);
    scale_inputs_outputs(&a, &mut b, &mut c, &mut d);

    // One absolute tolerance for all rank decisions, relative to the scaled
    // system matrix (cf. MATLAB tzero's 10 eps ||A||_F).
    let n = a.nrows();
    let snorm = (a.norm_squared() + b.norm_squared() + c.norm_squared() + d.norm_squared()).sqrt();
    if snorm == 0.0 {
        return Err(LinalgError::Degenerate);
    }
    let tol = rtol.max(10.0 * (n + m) as f64 * f64::EPSILON) * snorm;

    let (a, b, c, d) = deflate_infinite_zeros(a, b, c, d, tol)?;
    let nu = a.nrows();
    if nu == 0 {
        return Ok(vec![]);
    }

    // [D C] has full row rank m now; with Z an orthonormal basis of its null
    // space, [B A-sI; D C] [Z Z'] = [[Af - s Bf, *], [0, R]] with R
    // nonsingular, so the zeros are the eigenvalues of (Af, Bf), and Bf (the
    // state part of Z) is nonsingular (the final step of Emami-Naeini & Van
    // Dooren 1982).
    let mut dc = DMatrix::<f64>::zeros(m, m + nu);
    dc.view_mut((0, 0), (m, m)).copy_from(&d);
    dc.view_mut((0, m), (m, nu)).copy_from(&c);
    let (_, _, v) = full_svd(&dc)?;
    let z = v.columns(m, nu).clone_owned();
    let mut ba = DMatrix::<f64>::zeros(nu, m + nu);
    ba.view_mut((0, 0), (nu, m)).copy_from(&b);
    ba.view_mut((0, m), (nu, nu)).copy_from(&a);
    let af = &ba * &z;
    let bf = z.rows(m, nu).clone_owned();

    let (alpha, beta) = gevd_values(&af, &bf)?;
    // Infinite eigenvalues cannot remain in exact arithmetic; still, reject
    // |alpha/beta| beyond ||S|| / ((n+m) eps), 10x above the largest zero
    // the rank tolerance lets through (|z| <~ ||S||^2 / tol).
    let big = snorm / ((n + m) as f64 * f64::EPSILON);
    let mut groups: Vec<(Complex<f64>, bool)> = Vec::with_capacity(nu);
    let mut j = 0;
    while j < nu {
        let finite = |k: usize| alpha[k].norm() < big * beta[k].abs();
        if alpha[j].im != 0.0 && j + 1 < nu {
            // Real QZ: a 2x2 block gives a conjugate pair (j, j+1).
            if finite(j) && finite(j + 1) {
                let z = alpha[j] / beta[j];
                groups.push((Complex::new(z.re, z.im.abs()), true));
            }
            j += 2;
        } else {
            if finite(j) {
                groups.push((Complex::new(alpha[j].re / beta[j], 0.0), false));
            }
            j += 1;
        }
    }
    groups.sort_by(|x, y| {
        let kx = (x.0.norm(), x.0.re, -x.0.im);
        let ky = (y.0.norm(), y.0.re, -y.0.im);
        kx.partial_cmp(&ky).unwrap_or(std::cmp::Ordering::Equal)
    });
    let mut zeros = Vec::with_capacity(nu);
    for (z, pair) in groups {
        zeros.push(z);
        if pair {
            zeros.push(z.conj());
        }
    }
    Ok(zeros)
}
/// Consistent shapes of `(A, B, C, D)` and finite entries.
pub(super) fn check_shapes(
    what: &str,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<(), LinalgError> {
    let n = a.nrows();
    if a.ncols() != n
        || b.nrows() != n
        || c.ncols() != n
        || d.nrows() != c.nrows()
        || d.ncols() != b.ncols()
    {
        return Err(LinalgError::InvalidInput {
            what: format!(
                "{what}: inconsistent shapes A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                a.nrows(),
                a.ncols(),
                b.nrows(),
                b.ncols(),
                c.nrows(),
                c.ncols(),
                d.nrows(),
                d.ncols()
            ),
        });
    }
    if a.iter()
        .chain(b.iter())
        .chain(c.iter())
        .chain(d.iter())
        .any(|x| !x.is_finite())
    {
        return Err(LinalgError::NonFinite);
    }
    Ok(())
}

/// Diagonal state similarity `A <- T^-1 A T, B <- T^-1 B, C <- C T` with
/// powers of 2 (exact), equalizing the off-diagonal row and column 1-norms of
/// the system matrix `[[A, B], [C, 0]]` over the state indices: the
/// Parlett-Reinsch iteration (B. N. Parlett and C. Reinsch, "Balancing a
/// matrix for calculation of eigenvalues and eigenvectors", Numer. Math.
/// 13:293-304, 1969) as applied to systems by SLICOT TB01ID.
fn balance_states(a: &mut DMatrix<f64>, b: &mut DMatrix<f64>, c: &mut DMatrix<f64>) {
    const RADIX: f64 = 2.0;
    const RADIX2: f64 = RADIX * RADIX;
    let n = a.nrows();
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let mut col = c.column(i).iter().map(|x| x.abs()).sum::<f64>();
            let mut row = b.row(i).iter().map(|x| x.abs()).sum::<f64>();
            for k in 0..n {
                if k != i {
                    col += a[(k, i)].abs();
                    row += a[(i, k)].abs();
                }
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let total = col + row;
            let mut f = 1.0;
            let g = row / RADIX;
            while col < g && f < 1e100 {
                f *= RADIX;
                col *= RADIX2;
            }
            let g = row * RADIX;
            while col >= g && f > 1e-100 {
                f /= RADIX;
                col /= RADIX2;
            }
            if (col + row) / f < 0.95 * total {
                converged = false;
                a.column_mut(i).scale_mut(f);
                a.row_mut(i).scale_mut(1.0 / f);
                c.column_mut(i).scale_mut(f);
                b.row_mut(i).scale_mut(1.0 / f);
            }
        }
        if converged {
            break;
        }
    }
}

/// Scale each input (column of `B`, `D`) and output (row of `C`, `D`) by a
/// power of 2 bringing `||B e_j||` and `||e_i^T C||` to `||A||_F` (or to 1 if
/// `A = 0`). Input/output scaling leaves the zeros unchanged.
fn scale_inputs_outputs(
    a: &DMatrix<f64>,
    b: &mut DMatrix<f64>,
    c: &mut DMatrix<f64>,
    d: &mut DMatrix<f64>,
) {
    let na = a.norm();
    let target = if na > 0.0 { na } else { 1.0 };
    let pow2 = |from: f64| (target / from).log2().round().clamp(-1000.0, 1000.0).exp2();
    for j in 0..b.ncols() {
        let nb = b.column(j).norm();
        if nb > 0.0 {
            let s = pow2(nb);
            b.column_mut(j).scale_mut(s);
            d.column_mut(j).scale_mut(s);
        }
    }
    for i in 0..c.nrows() {
        let nc = c.row(i).norm();
        if nc > 0.0 {
            let s = pow2(nc);
            c.row_mut(i).scale_mut(s);
            d.row_mut(i).scale_mut(s);
        }
    }
}

type System = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// Emami-Naeini & Van Dooren (1982) reduction of a square system
/// (`C` and `D` have `m` rows) to one with the same finite zeros and `D`
/// nonsingular. Each step:
///
/// 1. row-compress `D` with an orthogonal `U`: `U^T [D C] = [[0, C1], [D2, C2]]`,
///    `D2` of full row rank `rho` (stop if `rho = m`);
/// 2. column-compress the `sigma = m - rho` rows `C1` with an orthogonal `V`:
///    `C1 V = [0, C12]`, `C12` of full column rank `tau`; for a square system
///    of full normal rank `tau = sigma` (else a combination of pencil rows is
///    identically zero: [`LinalgError::Degenerate`]);
/// 3. with `x = V [x1; x2]` the pencil reads
///    `[[B1, A11-sI, A12], [B2, A21, A22-sI], [0, 0, C12], [D2, C21, C22]]`;
///    unimodular row operations with the nonsingular `C12` clear the `x2`
///    column, so the finite zeros are those of the smaller system
///    `(A11, B1, [A21; C21], [B2; D2])`, which again has `m` outputs.
///
/// `tau >= 1` states are removed per step, so at most `n` steps.
fn deflate_infinite_zeros(
    mut a: DMatrix<f64>,
    mut b: DMatrix<f64>,
    mut c: DMatrix<f64>,
    mut d: DMatrix<f64>,
    tol: f64,
) -> Result<System, LinalgError> {
    let m = d.nrows();
    loop {
        let nu = a.nrows();
        let (u, sv, _) = full_svd(&d)?;
        let rho = sv.iter().filter(|&&s| s > tol).count();
        if rho == m {
            return Ok((a, b, c, d));
        }
        let sigma = m - rho;
        // Null-space rows first: U_r = [U(:, rho..m), U(:, 0..rho)].
        let ur = DMatrix::from_fn(m, m, |i, j| u[(i, (j + rho) % m)]);
        let c_rot = ur.transpose() * &c;
        let mut d_rot = ur.transpose() * &d;
        d_rot.rows_mut(0, sigma).fill(0.0);
        if nu == 0 {
            return Err(LinalgError::Degenerate);
        }
        let c1 = c_rot.rows(0, sigma).clone_owned();
        let (_, sv1, v) = full_svd(&c1)?;
        let tau = sv1.iter().filter(|&&s| s > tol).count();
        if tau < sigma {
            return Err(LinalgError::Degenerate);
        }
        // Range columns last: V_r = [V(:, tau..nu), V(:, 0..tau)].
        let vr = DMatrix::from_fn(nu, nu, |i, j| v[(i, (j + tau) % nu)]);
        let a_t = vr.transpose() * &a * &vr;
        let b_t = vr.transpose() * &b;
        let c_t = &c_rot * &vr;
        let n1 = nu - tau;
        let mut c_new = DMatrix::<f64>::zeros(m, n1);
        c_new
            .view_mut((0, 0), (tau, n1))
            .copy_from(&a_t.view((n1, 0), (tau, n1)));
        c_new
            .view_mut((tau, 0), (rho, n1))
            .copy_from(&c_t.view((sigma, 0), (rho, n1)));
        let mut d_new = DMatrix::<f64>::zeros(m, b.ncols());
        d_new.rows_mut(0, tau).copy_from(&b_t.rows(n1, tau));
        d_new.rows_mut(tau, rho).copy_from(&d_rot.rows(sigma, rho));
        a = a_t.view((0, 0), (n1, n1)).clone_owned();
        b = b_t.rows(0, n1).clone_owned();
        c = c_new;
        d = d_new;
    }
}

type FullSvd = (DMatrix<f64>, Vec<f64>, DMatrix<f64>);

/// Full SVD `M = U diag(s) V^T` (faer, sequential): `U` is `r x r`, `V` is
/// `c x c`, `s` has `min(r, c)` entries in nonincreasing order.
fn full_svd(mat: &DMatrix<f64>) -> Result<FullSvd, LinalgError> {
    use faer::linalg::svd;
    let (r, c) = mat.shape();
    if r == 0 || c == 0 {
        return Ok((DMatrix::identity(r, r), vec![], DMatrix::identity(c, c)));
    }
    let par = faer::Par::Seq;
    let fm = faer::Mat::<f64>::from_fn(r, c, |i, j| mat[(i, j)]);
    let mut u = faer::Mat::<f64>::zeros(r, r);
    let mut v = faer::Mat::<f64>::zeros(c, c);
    let mut s = faer::diag::Diag::<f64>::zeros(r.min(c));
    let mut mem = MemBuffer::new(svd::svd_scratch::<f64>(
        r,
        c,
        svd::ComputeSvdVectors::Full,
        svd::ComputeSvdVectors::Full,
        par,
        Default::default(),
    ));
    svd::svd(
        fm.as_ref(),
        s.as_mut(),
        Some(u.as_mut()),
        Some(v.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| LinalgError::NoConvergence)?;
    Ok((
        DMatrix::from_fn(r, r, |i, j| u[(i, j)]),
        (0..r.min(c)).map(|i| s[i]).collect(),
        DMatrix::from_fn(c, c, |i, j| v[(i, j)]),
    ))
}

/// Generalized eigenvalues `alpha_i / beta_i` of the real pencil `(A, B)` by
/// faer's real QZ (sequential). A conjugate pair occupies two consecutive
/// slots.
fn gevd_values(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<(Vec<Complex<f64>>, Vec<f64>), LinalgError> {
    use faer::linalg::gevd;
    let n = a.nrows();
    let par = faer::Par::Seq;
    let mut fa = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let mut fb = faer::Mat::<f64>::from_fn(n, n, |i, j| b[(i, j)]);
    let mut s_re = faer::diag::Diag::<f64>::zeros(n);
    let mut s_im = faer::diag::Diag::<f64>::zeros(n);
    let mut beta = faer::diag::Diag::<f64>::zeros(n);
    // The right eigenvectors are computed (and dropped) because faer
    // 0.24.4's real QZ without eigenvectors returns alpha = beta = 0 for
    // most eigenvalues from about n = 40 on (found on 52-state pencils of
    // 25-mode aircraft; `tests` checks a 60-state system).
    let mut ur = faer::Mat::<f64>::zeros(n, n);
    // (faer's `gevd_scratch` leaves out the eigenvector stage's four n x 2
    // temporaries, which overflows the buffer for small n: added here)
    let mut mem = MemBuffer::new(
        gevd::gevd_scratch::<f64>(
            n,
            gevd::ComputeEigenvectors::No,
            gevd::ComputeEigenvectors::Yes,
            par,
            Default::default(),
        )
        .and(faer::linalg::temp_mat_scratch::<f64>(n, 2).array(4)),
    );
    gevd::gevd_real(
        fa.as_mut(),
        fb.as_mut(),
        s_re.as_mut(),
        s_im.as_mut(),
        beta.as_mut(),
        None,
        Some(ur.as_mut()),
        par,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .map_err(|_| LinalgError::NoConvergence)?;
    let alpha = (0..n).map(|i| Complex::new(s_re[i], s_im[i])).collect();
    let beta = (0..n).map(|i| beta[i]).collect();
    Ok((alpha, beta))
}

#[cfg(test)]
mod tests;
