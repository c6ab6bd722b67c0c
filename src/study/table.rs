//! A small table value rendered as aligned text (comfy-table) or Markdown.

use comfy_table::presets::{ASCII_MARKDOWN, UTF8_FULL_CONDENSED};
use comfy_table::{ContentArrangement, Table as Comfy};

/// Header and rows of strings.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    fn render(&self, preset: &str) -> String {
        let mut t = Comfy::new();
        t.load_preset(preset)
            .set_content_arrangement(ContentArrangement::Disabled)
            .set_header(self.header.clone());
        for r in &self.rows {
            t.add_row(r.clone());
        }
        t.to_string()
    }
    /// Aligned plain text for a terminal.
    pub fn to_text(&self) -> String {
        self.render(UTF8_FULL_CONDENSED)
    }
    /// A GitHub-flavoured Markdown table.
    pub fn to_markdown(&self) -> String {
        self.render(ASCII_MARKDOWN)
    }
    /// CSV (fields quoted when needed).
    pub fn to_csv(&self) -> String {
        let q = |s: &String| {
            if s.contains([',', '"', '\n']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.clone()
            }
        };
        let mut out = String::new();
        for r in std::iter::once(&self.header).chain(&self.rows) {
            out.push_str(&r.iter().map(q).collect::<Vec<_>>().join(","));
            out.push('\n');
        }
        out
    }
}
