//! Parsing of aircraft and study files: TOML or JSON text into one JSON
//! value tree (JSON duplicate keys rejected, as TOML rejects them), the
//! unknown-key walk with nearest-name hints, and deserialization into serde
//! types with messages in the file's terms (never Rust type names).

use super::file::{FileFormat, InputError};
use std::path::Path;

/// A section of the schema: its valid keys (the field names of its serde
/// struct, [`fields_of`]: the struct is the one place they are written)
/// and, for keys that hold a table or an array of tables, the schema of
/// that child.
pub(crate) struct Section {
    pub keys: fn() -> &'static [&'static str],
    pub children: &'static [(&'static str, &'static Section)],
}

/// The field names of a serde struct, as its derived `Deserialize` declares
/// them (what `deny_unknown_fields` accepts): read by asking the struct to
/// deserialize itself from a deserializer that records the names it is
/// given and stops.
pub(crate) fn fields_of<T: serde::de::DeserializeOwned>() -> &'static [&'static str] {
    use serde::de::{Error as _, Visitor};
    #[derive(Debug)]
    struct Stop;
    impl std::fmt::Display for Stop {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("field names recorded")
        }
    }
    impl std::error::Error for Stop {}
    impl serde::de::Error for Stop {
        fn custom<M: std::fmt::Display>(_: M) -> Self {
            Stop
        }
    }
    struct Names<'a>(&'a mut &'static [&'static str]);
    impl<'de> serde::Deserializer<'de> for Names<'_> {
        type Error = Stop;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop::custom(""))
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Stop> {
            *self.0 = fields;
            Err(Stop)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
            bytes byte_buf option unit unit_struct newtype_struct seq tuple
            tuple_struct map enum identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    // always `Err(Stop)`: the names are what we came for
    let _ = T::deserialize(Names(&mut fields));
    fields
}

/// Nearest valid key for a hint, if one is close enough: at most a third
/// of the key's letters edited (at least one), never a full replacement
/// (`a` gets no `CL` hint), case ignored.
pub(crate) fn nearest<'a>(key: &str, valid: &[&'a str]) -> Option<&'a str> {
    let lower = key.to_ascii_lowercase();
    valid
        .iter()
        .map(|v| {
            let d = strsim::levenshtein(&lower, &v.to_ascii_lowercase());
            (d, *v)
        })
        .filter(|(d, v)| {
            let shorter = lower.chars().count().min(v.chars().count());
            *d <= 1.max(shorter / 3) && *d < shorter
        })
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| v)
}

/// Keys that hold an array of tables (`[[controls]]`, `[[response]]`, ...)
/// in the aircraft and study schemas; every other key with a child schema
/// holds one table.
const ARRAY_TABLES: &[&str] = &[
    "controls",
    "modes",
    "feedback",
    "loads",
    "sections",
    "flaps",
    "paper",
    "paper_derivatives",
    "transfer",
    "response",
    "variables",
    "constraints",
    "linear",
    "residuals",
];

fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "true or false",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "text",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "a table",
    }
}

/// Walk a parsed document against a schema: the first unknown key is an
/// error (with a hint only for a close key of the same table), and so is a
/// value of the wrong shape where a table or an array of tables belongs.
pub(crate) fn check_keys(
    file: &str,
    value: &serde_json::Value,
    section: &Section,
    prefix: &str,
) -> Result<(), InputError> {
    let serde_json::Value::Object(map) = value else {
        return Ok(()); // the caller checked the shape
    };
    let shape = |path: &str, want: &str, found: &serde_json::Value| InputError::Field {
        file: file.to_string(),
        path: path.to_string(),
        message: format!("expected {want}, found {}", json_kind(found)),
    };
    for (key, child) in map {
        let shown = crate::fmt::printable(key, 60);
        let path = if prefix.is_empty() {
            shown.clone()
        } else {
            format!("{prefix}.{shown}")
        };
        let keys = (section.keys)();
        if !keys.contains(&key.as_str()) {
            let hint = match nearest(key, keys) {
                Some(n) => format!(" (did you mean `{n}`?)"),
                None => format!("; valid keys here: {}", keys.join(", ")),
            };
            return Err(InputError::UnknownKey {
                file: file.to_string(),
                path,
                hint,
            });
        }
        if let Some((_, sub)) = section.children.iter().find(|(k, _)| k == key) {
            if ARRAY_TABLES.contains(&key.as_str()) {
                let serde_json::Value::Array(items) = child else {
                    return Err(shape(
                        &path,
                        &format!("an array of tables `[[{key}]]`"),
                        child,
                    ));
                };
                for (i, item) in items.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    if !item.is_object() {
                        return Err(shape(&p, "a table", item));
                    }
                    check_keys(file, item, sub, &p)?;
                }
            } else {
                if !child.is_object() {
                    return Err(shape(&path, &format!("a table `[{key}]`"), child));
                }
                check_keys(file, child, sub, &path)?;
            }
        }
    }
    Ok(())
}

/// A parser's error: its full message (with the source line, for TOML)
/// and its reason with the position only.
struct ParseFailure {
    message: String,
    reason: String,
}

/// Line and column (1-based, in characters) of byte offset `at` of `text`.
fn position(text: &str, at: usize) -> (usize, usize) {
    let before = text.get(..at).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Parse TOML or JSON text into a JSON value tree (TOML NaN/inf become
/// strings `"nan"`/`"inf"` so that the finiteness check can name them).
pub(crate) fn parse_tree(
    file: &str,
    text: &str,
    format: Option<FileFormat>,
) -> Result<(serde_json::Value, FileFormat), InputError> {
    let try_toml = |text: &str| -> Result<serde_json::Value, ParseFailure> {
        let table: toml::Table = toml::from_str(text).map_err(|e| {
            let reason = crate::fmt::printable(e.message().trim(), 200);
            ParseFailure {
                message: e.to_string(),
                reason: match e.span() {
                    Some(span) => {
                        let (line, col) = position(text, span.start);
                        format!("{reason} (at line {line}, column {col})")
                    }
                    None => reason,
                },
            }
        })?;
        Ok(toml_to_json(toml::Value::Table(table)))
    };
    // serde_json's messages quote no source text: "expected value at line
    // 1 column 1"
    let try_json = |text: &str| -> Result<serde_json::Value, ParseFailure> {
        serde_json::from_str::<Strict>(text)
            .map(|s| s.0)
            .map_err(|e| ParseFailure {
                message: e.to_string(),
                reason: e.to_string(),
            })
    };
    let syntax = |format: &'static str, f: ParseFailure| InputError::Syntax {
        file: file.into(),
        format,
        message: f.message,
        reason: f.reason,
    };
    match format {
        Some(FileFormat::Toml) => try_toml(text)
            .map(|v| (v, FileFormat::Toml))
            .map_err(|f| syntax("TOML", f)),
        Some(FileFormat::Json) => try_json(text)
            .map(|v| (v, FileFormat::Json))
            .map_err(|f| syntax("JSON", f)),
        None => match try_json(text) {
            Ok(v) => Ok((v, FileFormat::Json)),
            Err(_) => try_toml(text)
                .map(|v| (v, FileFormat::Toml))
                .map_err(|f| syntax("TOML or JSON", f)),
        },
    }
}

fn toml_to_json(v: toml::Value) -> serde_json::Value {
    use serde_json::Value as J;
    match v {
        toml::Value::String(s) => J::String(s),
        toml::Value::Integer(i) => J::from(i),
        toml::Value::Float(f) => serde_json::Number::from_f64(f)
            .map(J::Number)
            .unwrap_or_else(|| J::String(format!("{f}"))),
        toml::Value::Boolean(b) => J::Bool(b),
        toml::Value::Datetime(d) => J::String(d.to_string()),
        toml::Value::Array(a) => J::Array(a.into_iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => {
            J::Object(t.into_iter().map(|(k, v)| (k, toml_to_json(v))).collect())
        }
    }
}

/// A JSON value parsed with duplicate keys rejected (serde_json keeps the
/// last one silently; TOML rejects them, and so do we for JSON).
struct Strict(serde_json::Value);

impl<'de> serde::Deserialize<'de> for Strict {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> serde::de::Visitor<'de> for StrictVisitor {
    type Value = serde_json::Value;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_i64<E>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E>(self, v: f64) -> Result<Self::Value, E> {
        Ok(serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, Into::into))
    }
    fn visit_str<E>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_string<E>(self, v: String) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_unit<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(Strict(v)) = a.next_element()? {
            out.push(v);
        }
        Ok(out.into())
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut a: A) -> Result<Self::Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(k) = a.next_key::<String>()? {
            if out.contains_key(&k) {
                return Err(serde::de::Error::custom(format!(
                    "duplicate key `{}` (a key may appear once per table, as in TOML)",
                    crate::fmt::printable(&k, 60)
                )));
            }
            let Strict(v) = a.next_value()?;
            out.insert(k, v);
        }
        Ok(out.into())
    }
}

/// What serde's name of an expected type means in a file.
fn expected_in_words(e: &str) -> String {
    let e = e.trim();
    match e {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number (0 or more)".into(),
        "i64" | "i32" => "a whole number".into(),
        "a string" | "a path string" | "path string" => "text in quotes".into(),
        "a sequence" => "an array".into(),
        "a boolean" => "true or false".into(),
        "a map" | "map" => "a table".into(),
        _ if e.starts_with("struct ") => "a table".into(),
        _ if e.starts_with("tuple struct") => "an array".into(),
        _ => crate::fmt::printable(e, 80),
    }
}

/// What serde's description of a found value means in a file.
fn found_in_words(f: &str) -> String {
    let f = f.trim();
    let tick = |s: &str| s.trim_matches('`').to_string();
    if let Some(x) = f.strip_prefix("floating point ") {
        format!("the number {}", tick(x))
    } else if let Some(x) = f.strip_prefix("integer ") {
        format!("the number {}", tick(x))
    } else if let Some(x) = f.strip_prefix("string ") {
        format!("the text {}", crate::fmt::printable(x, 60))
    } else if let Some(x) = f.strip_prefix("boolean ") {
        tick(x)
    } else {
        match f {
            "map" => "a table".into(),
            "sequence" => "an array".into(),
            "unit value" | "null" => "nothing (null)".into(),
            other => crate::fmt::printable(other, 60),
        }
    }
}

/// A serde error message in the file's terms: `expected a number, found a
/// table` instead of `invalid type: map, expected f64`.
fn in_words(inner: &str) -> String {
    if let Some(rest) = inner.strip_prefix("invalid type: ") {
        if let Some((found, expected)) = rest.rsplit_once(", expected ") {
            return format!(
                "expected {}, found {}",
                expected_in_words(expected),
                found_in_words(found)
            );
        }
    }
    if let Some(rest) = inner.strip_prefix("invalid value: ") {
        if let Some((found, expected)) = rest.rsplit_once(", expected ") {
            return format!(
                "expected {}, found {}",
                expected_in_words(expected),
                found_in_words(found)
            );
        }
    }
    if let Some(rest) = inner.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            return format!("expected {}, found {n} values", expected_in_words(expected));
        }
    }
    crate::fmt::printable(inner, 200)
}

/// Deserialize a checked tree into serde type `D`, mapping serde's errors
/// to [`InputError::Field`] with the dotted path and a message in the
/// file's terms.
pub(crate) fn deserialize_tree<D: serde::de::DeserializeOwned>(
    file: &str,
    tree: serde_json::Value,
) -> Result<D, InputError> {
    serde_path_to_error::deserialize::<_, D>(tree).map_err(|e| {
        let mut path = crate::fmt::printable(&e.path().to_string(), 120);
        let inner = e.inner().to_string();
        let message = if let Some(rest) = inner.strip_prefix("missing field `") {
            let field = rest.split('`').next().unwrap_or("");
            path = if path == "." || path.is_empty() {
                field.to_string()
            } else {
                format!("{path}.{field}")
            };
            "missing (required)".to_string()
        } else if inner
            .strip_prefix("invalid type: string \"")
            .and_then(|r| r.split('"').next())
            .and_then(|x| x.parse::<f64>().ok())
            .is_some_and(|x| !x.is_finite())
        {
            "expected a finite number, found NaN or infinity".to_string()
        } else {
            in_words(&inner)
        };
        InputError::Field {
            file: file.into(),
            path,
            message,
        }
    })
}

/// Read an aircraft or study file through the bounded reader
/// ([`super::input::read_bounded`], [`super::input::FILE_LIMIT`]); the
/// error names it.
pub(crate) fn read_text(path: &Path) -> Result<String, InputError> {
    read_named(
        path,
        &crate::fmt::printable(&path.display().to_string(), 200),
    )
}

/// [`read_text`], the error naming the file `name` (the server names a
/// file as its client wrote it, not by its canonical path).
pub(crate) fn read_named(path: &Path, name: &str) -> Result<String, InputError> {
    super::input::read_bounded(path, super::input::FILE_LIMIT, "aircraft and study files").map_err(
        |e| InputError::Io {
            file: name.to_string(),
            message: match e {
                // the Io message says "cannot read the file" itself
                super::input::ReadError::Io(m) => m,
                other => other.to_string(),
            },
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn syntax_errors_have_a_reason_without_the_source_line() {
        let text = "name = \"x\"\nroot:$6$SECRET:19000:0:99999:7:::\n";
        let e = parse_tree("f", text, None).unwrap_err();
        // the full message quotes the line (the CLI shows it) ...
        assert!(e.to_string().contains("SECRET"), "{e}");
        // ... the reason does not, and gives the position
        let quiet = e.without_source().to_string();
        assert!(!quiet.contains("SECRET"), "{quiet}");
        assert!(
            quiet.starts_with("f: not valid TOML or JSON: ") && quiet.contains("line 2, column"),
            "{quiet}"
        );
        let e = parse_tree("f.json", "{\"a\": SECRET}", Some(FileFormat::Json)).unwrap_err();
        let quiet = e.without_source().to_string();
        assert!(
            !quiet.contains("SECRET") && quiet.contains("line 1 column"),
            "{quiet}"
        );
        assert_eq!(position("ab\ncdé\nf", 7), (2, 4));
        assert_eq!(position("abc", 0), (1, 1));
    }
}
