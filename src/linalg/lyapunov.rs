//! The continuous Lyapunov equation `A X + X A^T + W = 0` by the
//! Bartels-Stewart method (Bartels and Stewart, CACM 1972): the real Schur
//! form `A = U T U^T` (nalgebra's Francis QR) turns it into `T Y + Y T^T =
//! -U^T W U`, solved block by block (1x1 and 2x2 diagonal blocks of the
//! quasi-triangular `T`) from the last block column and row up, and `X = U
//! Y U^T`. `O(n^3)`; unique when no two eigenvalues of `A` sum to zero (in
//! particular for a stable `A`).

use nalgebra::{DMatrix, Matrix4, Vector4};

/// Why the equation has no (unique) solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LyapunovError {
    #[error("the Lyapunov equation is singular: eigenvalues of A sum to (nearly) zero")]
    Singular,
    #[error("the real Schur form did not converge")]
    NoSchur,
    #[error("A is {0} x {1}: expected a square matrix the size of W")]
    Shape(usize, usize),
}

/// The diagonal blocks of a quasi-upper-triangular `T`: `(start, size)`.
fn blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::new();
    let mut i = 0;
    while i < n {
        let two = i + 1 < n
            && t[(i + 1, i)].abs()
                > 1e-14 * (t[(i, i)].abs() + t[(i + 1, i + 1)].abs()).max(1e-300);
        let s = if two { 2 } else { 1 };
        out.push((i, s));
        i += s;
    }
    out
}

/// Solve `A X + X A^T + W = 0` (`W` symmetric); `X` is symmetrized.
pub fn lyapunov(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>, LyapunovError> {
    let n = a.nrows();
    if a.ncols() != n || w.shape() != (n, n) {
        return Err(LyapunovError::Shape(a.nrows(), a.ncols()));
    }
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let schur =
        nalgebra::linalg::Schur::try_new(a.clone(), 1e-15, 10_000).ok_or(LyapunovError::NoSchur)?;
    let (u, t) = schur.unpack();
    let f = u.transpose() * w * &u;
    let bl = blocks(&t);
    let scale = t.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let mut y = DMatrix::<f64>::zeros(n, n);
    for (bj, &(j0, nj)) in bl.iter().enumerate().rev() {
        for (bi, &(i0, ni)) in bl.iter().enumerate().rev() {
            // R = -F_ij - sum_{l > i} T_il Y_lj - sum_{k > j} Y_ik T_jk^T
            let mut r = [[0.0f64; 2]; 2];
            for (p, row) in r.iter_mut().enumerate().take(ni) {
                for (q, x) in row.iter_mut().enumerate().take(nj) {
                    let (ii, jj) = (i0 + p, j0 + q);
                    let mut s = -f[(ii, jj)];
                    for &(l0, nl) in &bl[bi + 1..] {
                        for l in l0..l0 + nl {
                            s -= t[(ii, l)] * y[(l, jj)];
                        }
                    }
                    for &(k0, nk) in &bl[bj + 1..] {
                        for k in k0..k0 + nk {
                            s -= y[(ii, k)] * t[(jj, k)];
                        }
                    }
                    *x = s;
                }
            }
            // T_ii Y + Y T_jj^T = R: (I (x) T_ii + T_jj (x) I) vec(Y) = vec(R)
            let m = ni * nj;
            let mut k4 = Matrix4::<f64>::identity();
            let mut rhs = Vector4::<f64>::zeros();
            let idx = |p: usize, q: usize| q * ni + p;
            for q in 0..nj {
                for p in 0..ni {
                    let row = idx(p, q);
                    k4[(row, row)] = 0.0;
                    for pp in 0..ni {
                        k4[(row, idx(pp, q))] += t[(i0 + p, i0 + pp)];
                    }
                    for qq in 0..nj {
                        k4[(row, idx(p, qq))] += t[(j0 + q, j0 + qq)];
                    }
                    rhs[row] = r[p][q];
                }
            }
            let sol = if m == 4 {
                k4.lu().solve(&rhs)
            } else {
                let km = k4.view((0, 0), (m, m)).into_owned();
                let rm = rhs.rows(0, m).into_owned();
                km.lu().solve(&rm).map(|v| {
                    let mut out = Vector4::zeros();
                    out.rows_mut(0, m).copy_from(&v);
                    out
                })
            };
            let sol = sol.ok_or(LyapunovError::Singular)?;
            // a near-singular small system: eigenvalues summing to ~0
            // relative to the whole spectrum's size
            let km = k4.view((0, 0), (m, m)).into_owned();
            let smallest = km.clone().svd(false, false).singular_values.min();
            if smallest <= 1e-13 * scale {
                return Err(LyapunovError::Singular);
            }
            for q in 0..nj {
                for p in 0..ni {
                    y[(i0 + p, j0 + q)] = sol[idx(p, q)];
                }
            }
        }
    }
    let x = &u * y * u.transpose();
    Ok((&x + x.transpose()) * 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the Kronecker form `(I (x) A + A (x) I) vec(X) = -vec(W)`
    /// on a stable matrix with a complex pair, a repeated real eigenvalue
    /// (a Jordan block: no eigenvector basis, as a second-order gust
    /// filter has) and a real one: residual and solution to 1e-12.
    #[test]
    fn matches_the_kronecker_solution() {
        let a = DMatrix::from_row_slice(
            5,
            5,
            &[
                -0.5, 3.0, 0.1, 0.0, 0.2, //
                -3.0, -0.5, 0.0, 0.3, 0.0, //
                0.0, 0.0, -2.0, 1.0, 0.0, //
                0.0, 0.0, 0.0, -2.0, 0.4, //
                0.1, 0.0, 0.0, 0.0, -0.1,
            ],
        );
        let b = DMatrix::from_row_slice(5, 2, &[1.0, 0.0, 0.5, 1.0, 0.0, 2.0, 1.0, 1.0, 0.3, 0.0]);
        let w = &b * b.transpose();
        let x = lyapunov(&a, &w).unwrap();
        let res = &a * &x + &x * a.transpose() + &w;
        assert!(res.norm() < 1e-12 * w.norm(), "{}", res.norm());
        let n = 5;
        let i = DMatrix::<f64>::identity(n, n);
        let k = i.kronecker(&a) + a.kronecker(&i);
        let v = k
            .lu()
            .solve(&(-DMatrix::from_column_slice(n * n, 1, w.as_slice())))
            .unwrap();
        let xk = DMatrix::from_column_slice(n, n, v.as_slice());
        assert!((&x - &xk).norm() < 1e-12 * xk.norm());
        // a marginal A (eigenvalues 0 and 0 sum to 0) is an error
        let z = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0]);
        assert_eq!(
            lyapunov(&z, &DMatrix::identity(2, 2)),
            Err(LyapunovError::Singular)
        );
    }
}
