//! Export of a model's `A, B, C, D` with state, input and output names and
//! units: JSON, CSV, a MATLAB Level-5 MAT-file and a python-control module.
//!
//! Every form carries the same [`ExportDoc`]. Matrices are row-major lists
//! of rows in JSON and Python, column-major in the MAT-file (MATLAB's own
//! layout); in CSV one row per matrix entry
//! (`matrix,row,column,row_name,column_name,value`).
//!
//! The MAT-file writer is ours (about 100 lines): `matio-rs` needs the C
//! library matio, and the pure-Rust crates were young or read-only
//! (`matfile`) when this was written. It writes the uncompressed Level-5
//! format of the MathWorks "MAT-File Format" document: a 128-byte header,
//! then one `miMATRIX` element per variable (double matrices, char rows and
//! cell rows of char), each sub-element padded to 8 bytes.

use crate::model::{ModelKind, StateSpace};
use crate::vehicle::Vehicle;
use serde::{Deserialize, Serialize};

/// A named quantity with its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Named {
    pub name: String,
    pub unit: String,
}

/// The exported model: `xdot = A x + B u`, `y = C x + D u`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportDoc {
    pub aircraft: String,
    pub model: ModelKind,
    /// Unit system of the file (`us` or `si`).
    pub units: String,
    /// Flight speed (`speed_unit`) and density (`density_unit`) of the model.
    pub speed: f64,
    pub speed_unit: String,
    pub density: f64,
    pub density_unit: String,
    pub states: Vec<Named>,
    pub inputs: Vec<Named>,
    pub outputs: Vec<Named>,
    /// Row-major: `A[i][j]` couples state `j` into the rate of state `i`.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
}

/// Unit of a state or output named as flexdyn names them.
fn unit_of(name: &str, speed_unit: &str, length_unit: &str) -> String {
    if let Some(u) = crate::model::signal_unit(name, speed_unit, length_unit) {
        return u;
    }
    match name {
        n if n.starts_with("etadot_") => "1/s (modal rate)".into(),
        n if n.starts_with("eta_") => "- (modal coordinate)".into(),
        _ => "-".into(),
    }
}

/// A Python string literal (double quotes; backslash, quote and
/// non-printable characters escaped).
fn py_str(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '\\' => out.push_str("\\\\"),
            '"' => out.push_str("\\\""),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A Python float literal (non-finite values as `float("nan")` etc.).
fn py_float(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        format!("float(\"{x}\")")
    }
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// A matrix of the export with its name and its row and column names.
type Block<'a> = (&'static str, &'a Vec<Vec<f64>>, &'a [Named], &'a [Named]);

impl ExportDoc {
    /// The export of model `m` of aircraft `v`.
    pub fn new(v: &Vehicle<f64>, m: &StateSpace<f64>) -> Self {
        let su = v.units.speed();
        let named = |names: &[String], input: bool| {
            names
                .iter()
                .map(|n| Named {
                    name: n.clone(),
                    unit: if input {
                        crate::model::gust::input_unit(n, su)
                    } else {
                        unit_of(n, su, v.units.length())
                    },
                })
                .collect()
        };
        Self {
            aircraft: v.name.clone(),
            model: m.kind,
            units: v.units.name().to_string(),
            speed: m.speed,
            speed_unit: su.to_string(),
            density: m.density,
            density_unit: v.units.density().to_string(),
            states: named(&m.states, false),
            inputs: named(&m.inputs, true),
            outputs: named(&m.outputs, false),
            a: rows(&m.a),
            b: rows(&m.b),
            c: rows(&m.c),
            d: rows(&m.d),
        }
    }

    /// The four matrices with their row and column names.
    fn blocks(&self) -> [Block<'_>; 4] {
        [
            ("A", &self.a, &self.states, &self.states),
            ("B", &self.b, &self.states, &self.inputs),
            ("C", &self.c, &self.outputs, &self.states),
            ("D", &self.d, &self.outputs, &self.inputs),
        ]
    }

    /// Pretty JSON (keys `A`, `B`, `C`, `D` as lists of rows): python-control
    /// loads it with `control.ss(*(json.load(open(f))[k] for k in "ABCD"))`.
    pub fn to_json(&self) -> String {
        // Serializing plain numbers and strings cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// One row per matrix entry: `matrix,row,column,row_name,column_name,value`
    /// (0-based indices; values printed with full round-trip precision).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("matrix,row,column,row_name,column_name,value\n");
        for (name, m, rn, cn) in self.blocks() {
            for (i, row) in m.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    s.push_str(&format!(
                        "{name},{i},{j},{},{},{x:e}\n",
                        rn[i].name, cn[j].name
                    ));
                }
            }
        }
        s
    }

    /// A Python module defining `A, B, C, D` (lists of rows), the names and
    /// units, and `sys()`, which returns `control.ss(A, B, C, D)` with the
    /// state, input and output names (python-control 0.9 or newer).
    pub fn to_python(&self) -> String {
        let list = |m: &Vec<Vec<f64>>| {
            let rows: Vec<String> = m
                .iter()
                .map(|r| {
                    let xs: Vec<String> = r.iter().map(|x| py_float(*x)).collect();
                    format!("    [{}],", xs.join(", "))
                })
                .collect();
            format!("[\n{}\n]", rows.join("\n"))
        };
        let names = |v: &[Named]| {
            let xs: Vec<String> = v.iter().map(|n| py_str(&n.name)).collect();
            format!("[{}]", xs.join(", "))
        };
        let units = |v: &[Named]| {
            let xs: Vec<String> = v.iter().map(|n| py_str(&n.unit)).collect();
            format!("[{}]", xs.join(", "))
        };
        format!(
            "\"\"\"flexdyn export: {aircraft}, {model} model at {speed} {su}, density {rho} {du}.\n\n\
             xdot = A x + B u, y = C x + D u. Load with python-control:\n\n    \
             import control, this_module as m\n    sys = control.ss(m.A, m.B, m.C, m.D)  # or m.sys()\n\"\"\"\n\n\
             aircraft = {pa}\nmodel = {pm}\nspeed = {ps}\nspeed_unit = {psu}\n\
             density = {prho}\ndensity_unit = {pdu}\n\n\
             states = {sn}\nstate_units = {suu}\ninputs = {inn}\ninput_units = {inu}\n\
             outputs = {on}\noutput_units = {ou}\n\n\
             A = {a}\n\nB = {b}\n\nC = {c}\n\nD = {d}\n\n\n\
             def sys():\n    \"\"\"control.ss(A, B, C, D) with the state, input and output names.\"\"\"\n    \
             import control\n\n    return control.ss(A, B, C, D, states=states, inputs=inputs, outputs=outputs)\n",
            aircraft = self.aircraft.replace(['"', '\\'], "'"),
            model = self.model.name(),
            pa = py_str(&self.aircraft),
            pm = py_str(self.model.name()),
            ps = py_float(self.speed),
            psu = py_str(&self.speed_unit),
            prho = py_float(self.density),
            pdu = py_str(&self.density_unit),
            speed = self.speed,
            su = self.speed_unit,
            rho = self.density,
            du = self.density_unit,
            sn = names(&self.states),
            suu = units(&self.states),
            inn = names(&self.inputs),
            inu = units(&self.inputs),
            on = names(&self.outputs),
            ou = units(&self.outputs),
            a = list(&self.a),
            b = list(&self.b),
            c = list(&self.c),
            d = list(&self.d),
        )
    }

    /// A MATLAB Level-5 MAT-file with the variables `A, B, C, D` (double),
    /// `states, inputs, outputs, state_units, input_units, output_units`
    /// (1-by-n cell arrays of char rows), `aircraft`, `model`, `speed_unit`,
    /// `density_unit` (char rows), `speed`, `density` (double scalars). In
    /// MATLAB: `s = load(f); sys = ss(s.A, s.B, s.C, s.D, 'StateName',
    /// s.states, 'InputName', s.inputs, 'OutputName', s.outputs)`.
    pub fn to_mat(&self) -> Vec<u8> {
        let mut out = mat::header(&format!(
            "MATLAB 5.0 MAT-file, written by flexdyn {}: {} {} model",
            env!("CARGO_PKG_VERSION"),
            self.aircraft,
            self.model.name()
        ));
        for (name, m, _, _) in self.blocks() {
            let ncols = m.first().map_or(0, Vec::len);
            mat::double(&mut out, name, m.len(), ncols, |i, j| m[i][j]);
        }
        let cells = [
            ("states", &self.states, false),
            ("inputs", &self.inputs, false),
            ("outputs", &self.outputs, false),
            ("state_units", &self.states, true),
            ("input_units", &self.inputs, true),
            ("output_units", &self.outputs, true),
        ];
        for (var, list, unit) in cells {
            let texts: Vec<&str> = list
                .iter()
                .map(|n| {
                    if unit {
                        n.unit.as_str()
                    } else {
                        n.name.as_str()
                    }
                })
                .collect();
            mat::cell_of_chars(&mut out, var, &texts);
        }
        for (var, text) in [
            ("aircraft", self.aircraft.as_str()),
            ("model", self.model.name()),
            ("speed_unit", self.speed_unit.as_str()),
            ("density_unit", self.density_unit.as_str()),
        ] {
            mat::element(&mut out, MI_MATRIX, &mat::chars(var, text));
        }
        mat::double(&mut out, "speed", 1, 1, |_, _| self.speed);
        mat::double(&mut out, "density", 1, 1, |_, _| self.density);
        out
    }
}

const MI_MATRIX: u32 = 14;

/// Level-5 MAT-file building blocks (little endian).
mod mat {
    const MI_INT8: u32 = 1;
    const MI_UINT16: u32 = 4;
    const MI_INT32: u32 = 5;
    const MI_UINT32: u32 = 6;
    const MI_DOUBLE: u32 = 9;
    const MX_CELL: u32 = 1;
    const MX_CHAR: u32 = 4;
    const MX_DOUBLE: u32 = 6;

    /// 116 bytes of text, 8 bytes of subsystem offset (none), version
    /// 0x0100 and the endian indicator "IM" (written little endian).
    pub(super) fn header(text: &str) -> Vec<u8> {
        let mut h: Vec<u8> = text.bytes().filter(u8::is_ascii).take(116).collect();
        h.resize(116, b' ');
        h.extend([0u8; 8]);
        h.extend(0x0100u16.to_le_bytes());
        h.extend(*b"IM");
        h
    }

    /// Tag (type, byte count) and data, padded to a multiple of 8 bytes.
    pub(super) fn element(out: &mut Vec<u8>, ty: u32, data: &[u8]) {
        out.extend(ty.to_le_bytes());
        out.extend((data.len() as u32).to_le_bytes());
        out.extend(data);
        out.resize(out.len().next_multiple_of(8), 0);
    }

    /// Array flags, dimensions and name: the start of every miMATRIX.
    fn matrix_head(class: u32, rows: usize, cols: usize, name: &str) -> Vec<u8> {
        let mut m = Vec::new();
        let flags: Vec<u8> = class.to_le_bytes().into_iter().chain([0u8; 4]).collect();
        element(&mut m, MI_UINT32, &flags);
        let dims: Vec<u8> = [rows as i32, cols as i32]
            .iter()
            .flat_map(|d| d.to_le_bytes())
            .collect();
        element(&mut m, MI_INT32, &dims);
        element(&mut m, MI_INT8, name.as_bytes());
        m
    }

    /// A real double matrix, data column-major.
    pub(super) fn double(
        out: &mut Vec<u8>,
        name: &str,
        rows: usize,
        cols: usize,
        at: impl Fn(usize, usize) -> f64,
    ) {
        let mut m = matrix_head(MX_DOUBLE, rows, cols, name);
        let data: Vec<u8> = (0..cols)
            .flat_map(|j| (0..rows).map(move |i| (i, j)))
            .flat_map(|(i, j)| at(i, j).to_le_bytes())
            .collect();
        element(&mut m, MI_DOUBLE, &data);
        element(out, super::MI_MATRIX, &m);
    }

    /// A 1-by-n char row (UTF-16 code units), as miMATRIX contents.
    pub(super) fn chars(name: &str, text: &str) -> Vec<u8> {
        let units: Vec<u16> = text.encode_utf16().collect();
        let mut m = matrix_head(MX_CHAR, 1, units.len(), name);
        let data: Vec<u8> = units.iter().flat_map(|u| u.to_le_bytes()).collect();
        element(&mut m, MI_UINT16, &data);
        m
    }

    /// A 1-by-n cell array of char rows (cells are unnamed miMATRIX elements).
    pub(super) fn cell_of_chars(out: &mut Vec<u8>, name: &str, texts: &[&str]) {
        let mut m = matrix_head(MX_CELL, 1, texts.len(), name);
        for t in texts {
            element(&mut m, super::MI_MATRIX, &chars("", t));
        }
        element(out, super::MI_MATRIX, &m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimal reader of what `to_mat` writes (double and char matrices,
    /// cells): an independent walk over tags, sizes and padding.
    fn read_mat(bytes: &[u8]) -> Vec<(String, usize, usize, Vec<f64>)> {
        let u32_at = |b: &[u8], k: usize| u32::from_le_bytes(b[k..k + 4].try_into().unwrap());
        assert_eq!(&bytes[126..128], b"IM");
        assert_eq!(u16::from_le_bytes([bytes[124], bytes[125]]), 0x0100);
        let mut k = 128;
        let mut vars = Vec::new();
        while k < bytes.len() {
            assert_eq!(u32_at(bytes, k), 14, "miMATRIX expected at {k}");
            let n = u32_at(bytes, k + 4) as usize;
            let body = &bytes[k + 8..k + 8 + n];
            // flags (16 bytes), dims (8 + 8), name (8 + padded)
            let class = body[8];
            let rows = u32_at(body, 24) as usize;
            let cols = u32_at(body, 28) as usize;
            let name_len = u32_at(body, 36) as usize;
            let name = String::from_utf8(body[40..40 + name_len].to_vec()).unwrap();
            let data_at = 40 + name_len.next_multiple_of(8);
            let mut values = Vec::new();
            if class == 6 {
                assert_eq!(u32_at(body, data_at), 9);
                let nb = u32_at(body, data_at + 4) as usize;
                for c in body[data_at + 8..data_at + 8 + nb].chunks(8) {
                    values.push(f64::from_le_bytes(c.try_into().unwrap()));
                }
            }
            vars.push((name, rows, cols, values));
            k += 8 + n.next_multiple_of(8);
        }
        vars
    }

    #[test]
    fn mat_file_holds_the_matrices_column_major() {
        let v = crate::load("studies/maewing1.toml").unwrap();
        let m = crate::model::assemble(&v, ModelKind::Elastic).unwrap();
        let doc = ExportDoc::new(&v, &m);
        let bytes = doc.to_mat();
        let vars = read_mat(&bytes);
        let a = vars.iter().find(|x| x.0 == "A").unwrap();
        assert_eq!((a.1, a.2), (m.a.nrows(), m.a.ncols()));
        // Column-major, bit for bit.
        for j in 0..m.a.ncols() {
            for i in 0..m.a.nrows() {
                assert_eq!(a.3[j * m.a.nrows() + i], m.a[(i, j)]);
            }
        }
        let d = vars.iter().find(|x| x.0 == "D").unwrap();
        assert_eq!((d.1, d.2), (m.d.nrows(), m.d.ncols()));
        let names: Vec<&str> = vars.iter().map(|x| x.0.as_str()).collect();
        for n in ["B", "C", "states", "inputs", "outputs", "speed", "density"] {
            assert!(names.contains(&n), "{n} missing");
        }
        let speed = vars.iter().find(|x| x.0 == "speed").unwrap();
        assert_eq!(speed.3, vec![85.3]);
    }

    #[test]
    fn json_and_csv_round_trip() {
        let v = crate::load("studies/maewing1.toml").unwrap();
        let m = crate::model::assemble(&v, ModelKind::Sea).unwrap();
        let doc = ExportDoc::new(&v, &m);
        let back: ExportDoc = serde_json::from_str(&doc.to_json()).unwrap();
        assert_eq!(back, doc);
        let csv = doc.to_csv();
        let mut n = 0;
        for line in csv.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            let (i, j): (usize, usize) = (f[1].parse().unwrap(), f[2].parse().unwrap());
            let x: f64 = f[5].parse().unwrap();
            let (mat, rn, cn) = match f[0] {
                "A" => (&m.a, &m.states, &m.states),
                "B" => (&m.b, &m.states, &m.inputs),
                "C" => (&m.c, &m.outputs, &m.states),
                _ => (&m.d, &m.outputs, &m.inputs),
            };
            assert_eq!(x, mat[(i, j)], "{line}");
            assert_eq!((f[3], f[4]), (rn[i].as_str(), cn[j].as_str()));
            n += 1;
        }
        assert_eq!(n, m.a.len() + m.b.len() + m.c.len() + m.d.len());
        assert_eq!(doc.states[1].unit, "rad");
    }
}
