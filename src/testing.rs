//! Deterministic random aircraft for tests, benchmarks and examples (cargo
//! feature `testing`, which they enable; not part of a normal build).
//!
//! [`random_aircraft_toml`] writes an aircraft file (the crate's own TOML
//! schema) with mAEWing1's reference, mass, flight condition, rigid and
//! control data (paper Tables 3 and 6) and `n` random elastic modes;
//! [`random_aircraft`] parses it with [`crate::parse`], so every
//! generated aircraft is also validated like a user's file, and the same text
//! can be written to disk for the command line.
//!
//! Why here rather than in `tests/common` and `benches/common`: integration
//! tests, benchmarks and examples are separate crates, and a single
//! definition compiled with the library is the only way all of them get the
//! same aircraft without copying the generator (or `#[path]` includes) into
//! each of them.
//!
//! The modes follow the scheme of `tests/gradients_random.rs` (frequencies
//! spread over 4-30 Hz, derivatives of the size of the paper's Table C), with
//! the modal cross-couplings `CQ_eta[j]`, `CQ_etadot[j]` decaying like
//! `1 / (1 + |i - j|)`, so that the coupling a mode sees grows only
//! logarithmically with the number of modes and 100-mode aircraft stay
//! aircraft-like (a few flutter crossings in 30-160 kt, not hundreds).

use crate::vehicle::{FileFormat, InputError, Vehicle};
use std::fmt::Write;

/// SplitMix64 (Steele, Lea and Flood 2014): a small, well-mixed,
/// deterministic generator; [`Rng::uniform`] draws in `[-1, 1)`.
#[derive(Debug, Clone)]
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-1, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    /// A column-major `r x c` matrix of uniform draws.
    pub fn matrix(&mut self, r: usize, c: usize) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(r, c, |_, _| self.uniform())
    }
}

/// The mode counts of the size-scaling benchmark (`benches/scaling.rs`).
pub const SCALING_SIZES: [usize; 5] = [3, 10, 25, 50, 100];

/// TOML text of a random aircraft with `n` modes (`n >= 1`), reproducible
/// from `seed`.
pub fn random_aircraft_toml(n: usize, seed: u64) -> String {
    let mut rng = Rng(seed ^ (n as u64).wrapping_mul(0x2545_F491_4F6C_DD1D));
    let mut s = String::new();
    // Writing to a String cannot fail; the results are ignored.
    let _ = write!(
        s,
        r#"# Random aircraft for tests and benchmarks (flexdyn::testing), {n} modes, seed {seed}:
# mAEWing1's rigid data (AIAA 2018-3425 Tables 3 and 6), random modes.
name = "random-{n}"
units = "us"
elastic_rates = "per_V"

[reference]
area = 11.55
chord = 1.312
span = 10.0

[mass]
weight = 14.7
iyy = 0.3983

[flight]
speed = 85.3
altitude = 1000.0

[rigid]
CL_alpha = 4.59
CL_q = 4.13
CM_alpha = -0.16
CM_q = -1.85
CD_0 = 0.0
CD_alpha = 0.0
CD_q = 0.0
"#
    );
    let controls = [
        ("delta_1", 0.77, 0.021),
        ("delta_2", 0.61, -0.048),
        ("delta_3", 0.50, -0.20),
        ("delta_4", 0.43, -0.31),
    ];
    for (name, cl, cm) in controls {
        let _ = write!(
            s,
            "\n[[controls]]\nname = \"{name}\"\nCL = {cl:?}\nCD = 0.0\nCM = {cm:?}\n"
        );
    }
    let list = |v: &[f64]| {
        let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", items.join(", "))
    };
    for i in 0..n {
        let freq = 4.0 + 26.0 * (i as f64 + 0.5 * (rng.uniform() + 1.0)) / n as f64;
        let cl_eta = rng.uniform();
        let cl_etadot = 0.5 * rng.uniform();
        let cm_eta = 0.5 * rng.uniform();
        let cm_etadot = 0.5 * rng.uniform();
        let cq_alpha = 0.5 * rng.uniform();
        let cq_q = 0.5 * rng.uniform();
        let decay = |j: usize| 1.0 / (1.0 + i.abs_diff(j) as f64);
        let cq_eta: Vec<f64> = (0..n).map(|j| 0.2 * decay(j) * rng.uniform()).collect();
        let cq_etadot: Vec<f64> = (0..n).map(|j| 0.2 * decay(j) * rng.uniform()).collect();
        let cq_delta: Vec<f64> = (0..controls.len()).map(|_| 0.1 * rng.uniform()).collect();
        let slope = 0.3 * rng.uniform();
        let _ = write!(
            s,
            "\n[[modes]]\nname = \"mode {k}\"\nfrequency_hz = {freq:?}\ndamping = 0.02\n\
             generalized_mass = 0.08333333333333333\nCL_eta = {cl_eta:?}\n\
             CL_etadot = {cl_etadot:?}\nCM_eta = {cm_eta:?}\nCM_etadot = {cm_etadot:?}\n\
             CQ_alpha = {cq_alpha:?}\nCQ_q = {cq_q:?}\nCQ_eta = {}\nCQ_etadot = {}\n\
             CQ_delta = {}\npitch_slope = {slope:?}\n",
            list(&cq_eta),
            list(&cq_etadot),
            list(&cq_delta),
            k = i + 1,
        );
    }
    s
}

/// The random aircraft of [`random_aircraft_toml`], parsed and validated.
pub fn random_aircraft(n: usize, seed: u64) -> Result<Vehicle<f64>, InputError> {
    crate::parse(
        &format!("random-{n}.toml"),
        &random_aircraft_toml(n, seed),
        Some(FileFormat::Toml),
    )
}

/// Every aircraft file shipped in this repository (`studies/` and its
/// `geri`, `maewing1` and `maewing2` folders, TOML or JSON) that loads as an
/// aircraft, with its path, sorted by path; study files and the GeRi
/// mode-shape table do not load as aircraft and are skipped. For the tests
/// that must hold on every shipped aircraft (the paths are this checkout's,
/// fixed when the crate is compiled).
pub fn shipped_aircraft() -> std::io::Result<Vec<(std::path::PathBuf, Vehicle<f64>)>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [
        "studies",
        "studies/geri",
        "studies/maewing1",
        "studies/maewing2",
    ] {
        for entry in std::fs::read_dir(root.join(dir))? {
            let p = entry?.path();
            if matches!(
                p.extension().and_then(|x| x.to_str()),
                Some("toml" | "json")
            ) {
                files.push(p);
            }
        }
    }
    files.sort();
    Ok(files
        .into_iter()
        .filter_map(|f| {
            let v = crate::load(&f).ok()?;
            Some((f, v))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_valid_and_sized() {
        for n in [1, 3, 10] {
            let a = random_aircraft(n, 7).expect("valid aircraft");
            let b = random_aircraft(n, 7).expect("valid aircraft");
            assert_eq!(a, b, "same seed, same aircraft");
            assert_eq!(a.n_modes(), n);
            // registry: 28 rigid/control parameters + (10 + 2n + 4 + 1) per mode
            assert_eq!(a.params().len(), 28 + n * (15 + 2 * n));
        }
        assert_ne!(
            random_aircraft(3, 1).expect("valid"),
            random_aircraft(3, 2).expect("valid")
        );
    }
}
