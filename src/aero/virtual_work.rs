//! Generalized forces by virtual work (seed paper Eqs. 1-4, after Schmidt,
//! *Modern Flight Dynamics*, Ch. 7) and the rigid-body coefficients, from a
//! spanwise loading.
//!
//! A loading gives, per strip and side, the strip lift `G_k` (lift / qbar,
//! area units) and its first moment `M_k = sum G_p x_p` about `x = 0`
//! (`x` aft). The virtual work of the section lift `L'` and the section
//! moment about the mode's reference axis `M' = -L' (x - x_axis)` (nose
//! up) through a virtual displacement `delta w = plunge delta eta` and
//! rotation `delta theta = twist delta eta` (Eqs. 1-3) is
//! `delta W = sum_k [plunge_k G_k + twist_k (x_axis,k G_k - M_k)] qbar delta eta`,
//! and the generalized force is `Xi = d(delta W) / d(delta eta)` (Eq. 4),
//! normalized as `C_Q = Xi / (qbar S cbar)`.

use crate::vehicle::ModeShape;
use crate::Scalar;

/// Strip loading of one unit input over both half-wings.
#[derive(Debug, Clone)]
pub struct Loading<T> {
    /// Strip lift / qbar, right half-wing, root to tip.
    pub lift_r: Vec<T>,
    /// Strip lift / qbar of the left half-wing's mirror strips.
    pub lift_l: Vec<T>,
    /// First moments `sum G_p x_p` (about x = 0) of the right strips.
    pub moment_r: Vec<T>,
    pub moment_l: Vec<T>,
}

impl<T: Scalar> Loading<T> {
    pub fn zeros(ns: usize) -> Self {
        Loading {
            lift_r: vec![T::zero(); ns],
            lift_l: vec![T::zero(); ns],
            moment_r: vec![T::zero(); ns],
            moment_l: vec![T::zero(); ns],
        }
    }
    /// `self + a * other` (loadings are linear in the inputs).
    pub fn add_scaled(&mut self, a: &T, other: &Loading<T>) {
        for (x, y) in [
            (&mut self.lift_r, &other.lift_r),
            (&mut self.lift_l, &other.lift_l),
            (&mut self.moment_r, &other.moment_r),
            (&mut self.moment_l, &other.moment_l),
        ] {
            for (u, v) in x.iter_mut().zip(y) {
                *u += v.clone() * a.clone();
            }
        }
    }
}

/// A mode shape sampled at the strips: right and left values.
#[derive(Debug, Clone)]
pub struct ShapeAtStrips<T> {
    pub plunge_r: Vec<T>,
    pub plunge_l: Vec<T>,
    pub twist_r: Vec<T>,
    pub twist_l: Vec<T>,
    pub axis_r: Vec<T>,
    pub axis_l: Vec<T>,
}

pub use crate::vehicle::geometry::interpolate;

impl<T: Scalar> ShapeAtStrips<T> {
    /// Sample a shape at the strip stations `strip_y` (right half-wing);
    /// the left values are at `-y`, or the mirror image for a half-span
    /// (symmetric) shape.
    pub fn new(shape: &ModeShape<T>, strip_y: &[T]) -> Self {
        let half = shape.is_half_span();
        let at = |v: &[T], y: &T| interpolate(&shape.y, v, y);
        let side = |v: &[T], sign: f64| -> Vec<T> {
            strip_y
                .iter()
                .map(|y| {
                    let yy = if half { y.clone() } else { y.clone() * sign };
                    at(v, &yy)
                })
                .collect()
        };
        ShapeAtStrips {
            plunge_r: side(&shape.plunge, 1.0),
            plunge_l: side(&shape.plunge, -1.0),
            twist_r: side(&shape.twist, 1.0),
            twist_l: side(&shape.twist, -1.0),
            axis_r: side(&shape.x_axis, 1.0),
            axis_l: side(&shape.x_axis, -1.0),
        }
    }
    /// Twist at the centerline (the mode's pitch slope at the centerbody).
    pub fn centerline_twist(shape: &ModeShape<T>) -> T {
        interpolate(&shape.y, &shape.twist, &T::zero())
    }
}

/// Reference values that normalize the coefficients.
#[derive(Debug, Clone)]
pub struct Norm<T> {
    pub area: T,
    pub chord: T,
    pub span: T,
    pub x_ref: T,
}

/// `C_L` of a loading.
pub fn lift<T: Scalar>(l: &Loading<T>, n: &Norm<T>) -> T {
    let s: T = l.lift_r.iter().chain(&l.lift_l).cloned().sum();
    s / n.area.clone()
}

/// `C_M` about `x_ref`, nose up positive.
pub fn moment<T: Scalar>(l: &Loading<T>, n: &Norm<T>) -> T {
    let mut m = T::zero();
    for (g, mx) in l
        .lift_r
        .iter()
        .zip(&l.moment_r)
        .chain(l.lift_l.iter().zip(&l.moment_l))
    {
        m -= mx.clone() - g.clone() * n.x_ref.clone();
    }
    m / (n.area.clone() * n.chord.clone())
}

/// Rolling moment coefficient `C_l` (right wing down positive, per `S b`).
pub fn roll<T: Scalar>(l: &Loading<T>, strip_y: &[T], n: &Norm<T>) -> T {
    let mut m = T::zero();
    for (k, y) in strip_y.iter().enumerate() {
        m -= (l.lift_r[k].clone() - l.lift_l[k].clone()) * y.clone();
    }
    m / (n.area.clone() * n.span.clone())
}

/// Generalized force coefficient `C_Q` of a mode (Eqs. 1-4).
pub fn generalized_force<T: Scalar>(l: &Loading<T>, sh: &ShapeAtStrips<T>, n: &Norm<T>) -> T {
    let mut w = T::zero();
    let sides = [
        (
            &l.lift_r,
            &l.moment_r,
            &sh.plunge_r,
            &sh.twist_r,
            &sh.axis_r,
        ),
        (
            &l.lift_l,
            &l.moment_l,
            &sh.plunge_l,
            &sh.twist_l,
            &sh.axis_l,
        ),
    ];
    for (g, m, h, th, xa) in sides {
        for k in 0..g.len() {
            // delta W per delta eta: L' plunge + M'_axis twist (Eq. 3)
            w += g[k].clone() * h[k].clone()
                + th[k].clone() * (xa[k].clone() * g[k].clone() - m[k].clone());
        }
    }
    w / (n.area.clone() * n.chord.clone())
}
