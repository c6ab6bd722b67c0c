//! Transmission (invariant) zeros of square state-space systems, the gain of
//! the zero-pole-gain form, and polynomials from roots.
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

/// The constant `K` in `G(s) = K prod(s - z_i) / prod(s - p_j)` for a SISO
/// system, given its zeros (e.g. from [`transmission_zeros`]) and poles (the
/// eigenvalues of `A`).
///
/// `G(s0) = C (s0 I - A)^-1 B + D` is evaluated by complex LU at three points
/// `s0` and divided by the product form (summed in logarithms, so high
/// orders do not overflow). The points are the best of a grid in the upper
/// half plane, `|s0| = rho {1/4, 1/2, 3/4, 1, 5/4, 8/5}` with `rho` the
/// spectral radius of `A`, ranked by distance to the nearest pole or zero:
/// not beyond the spectrum, where for a high relative degree `r` the
/// rounding in `G(s0) ~ K / s0^r` grows like `|s0|^(r-1)`, and not near large
/// (possibly spurious) zeros. The three estimates must agree to 1e-5
/// relative and be real to that accuracy (well-conditioned systems reach
/// ~1e-12; the slack is for clustered or far-out ill-conditioned zeros), otherwise the zeros/poles do not
/// belong to the system (or are very inaccurate) and
/// [`LinalgError::GainMismatch`] is returned. `G = 0` gives `K = 0`.
pub fn siso_gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    zeros: &[Complex<f64>],
    poles: &[Complex<f64>],
) -> Result<f64, LinalgError> {
    check_shapes("siso_gain", a, b, c, d)?;
    if b.ncols() != 1 || c.nrows() != 1 {
        return Err(LinalgError::InvalidInput {
            what: format!(
                "siso_gain: the system must be SISO, got {} outputs and {} inputs",
                c.nrows(),
                b.ncols()
            ),
        });
    }
    if zeros
        .iter()
        .chain(poles)
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(LinalgError::NonFinite);
    }
    let points = gain_points(zeros, poles);
    let mut gains = [Complex::new(0.0, 0.0); 3];
    for (k, &s0) in points.iter().enumerate() {
        let g = eval_siso(a, b, c, d, s0)?;
        if g == Complex::new(0.0, 0.0) {
            continue;
        }
        let mut log = g.ln();
        for p in poles {
            log += (s0 - p).ln();
        }
        for z in zeros {
            log -= (s0 - z).ln();
        }
        gains[k] = log.exp();
    }
    if gains
        .iter()
        .any(|g| !(g.re.is_finite() && g.im.is_finite()))
    {
        return Err(LinalgError::Overflow {
            what: "siso_gain".into(),
        });
    }
    let k = gains.iter().map(|g| g.re).sum::<f64>() / 3.0;
    let spread = gains.iter().map(|g| (g - k).norm()).fold(0.0, f64::max);
    if spread == 0.0 {
        return Ok(k);
    }
    let rel = spread / k.abs();
    if rel.is_nan() || rel > 1e-5 {
        return Err(LinalgError::GainMismatch { spread: rel });
    }
    Ok(k)
}

/// Real coefficients, highest power first, of the monic polynomial
/// `prod(s - r_i)`: `[1, c_1, ..., c_n]`. The roots should be closed under
/// conjugation (as [`transmission_zeros`] and eigenvalues of real matrices
/// are); the imaginary parts of the coefficients, zero for such root sets up
/// to rounding, are dropped.
pub fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut coef = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        coef.push(Complex::new(0.0, 0.0));
        for k in (1..coef.len()).rev() {
            let prev = coef[k - 1];
            coef[k] -= r * prev;
        }
    }
    coef.into_iter().map(|z| z.re).collect()
}

/// Three evaluation points for [`siso_gain`] (see there), best first.
fn gain_points(zeros: &[Complex<f64>], poles: &[Complex<f64>]) -> [Complex<f64>; 3] {
    let pmax = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let zmax = zeros.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let rho = if pmax > 0.0 {
        pmax
    } else if zmax > 0.0 {
        zmax
    } else {
        1.0
    };
    let mut cands: Vec<(f64, Complex<f64>)> = Vec::with_capacity(96);
    for r in [0.25, 0.5, 0.75, 1.0, 1.25, 1.6] {
        for k in 0..16 {
            let s0 = Complex::from_polar(r * rho, (k as f64 + 0.5) * std::f64::consts::PI / 16.0);
            let gap = zeros
                .iter()
                .chain(poles)
                .map(|q| (s0 - q).norm())
                .fold(f64::INFINITY, f64::min);
            cands.push((gap, s0));
        }
    }
    // Stable sort, largest gap first; ties keep the grid order.
    cands.sort_by(|x, y| y.0.partial_cmp(&x.0).unwrap_or(std::cmp::Ordering::Equal));
    [cands[0].1, cands[1].1, cands[2].1]
}

/// `G(s0) = C (s0 I - A)^-1 B + D` for a SISO system (complex LU).
fn eval_siso(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s0: Complex<f64>,
) -> Result<Complex<f64>, LinalgError> {
    let n = a.nrows();
    if n == 0 {
        // (nalgebra's LU solve does not accept 0x0 systems.)
        return Ok(Complex::new(d[(0, 0)], 0.0));
    }
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let diag = if i == j { s0 } else { Complex::new(0.0, 0.0) };
        diag - a[(i, j)]
    });
    let bc = b.map(|x| Complex::new(x, 0.0));
    let x = m.lu().solve(&bc).ok_or_else(|| LinalgError::Singular {
        what: "siso_gain: s0 I - A".into(),
    })?;
    let g = (0..n).map(|i| x[(i, 0)] * c[(0, i)]).sum::<Complex<f64>>() + d[(0, 0)];
    if !(g.re.is_finite() && g.im.is_finite()) {
        return Err(LinalgError::Singular {
            what: "siso_gain: s0 I - A".into(),
        });
    }
    Ok(g)
}

fn check_shapes(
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
/// faer's real QZ (sequential, no eigenvectors). A conjugate pair occupies two
/// consecutive slots.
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
    let mut mem = MemBuffer::new(gevd::gevd_scratch::<f64>(
        n,
        gevd::ComputeEigenvectors::No,
        gevd::ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    gevd::gevd_real(
        fa.as_mut(),
        fb.as_mut(),
        s_re.as_mut(),
        s_im.as_mut(),
        beta.as_mut(),
        None,
        None,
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
mod tests {
    use super::*;
    use crate::linalg::eigen;
    use proptest::prelude::*;

    fn c(re: f64, im: f64) -> Complex<f64> {
        Complex::new(re, im)
    }

    fn reals(v: &[f64]) -> Vec<Complex<f64>> {
        v.iter().map(|&x| c(x, 0.0)).collect()
    }

    /// Controllable canonical form of `num(s) / den(s)` (coefficients highest
    /// power first, `den` monic, `deg num <= deg den`).
    fn ccf(num: &[f64], den: &[f64]) -> System {
        let n = den.len() - 1;
        assert!(num.len() <= n + 1 && den[0] == 1.0);
        let mut b_full = vec![0.0; n + 1 - num.len()];
        b_full.extend_from_slice(num);
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n.saturating_sub(1) {
            a[(i, i + 1)] = 1.0;
        }
        for j in 0..n {
            a[(n - 1, j)] = -den[n - j];
        }
        let mut b = DMatrix::zeros(n, 1);
        b[(n - 1, 0)] = 1.0;
        let d0 = b_full[0];
        let cm = DMatrix::from_fn(1, n, |_, j| b_full[n - j] - den[n - j] * d0);
        (a, b, cm, DMatrix::from_element(1, 1, d0))
    }

    use crate::testutil::Lcg;

    /// Similarity `(T^-1 A T, T^-1 B, C T, D)`: orthogonal `T` if `orth`,
    /// otherwise `I + 0.3 R` (well conditioned, not orthogonal).
    fn transform(sys: &System, seed: u64, orth: bool) -> System {
        let (a, b, cm, d) = sys;
        let n = a.nrows();
        let mut rng = Lcg(seed);
        let t = if orth {
            rng.mat(n, n).qr().q()
        } else {
            DMatrix::identity(n, n) + rng.mat(n, n) * (0.3 / n as f64)
        };
        let ti = t.clone().try_inverse().unwrap();
        (&ti * a * &t, &ti * b, cm * &t, d.clone())
    }

    /// Every expected value matched (greedily, nearest first) by a distinct
    /// computed one within `tol * max(1, |z|)`.
    fn assert_zeros(got: &[Complex<f64>], expected: &[Complex<f64>], tol: f64) {
        assert_eq!(
            got.len(),
            expected.len(),
            "got {got:?}, expected {expected:?}"
        );
        let mut used = vec![false; got.len()];
        for e in expected {
            let (k, dist) = got
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, g)| (k, (g - e).norm()))
                .fold(
                    (usize::MAX, f64::INFINITY),
                    |b, x| if x.1 < b.1 { x } else { b },
                );
            assert!(
                dist <= tol * e.norm().max(1.0),
                "zero {e} not found in {got:?} (dist {dist:e})"
            );
            used[k] = true;
        }
    }

    fn poles(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
        eigen(a).unwrap().values
    }

    #[test]
    fn poly_from_roots_basics() {
        assert_eq!(poly_from_roots(&[]), vec![1.0]);
        assert_eq!(poly_from_roots(&reals(&[1.0, -2.0])), vec![1.0, 1.0, -2.0]);
        // (s^2 + 0.4 s + 9) from its roots -0.2 +- i sqrt(8.96)
        let w = 8.96f64.sqrt();
        let p = poly_from_roots(&[c(-0.2, w), c(-0.2, -w)]);
        assert_eq!(p.len(), 3);
        assert!(
            (p[0] - 1.0).abs() < 1e-15 && (p[1] - 0.4).abs() < 1e-15 && (p[2] - 9.0).abs() < 1e-14
        );
    }

    /// `K (s+2)(s^2+0.4s+9) / ((s+1)(s+3)(s^2+s+25)(s+7))`, in controllable
    /// canonical form and in two other state bases. Tolerance 1e-9 relative
    /// on zeros and gain (companion matrices are not well conditioned).
    #[test]
    fn known_transfer_function() {
        let w = 8.96f64.sqrt();
        let zeros_ref = vec![c(-2.0, 0.0), c(-0.2, w), c(-0.2, -w)];
        let w2 = 24.75f64.sqrt();
        let poles_ref = vec![
            c(-1.0, 0.0),
            c(-3.0, 0.0),
            c(-0.5, w2),
            c(-0.5, -w2),
            c(-7.0, 0.0),
        ];
        let k = 2.5;
        let num: Vec<f64> = poly_from_roots(&zeros_ref).iter().map(|x| k * x).collect();
        let den = poly_from_roots(&poles_ref);
        let sys = ccf(&num, &den);
        for (label, s) in [
            ("ccf", sys.clone()),
            ("orthogonal", transform(&sys, 7, true)),
            ("general", transform(&sys, 11, false)),
        ] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert_zeros(&z, &zeros_ref, 1e-9);
            // Order: by modulus, the Im > 0 member of the pair first, exactly conjugate.
            assert!((z[0] - zeros_ref[0]).norm() < 1e-9, "{label}: {z:?}");
            assert!(z[1].im > 0.0 && z[2] == z[1].conj(), "{label}: {z:?}");
            let p = poles(&s.0);
            assert_zeros(&p, &poles_ref, 1e-9);
            let kk = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &p).unwrap();
            assert!((kk - k).abs() < 1e-9 * k, "{label}: K = {kk}");
        }
    }

    #[test]
    fn relative_degree_three_has_no_finite_zeros() {
        let den = poly_from_roots(&reals(&[-1.0, -2.0, -3.0]));
        let sys = ccf(&[6.0], &den);
        for s in [
            sys.clone(),
            transform(&sys, 3, true),
            transform(&sys, 5, false),
        ] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert!(z.is_empty(), "{z:?}");
            let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
            assert!((k - 6.0).abs() < 1e-10, "K = {k}");
        }
    }

    /// Series connection `G2(s) G1(s)`: `G1 = (A1, B1, C1, D1)` feeds `G2`.
    fn series(g1: &System, g2: &System) -> System {
        let (n1, n2) = (g1.0.nrows(), g2.0.nrows());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&g1.0);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&g2.0);
        a.view_mut((n1, 0), (n2, n1)).copy_from(&(&g2.1 * &g1.2));
        let mut b = DMatrix::zeros(n1 + n2, 1);
        b.view_mut((0, 0), (n1, 1)).copy_from(&g1.1);
        b.view_mut((n1, 0), (n2, 1)).copy_from(&(&g2.1 * &g1.3));
        let mut cm = DMatrix::zeros(1, n1 + n2);
        cm.view_mut((0, 0), (1, n1)).copy_from(&(&g2.3 * &g1.2));
        cm.view_mut((0, n1), (1, n2)).copy_from(&g2.2);
        (a, b, cm, &g2.3 * &g1.3)
    }

    /// Chain of first-order lags `prod 1/(s + p_i)` (lower bidiagonal `A`,
    /// a well-conditioned realization of relative degree `len(p)`).
    fn lag_chain(p: &[f64], gain: f64) -> System {
        let n = p.len();
        let a = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -p[i]
            } else if i == j + 1 {
                1.0
            } else {
                0.0
            }
        });
        let mut b = DMatrix::zeros(n, 1);
        b[(0, 0)] = gain;
        let mut cm = DMatrix::zeros(1, n);
        cm[(0, n - 1)] = 1.0;
        (a, b, cm, DMatrix::zeros(1, 1))
    }

    /// High relative degree (a chain of actuator, sensor and filter lags).
    /// Direct QZ on the `(n+1) x (n+1)` pencil splits the size-`r` infinite
    /// Jordan block into spurious finite values of modulus
    /// `~ eps^(-1/(r-1))` that no beta-threshold rejects (measured with
    /// faer: r = 5 in a rotated basis gives 4 values at |z| ~ 1.1e4 with
    /// beta ~ 9e-5; r = 10 gives 9 at |z| ~ 50 with beta ~ 2e-2). The
    /// deflation must find none, and exactly the genuine zeros when present.
    #[test]
    fn high_relative_degree_is_robust() {
        let pl: Vec<f64> = (1..=10).map(|i| i as f64 * 0.7).collect();
        // Structurally exact basis, r = 10, and rotated basis, r = 5.
        let chain10 = lag_chain(&pl, 3.0);
        let chain5 = lag_chain(&pl[..5], 3.0);
        for s in [chain10.clone(), transform(&chain5, 17, true)] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert!(z.is_empty(), "{z:?}");
            let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
            assert!((k - 3.0).abs() < 1e-10, "K = {k}");
        }
        // Two genuine zeros behind a 6-lag chain (r = 6), structurally exact
        // and rotated. Rotated, rounding leaves 3 more far out (see below).
        let zref = [c(-0.5, 2.0), c(-0.5, -2.0)];
        let lead = ccf(
            &poly_from_roots(&zref),
            &poly_from_roots(&reals(&[-8.0, -9.5])),
        );
        let sys = series(&lead, &lag_chain(&pl[..6], 3.0));
        for (rot, s) in [(false, sys.clone()), (true, transform(&sys, 19, true))] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert_zeros(&z[..2], &zref, 1e-10);
            assert!(
                z[2..].iter().all(|z| z.norm() > 100.0 * 9.5),
                "rotated {rot}: {z:?}"
            );
            assert!(rot || z.len() == 2, "{z:?}");
            // K belongs to the zpk form with all returned zeros: the far
            // ones contribute prod(-z) at in-band frequencies.
            let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
            let far: Complex<f64> = z[2..].iter().map(|z| -z).product();
            assert!(
                (k * far.re - 3.0).abs() < 1e-6 && far.im.abs() < 1e-6 * far.norm(),
                "K = {k}"
            );
            let z = transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, 1e-8).unwrap();
            assert_zeros(&z, &zref, 1e-10);
        }
    }

    /// r = 10 in a rotated basis: the rounded system itself has finite zeros
    /// far out (|z| ~ 450 here, ~65 x the fastest pole); the default keeps
    /// them (they are zeros of the matrices as stored, and the zpk form with
    /// them still reproduces G in band), a relative tolerance removes them.
    #[test]
    fn high_relative_degree_rotated_needs_tolerance() {
        let pl: Vec<f64> = (1..=10).map(|i| i as f64 * 0.7).collect();
        let s = transform(&lag_chain(&pl, 3.0), 17, true);
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert!(z.iter().all(|z| z.norm() > 20.0 * 7.0), "{z:?}");
        let p = poles(&s.0);
        let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &p).unwrap();
        for s0 in [c(0.0, 1.0), c(-2.0, 5.0)] {
            let g = eval_siso(&s.0, &s.1, &s.2, &s.3, s0).unwrap();
            let mut zpk = c(k, 0.0);
            z.iter().for_each(|zi| zpk *= s0 - zi);
            p.iter().for_each(|pi| zpk /= s0 - pi);
            assert!((g - zpk).norm() < 1e-6 * g.norm(), "{g} vs {zpk}");
        }
        let z = transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, 1e-8).unwrap();
        assert!(z.is_empty(), "{z:?}");
        assert!(matches!(
            transmission_zeros_with_tol(&s.0, &s.1, &s.2, &s.3, f64::NAN),
            Err(LinalgError::InvalidInput { .. })
        ));
    }

    #[test]
    fn zero_at_origin() {
        // 3 s / ((s+1)(s+2)): washout-like.
        let sys = ccf(&[3.0, 0.0], &poly_from_roots(&reals(&[-1.0, -2.0])));
        for s in [sys.clone(), transform(&sys, 23, false)] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert_eq!(z.len(), 1);
            assert!(z[0].norm() < 1e-13, "{z:?}");
            let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
            assert!((k - 3.0).abs() < 1e-12, "K = {k}");
        }
    }

    #[test]
    fn non_minimum_phase_zero() {
        // (-2 s + 6) / ((s+1)(s+2)(s+4)) = -2 (s - 3) / (...)
        let sys = ccf(&[-2.0, 6.0], &poly_from_roots(&reals(&[-1.0, -2.0, -4.0])));
        for s in [sys.clone(), transform(&sys, 29, true)] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert_zeros(&z, &[c(3.0, 0.0)], 1e-12);
            let k = siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap();
            assert!((k + 2.0).abs() < 1e-12, "K = {k}");
        }
    }

    #[test]
    fn biproper_and_integrators() {
        // (2 s + 3) / (s + 1): D = 2, zero -1.5.
        let s = ccf(&[2.0, 3.0], &[1.0, 1.0]);
        let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
        assert_zeros(&z, &[c(-1.5, 0.0)], 1e-14);
        assert!((siso_gain(&s.0, &s.1, &s.2, &s.3, &z, &poles(&s.0)).unwrap() - 2.0).abs() < 1e-14);
        // Elevator to pitch attitude, theta' = q, q' = M_q q + M_de de, with
        // y = theta: 1.5 / (s (s + 0.8)); singular A, no finite zeros.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -0.8]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.5]);
        let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let d = DMatrix::zeros(1, 1);
        let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
        assert!(z.is_empty(), "{z:?}");
        let p = reals(&[0.0, -0.8]);
        assert!((siso_gain(&a, &b, &cm, &d, &z, &p).unwrap() - 1.5).abs() < 1e-13);
        // Same with y = q: 1.5 s / (s (s + 0.8)), invariant zero at the origin.
        let cm = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
        assert_zeros(&z, &[c(0.0, 0.0)], 1e-14);
        // Double integrator 1 / s^2: all poles and zeros at 0.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
        assert!(z.is_empty());
        let k = siso_gain(&a, &b, &cm, &d, &z, &reals(&[0.0, 0.0])).unwrap();
        assert!((k - 1.0).abs() < 1e-14);
    }

    #[test]
    fn decoupling_zero_is_an_invariant_zero() {
        // The mode at -2 is uncontrollable: G = 1/(s+1), invariant zero -2.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        let cm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let d = DMatrix::zeros(1, 1);
        let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
        assert_zeros(&z, &[c(-2.0, 0.0)], 1e-13);
        let k = siso_gain(&a, &b, &cm, &d, &z, &reals(&[-1.0, -2.0])).unwrap();
        assert!((k - 1.0).abs() < 1e-13);
    }

    #[test]
    fn mimo_diagonal() {
        // diag((s+2)/((s+1)(s+3)), 4(s-1)/(s+5)): zeros {-2, 1}.
        let g1 = ccf(&[1.0, 2.0], &poly_from_roots(&reals(&[-1.0, -3.0])));
        let g2 = ccf(&[4.0, -4.0], &[1.0, 5.0]);
        let mut a = DMatrix::zeros(3, 3);
        a.view_mut((0, 0), (2, 2)).copy_from(&g1.0);
        a.view_mut((2, 2), (1, 1)).copy_from(&g2.0);
        let mut b = DMatrix::zeros(3, 2);
        b.view_mut((0, 0), (2, 1)).copy_from(&g1.1);
        b.view_mut((2, 1), (1, 1)).copy_from(&g2.1);
        let mut cm = DMatrix::zeros(2, 3);
        cm.view_mut((0, 0), (1, 2)).copy_from(&g1.2);
        cm.view_mut((1, 2), (1, 1)).copy_from(&g2.2);
        let mut d = DMatrix::zeros(2, 2);
        d[(1, 1)] = g2.3[(0, 0)];
        let sys = (a, b, cm, d);
        for s in [sys.clone(), transform(&sys, 31, false)] {
            let z = transmission_zeros(&s.0, &s.1, &s.2, &s.3).unwrap();
            assert_zeros(&z, &reals(&[1.0, -2.0]), 1e-12);
            assert!(z[0].re > 0.0, "sorted by modulus: {z:?}");
        }
    }

    /// Smallest singular value of the system pencil at `s`, relative to its
    /// norm: ~eps at an invariant zero.
    fn pencil_rank_gap(sys: &System, s: Complex<f64>) -> f64 {
        let (a, b, cm, d) = sys;
        let (n, m) = (a.nrows(), b.ncols());
        let mut p = DMatrix::<Complex<f64>>::zeros(n + m, n + m);
        for i in 0..n + m {
            for j in 0..n + m {
                let v = match (i < n, j < n) {
                    (true, true) => a[(i, j)],
                    (true, false) => b[(i, j - n)],
                    (false, true) => cm[(i - n, j)],
                    (false, false) => d[(i - n, j - n)],
                };
                p[(i, j)] = c(v, 0.0) - if i == j && i < n { s } else { c(0.0, 0.0) };
            }
        }
        let sv = p.singular_values();
        sv.min() / sv.max()
    }

    #[test]
    fn mimo_coupled_zeros_drop_pencil_rank() {
        // Random 2x2 system with 6 states, D = 0 (4 finite zeros), and one with
        // a rank-1 D (infinite zero of order 1 in one direction only).
        let mut rng = Lcg(41);
        for rank1_d in [false, true] {
            let a = rng.mat(6, 6) - DMatrix::identity(6, 6) * 2.0;
            let b = rng.mat(6, 2);
            let cm = rng.mat(2, 6);
            let d = if rank1_d {
                DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 2.0, 1.0])
            } else {
                DMatrix::zeros(2, 2)
            };
            let sys = (a, b, cm, d);
            let z = transmission_zeros(&sys.0, &sys.1, &sys.2, &sys.3).unwrap();
            // n - (sum of infinite zero orders): 6 - 2 (D = 0) or 6 - 1.
            assert_eq!(z.len(), if rank1_d { 5 } else { 4 }, "{z:?}");
            for zi in &z {
                let gap = pencil_rank_gap(&sys, *zi);
                assert!(gap < 1e-12, "zero {zi}: gap {gap:e}");
            }
        }
    }

    #[test]
    fn errors_are_typed() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let b = DMatrix::from_row_slice(2, 1, &[1.0, 1.0]);
        let cm0 = DMatrix::zeros(1, 2);
        let d = DMatrix::zeros(1, 1);
        // G = 0: every s is an invariant zero.
        assert_eq!(
            transmission_zeros(&a, &b, &cm0, &d),
            Err(LinalgError::Degenerate)
        );
        // G = 1/(s+1) - 1/(s+1) = 0 with nonzero C.
        let cm = DMatrix::from_row_slice(1, 2, &[1.0, -1.0]);
        let a1 = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -1.0]);
        assert_eq!(
            transmission_zeros(&a1, &b, &cm, &d),
            Err(LinalgError::Degenerate)
        );
        // Static zero gain.
        let e = DMatrix::zeros(0, 0);
        assert_eq!(
            transmission_zeros(&e, &DMatrix::zeros(0, 1), &DMatrix::zeros(1, 0), &d),
            Err(LinalgError::Degenerate)
        );
        // Static nonzero gain: no zeros, K = D.
        let (b0, c0) = (DMatrix::zeros(0, 1), DMatrix::zeros(1, 0));
        let d1 = DMatrix::from_element(1, 1, 2.0);
        assert_eq!(transmission_zeros(&e, &b0, &c0, &d1), Ok(vec![]));
        assert_eq!(siso_gain(&e, &b0, &c0, &d1, &[], &[]), Ok(2.0));
        let bad = [
            transmission_zeros(&a, &DMatrix::zeros(3, 1), &cm, &d),
            transmission_zeros(
                &a,
                &DMatrix::zeros(2, 2),
                &DMatrix::zeros(1, 2),
                &DMatrix::zeros(1, 2),
            ),
            transmission_zeros(
                &a,
                &DMatrix::zeros(2, 0),
                &DMatrix::zeros(0, 2),
                &DMatrix::zeros(0, 0),
            ),
        ];
        for r in bad {
            assert!(matches!(r, Err(LinalgError::InvalidInput { .. })), "{r:?}");
        }
        let mut an = a.clone();
        an[(0, 1)] = f64::INFINITY;
        assert_eq!(
            transmission_zeros(&an, &b, &cm, &d),
            Err(LinalgError::NonFinite)
        );
        // Wrong poles for the gain.
        let cm = DMatrix::from_row_slice(1, 2, &[1.0, 2.0]);
        let z = transmission_zeros(&a, &b, &cm, &d).unwrap();
        assert!(matches!(
            siso_gain(&a, &b, &cm, &d, &z, &reals(&[-1.0, -3.0])),
            Err(LinalgError::GainMismatch { .. })
        ));
        assert!(matches!(
            siso_gain(
                &a,
                &DMatrix::zeros(2, 2),
                &DMatrix::zeros(2, 2),
                &DMatrix::zeros(2, 2),
                &z,
                &[]
            ),
            Err(LinalgError::InvalidInput { .. })
        ));
    }

    /// Random SISO system of order n with relative degree `r` (r = 0: random
    /// D; r >= 1: D = 0 and C orthogonal to B, AB, ..., A^(r-2) B).
    fn random_siso(entries: &[f64], n: usize, r: usize, dval: f64) -> System {
        let a = DMatrix::from_row_slice(n, n, &entries[..n * n]);
        let b = DMatrix::from_row_slice(n, 1, &entries[n * n..n * n + n]);
        let mut cm = DMatrix::from_row_slice(1, n, &entries[n * n + n..n * n + 2 * n]);
        // Orthonormal basis of span{B, AB, ..., A^(r-2) B}; C projected off it.
        let mut basis: Vec<DMatrix<f64>> = vec![];
        let mut kv = b.clone();
        for _ in 1..r {
            let mut q = kv.clone();
            for _ in 0..2 {
                for e in &basis {
                    q -= e * (e.transpose() * &q)[(0, 0)];
                }
            }
            q /= q.norm();
            basis.push(q);
            kv = &a * kv;
        }
        for _ in 0..2 {
            for e in &basis {
                cm -= e.transpose() * (&cm * e)[(0, 0)];
            }
        }
        let d = if r == 0 { dval } else { 0.0 };
        (a, b, cm, DMatrix::from_element(1, 1, d))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// `C (sI - A)^-1 B + D = K prod(s - z) / prod(s - p)` at test points
        /// other than those `siso_gain` uses, to 1e-8 relative. Draws are
        /// skipped (prop_assume) when ill conditioned: A with an eigenvector
        /// matrix of condition > 1e6, or a test point closer than 5% of the
        /// spectral scale to a pole or zero.
        #[test]
        fn zpk_form_reproduces_transfer_function(
            entries in proptest::collection::vec(-1.0f64..1.0, 8 * 8 + 16),
            n in 1usize..=8,
            r in 0usize..=3,
            dval in 0.2f64..2.0,
        ) {
            let r = r.min(n);
            let sys = random_siso(&entries, n, r, dval);
            let (a, b, cm, d) = &sys;
            let ev = eigen(a);
            prop_assume!(ev.is_ok());
            let ev = ev.unwrap();
            let cond = ev.right.norm() * ev.left.norm();
            prop_assume!(cond < 1e6);
            let p = ev.values.clone();
            let z = transmission_zeros(a, b, cm, d);
            prop_assume!(!matches!(z, Err(LinalgError::Degenerate)));
            let z = z.unwrap();
            // Number of zeros = n - relative degree (generically).
            // Number of zeros = n - relative degree. C is orthogonalized in
            // floating point, so C A^k B ~ eps instead of 0 and a zero near
            // ||A|| / eps may be reported: count |z| > 1e10 scale as infinite.
            let scale = p.iter().map(|q| q.norm()).fold(1.0, f64::max);
            let nfinite = z.iter().filter(|q| q.norm() < 1e10 * scale).count();
            prop_assert_eq!(nfinite + r, n, "zeros {:?} for n = {}, r = {}", z, n, r);
            let k = siso_gain(a, b, cm, d, &z, &p).unwrap();
            for s in [c(0.3, 0.9), c(-0.7, 0.4), c(0.05, -0.6), c(1.7, 0.0)] {
                let s = s * scale;
                let gap = p.iter().chain(&z).map(|q| (s - q).norm()).fold(f64::INFINITY, f64::min);
                if gap < 0.05 * scale {
                    continue;
                }
                let g = eval_siso(a, b, cm, d, s).unwrap();
                let mut zpk = c(k, 0.0);
                for zi in &z { zpk *= s - zi; }
                for pi in &p { zpk /= s - pi; }
                let err = (g - zpk).norm() / g.norm();
                prop_assert!(err < 1e-8, "s = {s}: G = {g}, zpk = {zpk}, rel err {err:e}; z = {z:?}, p = {p:?}");
            }
        }
    }
}
