//! Tests of the eigenpair lifting against the classical first-order formula,
//! finite differences of f64 decompositions, and between dual types.

use super::*;
use crate::linalg::eigen::eigen;
use nalgebra::{Const, Dyn, U1};
use num_dual::{Dual2_64, Dual3_64, Dual64, DualDVec64, DualSVec64, HyperDual64};

use crate::testutil::Lcg;

/// `A(p) = sum_m p^m coef[m]`.
struct Family {
    coef: Vec<DMatrix<f64>>,
}

impl Family {
    fn random(n: usize, seed: u64, degree: usize) -> Self {
        let mut rng = Lcg(seed);
        Self {
            coef: (0..=degree).map(|_| rng.mat(n, n)).collect(),
        }
    }
    fn n(&self) -> usize {
        self.coef[0].nrows()
    }
    fn eval<T: Scalar>(&self, p: T) -> DMatrix<T> {
        let n = self.n();
        DMatrix::from_fn(n, n, |i, j| {
            let mut acc = T::cst(0.0);
            for c in self.coef.iter().rev() {
                acc = acc * p.clone() + T::cst(c[(i, j)]);
            }
            acc
        })
    }
    fn deriv(&self, p: f64) -> DMatrix<f64> {
        let n = self.n();
        DMatrix::from_fn(n, n, |i, j| {
            let mut acc = 0.0;
            for (m, c) in self.coef.iter().enumerate().skip(1).rev() {
                acc = acc * p + m as f64 * c[(i, j)];
            }
            acc
        })
    }
}

const P0: f64 = 0.3;
const CASES: [(usize, u64); 4] = [(6, 1), (6, 7), (10, 3), (10, 11)];

pub(super) fn nearest(values: &[Complex<f64>], z: Complex<f64>) -> usize {
    let mut best = (0, f64::INFINITY);
    for (j, v) in values.iter().enumerate() {
        if (v - z).norm() < best.1 {
            best = (j, (v - z).norm());
        }
    }
    best.0
}

/// Classical first-order formula `dlambda = w dA v / (w v)` (no conjugation).
fn eigenvalue_derivative_formula(eig: &Eigen, i: usize, da: &DMatrix<f64>) -> Complex<f64> {
    let dac = da.map(|x| Complex::new(x, 0.0));
    let v = eig.right.column(i);
    let w = eig.left.row(i);
    let num = (w * dac * v)[(0, 0)];
    let den = (w * v)[(0, 0)];
    num / den
}

/// f64 eigenpair of `A(p)` nearest to `lambda`, normalized like the lift:
/// `v[k] = 1`, `w v = 1`.
fn f64_pair(
    fam: &Family,
    p: f64,
    lambda: Complex<f64>,
    k: usize,
) -> (Complex<f64>, DVector<Complex<f64>>, DVector<Complex<f64>>) {
    let e = eigen(&fam.eval(p)).expect("f64 eigen");
    let j = nearest(&e.values, lambda);
    let uk = e.right[(k, j)];
    let v = e.right.column(j).map(|z| z / uk);
    let w = e.left.row(j).transpose().map(|z| z * uk);
    (e.values[j], v, w)
}

pub(super) fn dual_c(z: &Complex<Dual64>) -> (Complex<f64>, Complex<f64>) {
    (
        Complex::new(z.re.re, z.im.re),
        Complex::new(z.re.eps, z.im.eps),
    )
}

fn dual_vec_c(v: &DVector<Complex<Dual64>>) -> DVector<Complex<f64>> {
    v.map(|z| dual_c(&z).1)
}

fn lift_dual(fam: &Family, p: f64) -> (Eigen, Vec<LiftedPair<Dual64>>) {
    let e = eigen(&fam.eval(p)).expect("f64 eigen");
    let a = fam.eval(Dual64::new(p, 1.0));
    let l = lift_all(&a, &e).expect("lift");
    (e, l)
}

#[test]
fn linalg_lift_first_derivative_matches_formula_and_fd() {
    let mut worst_formula = 0.0_f64;
    let mut worst_fd = 0.0_f64;
    for (n, seed) in CASES {
        let fam = Family::random(n, seed, 2);
        let (e, lifted) = lift_dual(&fam, P0);
        let da = fam.deriv(P0);
        for (i, pair) in lifted.iter().enumerate() {
            let (val, dval) = dual_c(&pair.value);
            assert!((val - e.values[i]).norm() < 1e-12 * (1.0 + val.norm()));
            let f = eigenvalue_derivative_formula(&e, i, &da);
            let err = (dval - f).norm() / (1.0 + f.norm());
            worst_formula = worst_formula.max(err);
            assert!(err < 1e-12, "n={n} seed={seed} i={i}: formula err {err:e}");
            // Step study of central differences; the best step must agree.
            let mut best = f64::INFINITY;
            for h in [1e-3, 1e-4, 1e-5, 1e-6] {
                let (lp, _, _) = f64_pair(&fam, P0 + h, val, pair.norm_index);
                let (lm, _, _) = f64_pair(&fam, P0 - h, val, pair.norm_index);
                let fd = (lp - lm) / (2.0 * h);
                best = best.min((fd - dval).norm() / (1.0 + dval.norm()));
            }
            worst_fd = worst_fd.max(best);
            assert!(best < 1e-7, "n={n} seed={seed} i={i}: fd err {best:e}");
        }
    }
    println!("first derivative: max rel err vs formula {worst_formula:.2e}, vs FD {worst_fd:.2e}");
}

#[test]
fn linalg_lift_damped_oscillator_analytic() {
    // lambda = -zeta w + i w sqrt(1 - zeta^2); d/dw = -zeta + i sqrt(1 - zeta^2).
    let (w0, z) = (3.0, 0.1);
    let w = Dual64::new(w0, 1.0);
    let a = DMatrix::from_row_slice(
        2,
        2,
        &[Dual64::from(0.0), Dual64::from(1.0), -w * w, w * (-2.0 * z)],
    );
    let e = eigen(&a.map(|x| x.re)).expect("eigen");
    let l = lift_all(&a, &e).expect("lift");
    let (_, d) = dual_c(&l[0].value);
    let exact = Complex::new(-z, (1.0 - z * z).sqrt());
    assert!((d - exact).norm() < 1e-14, "{d} vs {exact}");
    assert_eq!(l[1].value, l[0].value.conj());
}

#[test]
fn linalg_lift_eigenvector_derivatives_match_fd() {
    let mut worst_right = 0.0_f64;
    let mut worst_left = 0.0_f64;
    for (n, seed) in CASES {
        let fam = Family::random(n, seed, 2);
        let (_, lifted) = lift_dual(&fam, P0);
        for (i, pair) in lifted.iter().enumerate() {
            let k = pair.norm_index;
            assert_eq!(pair.right[k].re.re, 1.0);
            assert_eq!(pair.right[k].re.eps, 0.0);
            assert_eq!(pair.right[k].im.eps, 0.0);
            let (val, _) = dual_c(&pair.value);
            let dv = dual_vec_c(&pair.right);
            let dw = dual_vec_c(&pair.left);
            let (mut best_v, mut best_w) = (f64::INFINITY, f64::INFINITY);
            for h in [1e-3, 1e-4, 1e-5, 1e-6] {
                let (_, vp, wp) = f64_pair(&fam, P0 + h, val, k);
                let (_, vm, wm) = f64_pair(&fam, P0 - h, val, k);
                let fdv = (vp - vm) / Complex::new(2.0 * h, 0.0);
                let fdw = (wp - wm) / Complex::new(2.0 * h, 0.0);
                best_v = best_v.min((&fdv - &dv).norm() / (1.0 + dv.norm()));
                best_w = best_w.min((&fdw - &dw).norm() / (1.0 + dw.norm()));
            }
            worst_right = worst_right.max(best_v);
            worst_left = worst_left.max(best_w);
            assert!(
                best_v < 1e-7,
                "n={n} seed={seed} i={i}: dv fd err {best_v:e}"
            );
            assert!(
                best_w < 1e-7,
                "n={n} seed={seed} i={i}: dw fd err {best_w:e}"
            );
        }
    }
    println!("eigenvector derivative vs FD: right {worst_right:.2e}, left {worst_left:.2e}");
}

/// Eigenvalues of `A(p)` with their exact derivative of order `order` (1: Dual64, 2: HyperDual64).
fn values_and_derivative(fam: &Family, p: f64, order: usize) -> Vec<(Complex<f64>, Complex<f64>)> {
    let e = eigen(&fam.eval(p)).expect("eigen");
    if order == 1 {
        let l = lift_all(&fam.eval(Dual64::new(p, 1.0)), &e).expect("lift");
        l.iter().map(|q| dual_c(&q.value)).collect()
    } else {
        let l = lift_all(&fam.eval(HyperDual64::new(p, 1.0, 1.0, 0.0)), &e).expect("lift");
        l.iter()
            .map(|q| {
                let (re, im) = (&q.value.re, &q.value.im);
                (
                    Complex::new(re.re, im.re),
                    Complex::new(re.eps1eps2, im.eps1eps2),
                )
            })
            .collect()
    }
}

/// Richardson-extrapolated central difference (error O(h^4)) of the exact
/// derivative of order `order` of the eigenvalue nearest `val`.
fn richardson(fam: &Family, val: Complex<f64>, order: usize, h: f64) -> Complex<f64> {
    let at = |p: f64| {
        let l = values_and_derivative(fam, p, order);
        let vals: Vec<Complex<f64>> = l.iter().map(|x| x.0).collect();
        l[nearest(&vals, val)].1
    };
    let central = |h: f64| (at(P0 + h) - at(P0 - h)) / (2.0 * h);
    (central(h / 2.0) * 4.0 - central(h)) / 3.0
}

#[test]
fn linalg_lift_second_and_third_derivatives() {
    let mut worst_fd2 = 0.0_f64;
    let mut worst_dual2 = 0.0_f64;
    let mut worst_fd3 = 0.0_f64;
    for (n, seed) in CASES {
        // Cubic family so that the third derivative is not trivially small.
        let fam = Family::random(n, seed, 3);
        let e = eigen(&fam.eval(P0)).expect("eigen");
        let hd = lift_all(&fam.eval(HyperDual64::new(P0, 1.0, 1.0, 0.0)), &e).expect("lift");
        let d2 = lift_all(&fam.eval(Dual2_64::new(P0, 1.0, 0.0)), &e).expect("lift");
        let d3 = lift_all(&fam.eval(Dual3_64::new(P0, 1.0, 0.0, 0.0)), &e).expect("lift");
        for i in 0..n {
            let val = e.values[i];
            let sec = Complex::new(hd[i].value.re.eps1eps2, hd[i].value.im.eps1eps2);
            // Both first-derivative slots of the hyper-dual agree with each other.
            assert_eq!(hd[i].value.re.eps1, hd[i].value.re.eps2);
            let fd = richardson(&fam, val, 1, 2.5e-4);
            let err = (fd - sec).norm() / (1.0 + sec.norm());
            worst_fd2 = worst_fd2.max(err);
            assert!(err < 1e-6, "n={n} seed={seed} i={i}: d2 fd err {err:e}");
            let sec2 = Complex::new(d2[i].value.re.v2, d2[i].value.im.v2);
            let err2 = (sec2 - sec).norm() / (1.0 + sec.norm());
            worst_dual2 = worst_dual2.max(err2);
            assert!(err2 < 1e-11, "Dual2 vs HyperDual {err2:e}");
            let third = Complex::new(d3[i].value.re.v3, d3[i].value.im.v3);
            let sec3 = Complex::new(d3[i].value.re.v2, d3[i].value.im.v2);
            assert!((sec3 - sec).norm() < 1e-11 * (1.0 + sec.norm()));
            let fd3 = richardson(&fam, val, 2, 2.5e-4);
            let err3 = (fd3 - third).norm() / (1.0 + third.norm());
            worst_fd3 = worst_fd3.max(err3);
            assert!(err3 < 1e-6, "n={n} seed={seed} i={i}: d3 fd err {err3:e}");
        }
    }
    println!(
        "second derivative vs FD of exact first: {worst_fd2:.2e}; Dual2 vs HyperDual: \
         {worst_dual2:.2e}; third (Dual3) vs FD of exact second: {worst_fd3:.2e}"
    );
}

/// `A(p1, p2, p3) = A0 + p1 A1 + p2 A2 + p3 A3 + p1 p3 A4 + p2^2 A5`.
fn three_param<T: Scalar>(m: &[DMatrix<f64>], p: [T; 3]) -> DMatrix<T> {
    let n = m[0].nrows();
    let [p1, p2, p3] = p;
    DMatrix::from_fn(n, n, |i, j| {
        T::cst(m[0][(i, j)])
            + p1.clone() * m[1][(i, j)]
            + p2.clone() * m[2][(i, j)]
            + p3.clone() * m[3][(i, j)]
            + p1.clone() * p3.clone() * m[4][(i, j)]
            + p2.clone() * p2.clone() * m[5][(i, j)]
    })
}

#[test]
fn linalg_lift_gradients_match_separate_dual_runs() {
    let q = [0.2, -0.4, 0.7];
    let mut worst = 0.0_f64;
    for (n, seed) in CASES {
        let mut rng = Lcg(seed + 100);
        let m: Vec<DMatrix<f64>> = (0..6).map(|_| rng.mat(n, n)).collect();
        let e = eigen(&three_param(&m, q)).expect("eigen");
        let sv: [DualSVec64<3>; 3] =
            std::array::from_fn(|j| DualSVec64::<3>::from_re(q[j]).derivative(j));
        let dv: [DualDVec64; 3] =
            std::array::from_fn(|j| DualDVec64::from_re(q[j]).derivative(3, j));
        let ls = lift_all(&three_param(&m, sv), &e).expect("lift");
        let ld = lift_all(&three_param(&m, dv), &e).expect("lift");
        let singles: Vec<Vec<LiftedPair<Dual64>>> = (0..3)
            .map(|j| {
                let p: [Dual64; 3] = std::array::from_fn(|l| Dual64::new(q[l], f64::from(l == j)));
                lift_all(&three_param(&m, p), &e).expect("lift")
            })
            .collect();
        for i in 0..n {
            let gs = |z: &DualSVec64<3>| z.eps.unwrap_generic(Const::<3>, U1);
            let gd = |z: &DualDVec64| z.eps.clone().unwrap_generic(Dyn(3), U1);
            let (sre, sim) = (gs(&ls[i].value.re), gs(&ls[i].value.im));
            let (dre, dim) = (gd(&ld[i].value.re), gd(&ld[i].value.im));
            for j in 0..3 {
                let (_, d1) = dual_c(&singles[j][i].value);
                let scale = 1.0 + d1.norm();
                let es = (Complex::new(sre[j], sim[j]) - d1).norm() / scale;
                let ed = (Complex::new(dre[j], dim[j]) - d1).norm() / scale;
                worst = worst.max(es).max(ed);
                assert!(es < 1e-13 && ed < 1e-13, "i={i} j={j}: {es:e} {ed:e}");
                // Eigenvectors too.
                let v1 = dual_vec_c(&singles[j][i].right);
                let vs = ls[i]
                    .right
                    .map(|z| Complex::new(gs(&z.re)[j], gs(&z.im)[j]));
                assert!((&vs - &v1).norm() < 1e-13 * (1.0 + v1.norm()));
            }
        }
    }
    println!("gradient (DualSVec64<3>, DualDVec64) vs three Dual64 runs: {worst:.2e}");
}

/// All components of a hyper-dual number.
fn hd_parts(x: &HyperDual64) -> [f64; 4] {
    [x.re, x.eps1, x.eps2, x.eps1eps2]
}

#[test]
fn linalg_lift_invariants_hold_in_all_components() {
    let mut worst_wv = 0.0_f64;
    let mut worst_res = 0.0_f64;
    for (n, seed) in CASES {
        let fam = Family::random(n, seed, 2);
        let e = eigen(&fam.eval(P0)).expect("eigen");
        let a = fam.eval(HyperDual64::new(P0, 1.0, 1.0, 0.0));
        let lifted = lift_all(&a, &e).expect("lift");
        let ac = a.map(|x| Complex::new(x, HyperDual64::from(0.0)));
        for pair in &lifted {
            let wv = dot(&pair.left, &pair.right)
                - Complex::new(HyperDual64::from(1.0), HyperDual64::from(0.0));
            // Rounding scale: sum_j |w_j| |v_j| over all derivative components.
            let big = |z: &Complex<HyperDual64>| {
                hd_parts(&z.re)
                    .iter()
                    .chain(hd_parts(&z.im).iter())
                    .fold(0.0_f64, |m, x| m.max(x.abs()))
            };
            let scale: f64 = pair
                .left
                .iter()
                .zip(pair.right.iter())
                .map(|(w, v)| (1.0 + big(w)) * (1.0 + big(v)))
                .sum();
            for c in hd_parts(&wv.re).iter().chain(hd_parts(&wv.im).iter()) {
                worst_wv = worst_wv.max(c.abs() / scale);
                assert!(
                    c.abs() < 1e-14 * scale,
                    "w v - 1 component {c:e} (scale {scale:e})"
                );
            }
            let lam = pair.value;
            let rv = &ac * &pair.right - pair.right.map(|z| z * lam);
            let rw = ac.transpose() * &pair.left - pair.left.map(|z| z * lam);
            let scale = 1.0
                + hd_parts(&lam.re)
                    .iter()
                    .chain(hd_parts(&lam.im).iter())
                    .fold(0.0_f64, |m, x| m.max(x.abs()));
            for z in rv.iter().chain(rw.iter()) {
                for c in hd_parts(&z.re).iter().chain(hd_parts(&z.im).iter()) {
                    let r = c.abs() / (scale * (1.0 + pair.left.len() as f64));
                    worst_res = worst_res.max(r);
                    assert!(r < 1e-11, "eigen residual component {c:e}");
                }
            }
            // The residue does not depend on the right-vector scaling.
            let res = pair.residue();
            let tr = (0..n).fold(
                Complex::new(HyperDual64::from(0.0), HyperDual64::from(0.0)),
                |s, j| s + res[(j, j)],
            );
            for c in hd_parts(&tr.re)
                .iter()
                .skip(1)
                .chain(hd_parts(&tr.im).iter())
            {
                assert!(
                    c.abs() < 1e-11,
                    "trace of residue must be 1 in all components: {c:e}"
                );
            }
        }
    }
    println!("invariants (HyperDual64): |w v - 1| {worst_wv:.2e}; eigen residual {worst_res:.2e}");
}

#[test]
fn linalg_lift_f64_path_is_unchanged() {
    for (n, seed) in CASES {
        let a = Lcg(seed).mat(n, n);
        let e = eigen(&a).expect("eigen");
        let l = lift_all(&a, &e).expect("lift");
        for (i, p) in l.iter().enumerate() {
            assert!((p.value - e.values[i]).norm() <= 1e-12 * (1.0 + e.values[i].norm()));
            let uk = e.right[(p.norm_index, i)];
            let v = e.right.column(i).map(|z| z / uk);
            let w = e.left.row(i).transpose().map(|z| z * uk);
            assert!((&p.right - &v).norm() <= 1e-12 * v.norm());
            assert!((&p.left - &w).norm() <= 1e-12 * w.norm());
            assert_eq!(p.right[p.norm_index], Complex::new(1.0, 0.0));
        }
    }
}

#[test]
fn linalg_lift_conjugate_shortcut_matches_direct_lift() {
    let fam = Family::random(10, 3, 2);
    let e = eigen(&fam.eval(P0)).expect("eigen");
    let a = fam.eval(Dual64::new(P0, 1.0));
    let all = lift_all(&a, &e).expect("lift");
    let mut seen = 0;
    for (i, lifted) in all.iter().enumerate() {
        if e.values[i].im < 0.0 {
            seen += 1;
            let direct = lift_pair(&a, &e, i).expect("lift");
            assert_eq!(direct.norm_index, lifted.norm_index);
            let (v0, d0) = dual_c(&direct.value);
            let (v1, d1) = dual_c(&lifted.value);
            assert!((v0 - v1).norm() < 1e-12 && (d0 - d1).norm() < 1e-11);
            let dv = dual_vec_c(&direct.right) - dual_vec_c(&lifted.right);
            assert!(dv.norm() < 1e-10);
            let dw = dual_vec_c(&direct.left) - dual_vec_c(&lifted.left);
            assert!(dw.norm() < 1e-10);
        }
    }
    assert!(seen > 0, "test matrix must have complex pairs");
}
