//! Realistic sample charts for visual inspection.

use super::tests::{linspace, step};
use super::*;

/// Realistic examples of every chart, written to `target/plot-samples/`
/// for visual inspection.
#[test]
fn write_samples() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/plot-samples");
    let save = |name: &str, svg: Result<String, PlotError>| {
        write_svg(dir.join(name), &svg.unwrap()).unwrap();
    };

    // Step responses of three models.
    let t = linspace(0.0, 8.0, 400);
    let resp = |label: &str, k: f64, z: f64, w: f64, zf: f64, wf: f64, a: f64| {
        let y = t
            .iter()
            .map(|&t| {
                let wd = w * (1.0 - z * z).sqrt();
                let wdf = wf * (1.0 - zf * zf).sqrt();
                k * (1.0 - (-z * w * t).exp() * (wd * t).cos())
                    + a * (-zf * wf * t).exp() * (wdf * t).sin()
            })
            .collect();
        Series::new(label, t.clone(), y)
    };
    save(
        "step_response.svg",
        line_chart(
            &Axes::new(
                "Pitch-rate response to a 1° elevator step",
                "time [s]",
                "pitch rate q [deg/s]",
            )
            .hline(0.0),
            &[
                resp("rigid", 2.0, 0.45, 3.0, 0.1, 20.0, 0.0),
                resp("quasi-static flexible", 1.8, 0.40, 2.7, 0.1, 20.0, 0.0),
                resp(
                    "dynamic flexible (12 modes)",
                    1.8,
                    0.40,
                    2.7,
                    0.05,
                    18.0,
                    0.35,
                ),
            ],
        ),
    );

    // V-g and V-f diagrams.
    let v = linspace(40.0, 260.0, 23);
    let modes = [
        ("1st wing bending", 2.1, -0.02, 0.01, 0.0),
        ("1st wing torsion", 6.8, -0.03, -0.25, 0.0),
        ("2nd wing bending", 9.5, -0.025, 0.06, 0.12),
        ("fuselage bending", 4.2, -0.015, -0.005, 0.0),
    ];
    let vg: Vec<Series> = modes
        .iter()
        .map(|&(l, _, g0, slope, bump)| {
            let g = v
                .iter()
                .map(|&v| {
                    let s = (v - 40.0) / 220.0;
                    g0 + slope * s * s + bump * (s * 3.0).powi(4) / 81.0 * 3.0
                })
                .collect();
            Series::new(l, v.clone(), g)
        })
        .collect();
    save(
        "v_g.svg",
        line_chart(
            &Axes::new(
                "V-g diagram",
                "true airspeed [m/s]",
                "structural damping g [-]",
            )
            .hline(0.0)
            .points(),
            &vg,
        ),
    );
    let vf: Vec<Series> = modes
        .iter()
        .map(|&(l, f0, ..)| {
            let f = v
                .iter()
                .map(|&v| f0 * (1.0 - 0.0004 * (v - 40.0) * f0 / 6.8))
                .collect();
            Series::new(l, v.clone(), f)
        })
        .collect();
    save(
        "v_f.svg",
        line_chart(
            &Axes::new("V-f diagram", "true airspeed [m/s]", "frequency [Hz]").points(),
            &vf,
        ),
    );

    // Bode magnitude, log x.
    let w: Vec<f64> = linspace(-1.0, 2.5, 300)
        .into_iter()
        .map(|e| 10f64.powf(e))
        .collect();
    let bode = |label: &str, wn: f64, z: f64, wf: f64, zf: f64| {
        let m = w
            .iter()
            .map(|&w| {
                let a = num_complex::Complex64::new(wn * wn - w * w, 2.0 * z * wn * w);
                let b = num_complex::Complex64::new(wf * wf - w * w, 2.0 * zf * wf * w);
                20.0 * (wn * wn / a.norm() * (1.0 + 0.3 * wf * wf / b.norm())).log10()
            })
            .collect();
        Series::new(label, w.clone(), m)
    };
    save(
        "bode.svg",
        line_chart(
            &Axes::new(
                "Elevator to pitch rate",
                "frequency [rad/s]",
                "magnitude [dB]",
            )
            .log_x(),
            &[
                bode("rigid", 3.0, 0.5, 1e3, 1.0),
                bode("flexible", 2.8, 0.45, 20.0, 0.03),
            ],
        ),
    );

    // Root locus over speed with a flutter crossing.
    let s = linspace(0.0, 1.0, 25);
    let locus = |label: &str, re: &dyn Fn(f64) -> f64, im: &dyn Fn(f64) -> f64| {
        Series::new(
            label,
            s.iter().map(|&s| re(s)).collect(),
            s.iter().map(|&s| im(s)).collect(),
        )
    };
    let branches = [
        locus("short period", &|s| -1.5 - 2.5 * s, &|s| 1.5 + 3.0 * s),
        locus("1st wing bending", &|s| -0.8 - 2.0 * s * s, &|s| {
            13.0 + 4.0 * s
        }),
        locus("1st wing torsion", &|s| -1.0 + 2.2 * s * s, &|s| {
            42.0 - 18.0 * s
        }),
        locus("2nd wing bending", &|s| -1.2 - 0.5 * s, &|s| 58.0 - 4.0 * s),
    ];
    save(
        "root_locus.svg",
        root_locus(
            &Axes::new(
                "Root locus, V = 40 … 260 m/s",
                "real part [1/s]",
                "imaginary part [rad/s]",
            )
            .endpoint_labels("V = 40 m/s", "V = 260 m/s"),
            &branches,
            &[Marker::new("flutter, V = 215 m/s", 0.0, 30.0)],
        ),
    );

    // Grouped bars.
    let cats: Vec<String> = [
        "short period",
        "phugoid",
        "1st bending",
        "1st torsion",
        "2nd bending",
        "fin bending",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    save(
        "residues.svg",
        bar_chart(
            &Axes::new(
                "Impulse residue by mode and control surface",
                "mode",
                "|residue| [deg/s]",
            ),
            &cats,
            &[
                ("elevator".into(), vec![4.2, 0.8, 1.1, 0.4, 0.2, 0.05]),
                ("aileron".into(), vec![0.1, 0.05, 2.3, 1.6, 0.7, 0.3]),
                ("rudder".into(), vec![0.02, 0.01, 0.4, 0.2, 0.1, 1.9]),
            ],
        ),
    );
    let long: Vec<String> = (1..=14)
        .map(|i| format!("mode {i} (coupled bending-torsion)"))
        .collect();
    save(
        "residues_long_labels.svg",
        bar_chart(
            &Axes::new("Long category names", "", "residue [-]"),
            &long,
            &[
                (
                    "flap 1".into(),
                    (0..14).map(|i| (i as f64 * 0.7).sin()).collect(),
                ),
                (
                    "flap 2".into(),
                    (0..14).map(|i| (i as f64 * 0.4).cos()).collect(),
                ),
            ],
        ),
    );

    // Tornado with 20 rows, sorted by magnitude.
    let params = [
        "wing bending stiffness EI",
        "wing torsional stiffness GJ",
        "elastic axis position",
        "CG position",
        "aileron mass balance",
        "engine pylon stiffness",
        "fuel mass",
        "tip mass",
        "structural damping",
        "Mach number",
        "altitude",
        "lift-curve slope",
        "aerodynamic centre",
        "flap hinge stiffness",
        "fuselage EI",
        "tail mass",
        "payload mass",
        "wing sweep",
        "dihedral",
        "control-system delay",
    ];
    let mut rows: Vec<(String, f64)> = params
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let v = 40.0 / (1.0 + i as f64) * if i % 3 == 1 { -1.0 } else { 1.0 };
            (p.to_string(), v)
        })
        .collect();
    rows.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    let (labels, values): (Vec<String>, Vec<f64>) = rows.into_iter().unzip();
    save(
        "tornado.svg",
        tornado(
            &Axes::new(
                "Flutter-speed sensitivity (±10 % parameter change)",
                "change in flutter speed [m/s]",
                "",
            ),
            &labels,
            &values,
        ),
    );

    // Many series: dashed second cycle, legend outside.
    let many: Vec<Series> = (0..14)
        .map(|i| {
            let x = linspace(0.0, 10.0, 100);
            let y = x
                .iter()
                .map(|x| (x * 0.5 + i as f64 * 0.3).sin() + i as f64 * 0.2)
                .collect();
            Series::new(format!("case {}", i + 1), x, y)
        })
        .collect();
    save(
        "many_series.svg",
        line_chart(
            &Axes::new("Fourteen load cases", "time [s]", "load factor [g]"),
            &many,
        ),
    );

    // Degenerate range and NaN gaps.
    let mut gap = step("gapped response", 0.3, 2.0);
    for i in 60..70 {
        gap.y[i] = f64::NAN;
    }
    save(
        "degenerate.svg",
        line_chart(
            &Axes::new("Constant signal and a NaN gap", "time [s]", "value [-]"),
            &[
                Series::new("constant", linspace(0.0, 10.0, 11), vec![1.0; 11]),
                gap,
            ],
        ),
    );

    // Edge cases: constant signal, small canvas, narrow log range, tiny/huge numbers.
    save(
        "constant.svg",
        line_chart(
            &Axes::new("Constant signal", "time [s]", "value [-]"),
            &[Series::new(
                "constant",
                linspace(0.0, 10.0, 11),
                vec![1.0; 11],
            )],
        ),
    );
    save(
        "small.svg",
        line_chart(
            &Axes::new("V-g, 420x300", "V [m/s]", "g [-]")
                .size(420, 300)
                .hline(0.0),
            &vg[..2],
        ),
    );
    let x = linspace(2.0, 8.0, 50);
    save(
        "loglog_narrow.svg",
        line_chart(
            &Axes::new("Narrow log-log range", "x [-]", "y [-]")
                .log_x()
                .log_y(),
            &[Series::new(
                "y = x^2",
                x.clone(),
                x.iter().map(|x| x * x).collect(),
            )],
        ),
    );
    let x = linspace(0.0, 3e6, 50);
    save(
        "sci_ticks.svg",
        line_chart(
            &Axes::new(
                "Scientific tick labels",
                "stiffness [N/m]",
                "compliance [m/N]",
            ),
            &[Series::new(
                "c",
                x.clone(),
                x.iter().map(|x| 1e-5 / (1.0 + x / 1e6)).collect(),
            )],
        ),
    );
}
