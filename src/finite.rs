//! The crate-wide finite-results check: every number of a result document
//! must be finite before anything is printed or written (a NaN or an
//! infinity is never passed off as a result; serde_json would print it as
//! `null`).
//!
//! [`first_non_finite`] walks any `Serialize` document with a serializer
//! that records the dotted path of the value it is at (`models[2].
//! derivatives.controls[0].CL`) and stops at the first non-finite `f64`.
//! [`check`] turns a find into a [`NonFiniteResult`] error, with the inputs
//! of extreme magnitude named as the likely cause.

use serde::ser::{self, Serialize};
use std::fmt;

/// A result that is not a number: nothing was printed or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{document}: `{quantity}` is {value}, not a finite number ({cause}); nothing was written")]
pub struct NonFiniteResult {
    /// The document (`analyze`, `study results`, ...).
    pub document: String,
    /// Dotted path of the first non-finite value.
    pub quantity: String,
    pub value: f64,
    /// The likely cause: the inputs of extreme magnitude, if any.
    pub cause: String,
}

/// Path and value of the first non-finite number of `doc`, if any.
pub fn first_non_finite<T: Serialize + ?Sized>(doc: &T) -> Option<(String, f64)> {
    let mut w = Walker { path: Vec::new() };
    match doc.serialize(&mut w) {
        Err(Stop::Found(path, x)) => Some((path, x)),
        _ => None,
    }
}

/// `Ok` when every number of `doc` is finite; else a typed error naming the
/// document, the quantity and, where `v` has inputs of extreme magnitude,
/// those inputs.
pub fn check<T: Serialize + ?Sized>(
    document: &str,
    doc: &T,
    v: Option<&crate::Vehicle<f64>>,
) -> Result<(), NonFiniteResult> {
    let Some((quantity, value)) = first_non_finite(doc) else {
        return Ok(());
    };
    Err(NonFiniteResult {
        document: document.to_string(),
        quantity,
        value,
        cause: v.map(extreme_inputs).unwrap_or_default(),
    })
}

/// The inputs whose magnitude is outside `[1e-6, 1e6]` (zero excepted),
/// most extreme first, as a clause for the error message.
fn extreme_inputs(v: &crate::Vehicle<f64>) -> String {
    let mut odd: Vec<(f64, String)> = v
        .params()
        .into_iter()
        .filter(|p| p.value != 0.0 && !(1e-6..=1e6).contains(&p.value.abs()))
        .map(|p| {
            (
                p.value.abs().log10().abs(),
                format!("{} = {}", p.name, crate::fmt::sig(p.value, 3)),
            )
        })
        .collect();
    odd.sort_by(|a, b| b.0.total_cmp(&a.0));
    if odd.is_empty() {
        return "an intermediate result exceeded the floating-point range (|x| > 1.8e308) \
                or was undefined (0/0)"
            .into();
    }
    let list: Vec<String> = odd.into_iter().take(3).map(|(_, s)| s).collect();
    format!("it overflowed because of {}", list.join(", "))
}

enum Seg {
    Field(&'static str),
    Index(usize),
    Key(String),
}

struct Walker {
    path: Vec<Seg>,
}

impl Walker {
    fn path_string(&self) -> String {
        let mut s = String::new();
        for seg in &self.path {
            match seg {
                Seg::Field(f) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(f);
                }
                Seg::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
                Seg::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        if s.is_empty() {
            "(document)".into()
        } else {
            s
        }
    }
    fn float(&self, x: f64) -> Result<(), Stop> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(Stop::Found(self.path_string(), x))
        }
    }
}

#[derive(Debug)]
enum Stop {
    Found(String, f64),
    Other(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Found(p, x) => write!(f, "{p} = {x}"),
            Stop::Other(m) => f.write_str(m),
        }
    }
}
impl std::error::Error for Stop {}
impl ser::Error for Stop {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Stop::Other(msg.to_string())
    }
}

/// Map keys as text (they are strings in every flexdyn document).
struct KeyText;

macro_rules! key_plain {
    ($($m:ident: $t:ty),*) => {$(
        fn $m(self, v: $t) -> Result<String, Stop> { Ok(v.to_string()) }
    )*};
}

impl ser::Serializer for KeyText {
    type Ok = String;
    type Error = Stop;
    type SerializeSeq = ser::Impossible<String, Stop>;
    type SerializeTuple = ser::Impossible<String, Stop>;
    type SerializeTupleStruct = ser::Impossible<String, Stop>;
    type SerializeTupleVariant = ser::Impossible<String, Stop>;
    type SerializeMap = ser::Impossible<String, Stop>;
    type SerializeStruct = ser::Impossible<String, Stop>;
    type SerializeStructVariant = ser::Impossible<String, Stop>;
    key_plain!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_f32: f32, serialize_f64: f64, serialize_char: char,
        serialize_str: &str);
    fn serialize_bytes(self, _: &[u8]) -> Result<String, Stop> {
        Ok("(bytes)".into())
    }
    fn serialize_none(self) -> Result<String, Stop> {
        Ok("null".into())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<String, Stop> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<String, Stop> {
        Ok("()".into())
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result<String, Stop> {
        Ok(name.into())
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        v: &'static str,
    ) -> Result<String, Stop> {
        Ok(v.into())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<String, Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        v: &T,
    ) -> Result<String, Stop> {
        v.serialize(self)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Stop> {
        Err(Stop::Other("composite map key".into()))
    }
}

macro_rules! ignore {
    ($($m:ident: $t:ty),*) => {$(
        fn $m(self, _: $t) -> Result<(), Stop> { Ok(()) }
    )*};
}

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Seq<'a>;
    type SerializeTuple = Seq<'a>;
    type SerializeTupleStruct = Seq<'a>;
    type SerializeTupleVariant = Seq<'a>;
    type SerializeMap = Map<'a>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;
    ignore!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_char: char, serialize_str: &str, serialize_bytes: &[u8]);
    fn serialize_f32(self, v: f32) -> Result<(), Stop> {
        self.float(v as f64)
    }
    fn serialize_f64(self, v: f64) -> Result<(), Stop> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        self.path.push(Seg::Field(variant));
        v.serialize(&mut *self)?;
        self.path.pop();
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Seq<'a>, Stop> {
        Ok(Seq { w: self, i: 0 })
    }
    fn serialize_tuple(self, _: usize) -> Result<Seq<'a>, Stop> {
        Ok(Seq { w: self, i: 0 })
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Seq<'a>, Stop> {
        Ok(Seq { w: self, i: 0 })
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Seq<'a>, Stop> {
        Ok(Seq { w: self, i: 0 })
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Map<'a>, Stop> {
        Ok(Map { w: self })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Stop> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, Stop> {
        Ok(self)
    }
}

struct Seq<'a> {
    w: &'a mut Walker,
    i: usize,
}

impl Seq<'_> {
    fn item<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.w.path.push(Seg::Index(self.i));
        v.serialize(&mut *self.w)?;
        self.w.path.pop();
        self.i += 1;
        Ok(())
    }
}

macro_rules! seq_impl {
    ($($tr:ident: $m:ident),*) => {$(
        impl ser::$tr for Seq<'_> {
            type Ok = ();
            type Error = Stop;
            fn $m<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
                self.item(v)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )*};
}
seq_impl!(SerializeSeq: serialize_element, SerializeTuple: serialize_element,
    SerializeTupleStruct: serialize_field, SerializeTupleVariant: serialize_field);

struct Map<'a> {
    w: &'a mut Walker,
}

impl ser::SerializeMap for Map<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Stop> {
        let key = k.serialize(KeyText).unwrap_or_else(|_| "?".into());
        self.w.path.push(Seg::Key(key));
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        v.serialize(&mut *self.w)?;
        self.w.path.pop();
        Ok(())
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStruct for &mut Walker {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        self.path.push(Seg::Field(key));
        v.serialize(&mut **self)?;
        self.path.pop();
        Ok(())
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for &mut Walker {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        ser::SerializeStruct::serialize_field(self, key, v)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    #[derive(serde::Serialize)]
    struct Inner {
        name: &'static str,
        #[serde(rename = "CL")]
        cl: f64,
        maybe: Option<f64>,
    }
    #[derive(serde::Serialize)]
    struct Doc {
        kind: &'static str,
        items: Vec<Inner>,
        series: BTreeMap<String, Vec<f64>>,
        #[serde(flatten)]
        flat: Inner,
    }

    fn doc() -> Doc {
        let mut series = BTreeMap::new();
        series.insert("q_cb".to_string(), vec![0.0, 1.0, 2.0]);
        Doc {
            kind: "sea",
            items: vec![
                Inner {
                    name: "a",
                    cl: 1.0,
                    maybe: None,
                },
                Inner {
                    name: "b",
                    cl: 2.0,
                    maybe: Some(3.0),
                },
            ],
            series,
            flat: Inner {
                name: "f",
                cl: 0.5,
                maybe: None,
            },
        }
    }

    #[test]
    fn finds_the_path_of_the_first_non_finite_number() {
        assert_eq!(first_non_finite(&doc()), None);
        let mut d = doc();
        d.items[1].cl = f64::INFINITY;
        assert_eq!(
            first_non_finite(&d),
            Some(("items[1].CL".to_string(), f64::INFINITY))
        );
        let mut d = doc();
        d.items[1].maybe = Some(f64::NAN);
        let (p, x) = first_non_finite(&d).unwrap();
        assert_eq!(p, "items[1].maybe");
        assert!(x.is_nan());
        let mut d = doc();
        d.series.get_mut("q_cb").unwrap()[2] = f64::NEG_INFINITY;
        assert_eq!(first_non_finite(&d).unwrap().0, "series.q_cb[2]");
        let mut d = doc();
        d.flat.cl = f64::NAN;
        assert_eq!(first_non_finite(&d).unwrap().0, "CL");
        // serde_json would have printed `null` for all of these
        assert!(serde_json::to_string(&d).unwrap().contains("null"));
    }
}
