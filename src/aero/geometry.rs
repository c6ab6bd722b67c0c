//! The lattice of a planform: strips, panels, bound vortices, control and
//! force points, and the flap coverage weights, all in `T` so that the
//! planform and the flap layout are differentiable.
//!
//! Spanwise, the half-wing is cut into strips whose edges follow sine
//! spacing `y = s sin(pi u / 2)` (clustered at the tip, where the loading
//! falls steeply), with every planform station on a strip edge (strips are
//! shared out among the segments in proportion to their extent in `u`).
//! Chordwise, each strip has equal panels; the bound vortex lies at the
//! panel's quarter chord, the control point at its three-quarter chord (the
//! 1/4-3/4 rule, exact for the flat-plate lift slope and for parabolic
//! camber in two dimensions).

use super::AeroError;
use crate::vehicle::{FlapChord, Geometry};
use crate::Scalar;

/// Lattice geometry of the right half-wing (the left half is its mirror).
#[derive(Debug, Clone)]
pub struct Lattice<T> {
    /// Strips per half-wing.
    pub ns: usize,
    /// Panels per strip.
    pub nc: usize,
    /// Strip edges, root (0) to tip (semi-span): `ns + 1` values.
    pub edges: Vec<T>,
    /// Strip mid-span stations.
    pub strip_y: Vec<T>,
    /// Strip widths.
    pub strip_dy: Vec<T>,
    /// Mean strip chord and leading edge.
    pub strip_chord: Vec<T>,
    pub strip_xle: Vec<T>,
    /// Panels (`k nc + m`, strip `k`, chordwise `m` from the leading edge):
    /// bound-vortex end points `(x, y)`, inboard `a` and outboard `b`.
    pub bound_a: Vec<[T; 2]>,
    pub bound_b: Vec<[T; 2]>,
    /// Control points (three-quarter chord of the panel, mid-strip).
    pub control: Vec<[T; 2]>,
}

impl<T: Scalar> Lattice<T> {
    /// Panels per half-wing.
    pub fn n(&self) -> usize {
        self.ns * self.nc
    }
    /// Force point (bound-vortex mid-point) of panel `p`.
    pub fn force_point(&self, p: usize) -> [T; 2] {
        let (a, b) = (&self.bound_a[p], &self.bound_b[p]);
        [
            (a[0].clone() + b[0].clone()) * 0.5,
            (a[1].clone() + b[1].clone()) * 0.5,
        ]
    }
    /// Whether any lattice coordinate carries a derivative (the planform is
    /// seeded): then the influence matrix depends on the seeds.
    pub fn has_derivative(&self) -> bool {
        let pts = self
            .bound_a
            .iter()
            .chain(&self.bound_b)
            .chain(&self.control);
        pts.flat_map(|p| p.iter()).any(Scalar::has_derivative)
    }
}

/// Leading edge and chord at station `y` (linear between stations).
pub fn planform_at<T: Scalar>(g: &Geometry<T>, y: &T) -> (T, T) {
    let s = &g.sections;
    let yr = y.re();
    let k = s
        .windows(2)
        .position(|w| yr <= w[1].y.re())
        .unwrap_or(s.len().saturating_sub(2));
    let (a, b) = (&s[k], &s[k + 1]);
    let t = (y.clone() - a.y.clone()) / (b.y.clone() - a.y.clone());
    let lerp = |u: &T, v: &T| u.clone() + (v.clone() - u.clone()) * t.clone();
    (lerp(&a.x_le, &b.x_le), lerp(&a.chord, &b.chord))
}

/// Strips per planform segment: proportional to the segment's extent in
/// the sine-spacing coordinate `u`, at least one each, `total` in all.
fn strip_counts(u: &[f64], total: usize) -> Vec<usize> {
    let nseg = u.len() - 1;
    let mut counts: Vec<usize> = (0..nseg)
        .map(|k| (((u[k + 1] - u[k]) * total as f64).round() as usize).max(1))
        .collect();
    // adjust to the total: add to (or take from) the segments whose strips
    // are widest (narrowest) in u
    while counts.iter().sum::<usize>() < total {
        let k = (0..nseg)
            .max_by(|&a, &b| {
                ((u[a + 1] - u[a]) / counts[a] as f64)
                    .total_cmp(&((u[b + 1] - u[b]) / counts[b] as f64))
            })
            .unwrap_or(0);
        counts[k] += 1;
    }
    while counts.iter().sum::<usize>() > total {
        let k = (0..nseg).filter(|&k| counts[k] > 1).min_by(|&a, &b| {
            ((u[a + 1] - u[a]) / counts[a] as f64)
                .total_cmp(&((u[b + 1] - u[b]) / counts[b] as f64))
        });
        match k {
            Some(k) => counts[k] -= 1,
            None => break,
        }
    }
    counts
}

/// Build the lattice of a geometry.
pub fn lattice<T: Scalar>(g: &Geometry<T>) -> Result<Lattice<T>, AeroError> {
    let s = g
        .semi_span()
        .cloned()
        .ok_or_else(|| AeroError::field("geometry.sections", "no stations"))?;
    let half_pi = std::f64::consts::FRAC_PI_2;
    // u of each station: y = s sin(pi u / 2)
    let u: Vec<T> = g
        .sections
        .iter()
        .enumerate()
        .map(|(k, st)| {
            if k + 1 == g.sections.len() {
                T::one()
            } else if k == 0 {
                T::zero()
            } else {
                (st.y.clone() / s.clone()).asin() / half_pi
            }
        })
        .collect();
    let u0: Vec<f64> = u.iter().map(|x| x.re()).collect();
    let counts = strip_counts(&u0, g.panels.spanwise);
    let mut edges = vec![T::zero()];
    for (k, &nk) in counts.iter().enumerate() {
        for j in 1..=nk {
            let e = if j == nk {
                g.sections[k + 1].y.clone()
            } else {
                let uu = u[k].clone() + (u[k + 1].clone() - u[k].clone()) * (j as f64 / nk as f64);
                s.clone() * (uu * half_pi).sin()
            };
            edges.push(e);
        }
    }
    let ns = edges.len() - 1;
    let nc = g.panels.chordwise;
    let at_edges: Vec<(T, T)> = edges.iter().map(|y| planform_at(g, y)).collect();
    let mut lat = Lattice {
        ns,
        nc,
        strip_y: Vec::with_capacity(ns),
        strip_dy: Vec::with_capacity(ns),
        strip_chord: Vec::with_capacity(ns),
        strip_xle: Vec::with_capacity(ns),
        bound_a: Vec::with_capacity(ns * nc),
        bound_b: Vec::with_capacity(ns * nc),
        control: Vec::with_capacity(ns * nc),
        edges: edges.clone(),
    };
    for k in 0..ns {
        let (ya, yb) = (&edges[k], &edges[k + 1]);
        let ((xa, ca), (xb, cb)) = (&at_edges[k], &at_edges[k + 1]);
        lat.strip_y.push((ya.clone() + yb.clone()) * 0.5);
        lat.strip_dy.push(yb.clone() - ya.clone());
        lat.strip_chord.push((ca.clone() + cb.clone()) * 0.5);
        lat.strip_xle.push((xa.clone() + xb.clone()) * 0.5);
        for m in 0..nc {
            let q = (m as f64 + 0.25) / nc as f64;
            let t = (m as f64 + 0.75) / nc as f64;
            let pa = xa.clone() + ca.clone() * q;
            let pb = xb.clone() + cb.clone() * q;
            let ta = xa.clone() + ca.clone() * t;
            let tb = xb.clone() + cb.clone() * t;
            lat.bound_a.push([pa, ya.clone()]);
            lat.bound_b.push([pb, yb.clone()]);
            lat.control
                .push([(ta + tb) * 0.5, (ya.clone() + yb.clone()) * 0.5]);
        }
    }
    Ok(lat)
}

/// The overlap of `[a, b]` and `[lo, hi]` (0 if none), in `T`: the branch
/// is chosen on the f64 parts, so the result is continuous in every
/// argument and differentiable away from coincident ends.
pub fn overlap<T: Scalar>(a: &T, b: &T, lo: &T, hi: &T) -> T {
    let left = if a.re() >= lo.re() { a } else { lo };
    let right = if b.re() <= hi.re() { b } else { hi };
    if right.re() > left.re() {
        right.clone() - left.clone()
    } else {
        T::zero()
    }
}

/// Flap deflection weights of the right half-wing's panels for flap `f`
/// (per rad of its deflection, trailing edge down): the fraction of each
/// panel covered by the flap, spanwise (covered part of the strip width)
/// times chordwise (covered part of the panel chord, hinge at
/// `1 - chord_fraction` of the local chord). A flap edge or hinge inside a
/// panel deflects that panel partly, so every derivative is continuous in
/// the flap layout.
pub fn flap_weights<T: Scalar>(g: &Geometry<T>, lat: &Lattice<T>, f: usize) -> Vec<T> {
    let flap = &g.flaps[f];
    let nc = lat.nc;
    let mut w = vec![T::zero(); lat.n()];
    for k in 0..lat.ns {
        let span = overlap(&lat.edges[k], &lat.edges[k + 1], &flap.y_in, &flap.y_out);
        if span.re() <= 0.0 {
            continue;
        }
        let span = span / lat.strip_dy[k].clone();
        // hinge position as a fraction of the strip chord
        let hinge = match &flap.chord {
            FlapChord::Fraction(c) => T::one() - c.clone(),
            FlapChord::Length(c) => T::one() - c.clone() / lat.strip_chord[k].clone(),
        };
        for m in 0..nc {
            let (lo, hi) = (
                T::cst(m as f64 / nc as f64),
                T::cst((m + 1) as f64 / nc as f64),
            );
            let chord = overlap(&lo, &hi, &hinge, &T::one()) * nc as f64;
            if chord.re() > 0.0 {
                w[k * nc + m] = span.clone() * chord;
            }
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_share_the_total_and_give_each_segment_a_strip() {
        let u = [0.0, 0.05, 0.5, 1.0];
        for total in [3, 4, 10, 40] {
            let c = strip_counts(&u, total);
            assert_eq!(c.iter().sum::<usize>(), total);
            assert!(c.iter().all(|&x| x >= 1));
        }
        assert_eq!(strip_counts(&[0.0, 1.0], 7), vec![7]);
    }

    #[test]
    fn overlap_is_the_common_length() {
        let o = |a: f64, b: f64, lo: f64, hi: f64| overlap(&a, &b, &lo, &hi);
        assert_eq!(o(0.0, 1.0, 0.25, 0.5), 0.25);
        assert_eq!(o(0.0, 1.0, 0.5, 2.0), 0.5);
        assert_eq!(o(0.0, 1.0, 1.5, 2.0), 0.0);
        assert_eq!(o(0.0, 1.0, -1.0, 2.0), 1.0);
    }
}
