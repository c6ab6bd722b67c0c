//! Geometry helpers: runs of plottable points, clipping to the axes,
//! pixel sampling for legend placement.

use super::*;

/// Split a series into runs of consecutive plottable points.
pub(super) fn runs(s: &Series, x: &AxisSpec, y: &AxisSpec) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (&px, &py) in s.x.iter().zip(&s.y) {
        if x.accepts(px) && y.accepts(py) {
            cur.push((px, py));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Liang-Barsky: parameter interval of segment `p`-`q` inside the box.
pub(super) fn clip_segment(p: (f64, f64), q: (f64, f64), b: [f64; 4]) -> Option<(f64, f64)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (den, num) in [
        (-dx, p.0 - b[0]),
        (dx, b[1] - p.0),
        (-dy, p.1 - b[2]),
        (dy, b[3] - p.1),
    ] {
        if den == 0.0 {
            if num < 0.0 {
                return None;
            }
        } else {
            let r = num / den;
            if den < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Clip a polyline (plottable points) to the axes' ranges, in the axes'
/// linear coordinates; returns the visible pieces.
pub(super) fn clip_polyline(
    pts: &[(f64, f64)],
    x: &AxisSpec,
    y: &AxisSpec,
) -> Vec<Vec<(f64, f64)>> {
    let bounds = [x.t(x.lo), x.t(x.hi), y.t(y.lo), y.t(y.hi)];
    let mut out = Vec::new();
    if pts.len() == 1 {
        if x.contains(pts[0].0) && y.contains(pts[0].1) {
            out.push(pts.to_vec());
        }
        return out;
    }
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in pts.windows(2) {
        let p = (x.t(w[0].0), y.t(w[0].1));
        let q = (x.t(w[1].0), y.t(w[1].1));
        let at = |t: f64| {
            (
                x.t_inv(p.0 + t * (q.0 - p.0)),
                y.t_inv(p.1 + t * (q.1 - p.1)),
            )
        };
        match clip_segment(p, q, bounds) {
            None => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            Some((t0, t1)) => {
                if t0 > 0.0 || cur.is_empty() {
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.push(if t0 > 0.0 { at(t0) } else { w[0] });
                }
                cur.push(if t1 < 1.0 { at(t1) } else { w[1] });
                if t1 < 1.0 {
                    out.push(std::mem::take(&mut cur));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Append points every few pixels along a pixel polyline (legend placement).
pub(super) fn sample_path(px: &[(i32, i32)], out: &mut Vec<(i32, i32)>) {
    out.extend(px.first());
    for w in px.windows(2) {
        let (dx, dy) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
        let n = (dx.abs().max(dy.abs()) / 4).clamp(1, 2000);
        for k in 1..=n {
            out.push((w[0].0 + dx * k / n, w[0].1 + dy * k / n));
        }
    }
}

/// Append a grid of points covering a pixel rectangle (legend placement).
pub(super) fn sample_rect(a: (i32, i32), b: (i32, i32), out: &mut Vec<(i32, i32)>) {
    let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
    let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
    let mut yy = y0;
    while yy <= y1 {
        let mut xx = x0;
        while xx <= x1 {
            out.push((xx, yy));
            xx += 5;
        }
        out.push((x1, yy));
        yy += 5;
    }
}
