//! Shared look: palette, colours, fonts, text metrics, number formatting.

use super::*;

/// Tableau 10, a palette designed to stay distinguishable for colour-blind readers.
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(0x4E, 0x79, 0xA7), // blue
    RGBColor(0xF2, 0x8E, 0x2B), // orange
    RGBColor(0xE1, 0x57, 0x59), // red
    RGBColor(0x76, 0xB7, 0xB2), // teal
    RGBColor(0x59, 0xA1, 0x4F), // green
    RGBColor(0xED, 0xC9, 0x48), // yellow
    RGBColor(0xB0, 0x7A, 0xA1), // purple
    RGBColor(0xFF, 0x9D, 0xA7), // pink
    RGBColor(0x9C, 0x75, 0x5F), // brown
    RGBColor(0xBA, 0xB0, 0xAC), // grey
];
/// Tornado bars with a positive value.
pub(super) const POSITIVE: RGBColor = PALETTE[0];
/// Tornado bars with a negative value.
pub(super) const NEGATIVE: RGBColor = PALETTE[1];
pub(super) const TEXT: RGBColor = RGBColor(0x22, 0x22, 0x22);
pub(super) const TICK_TEXT: RGBColor = RGBColor(0x44, 0x44, 0x44);
pub(super) const AXIS: RGBColor = RGBColor(0x66, 0x66, 0x66);
pub(super) const GRID: RGBColor = RGBColor(0xE3, 0xE3, 0xE3);
pub(super) const GRID_MINOR: RGBColor = RGBColor(0xF2, 0xF2, 0xF2);
pub(super) const REFERENCE: RGBColor = RGBColor(0x55, 0x55, 0x55);
pub(super) const IMAG_AXIS: RGBColor = RGBColor(0x99, 0x99, 0x99);
pub(super) const LEGEND_BORDER: RGBColor = RGBColor(0xBB, 0xBB, 0xBB);
pub(super) const MARKER_INK: RGBColor = RGBColor(0x11, 0x11, 0x11);

pub(super) const DEFAULT_SIZE: (u32, u32) = (900, 600);
/// Smallest accepted width/height in pixels.
pub const MIN_SIZE: u32 = 200;
/// Largest accepted width/height in pixels.
pub const MAX_SIZE: u32 = 20_000;

pub(super) const TITLE_PX: f64 = 20.0;
pub(super) const DESC_PX: f64 = 15.0;
pub(super) const TICK_PX: f64 = 13.0;
pub(super) const LEGEND_PX: f64 = 13.0;
pub(super) const NOTE_PX: f64 = 12.0;
pub(super) const TICK_LEN: i32 = 5;

/// Plotters divides font sizes by 1.24 when writing SVG; undo that so the
/// constants above are the real CSS pixel sizes.
pub(super) const PLOTTERS_FONT_SCALE: f64 = 1.24;

pub(super) fn font(px: f64) -> FontDesc<'static> {
    FontDesc::new(
        FontFamily::SansSerif,
        px * PLOTTERS_FONT_SCALE,
        FontStyle::Normal,
    )
}

pub(super) fn text_style(px: f64, color: &RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
    font(px).color(color).pos(Pos::new(h, v))
}

/// Conservative estimate of the rendered width of `s` in pixels (metrics of
/// DejaVu Sans, the widest common sans-serif, so other fonts fit too).
pub(super) fn text_width(s: &str, px: f64) -> f64 {
    let em: f64 = s
        .chars()
        .map(|c| match c {
            'i' | 'j' | 'l' | '.' | ',' | ':' | ';' | '\'' | '!' | '|' | 'I' => 0.30,
            ' ' => 0.32,
            'f' | 't' | 'r' | '(' | ')' | '[' | ']' | '{' | '}' | '-' | '/' => 0.42,
            'm' | 'w' => 0.98,
            'M' | 'W' => 1.0,
            '0'..='9' => 0.64,
            c if c.is_ascii_lowercase() => 0.61,
            c if c.is_ascii_uppercase() => 0.74,
            _ => 0.70,
        })
        .sum();
    em * px
}

/// Shorten `s` with an ellipsis so that it is at most `max_w` pixels wide.
pub(super) fn fit_text(s: &str, px: f64, max_w: f64) -> String {
    if text_width(s, px) <= max_w {
        return s.to_string();
    }
    let mut out = String::new();
    for c in s.chars() {
        out.push(c);
        if text_width(&out, px) + text_width("…", px) > max_w {
            out.pop();
            break;
        }
    }
    out.push('…');
    out
}

pub(super) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Series beyond the palette size are dashed so that they stay distinguishable.
pub(super) fn dashed(i: usize) -> bool {
    (i / PALETTE.len()) % 2 == 1
}

/// `v` with `sig` significant digits, trailing zeros removed, scientific
/// notation outside [1e-3, 1e6).
pub(super) fn format_sig(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{v:.d$e}", d = sig.saturating_sub(1));
    }
    let d = (sig as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.d$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
