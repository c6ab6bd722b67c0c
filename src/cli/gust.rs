//! `flexdyn gust`: 1-cos gust peaks over a sweep of gradient distances,
//! RMS and zero-crossing rates in continuous turbulence, spectral
//! densities ([`crate::study::gust`]).

use super::paths::{dir_output, file_output, write_file};
use super::{emit, parse_speed, print_json, split_list};
use crate::analysis::turbulence::Spectrum;
use crate::study::gust::{gust_doc, GustSpec};
use crate::study::speed_unit::{parse_gust, parse_length, parse_signed_length};
use crate::Error;
use std::path::PathBuf;

/// Arguments of `flexdyn gust`.
#[derive(Debug, clap::Args)]
pub struct GustArgs {
    /// Aircraft file (TOML or JSON).
    pub file: PathBuf,
    /// Outputs, comma-separated: model outputs and accelerometers
    /// `nz(x=<length>,y=<length>)`, the mean-axis load factor `nz_cg`
    /// (e.g. `nz_cg,q_cb`).
    #[arg(long, default_value = "nz_cg")]
    pub outputs: String,
    /// Model(s): rigid, elastic, sea or all (comma-separated).
    #[arg(long, default_value = "all")]
    pub models: String,
    /// Flight speed, in the file's speed unit, or with a unit (`50kt`).
    #[arg(long)]
    pub speed: Option<String>,
    /// ISA altitude (file length unit, or `5000ft`, `1500m`): the density
    /// and the rule's gust velocity follow.
    #[arg(long, allow_hyphen_values = true)]
    pub altitude: Option<String>,
    /// Design gust velocity U_ds, upward (file speed unit, or `10ft/s`,
    /// `3m/s`); default: 14 CFR 25.341(a) at the altitude.
    #[arg(long, allow_hyphen_values = true)]
    pub u: Option<String>,
    /// The rule's flight-profile alleviation factor (without --u).
    #[arg(long, default_value_t = 1.0)]
    pub fg: f64,
    /// Gradient distances: FROM..TO (with --points) or a list `30,100,350`,
    /// in the file's length unit or with `ft`/`m`; default the rule's 30 to
    /// 350 ft.
    #[arg(long, allow_hyphen_values = true)]
    pub h: Option<String>,
    /// Number of gradient distances of a FROM..TO range, both ends included.
    #[arg(long, default_value_t = 21)]
    pub points: usize,
    /// Turbulence spectrum: von_karman or dryden.
    #[arg(long, default_value = "von_karman")]
    pub spectrum: String,
    /// RMS gust velocity of the turbulence (file speed unit or with a unit).
    #[arg(long)]
    pub sigma: Option<String>,
    /// Turbulence scale length L (file length unit or with `ft`/`m`);
    /// default 2,500 ft.
    #[arg(long)]
    pub scale: Option<String>,
    /// Lowest frequency of the spectral densities (rad/s).
    #[arg(long, default_value_t = 0.1)]
    pub wmin: f64,
    /// Highest frequency of the spectral densities (rad/s).
    #[arg(long, default_value_t = 1000.0)]
    pub wmax: f64,
    /// Print one JSON document.
    #[arg(long)]
    pub json: bool,
    /// Write the peaks (model, output, unit, h, u, peak, t_peak, rms, n0) as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the envelope, critical-gust, sweep and PSD charts (SVG) into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// The gradient distances of `--h`.
fn distances(
    text: &str,
    points: usize,
    v: &crate::vehicle::Vehicle<f64>,
) -> Result<Vec<f64>, Error> {
    if let Some((a, b)) = text.split_once("..") {
        let (a, b) = (parse_length("--h", a, v)?, parse_length("--h", b, v)?);
        if b <= a || !(2..=1000).contains(&points) {
            return Err(Error::usage(format!(
                "--h {text} --points {points}: expected FROM < TO and 2 to 1000 points"
            )));
        }
        return Ok((0..points)
            .map(|i| a + (b - a) * i as f64 / (points - 1) as f64)
            .collect());
    }
    split_list(text)
        .iter()
        .map(|s| parse_length("--h", s, v))
        .collect()
}

pub fn run(args: &GustArgs) -> Result<(), Error> {
    if let Some(p) = &args.csv {
        file_output("--csv", p)?;
    }
    if let Some(d) = &args.plot {
        dir_output("--plot", d)?;
    }
    let v = crate::load(&args.file)?;
    let mut spec = GustSpec::new(&v, split_list(&args.outputs));
    let (models, lenient) = crate::study::parse_model_list(&split_list(&args.models))?;
    spec.models = models;
    spec.lenient = lenient;
    spec.speed = args
        .speed
        .as_deref()
        .map(|s| parse_speed(s, &v))
        .transpose()?;
    spec.altitude = args
        .altitude
        .as_deref()
        .map(|s| parse_signed_length("--altitude", s, &v))
        .transpose()?;
    spec.velocity = args
        .u
        .as_deref()
        .map(|s| parse_gust("--u", s, &v))
        .transpose()?;
    spec.f_g = args.fg;
    if let Some(h) = &args.h {
        spec.h = distances(h, args.points, &v)?;
    }
    spec.turbulence.spectrum = Spectrum::parse(&args.spectrum).ok_or_else(|| {
        Error::usage(format!(
            "--spectrum: expected von_karman or dryden, found `{}`",
            crate::fmt::printable(&args.spectrum, 40)
        ))
    })?;
    if let Some(s) = &args.sigma {
        spec.turbulence.sigma = parse_gust("--sigma", s, &v)?;
    }
    if let Some(s) = &args.scale {
        spec.turbulence.scale = parse_length("--scale", s, &v)?;
    }
    spec.omega = (args.wmin, args.wmax);
    let doc = gust_doc(&v, &spec)?;
    crate::finite::check("gust", &doc, Some(&v))?;
    if let Some(p) = &args.csv {
        write_file("--csv", p, &doc.to_csv())?;
    }
    if let Some(d) = &args.plot {
        for p in doc.write_plots(d)? {
            if !args.json {
                eprintln!("wrote {}", p.display());
            }
        }
    }
    if args.json {
        print_json(&doc)
    } else {
        emit(&doc.to_text());
        Ok(())
    }
}
