//! `flexdyn aero FILE [--json] [--write OUT.toml] [--plot DIR]`: the
//! derivatives the aero layer derives from an aircraft's geometry, beside
//! the file's own tables where it has them.

use crate::aero::{apply, derivatives, AeroDerivatives, Options};
use crate::study::Table;
use crate::vehicle::names::{self, Coefficient};
use crate::vehicle::{file::load_tabulated, DerivativeSource, Vehicle};
use crate::Error;
use serde_json::{json, Value};
use std::path::Path;

/// One derived number beside the file's tabulated value.
struct Compared {
    name: String,
    derived: f64,
    tabulated: f64,
}

impl Compared {
    fn rel(&self) -> Option<f64> {
        (self.tabulated != 0.0).then(|| (self.derived - self.tabulated) / self.tabulated.abs())
    }
}

/// Run the command.
pub fn run(
    file: &Path,
    json_out: bool,
    write: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(), Error> {
    let tab = load_tabulated(file)?;
    let mut v = tab.vehicle.clone();
    let Some(g) = v.geometry.as_mut() else {
        return Err(Error::usage(format!(
            "{}: no [geometry] section: nothing to derive (README \"Geometry\")",
            file.display()
        )));
    };
    g.derivatives = DerivativeSource::Geometry;
    // modes without shapes (their tables come from elsewhere): the rigid
    // and flap derivatives only
    let bare = crate::aero::without_shapeless_modes(&v);
    let modes_skipped = bare.is_some() && !v.modes.is_empty();
    if modes_skipped && write.is_some() {
        return Err(Error::usage(format!(
            "--write: the modes of {} have no shapes, so the aero layer derives no modal              tables and the written file would lose them",
            file.display()
        )));
    }
    let v = bare.unwrap_or(v);
    let d = derivatives(&v, Options { lateral: true })?;
    let derived_v = apply(&v, &d);
    let compared = compare(&derived_v, &tab.vehicle, &tab.given);
    if let Some(out) = write {
        let header = format!(
            "Written by `flexdyn aero {} --write`: the tables are the aero layer's ({} method, {} x {} panels per half-wing).",
            file.display(),
            d.method.name(),
            v.geometry.as_ref().map_or(0, |g| g.panels.spanwise),
            v.geometry.as_ref().map_or(0, |g| g.panels.chordwise),
        );
        let text = crate::vehicle::write::to_toml(&derived_v, &header);
        std::fs::write(out, text).map_err(|e| Error::Write {
            path: out.display().to_string(),
            message: e.to_string(),
        })?;
        if !json_out {
            eprintln!("wrote {}", out.display());
        }
    }
    if let Some(dir) = plot {
        for p in write_plots(&derived_v, &d, dir)? {
            if !json_out {
                eprintln!("wrote {}", p.display());
            }
        }
    }
    let note = modes_skipped.then(|| {
        format!(
            "note: the {} modes have no shapes: the lattice gives the rigid and flap derivatives only; the modal tables stay the file's\n",
            tab.vehicle.n_modes()
        )
    });
    if json_out {
        let mut doc = to_json(&derived_v, &d, &compared);
        if let (Some(n), Some(o)) = (&note, doc.as_object_mut()) {
            o.insert(
                "note".into(),
                json!(n.trim_start_matches("note: ").trim_end()),
            );
        }
        super::print_json(&doc)
    } else {
        super::emit(&to_text(&derived_v, &d, &compared));
        if let Some(n) = note {
            super::emit(&n);
        }
        Ok(())
    }
}

fn compare(derived: &Vehicle<f64>, raw: &Vehicle<f64>, given: &[String]) -> Vec<Compared> {
    let mask = derived.derived_mask();
    let mut raw_vals = std::collections::HashMap::new();
    raw.map_fields(&mut |p, x| {
        raw_vals.insert(p.name(), *x);
    });
    let mut out = Vec::new();
    derived.map_fields(&mut |p, x| {
        let name = p.name();
        if mask.is_derived(p) && given.contains(&name) {
            if let Some(t) = raw_vals.get(&name) {
                out.push(Compared {
                    name,
                    derived: *x,
                    tabulated: *t,
                });
            }
        }
    });
    out
}

fn to_json(v: &Vehicle<f64>, d: &AeroDerivatives<f64>, cmp: &[Compared]) -> Value {
    let g = v.geometry.as_ref();
    let h: Vec<Vec<f64>> = (0..d.induced_drag.h.nrows())
        .map(|i| {
            (0..d.induced_drag.h.ncols())
                .map(|j| d.induced_drag.h[(i, j)])
                .collect()
        })
        .collect();
    json!({
        "aircraft": v.name,
        "units": v.units.name(),
        "speed": v.flight.speed,
        "density": v.density(),
        "elastic_rates": match v.elastic_rates { crate::vehicle::RateConvention::PerV => "per_V", crate::vehicle::RateConvention::PerQhat => "per_qhat" },
        "method": d.method.name(),
        "lattice": {"spanwise": g.map(|g| g.panels.spanwise), "chordwise": g.map(|g| g.panels.chordwise), "strips_per_half_wing": d.lattice.ns},
        "rigid": derived_rows(names::RIGID, v.rigid.coefficients()),
        "controls": d.controls.iter().map(|c| json!({"name": c.name, "CL": c.cl, "CM": c.cm, "CD": c.cd})).collect::<Vec<_>>(),
        "modes": d.modes.iter().zip(&v.modes).map(|(m, vm)| {
            let mut row = derived_rows(names::MODE, vm.coefficients());
            for (c, x) in names::MODE_ARRAYS.iter().zip([&m.cq_eta, &m.cq_etadot, &m.cq_delta]) {
                row.insert(c.key.into(), json!(x));
            }
            row.insert("name".into(), json!(m.name));
            row.insert("pitch_slope".into(), json!(m.pitch_slope));
            Value::Object(row)
        }).collect::<Vec<_>>(),
        "induced_drag": {"inputs": d.induced_drag.inputs, "H": h, "g": d.induced_drag.g, "c": d.induced_drag.c},
        "trim_alpha": d.trim_alpha,
        "lateral": {
            "normalization": "moments by qbar S b; CQ_p, CQ_r by qbar S cbar; rates per p b/2V, r b/2V (the modes' etadot per the elastic-rate convention)",
            "Cl_p": d.rigid.roll_p,
            "Cl_r": d.rigid.roll_r,
            "Cn_p": d.rigid.yaw_p,
            "controls": d.controls.iter().map(|c| json!({"name": c.name, "Cl_antisymmetric": c.roll_antisymmetric, "Cn_antisymmetric": c.yaw_antisymmetric})).collect::<Vec<_>>(),
            "modes": d.modes.iter().map(|m| json!({"name": m.name, "Cl_eta": m.roll_eta, "Cl_etadot": m.roll_etadot, "Cn_eta": m.yaw_eta, "Cn_etadot": m.yaw_etadot, "CQ_p": m.cq_p, "CQ_r": m.cq_r})).collect::<Vec<_>>(),
        },
        "tabulated": cmp.iter().map(|c| json!({"name": c.name, "derived": c.derived, "tabulated": c.tabulated, "relative_difference": c.rel()})).collect::<Vec<_>>(),
    })
}

/// The rows of a table that the aero layer derives ([`Presence::Table`]),
/// by key.
fn derived_rows(table: &[Coefficient], values: Vec<&f64>) -> serde_json::Map<String, Value> {
    table
        .iter()
        .zip(values)
        .filter(|(c, _)| c.presence.derivable())
        .map(|(c, x)| (c.key.to_string(), json!(x)))
        .collect()
}

/// The keys of a table's derived rows.
fn derived_keys(table: &[Coefficient]) -> impl Iterator<Item = String> + '_ {
    table
        .iter()
        .filter(|c| c.presence.derivable())
        .map(|c| c.key.to_string())
}

fn f(x: f64) -> String {
    format!("{x:.4}")
}

fn to_text(v: &Vehicle<f64>, d: &AeroDerivatives<f64>, cmp: &[Compared]) -> String {
    let g = v.geometry.as_ref();
    let mut s = format!(
        "{}: derivatives from the geometry ({} method, {} strips x {} panels per half-wing); per rad, \
         rigid rates per q cbar/2V, elastic rates per {}\n\n",
        v.name,
        d.method.name(),
        d.lattice.ns,
        g.map_or(0, |g| g.panels.chordwise),
        match v.elastic_rates {
            crate::vehicle::RateConvention::PerV => "rate/V",
            crate::vehicle::RateConvention::PerQhat => "rate cbar/2V",
        }
    );
    let r = &d.rigid;
    let t = Table {
        header: derived_keys(names::RIGID)
            .chain(["Cl_p", "Cl_r", "Cn_p"].map(String::from))
            .collect(),
        rows: vec![names::RIGID
            .iter()
            .zip(v.rigid.coefficients())
            .filter(|(c, _)| c.presence.derivable())
            .map(|(_, x)| f(*x))
            .chain([r.roll_p, r.roll_r, r.yaw_p].map(|x| x.map_or("-".into(), f)))
            .collect()],
    };
    s.push_str(&format!("Rigid\n{}\n\n", t.to_text()));
    let t = Table {
        header: [
            "control",
            "CL",
            "CM",
            "CD (trim)",
            "Cl (antisym.)",
            "Cn (antisym.)",
        ]
        .map(String::from)
        .to_vec(),
        rows: d
            .controls
            .iter()
            .map(|c| {
                vec![
                    c.name.clone(),
                    f(c.cl),
                    f(c.cm),
                    format!("{:.5}", c.cd),
                    c.roll_antisymmetric.map_or("-".into(), f),
                    c.yaw_antisymmetric
                        .map_or("-".into(), |x| format!("{x:.5}")),
                ]
            })
            .collect(),
    };
    s.push_str(&format!(
        "Controls (CD: induced drag at the rigid trim alpha {:.4} rad; antisymmetric: right trailing \
         edge down, Cn the yawing moment of induced drag there)\n{}\n\n",
        d.trim_alpha,
        t.to_text()
    ));
    let t = Table {
        header: std::iter::once("mode".to_string())
            .chain(derived_keys(names::MODE))
            .chain(["Cl_eta", "Cn_eta", "pitch_slope"].map(String::from))
            .collect(),
        rows: d
            .modes
            .iter()
            .zip(&v.modes)
            .map(|(m, vm)| {
                std::iter::once(m.name.clone())
                    .chain(
                        names::MODE
                            .iter()
                            .zip(vm.coefficients())
                            .filter(|(c, _)| c.presence.derivable())
                            .map(|(_, x)| f(*x)),
                    )
                    .chain([
                        f(m.roll_eta),
                        m.yaw_eta.map_or("-".into(), |x| format!("{x:.5}")),
                        f(m.pitch_slope),
                    ])
                    .collect()
            })
            .collect(),
    };
    if !d.modes.is_empty() {
        s.push_str(&format!("Modes\n{}\n\n", t.to_text()));
    }
    let mode_tables: &[(&str, usize)] = match d.modes.is_empty() {
        true => &[],
        false => &[
            ("CQ_eta (row i: mode i, column j: due to eta_j)", 0),
            ("CQ_etadot", 1),
            ("CQ_delta (columns: controls)", 2),
        ],
    };
    for &(title, get) in mode_tables {
        let rows = d
            .modes
            .iter()
            .map(|m| {
                let vals = match get {
                    0 => &m.cq_eta,
                    1 => &m.cq_etadot,
                    _ => &m.cq_delta,
                };
                std::iter::once(m.name.clone())
                    .chain(vals.iter().map(|x| f(*x)))
                    .collect()
            })
            .collect();
        let ncol = if get == 2 {
            d.controls.len()
        } else {
            d.modes.len()
        };
        let mut header = vec!["mode".to_string()];
        header.extend((0..ncol).map(|j| {
            if get == 2 {
                d.controls[j].name.clone()
            } else {
                format!("j = {}", j + 1)
            }
        }));
        s.push_str(&format!(
            "{title}\n{}\n\n",
            Table { header, rows }.to_text()
        ));
    }
    if !cmp.is_empty() {
        let t = Table {
            header: ["derivative", "derived", "tabulated", "relative difference"]
                .map(String::from)
                .to_vec(),
            rows: cmp
                .iter()
                .map(|c| {
                    vec![
                        c.name.clone(),
                        f(c.derived),
                        f(c.tabulated),
                        c.rel()
                            .map_or("-".into(), |x| format!("{:+.1} %", 100.0 * x)),
                    ]
                })
                .collect(),
        };
        s.push_str(&format!("Beside the file's tables\n{}\n\n", t.to_text()));
    }
    s.push_str(&format!(
        "Induced drag C_Di = x^T H x (Trefftz plane), x = [{}]: H diagonal {}\n",
        d.induced_drag.inputs.join(", "),
        (0..d.induced_drag.h.nrows())
            .map(|i| format!("{:.4}", d.induced_drag.h[(i, i)]))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    s
}

fn write_plots(
    v: &Vehicle<f64>,
    d: &AeroDerivatives<f64>,
    dir: &Path,
) -> Result<Vec<std::path::PathBuf>, Error> {
    use crate::report::{aero_plot, plot::write_svg};
    let err = |e: crate::report::plot::PlotError| Error::usage(format!("plot: {e}"));
    let mut out = Vec::new();
    let mut put = |name: &str, svg: String| -> Result<(), Error> {
        let p = dir.join(name);
        write_svg(&p, &svg).map_err(|e| Error::Write {
            path: p.display().to_string(),
            message: e.to_string(),
        })?;
        out.push(p);
        Ok(())
    };
    put("planform.svg", aero_plot::planform(v, d).map_err(err)?)?;
    let rigid = |n: &str| n == "alpha" || d.controls.iter().any(|c| c.name == n);
    put(
        "loading_rigid.svg",
        aero_plot::loadings(
            v,
            d,
            &rigid,
            &format!("{}: spanwise loading of alpha and the flaps", v.name),
        )
        .map_err(err)?,
    )?;
    if !v.modes.is_empty() {
        let modes = |n: &str| n.starts_with("eta:");
        put(
            "loading_modes.svg",
            aero_plot::loadings(
                v,
                d,
                &modes,
                &format!("{}: spanwise loading of the mode twists (eta)", v.name),
            )
            .map_err(err)?,
        )?;
    }
    Ok(out)
}
