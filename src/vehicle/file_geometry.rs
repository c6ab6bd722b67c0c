//! The file side of `[geometry]` and `[[modes]].shape`: serde types and
//! their conversion to [`Geometry`] / [`ModeShape`] (value checks are in
//! [`super::geometry::check`]).

use super::file::InputError;
use super::geometry::{
    AeroMethod, DerivativeSource, Flap, FlapChord, Geometry, ModeShape, Panels, Section,
    DEFAULT_PANELS,
};
use serde::Deserialize;

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub(crate) enum FileMethod {
    Vlm,
    Strip,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
pub(crate) enum FileSource {
    Geometry,
    Tables,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileGeometry {
    #[serde(default = "default_method")]
    pub(crate) method: FileMethod,
    pub(crate) derivatives: Option<FileSource>,
    pub(crate) x_ref: f64,
    #[serde(default)]
    pub(crate) mach: f64,
    pub(crate) sections: Vec<FileSection>,
    pub(crate) panels: Option<FilePanels>,
    #[serde(default)]
    pub(crate) flaps: Vec<FileFlap>,
}

fn default_method() -> FileMethod {
    FileMethod::Vlm
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileSection {
    pub(crate) y: f64,
    pub(crate) x_le: f64,
    pub(crate) chord: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FilePanels {
    pub(crate) spanwise: Option<usize>,
    pub(crate) chordwise: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileFlap {
    pub(crate) control: String,
    pub(crate) y_in: f64,
    pub(crate) y_out: f64,
    pub(crate) chord_fraction: Option<f64>,
    pub(crate) chord: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FileShape {
    pub(crate) y: Vec<f64>,
    pub(crate) x_axis: Vec<f64>,
    pub(crate) plunge: Vec<f64>,
    pub(crate) twist: Vec<f64>,
}

impl FileGeometry {
    /// The stated derivative source, if any.
    pub(crate) fn source(&self) -> Option<DerivativeSource> {
        self.derivatives.map(|d| match d {
            FileSource::Geometry => DerivativeSource::Geometry,
            FileSource::Tables => DerivativeSource::Tables,
        })
    }

    /// Convert to a [`Geometry`] with the given derivative source.
    pub(crate) fn build(
        self,
        file: &str,
        derivatives: DerivativeSource,
    ) -> Result<Geometry<f64>, InputError> {
        let err = |path: String, message: String| InputError::Field {
            file: file.into(),
            path,
            message,
        };
        let panels = match self.panels {
            None => DEFAULT_PANELS,
            Some(p) => Panels {
                spanwise: p.spanwise.unwrap_or(DEFAULT_PANELS.spanwise),
                chordwise: p.chordwise.unwrap_or(DEFAULT_PANELS.chordwise),
            },
        };
        let mut flaps = Vec::with_capacity(self.flaps.len());
        for (k, f) in self.flaps.into_iter().enumerate() {
            let chord =
                match (f.chord_fraction, f.chord) {
                    (Some(c), None) => FlapChord::Fraction(c),
                    (None, Some(c)) => FlapChord::Length(c),
                    (Some(_), Some(_)) => {
                        return Err(err(
                            format!("geometry.flaps[{k}]"),
                            "give either `chord_fraction` or `chord`, not both".into(),
                        ))
                    }
                    (None, None) => return Err(err(
                        format!("geometry.flaps[{k}].chord_fraction"),
                        "missing: give `chord_fraction` (of the local chord) or `chord` (a length)"
                            .into(),
                    )),
                };
            flaps.push(Flap {
                control: f.control,
                y_in: f.y_in,
                y_out: f.y_out,
                chord,
            });
        }
        Ok(Geometry {
            method: match self.method {
                FileMethod::Vlm => AeroMethod::Vlm,
                FileMethod::Strip => AeroMethod::Strip,
            },
            derivatives,
            x_ref: self.x_ref,
            mach: self.mach,
            sections: self
                .sections
                .into_iter()
                .map(|s| Section {
                    y: s.y,
                    x_le: s.x_le,
                    chord: s.chord,
                })
                .collect(),
            panels,
            flaps,
        })
    }
}

impl FileShape {
    /// Convert to a [`ModeShape`]; `pitch_given`: the mode has its own
    /// `pitch_slope`.
    pub(crate) fn build(self, pitch_given: bool) -> ModeShape<f64> {
        ModeShape {
            y: self.y,
            x_axis: self.x_axis,
            plunge: self.plunge,
            twist: self.twist,
            pitch_from_shape: !pitch_given,
        }
    }
}
