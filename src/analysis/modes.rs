//! Poles, natural frequency and damping, and mode identification.
//!
//! **Identification criterion.** For eigenvalue `i` with right eigenvector
//! `v_i` and left eigenvector `w_i` (`w_i v_i = 1`), the participation of
//! state `k` is `p_ki = |w_ik v_ki|` (Perez-Arriaga, Verghese and Schweppe's
//! participation factors: dimensionless and independent of state scaling),
//! normalized to sum to one. States are grouped as
//! - `phugoid`: `u`, `theta`;
//! - `short_period`: `alpha`, `q`;
//! - `aeroelastic_k`: `eta_k`, `etadot_k`;
//!
//! and in six-DOF models (`w` takes the place of `alpha` in body axes)
//! - `altitude`: `h` (one real pole, zero), `heading`: `psi` (likewise);
//! - `dutch_roll`: `beta`, `r`;
//! - `roll`: `p` (the roll subsidence, one real pole);
//! - `spiral`: `phi` (one real pole).
//!
//! Each group holds two states (the six-DOF `altitude`, `roll`, `spiral` and
//! `heading` one), so it takes one complex pair or two real
//! poles. Poles (one per conjugate pair) are assigned greedily: all (pole,
//! group) pairs sorted by group participation, largest first, each pole to the
//! first group that still has room. A group that receives two real poles
//! names them `<group>_a` (slower) and `<group>_b`. The winning participation
//! is reported as the identification's confidence.
//!
//! **Repeated eigenvalues** (two identical, decoupled modes) have no unique
//! eigenvectors; participations are then taken from the state-localized
//! basis of the eigenspace ([`super::repeated`]) and the poles are flagged
//! `repeated`.

use crate::linalg::{eigen, Eigen, LinalgError};
use crate::model::StateSpace;
use nalgebra::Complex;
use serde::Serialize;

/// Oscillatory (complex pair, reported once with `Im > 0`) or real.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PoleKind {
    Oscillatory,
    Real,
}

/// One pole of a model, identified with a mode.
#[derive(Debug, Clone, Serialize)]
pub struct Pole {
    /// `phugoid`, `short_period`, `aeroelastic_1`, ...
    pub mode: String,
    pub kind: PoleKind,
    pub re: f64,
    pub im: f64,
    /// Natural frequency `|lambda|`, rad/s.
    pub wn: f64,
    /// Damping ratio `-Re(lambda) / |lambda|`.
    pub zeta: f64,
    /// Damped frequency `Im(lambda) / 2 pi`, Hz.
    pub frequency_hz: f64,
    /// Participation of the identifying state group (0..1).
    pub confidence: f64,
    /// The eigenvalue is repeated (another pole of the model has the same
    /// value to `analysis::repeated::REPEATED_RELATIVE`): its mode shape is
    /// one basis vector of a shared eigenspace, chosen localized on the state
    /// groups (`analysis::repeated`). Left out of JSON when false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub repeated: bool,
    /// Six-DOF models: the symmetry of an aeroelastic mode
    /// ([`label_symmetry`]). Left out of JSON when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub symmetry: Option<Symmetry>,
    /// Participation of every state group, largest first.
    pub participation: Vec<Participation>,
    /// Index of this eigenvalue in [`Modal::eigen`].
    #[serde(skip)]
    pub index: usize,
}

impl Pole {
    pub fn lambda(&self) -> Complex<f64> {
        Complex::new(self.re, self.im)
    }
    /// The paper's `[omega, zeta]` notation.
    pub fn bracket(&self) -> String {
        match self.kind {
            PoleKind::Oscillatory => format!("[{:.2}, {:.3}]", self.wn, self.zeta),
            PoleKind::Real => format!("({:.3})", self.re),
        }
    }
}

/// The symmetry of an elastic mode about the aircraft's plane of symmetry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Symmetry {
    Symmetric,
    Antisymmetric,
    /// Both parts (a mode shape with both, or coefficients of both kinds).
    Mixed,
}

/// The symmetry of mode `i` of a vehicle: as declared (`symmetry` in the
/// file); else from a whole-span mode shape, by the share of its
/// antisymmetric part `(f(y) - f(-y)) / 2` in the squared plunge and twist
/// (below 10 %: symmetric, above 90 %: antisymmetric, else mixed; Geri's
/// FEM modes 7-12 measure 2, 94, 17, 99, 54 and 4 %); else from its
/// coefficients (no lateral one non-zero: symmetric; no longitudinal
/// aerodynamic one: antisymmetric).
pub fn mode_symmetry(veh: &crate::vehicle::Vehicle<f64>, i: usize) -> Symmetry {
    use crate::vehicle::ModeSymmetry;
    let m = &veh.modes[i];
    match m.symmetry {
        Some(ModeSymmetry::Symmetric) => return Symmetry::Symmetric,
        Some(ModeSymmetry::Antisymmetric) => return Symmetry::Antisymmetric,
        None => {}
    }
    if let Some(sh) = m
        .shape
        .as_ref()
        .filter(|sh| sh.y.first().is_some_and(|y| *y < 0.0))
    {
        let (mut even, mut odd) = (0.0, 0.0);
        for f in [&sh.plunge, &sh.twist] {
            for (k, &y) in sh.y.iter().enumerate() {
                let mirrored = crate::vehicle::geometry::interpolate(&sh.y, f, &-y);
                even += (0.5 * (f[k] + mirrored)).powi(2);
                odd += (0.5 * (f[k] - mirrored)).powi(2);
            }
        }
        let share = odd / (even + odd).max(f64::MIN_POSITIVE);
        return if share < 0.1 {
            Symmetry::Symmetric
        } else if share > 0.9 {
            Symmetry::Antisymmetric
        } else {
            Symmetry::Mixed
        };
    }
    let lateral = m
        .lateral
        .as_ref()
        .is_some_and(|l| l.coefficients().iter().any(|x| **x != 0.0));
    let longitudinal = [
        m.cl_eta,
        m.cl_etadot,
        m.cm_eta,
        m.cm_etadot,
        m.cq_alpha,
        m.cq_q,
    ]
    .iter()
    .any(|x| *x != 0.0);
    match (longitudinal, lateral) {
        (_, false) => Symmetry::Symmetric,
        (false, true) => Symmetry::Antisymmetric,
        (true, true) => Symmetry::Mixed,
    }
}

/// Set the `symmetry` of the aeroelastic poles of a six-DOF vehicle's
/// model ([`mode_symmetry`]; `aeroelastic_k`, `aeroelastic_k_a`, ... are
/// mode `k`). A longitudinal vehicle's poles are left without one.
pub fn label_symmetry(poles: &mut [Pole], veh: &crate::vehicle::Vehicle<f64>) {
    if veh.six_dof.is_none() {
        return;
    }
    for p in poles {
        let Some(rest) = p.mode.strip_prefix("aeroelastic_") else {
            continue;
        };
        let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
        if let Ok(k) = digits.parse::<usize>() {
            if (1..=veh.n_modes()).contains(&k) {
                p.symmetry = Some(mode_symmetry(veh, k - 1));
            }
        }
    }
}

/// Participation of one state group in a pole.
#[derive(Debug, Clone, Serialize)]
pub struct Participation {
    pub group: String,
    pub value: f64,
}

/// Eigen-decomposition of a model with its identified poles.
#[derive(Debug, Clone)]
pub struct Modal {
    pub eigen: Eigen,
    /// One entry per conjugate pair or real pole, sorted by mode name order
    /// (phugoid, short period, aeroelastic 1..n), then frequency.
    pub poles: Vec<Pole>,
}

impl Modal {
    pub fn pole(&self, mode: &str) -> Option<&Pole> {
        self.poles.iter().find(|p| p.mode == mode)
    }
}

/// A state group: its name and its (at most two) member states.
struct Group {
    name: String,
    members: [usize; 2],
    len: usize,
}

impl Group {
    fn new(name: String, a: Option<usize>, b: Option<usize>) -> Self {
        let mut g = Group {
            name,
            members: [0; 2],
            len: 0,
        };
        for s in [a, b].into_iter().flatten() {
            g.members[g.len] = s;
            g.len += 1;
        }
        g
    }
    fn members(&self) -> &[usize] {
        &self.members[..self.len]
    }
}

/// `k` if `name` is `prefix` followed by the decimal `k >= 1` as
/// `format!("{prefix}{k}")` writes it (no sign, no leading zero).
fn numbered(name: &str, prefix: &str) -> Option<usize> {
    let digits = name.strip_prefix(prefix)?;
    let ok = !digits.is_empty()
        && !digits.starts_with('0')
        && digits.bytes().all(|c| c.is_ascii_digit());
    ok.then(|| digits.parse().ok()).flatten()
}

/// State groups of a model, from its state names (one pass over the
/// names; the first state of each name counts): `phugoid` (`u`, `theta`),
/// `short_period` (`alpha`, `q`) and `aeroelastic_k` (`eta_k`, `etadot_k`)
/// for `k = 1, 2, ...` while `eta_k` exists.
fn groups(states: &[String]) -> Vec<Group> {
    let (mut u, mut theta, mut alpha, mut q) = (None, None, None, None);
    // six-DOF states
    let (mut h, mut beta, mut phi, mut p, mut r, mut psi) = (None, None, None, None, None, None);
    // eta_k and etadot_k at index k - 1
    let mut eta: Vec<Option<usize>> = Vec::new();
    let mut etadot: Vec<Option<usize>> = Vec::new();
    let first = |slot: &mut Option<usize>, i: usize| {
        slot.get_or_insert(i);
    };
    for (i, s) in states.iter().enumerate() {
        match s.as_str() {
            "u" => first(&mut u, i),
            "theta" => first(&mut theta, i),
            // `w` in body axes, `alpha` in stability axes
            "alpha" | "w" => first(&mut alpha, i),
            "q" => first(&mut q, i),
            "h" => first(&mut h, i),
            "beta" => first(&mut beta, i),
            "phi" => first(&mut phi, i),
            "p" => first(&mut p, i),
            "r" => first(&mut r, i),
            "psi" => first(&mut psi, i),
            _ => {
                let (list, k) = if let Some(k) = numbered(s, "eta_") {
                    (&mut eta, k)
                } else if let Some(k) = numbered(s, "etadot_") {
                    (&mut etadot, k)
                } else {
                    continue;
                };
                // (k <= number of states: a larger k cannot be reached by
                // the consecutive numbering below)
                if k <= states.len() {
                    if list.len() < k {
                        list.resize(k, None);
                    }
                    first(&mut list[k - 1], i);
                }
            }
        }
    }
    let mut g = vec![
        Group::new("phugoid".to_string(), u, theta),
        Group::new("short_period".to_string(), alpha, q),
    ];
    // six-DOF groups, only where their states exist (a longitudinal model
    // has exactly the groups above and the aeroelastic ones)
    for (name, a, b) in [
        ("altitude", h, None),
        ("dutch_roll", beta, r),
        ("roll", p, None),
        ("spiral", phi, None),
        ("heading", psi, None),
    ] {
        if a.is_some() {
            g.push(Group::new(name.to_string(), a, b));
        }
    }
    for (k, e) in eta.iter().map_while(|e| *e).enumerate() {
        let d = etadot.get(k).copied().flatten();
        g.push(Group::new(format!("aeroelastic_{}", k + 1), Some(e), d));
    }
    g
}

/// A (pole, group) candidate of the greedy assignment, ordered for a
/// max-heap: larger participation first (`f64::total_cmp`), then smaller
/// pole index, then smaller group index.
struct Cand {
    p: f64,
    r: usize,
    g: usize,
}

impl Ord for Cand {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.p
            .total_cmp(&o.p)
            .then((o.r, o.g).cmp(&(self.r, self.g)))
    }
}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl PartialEq for Cand {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o).is_eq()
    }
}
impl Eq for Cand {}

/// The greedy assignment of [`identify`]: `part` holds one row of `ng`
/// group participations per pole, `dims[r]` is pole `r`'s dimension (1
/// real, 2 a pair), `room[g]` group `g`'s capacity.
fn greedy(part: &[f64], ng: usize, dims: &[usize], mut room: Vec<usize>) -> Vec<Option<usize>> {
    let mut cands: Vec<Cand> = Vec::with_capacity(part.len());
    for (r, row) in part.chunks_exact(ng.max(1)).enumerate() {
        for (g, &p) in row.iter().enumerate() {
            cands.push(Cand { p, r, g });
        }
    }
    let mut heap = std::collections::BinaryHeap::from(cands);
    let mut assigned: Vec<Option<usize>> = vec![None; dims.len()];
    let mut unassigned = dims.len();
    while unassigned > 0 {
        let Some(Cand { r, g, .. }) = heap.pop() else {
            break;
        };
        if assigned[r].is_none() && room[g] >= dims[r] {
            assigned[r] = Some(g);
            room[g] -= dims[r];
            unassigned -= 1;
        }
    }
    assigned
}

/// Poles of a model and their identification (see the module docs).
pub fn modes(model: &StateSpace<f64>) -> Result<Modal, LinalgError> {
    let mut e = eigen(&model.a)?;
    // Repeated eigenvalues: a state-localized basis of each eigenspace, so
    // that residues and mode shapes read from `Modal::eigen` match the labels.
    super::repeated::localize(&mut e);
    let poles = identify(&e, &model.states);
    Ok(Modal { eigen: e, poles })
}

/// Identify the poles of a decomposition (see the module docs). At a
/// repeated eigenvalue the participations are those of a state-localized
/// basis of its eigenspace (`analysis::repeated`), whatever basis `e` holds.
pub fn identify(e: &Eigen, states: &[String]) -> Vec<Pole> {
    let mut local;
    let mut e = e;
    let repeated: Vec<usize> = super::repeated::clusters(&e.values).concat();
    if !repeated.is_empty() {
        local = e.clone();
        super::repeated::localize(&mut local);
        e = &local;
    }
    let n = e.len();
    let groups = groups(states);
    // One representative per conjugate pair (Im > 0) and every real pole.
    // (|lambda|^2, one square root: a hypot per eigenvalue costs more)
    let scale = e
        .values
        .iter()
        .map(|z| z.norm_sqr())
        .fold(1.0, f64::max)
        .sqrt();
    let is_real = |z: &Complex<f64>| z.im.abs() <= 1e-12 * scale;
    let reps: Vec<usize> = (0..n)
        .filter(|&i| is_real(&e.values[i]) || e.values[i].im > 0.0)
        .collect();
    // Participations, one row of `ng` per representative (one buffer for
    // the per-state factors).
    // (ng >= 2: phugoid and short_period are always groups)
    let ng = groups.len();
    let mut p = vec![0.0; n];
    let mut part_flat = vec![0.0; reps.len() * ng];
    for (&i, row) in reps.iter().zip(part_flat.chunks_exact_mut(ng)) {
        for (k, pk) in p.iter_mut().enumerate() {
            *pk = (e.left[(i, k)] * e.right[(k, i)]).norm_sqr().sqrt();
        }
        let total: f64 = p.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        for (x, g) in row.iter_mut().zip(&groups) {
            *x = g.members().iter().map(|&k| p[k]).sum::<f64>() / total;
        }
    }
    let part = |r: usize| &part_flat[r * ng..(r + 1) * ng];
    // Greedy assignment with capacity 2 per group: candidates by
    // participation, largest first, ties in (pole, group) order (the order
    // they are generated in, as a stable sort would keep them), popped from
    // a max-heap (built in O(N)) until every pole has a group: the same
    // sequence of decisions as sorting all `poles x groups` candidates,
    // without sorting the many that come after the last assignment.
    let dims: Vec<usize> = reps
        .iter()
        .map(|&i| if is_real(&e.values[i]) { 1 } else { 2 })
        .collect();
    let room: Vec<usize> = groups.iter().map(|g| g.len).collect();
    let mut assigned = greedy(&part_flat, ng, &dims, room);
    // Anything left (capacity fragmented): the group it participates in most.
    for (r, a) in assigned.iter_mut().enumerate() {
        if a.is_none() {
            let best = part(r)
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.total_cmp(y.1))
                .map(|(g, _)| g)
                .unwrap_or(0);
            *a = Some(best);
        }
    }
    let mut poles: Vec<(usize, Pole)> = reps
        .iter()
        .enumerate()
        .map(|(r, &i)| {
            let z = e.values[i];
            let g = assigned[r].unwrap_or(0);
            let wn = z.norm();
            let mut participation: Vec<Participation> = groups
                .iter()
                .zip(part(r))
                .map(|(grp, &p)| Participation {
                    group: grp.name.clone(),
                    value: p,
                })
                .collect();
            participation.sort_by(|a, b| b.value.total_cmp(&a.value));
            // (the group index: the sort key of the mode name below)
            let gi = if g < groups.len() { g } else { usize::MAX };
            let pole = Pole {
                mode: groups.get(g).map(|x| x.name.clone()).unwrap_or_default(),
                kind: if is_real(&z) {
                    PoleKind::Real
                } else {
                    PoleKind::Oscillatory
                },
                re: z.re,
                im: if is_real(&z) { 0.0 } else { z.im },
                wn,
                zeta: super::quantity::wn_zeta(z).1,
                frequency_hz: if is_real(&z) {
                    0.0
                } else {
                    z.im / (2.0 * std::f64::consts::PI)
                },
                confidence: part(r)[g],
                repeated: repeated.contains(&i),
                symmetry: None,
                participation,
                index: i,
            };
            (gi, pole)
        })
        .collect();
    // Name duplicates within a group (two real poles): _a (slower), _b.
    // Sorted by group (the position of the mode's name among the groups:
    // group names are distinct, so the group index itself), then `wn`.
    poles.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.wn.total_cmp(&b.1.wn)));
    let mut poles: Vec<Pole> = poles.into_iter().map(|(_, p)| p).collect();
    let mut k = 0;
    while k < poles.len() {
        let same = poles[k..]
            .iter()
            .take_while(|p| p.mode == poles[k].mode)
            .count();
        if same > 1 {
            for (j, p) in poles[k..k + same].iter_mut().enumerate() {
                let suffix = (b'a' + j as u8) as char;
                p.mode = format!("{}_{suffix}", p.mode);
            }
        }
        k += same;
    }
    poles
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn decoupled_blocks_are_named_by_their_states() {
        // u/theta block slow oscillation, alpha/q block fast, eta_1 block faster
        let mut a = DMatrix::<f64>::zeros(6, 6);
        let states = names(&["u", "alpha", "theta", "q", "eta_1", "etadot_1"]);
        // phugoid: u' = -0.01 u - 32 theta, theta' = 0.005 u
        a[(0, 0)] = -0.01;
        a[(0, 2)] = -32.0;
        a[(2, 0)] = 0.005;
        // short period: alpha' = -2 alpha + q, q' = -50 alpha - 3 q
        a[(1, 1)] = -2.0;
        a[(1, 3)] = 1.0;
        a[(3, 1)] = -50.0;
        a[(3, 3)] = -3.0;
        // mode: eta'' = -900 eta - 1.2 etadot
        a[(4, 5)] = 1.0;
        a[(5, 4)] = -900.0;
        a[(5, 5)] = -1.2;
        let e = eigen(&a).unwrap();
        let p = identify(&e, &states);
        assert_eq!(p.len(), 3);
        assert_eq!(p[0].mode, "phugoid");
        assert!((p[0].wn - (32.0f64 * 0.005).sqrt()).abs() < 1e-3);
        assert_eq!(p[1].mode, "short_period");
        assert!((p[1].wn - 56.0f64.sqrt()).abs() < 1e-9);
        assert_eq!(p[2].mode, "aeroelastic_1");
        assert!((p[2].wn - 30.0).abs() < 1e-9);
        assert!((p[2].zeta - 0.02).abs() < 1e-9);
        for x in &p {
            assert!(x.confidence > 0.999, "{x:?}");
        }
    }

    /// The one-pass grouping equals the definition (look up `u`, `theta`,
    /// `alpha`, `q`, then `eta_k`, `etadot_k` for k = 1, 2, ... by exact
    /// name, first match), also on names the parser must reject (`eta_01`,
    /// `eta_+2`, `eta_`), repeated names, gaps and a missing `etadot_k`.
    #[test]
    fn groups_match_the_lookup_definition() {
        fn reference(states: &[String]) -> Vec<(String, Vec<usize>)> {
            let idx = |n: &str| states.iter().position(|s| s == n);
            let pair = |a: &str, b: &str| [idx(a), idx(b)].into_iter().flatten().collect();
            let mut g = vec![
                ("phugoid".to_string(), pair("u", "theta")),
                ("short_period".to_string(), pair("alpha", "q")),
            ];
            let mut k = 1;
            while let Some(e) = idx(&format!("eta_{k}")) {
                let mut m = vec![e];
                m.extend(idx(&format!("etadot_{k}")));
                g.push((format!("aeroelastic_{k}"), m));
                k += 1;
            }
            g
        }
        let cases: Vec<Vec<&str>> = vec![
            vec![
                "u", "alpha", "theta", "q", "eta_1", "eta_2", "etadot_1", "etadot_2",
            ],
            vec!["q", "alpha", "u"],
            vec!["u", "u", "theta", "eta_1", "eta_1", "etadot_1"],
            vec!["eta_2", "etadot_2", "eta_1"],
            vec!["eta_01", "eta_+1", "eta_", "etadot_1", "eta_1", "eta_3"],
            vec!["alpha", "eta_1", "eta_2", "etadot_2", "eta_10", "etadot_10"],
            (0..24)
                .map(|i| ["eta_", "etadot_"][i % 2])
                .zip(1..)
                .map(|(p, k)| Box::leak(format!("{p}{}", k / 2 + 1).into_boxed_str()) as &str)
                .collect(),
            vec![],
        ];
        for case in cases {
            let states = names(&case);
            let got: Vec<(String, Vec<usize>)> = groups(&states)
                .iter()
                .map(|g| (g.name.clone(), g.members().to_vec()))
                .collect();
            assert_eq!(got, reference(&states), "{case:?}");
        }
    }

    /// The heap-based greedy equals its definition (every candidate sorted
    /// by participation, largest first, stable: ties in (pole, group)
    /// order), on random participations with many exact ties, zeros and
    /// fragmented capacity (real and complex poles mixed).
    #[test]
    fn greedy_matches_the_sorted_definition() {
        fn reference(
            part: &[f64],
            ng: usize,
            dims: &[usize],
            mut room: Vec<usize>,
        ) -> Vec<Option<usize>> {
            let mut cands: Vec<(f64, usize, usize)> = Vec::new();
            for (r, row) in part.chunks_exact(ng).enumerate() {
                for (g, &p) in row.iter().enumerate() {
                    cands.push((p, r, g));
                }
            }
            cands.sort_by(|a, b| b.0.total_cmp(&a.0));
            let mut assigned = vec![None; dims.len()];
            for &(_, r, g) in &cands {
                if assigned[r].is_none() && room[g] >= dims[r] {
                    assigned[r] = Some(g);
                    room[g] -= dims[r];
                }
            }
            assigned
        }
        let mut rng = crate::testutil::Lcg(12);
        for case in 0..400 {
            let ng = 2 + case % 9;
            let np = 1 + (case / 3) % 12;
            // participations from a few levels: exact ties are common
            let levels = [0.0, 0.1, 0.25, 0.5, 1.0 / 3.0];
            let part: Vec<f64> = (0..np * ng)
                .map(|_| {
                    let m = rng.mat(1, 1)[(0, 0)];
                    levels[((m.abs() * 1e6) as usize) % levels.len()]
                })
                .collect();
            let dims: Vec<usize> = (0..np)
                .map(|r| if (r + case) % 3 == 0 { 1 } else { 2 })
                .collect();
            let room: Vec<usize> = (0..ng)
                .map(|g| if (g + case) % 4 == 0 { 1 } else { 2 })
                .collect();
            assert_eq!(
                greedy(&part, ng, &dims, room.clone()),
                reference(&part, ng, &dims, room),
                "case {case}"
            );
        }
    }

    #[test]
    fn two_real_poles_in_one_group_are_suffixed() {
        let states = names(&["u", "alpha", "theta", "q"]);
        let mut a = DMatrix::<f64>::zeros(4, 4);
        a[(0, 0)] = -0.01;
        a[(0, 2)] = -32.0;
        a[(2, 0)] = 0.005;
        // overdamped short period: real poles -1 and -10
        a[(1, 1)] = -1.0;
        a[(3, 3)] = -10.0;
        a[(1, 3)] = 0.5;
        let e = eigen(&a).unwrap();
        let p = identify(&e, &states);
        let sp: Vec<&Pole> = p
            .iter()
            .filter(|x| x.mode.starts_with("short_period"))
            .collect();
        assert_eq!(sp.len(), 2);
        assert_eq!(sp[0].mode, "short_period_a");
        assert_eq!(sp[1].mode, "short_period_b");
        assert!((sp[0].re + 1.0).abs() < 1e-12 && (sp[1].re + 10.0).abs() < 1e-12);
        assert_eq!(sp[0].kind, PoleKind::Real);
        assert_eq!(sp[0].zeta, 1.0);
    }
}
