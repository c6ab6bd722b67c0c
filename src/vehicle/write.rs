//! Writing a vehicle as an aircraft file (TOML): what `flexdyn aero
//! --write` produces, a complete file with tables (and the geometry, with
//! `derivatives = "tables"`).

use super::{names, Air, FlapChord, MassSpec, Vehicle};
use std::fmt::Write;

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

/// An inline table `{ KEY = value, .. }` of a lateral table's rows.
fn inline(rows: &[names::Coefficient], values: &[&f64]) -> String {
    let items: Vec<String> = rows
        .iter()
        .zip(values)
        .map(|(c, x)| format!("{} = {x:?}", c.key))
        .collect();
    format!("{{ {} }}", items.join(", "))
}

/// The vehicle as TOML text (values in full precision).
pub fn to_toml(v: &Vehicle<f64>, header: &str) -> String {
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let q = |x: &str| format!("{x:?}");
    let _ = writeln!(s, "name = {}", q(&v.name));
    let _ = writeln!(s, "units = {}", q(v.units.name()));
    let rates = match v.elastic_rates {
        super::RateConvention::PerV => "per_V",
        super::RateConvention::PerQhat => "per_qhat",
    };
    let _ = writeln!(s, "elastic_rates = {}\n", q(rates));
    let r = &v.reference;
    let _ = writeln!(
        s,
        "[reference]\narea = {:?}\nchord = {:?}\nspan = {:?}\n",
        r.area, r.chord, r.span
    );
    let mut inertias = match &v.six_dof {
        Some(sd) => format!(
            "ixx = {:?}\nizz = {:?}\nixz = {:?}\n",
            sd.ixx, sd.izz, sd.ixz
        ),
        None => String::new(),
    };
    if let Some(x) = v.mass.x_cg {
        inertias.push_str(&format!("x_cg = {x:?}\n"));
    }
    let _ = match v.mass.mass {
        MassSpec::Weight(w) => writeln!(
            s,
            "[mass]\nweight = {w:?}\niyy = {:?}\n{inertias}",
            v.mass.iyy
        ),
        MassSpec::Mass(m) => writeln!(
            s,
            "[mass]\nmass = {m:?}\niyy = {:?}\n{inertias}",
            v.mass.iyy
        ),
    };
    let gravity = match v.flight.gravity {
        Some(g) => format!("gravity = {g:?}\n"),
        None => String::new(),
    };
    let _ = match v.flight.air {
        Air::Altitude(h) => writeln!(
            s,
            "[flight]\nspeed = {:?}\naltitude = {h:?}\n{gravity}",
            v.flight.speed
        ),
        Air::Density(d) => writeln!(
            s,
            "[flight]\nspeed = {:?}\ndensity = {d:?}\n{gravity}",
            v.flight.speed
        ),
    };
    if let Some(sd) = &v.six_dof {
        let axes = match sd.axes {
            super::Axes::Stability => "stability",
            super::Axes::Body => "body",
        };
        let _ = writeln!(
            s,
            "[six_dof]\naxes = {}\nalpha0_deg = {:?}\ntheta0_deg = {:?}\naltitude = {}\nheading = {}\n",
            q(axes),
            sd.alpha0_deg,
            sd.theta0_deg,
            sd.altitude,
            sd.heading
        );
        let _ = writeln!(s, "[lateral]");
        for (c, x) in names::LATERAL.iter().zip(sd.lateral.coefficients()) {
            let _ = writeln!(s, "{} = {x:?}", c.key);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "[rigid]");
    for (c, x) in names::RIGID.iter().zip(v.rigid.coefficients()) {
        let _ = writeln!(s, "{} = {x:?}", c.key);
    }
    let _ = writeln!(s);
    if let Some(g) = &v.gust {
        let _ = writeln!(s, "[gust]");
        for (c, x) in names::CONTROL.iter().zip(g.coefficients()) {
            let _ = writeln!(s, "{} = {x:?}", c.key);
        }
        if let Some(l) = &g.lateral {
            let _ = writeln!(
                s,
                "lateral = {}",
                inline(names::CONTROL_LATERAL, &l.coefficients())
            );
        }
        let _ = writeln!(s);
    }
    for c in &v.controls {
        let _ = writeln!(s, "[[controls]]\nname = {}", q(&c.name));
        if let Some(d) = &c.description {
            let _ = writeln!(s, "description = {}", q(d));
        }
        for (c, x) in names::CONTROL.iter().zip(c.coefficients()) {
            let _ = writeln!(s, "{} = {x:?}", c.key);
        }
        if let Some(l) = &c.lateral {
            let sym = match c.symmetry {
                super::Symmetry::Symmetric => "symmetric",
                super::Symmetry::Antisymmetric => "antisymmetric",
                super::Symmetry::Single => "single",
            };
            let _ = writeln!(
                s,
                "symmetry = {}\nlateral = {}",
                q(sym),
                inline(names::CONTROL_LATERAL, &l.coefficients())
            );
        }
        let _ = writeln!(s, "min_deg = {:?}\nmax_deg = {:?}\n", c.min_deg, c.max_deg);
    }
    for m in &v.modes {
        let _ = writeln!(s, "[[modes]]\nname = {}", q(&m.name));
        for (c, x) in names::MODE.iter().zip(m.coefficients()) {
            // the gust rows belong to a [gust] table
            if c.presence != names::Presence::Gust || v.gust.is_some() {
                let _ = writeln!(s, "{} = {x:?}", c.key);
            }
        }
        for (k, (c, x)) in names::MODE_ARRAYS.iter().zip(m.arrays()).enumerate() {
            let end = if k + 1 == names::MODE_ARRAYS.len() {
                ""
            } else {
                "\n"
            };
            let _ = write!(s, "{} = {}{end}", c.key, list(x));
        }
        let _ = writeln!(s);
        if let Some(p) = m.pitch_slope {
            let _ = writeln!(s, "pitch_slope = {p:?}");
        }
        if let Some(sh) = &m.shape {
            let _ = writeln!(
                s,
                "shape = {{ y = {}, x_axis = {}, plunge = {}, twist = {} }}",
                list(&sh.y),
                list(&sh.x_axis),
                list(&sh.plunge),
                list(&sh.twist)
            );
        }
        if let Some(sym) = m.symmetry {
            let sym = match sym {
                super::ModeSymmetry::Symmetric => "symmetric",
                super::ModeSymmetry::Antisymmetric => "antisymmetric",
            };
            let _ = writeln!(s, "symmetry = {}", q(sym));
        }
        if let Some(l) = &m.lateral {
            let _ = writeln!(
                s,
                "lateral = {}",
                inline(names::MODE_LATERAL, &l.coefficients())
            );
        }
        s.push('\n');
    }
    if let Some(geo) = &v.geometry {
        let _ = writeln!(
            s,
            "[geometry]\nmethod = {}\nderivatives = \"tables\"\nx_ref = {:?}\nmach = {:?}\nsections = [",
            q(geo.method.name()),
            geo.x_ref,
            geo.mach
        );
        for sec in &geo.sections {
            let _ = writeln!(
                s,
                "  {{ y = {:?}, x_le = {:?}, chord = {:?} }},",
                sec.y, sec.x_le, sec.chord
            );
        }
        let _ = writeln!(
            s,
            "]\npanels = {{ spanwise = {}, chordwise = {} }}\n",
            geo.panels.spanwise, geo.panels.chordwise
        );
        for f in &geo.flaps {
            let chord = match f.chord {
                FlapChord::Fraction(c) => format!("chord_fraction = {c:?}"),
                FlapChord::Length(c) => format!("chord = {c:?}"),
            };
            let _ = writeln!(
                s,
                "[[geometry.flaps]]\ncontrol = {}\ny_in = {:?}\ny_out = {:?}\n{chord}\n",
                q(&f.control),
                f.y_in,
                f.y_out
            );
        }
    }
    for l in &v.loads {
        let _ = writeln!(
            s,
            "[[loads]]\nname = {}\n{}unit = {}\nper_mode = {}\n",
            q(&l.name),
            l.description
                .as_ref()
                .map_or(String::new(), |d| format!("description = {}\n", q(d))),
            q(&l.unit),
            list(&l.per_mode)
        );
    }
    for f in &v.feedback {
        let names: Vec<String> = f.control_names.iter().map(|c| q(c)).collect();
        let _ = writeln!(
            s,
            "[[feedback]]\noutput = {}\ncontrols = [{}]\nblend = {}\ngain = {:?}\n",
            q(&f.output),
            names.join(", "),
            list(&f.blend),
            f.gain
        );
    }
    s
}
