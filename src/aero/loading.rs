//! Spanwise loadings of unit inputs from the vortex lattice: the adjoint
//! solution for the strip functionals, then every input as
//! `Lambda^T iota`.
//!
//! The functionals are the strip lift `G_k = sum_m 2 dy_p gamma_p` (lift /
//! qbar: the Kutta-Joukowski force `rho V Gamma dy` of each bound vortex)
//! and its first moment `M_k = sum_m 2 dy_p gamma_p x_p` (force point at the
//! bound vortex mid-point), for the symmetric and, when needed, the
//! antisymmetric part of the loading.

use super::geometry::Lattice;
use super::virtual_work::Loading;
use super::vlm::{adjoint, influence, Lu};
use super::AeroError;
use crate::Scalar;
use nalgebra::DMatrix;

/// Adjoint solutions of one symmetry part, reduced to the strips.
struct Part<T> {
    /// `Lambda` (panels x 2 ns): columns `k` (strip lift) and `ns + k`
    /// (strip moment).
    lam: DMatrix<T>,
    /// `z[(f, k)] = sum_m lam[(k nc + m, f)]`: response `f` to a unit
    /// incidence on strip `k`.
    z: DMatrix<T>,
    /// `zx[(f, k)] = sum_m lam[(k nc + m, f)] x_c`: to an incidence `x_c`.
    zx: DMatrix<T>,
    /// The same in f64 when they carry no derivative (the lattice is not
    /// seeded): inputs are then combined with f64 coefficients, and inputs
    /// without derivatives entirely in f64.
    f64s: Option<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)>,
}

/// The solved lattice: responses of the strip functionals to incidences.
pub struct Solved<T> {
    pub lat: Lattice<T>,
    sym: Part<T>,
    anti: Option<Part<T>>,
}

/// An incidence pattern that is, on each strip, `a_k + b_k x_c` (right and
/// left strips), or given per panel (flaps).
pub enum Incidence<T> {
    /// Per strip: `(a_r, b_r, a_l, b_l)`.
    Strips {
        a_r: Vec<T>,
        b_r: Vec<T>,
        a_l: Vec<T>,
        b_l: Vec<T>,
    },
    /// Per panel of the right half-wing, the same on the left (symmetric)
    /// or opposite (antisymmetric).
    Panels { w: Vec<T>, antisymmetric: bool },
}

fn part<T: Scalar>(lat: &Lattice<T>, k0: &Lu, k_t: Option<&DMatrix<T>>) -> Part<T> {
    let (ns, nc, n) = (lat.ns, lat.nc, lat.n());
    let mut f = DMatrix::<T>::zeros(n, 2 * ns);
    for k in 0..ns {
        for m in 0..nc {
            let p = k * nc + m;
            let g = lat.strip_dy[k].clone() * 2.0;
            f[(p, ns + k)] = g.clone() * lat.force_point(p)[0].clone();
            f[(p, k)] = g;
        }
    }
    let lam = adjoint(k0, k_t, &f);
    let mut z = DMatrix::<T>::zeros(2 * ns, ns);
    let mut zx = DMatrix::<T>::zeros(2 * ns, ns);
    for fi in 0..2 * ns {
        for k in 0..ns {
            let (mut s, mut sx) = (T::zero(), T::zero());
            for m in 0..nc {
                let p = k * nc + m;
                s += lam[(p, fi)].clone();
                sx += lam[(p, fi)].clone() * lat.control[p][0].clone();
            }
            z[(fi, k)] = s;
            zx[(fi, k)] = sx;
        }
    }
    let constant = !lam
        .iter()
        .chain(z.iter())
        .chain(zx.iter())
        .any(Scalar::has_derivative);
    let f64s = constant.then(|| (lam.map(|x| x.re()), z.map(|x| x.re()), zx.map(|x| x.re())));
    Part { lam, z, zx, f64s }
}

/// `out[f] += sum_k (z[(f, k)] a[k] + zx[(f, k)] b[k])`, in f64 when the
/// part and the input allow it.
fn strips_into<T: Scalar>(pt: &Part<T>, a: &[T], b: &[T], out: &mut [T]) {
    let (nf, ns) = pt.z.shape();
    if let Some((_, z0, zx0)) = &pt.f64s {
        if !a.iter().chain(b).any(Scalar::has_derivative) {
            for (f, o) in out.iter_mut().enumerate().take(nf) {
                let mut s = 0.0;
                for k in 0..ns {
                    s += z0[(f, k)] * a[k].re() + zx0[(f, k)] * b[k].re();
                }
                *o += T::cst(s);
            }
        } else {
            for (f, o) in out.iter_mut().enumerate().take(nf) {
                for k in 0..ns {
                    *o += a[k].clone() * z0[(f, k)] + b[k].clone() * zx0[(f, k)];
                }
            }
        }
        return;
    }
    for (f, o) in out.iter_mut().enumerate().take(nf) {
        for k in 0..ns {
            *o += pt.z[(f, k)].clone() * a[k].clone() + pt.zx[(f, k)].clone() * b[k].clone();
        }
    }
}

/// `out[f] += sum_p lam[(p, f)] w[p]`, in f64 where possible.
fn panels_into<T: Scalar>(pt: &Part<T>, w: &[T], out: &mut [T]) {
    if let Some((lam0, _, _)) = &pt.f64s {
        let seeded = w.iter().any(Scalar::has_derivative);
        for (f, o) in out.iter_mut().enumerate() {
            if seeded {
                for (p, wp) in w.iter().enumerate() {
                    if wp.re() != 0.0 || wp.has_derivative() {
                        *o += wp.clone() * lam0[(p, f)];
                    }
                }
            } else {
                let s: f64 = w
                    .iter()
                    .enumerate()
                    .map(|(p, wp)| lam0[(p, f)] * wp.re())
                    .sum();
                *o += T::cst(s);
            }
        }
        return;
    }
    for (p, wp) in w.iter().enumerate() {
        if wp.re() == 0.0 && !wp.has_derivative() {
            continue;
        }
        for (f, o) in out.iter_mut().enumerate() {
            *o += pt.lam[(p, f)].clone() * wp.clone();
        }
    }
}

/// Solve a lattice: `beta = sqrt(1 - M^2)`; `anti`: also the
/// antisymmetric system (asymmetric mode shapes, lateral outputs).
pub fn solve<T: Scalar>(lat: Lattice<T>, beta: &T, anti: bool) -> Result<Solved<T>, AeroError> {
    let lat0 = Lattice {
        ns: lat.ns,
        nc: lat.nc,
        edges: lat.edges.iter().map(|x| x.re()).collect(),
        strip_y: lat.strip_y.iter().map(|x| x.re()).collect(),
        strip_dy: lat.strip_dy.iter().map(|x| x.re()).collect(),
        strip_chord: lat.strip_chord.iter().map(|x| x.re()).collect(),
        strip_xle: lat.strip_xle.iter().map(|x| x.re()).collect(),
        bound_a: lat.bound_a.iter().map(|p| [p[0].re(), p[1].re()]).collect(),
        bound_b: lat.bound_b.iter().map(|p| [p[0].re(), p[1].re()]).collect(),
        control: lat.control.iter().map(|p| [p[0].re(), p[1].re()]).collect(),
    };
    let (ks0, ka0) = influence(&lat0, &beta.re(), anti);
    let lu_s = Lu::new(&ks0, "symmetric")?;
    let lu_a = ka0
        .as_ref()
        .map(|k| Lu::new(k, "antisymmetric"))
        .transpose()?;
    // the influence matrix in T only when the lattice carries derivatives
    let seeded = T::NDERIV > 0 && (lat.has_derivative() || beta.has_derivative());
    let (ks, ka) = if seeded {
        let (s, a) = influence(&lat, beta, anti);
        (Some(s), a)
    } else {
        (None, None)
    };
    let sym = part(&lat, &lu_s, ks.as_ref());
    let anti = match &lu_a {
        Some(lu) => Some(part(&lat, lu, ka.as_ref())),
        None => None,
    };
    Ok(Solved { lat, sym, anti })
}

impl<T: Scalar> Solved<T> {
    /// Whether the antisymmetric system was solved.
    pub fn has_anti(&self) -> bool {
        self.anti.is_some()
    }

    /// The loading of an incidence pattern. An antisymmetric part without
    /// the antisymmetric system is an error of the caller (checked by
    /// `derive`, which solves it whenever a shape is asymmetric).
    pub fn loading(&self, inc: &Incidence<T>) -> Loading<T> {
        let ns = self.lat.ns;
        let nf = 2 * ns;
        // responses of the symmetric and antisymmetric parts
        let mut ys = vec![T::zero(); nf];
        let mut ya = vec![T::zero(); nf];
        match inc {
            Incidence::Strips { a_r, b_r, a_l, b_l } => {
                let half = |u: &[T], v: &[T], sign: f64| -> Vec<T> {
                    u.iter()
                        .zip(v)
                        .map(|(x, y)| (x.clone() + y.clone() * sign) * 0.5)
                        .collect()
                };
                strips_into(
                    &self.sym,
                    &half(a_r, a_l, 1.0),
                    &half(b_r, b_l, 1.0),
                    &mut ys,
                );
                if let Some(an) = &self.anti {
                    strips_into(an, &half(a_r, a_l, -1.0), &half(b_r, b_l, -1.0), &mut ya);
                }
            }
            Incidence::Panels { w, antisymmetric } => {
                let part = if *antisymmetric {
                    self.anti.as_ref()
                } else {
                    Some(&self.sym)
                };
                let out = if *antisymmetric { &mut ya } else { &mut ys };
                if let Some(pt) = part {
                    panels_into(pt, w, out);
                }
            }
        }
        let mut l = Loading::zeros(ns);
        for k in 0..ns {
            l.lift_r[k] = ys[k].clone() + ya[k].clone();
            l.lift_l[k] = ys[k].clone() - ya[k].clone();
            l.moment_r[k] = ys[ns + k].clone() + ya[ns + k].clone();
            l.moment_l[k] = ys[ns + k].clone() - ya[ns + k].clone();
        }
        l
    }
}
