//! A serde format for one CSV row of plain cells, enough for [`super::LogRow`]: a struct
//! serialises to its `(field name, cell)` pairs, in field order (the header is the names);
//! a line deserialises by zipping its cells with the header's names, so that a field is found
//! by name. No cell holds a comma or a quote.
//!
//! Cells: integers and text as they are, and numbers through [`fixed`] or [`fixed_or_empty`],
//! which fix their decimals; a float without one of them is refused, so that no column's
//! format is left to chance. On reading, numbers and integers parse from their text, and an
//! empty cell is `None`.

use serde::de::value::{Error, MapDeserializer};
use serde::de::{self, IntoDeserializer, Visitor};
use serde::ser::{self, Impossible, Serialize, SerializeStruct, Serializer};
use serde::{Deserialize, forward_to_deserialize_any};

/// Writes a number with `N` decimals (a column's `serialize_with`).
pub(super) fn fixed<const N: usize, S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{:.*}", N, x))
}

/// Writes a number with `N` decimals, `None` as an empty cell.
#[allow(clippy::ref_option)] // serde's `serialize_with` passes the field by reference
pub(super) fn fixed_or_empty<const N: usize, S: Serializer>(
    x: &Option<f64>,
    s: S,
) -> Result<S::Ok, S::Error> {
    match x {
        Some(x) => fixed::<N, S>(x, s),
        None => s.serialize_str(""),
    }
}

/// The `(field name, cell)` pairs of `row`, in field order.
pub(super) fn columns<T: Serialize>(row: &T) -> Result<Vec<(&'static str, String)>, Error> {
    row.serialize(Row)
}

/// Reads `line` under `header` (both comma-separated).
pub(super) fn parse<'a, T: Deserialize<'a>>(header: &'a str, line: &'a str) -> Result<T, String> {
    let names: Vec<&str> = header.split(',').collect();
    let cells: Vec<Cell<'_>> = line.split(',').map(Cell).collect();
    if names.len() != cells.len() {
        return Err(format!(
            "{} cells under a header of {} columns",
            cells.len(),
            names.len()
        ));
    }
    T::deserialize(MapDeserializer::<_, Error>::new(
        names.into_iter().zip(cells),
    ))
    .map_err(|e| e.to_string())
}

/// Refuses every serde shape but the ones the serialiser lists.
macro_rules! refuse {
    ($why:expr; $($method:ident($($arg:ty),*) -> $ok:ty;)*) => {$(
        fn $method(self, $(_: $arg),*) -> Result<$ok, Error> {
            Err(ser::Error::custom($why))
        }
    )*};
}

/// Refuses serde's compound shapes other than a struct.
macro_rules! refuse_compounds {
    ($why:expr) => {
        refuse! { $why;
            serialize_unit() -> Self::Ok;
            serialize_unit_struct(&'static str) -> Self::Ok;
            serialize_unit_variant(&'static str, u32, &'static str) -> Self::Ok;
            serialize_bytes(&[u8]) -> Self::Ok;
            serialize_f32(f32) -> Self::Ok;
            serialize_f64(f64) -> Self::Ok;
            serialize_seq(Option<usize>) -> Self::SerializeSeq;
            serialize_tuple(usize) -> Self::SerializeTuple;
            serialize_tuple_struct(&'static str, usize) -> Self::SerializeTupleStruct;
            serialize_tuple_variant(&'static str, u32, &'static str, usize)
                -> Self::SerializeTupleVariant;
            serialize_map(Option<usize>) -> Self::SerializeMap;
            serialize_struct_variant(&'static str, u32, &'static str, usize)
                -> Self::SerializeStructVariant;
        }

        fn serialize_newtype_struct<T: ?Sized + Serialize>(
            self,
            _: &'static str,
            _: &T,
        ) -> Result<Self::Ok, Error> {
            Err(ser::Error::custom($why))
        }

        fn serialize_newtype_variant<T: ?Sized + Serialize>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<Self::Ok, Error> {
            Err(ser::Error::custom($why))
        }
    };
}

/// Serialises a struct to its `(field name, cell)` pairs.
struct Row;

/// The pairs collected so far.
struct Columns(Vec<(&'static str, String)>);

const NOT_A_ROW: &str = "a CSV row is a struct of cells";

impl Serializer for Row {
    type Ok = Vec<(&'static str, String)>;
    type Error = Error;
    type SerializeSeq = Impossible<Self::Ok, Error>;
    type SerializeTuple = Impossible<Self::Ok, Error>;
    type SerializeTupleStruct = Impossible<Self::Ok, Error>;
    type SerializeTupleVariant = Impossible<Self::Ok, Error>;
    type SerializeMap = Impossible<Self::Ok, Error>;
    type SerializeStruct = Columns;
    type SerializeStructVariant = Impossible<Self::Ok, Error>;

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Columns, Error> {
        Ok(Columns(Vec::with_capacity(len)))
    }

    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<Self::Ok, Error> {
        Err(ser::Error::custom(NOT_A_ROW))
    }

    refuse! { NOT_A_ROW;
        serialize_bool(bool) -> Self::Ok;
        serialize_i8(i8) -> Self::Ok;
        serialize_i16(i16) -> Self::Ok;
        serialize_i32(i32) -> Self::Ok;
        serialize_i64(i64) -> Self::Ok;
        serialize_u8(u8) -> Self::Ok;
        serialize_u16(u16) -> Self::Ok;
        serialize_u32(u32) -> Self::Ok;
        serialize_u64(u64) -> Self::Ok;
        serialize_char(char) -> Self::Ok;
        serialize_str(&str) -> Self::Ok;
        serialize_none() -> Self::Ok;
    }
    refuse_compounds!(NOT_A_ROW);
}

impl SerializeStruct for Columns {
    type Ok = Vec<(&'static str, String)>;
    type Error = Error;

    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Error> {
        self.0.push((key, value.serialize(CellText)?));
        Ok(())
    }

    fn end(self) -> Result<Self::Ok, Error> {
        Ok(self.0)
    }
}

/// Serialises one cell to its text.
struct CellText;

const NOT_A_CELL: &str =
    "a CSV cell is an integer, text, or a number written by `fixed` or `fixed_or_empty`";

/// Integers as they are.
macro_rules! integers {
    ($($method:ident($t:ty);)*) => {$(
        fn $method(self, v: $t) -> Result<String, Error> {
            Ok(v.to_string())
        }
    )*};
}

impl Serializer for CellText {
    type Ok = String;
    type Error = Error;
    type SerializeSeq = Impossible<String, Error>;
    type SerializeTuple = Impossible<String, Error>;
    type SerializeTupleStruct = Impossible<String, Error>;
    type SerializeTupleVariant = Impossible<String, Error>;
    type SerializeMap = Impossible<String, Error>;
    type SerializeStruct = Impossible<String, Error>;
    type SerializeStructVariant = Impossible<String, Error>;

    integers! {
        serialize_i8(i8);
        serialize_i16(i16);
        serialize_i32(i32);
        serialize_i64(i64);
        serialize_u8(u8);
        serialize_u16(u16);
        serialize_u32(u32);
        serialize_u64(u64);
    }

    fn serialize_str(self, v: &str) -> Result<String, Error> {
        Ok(v.to_owned())
    }

    fn serialize_none(self) -> Result<String, Error> {
        Ok(String::new())
    }

    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<String, Error> {
        v.serialize(self)
    }

    refuse! { NOT_A_CELL;
        serialize_bool(bool) -> String;
        serialize_char(char) -> String;
        serialize_struct(&'static str, usize) -> Self::SerializeStruct;
    }
    refuse_compounds!(NOT_A_CELL);
}

/// Deserialises one cell from its text.
#[derive(Debug, Clone, Copy)]
struct Cell<'a>(&'a str);

impl Cell<'_> {
    fn number<T: std::str::FromStr<Err: std::fmt::Display>>(self) -> Result<T, Error> {
        self.0
            .parse()
            .map_err(|e| de::Error::custom(format!("`{}`: {e}", self.0)))
    }
}

impl<'de> IntoDeserializer<'de, Error> for Cell<'de> {
    type Deserializer = Self;

    fn into_deserializer(self) -> Self {
        self
    }
}

impl<'de> de::Deserializer<'de> for Cell<'de> {
    type Error = Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_borrowed_str(self.0)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_f64(self.number()?)
    }

    fn deserialize_u64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_u64(self.number()?)
    }

    fn deserialize_i64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        visitor.visit_i64(self.number()?)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Error> {
        if self.0.is_empty() {
            visitor.visit_none()
        } else {
            visitor.visit_some(self)
        }
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i128 u8 u16 u32 u128 f32 char str string bytes byte_buf unit
        unit_struct newtype_struct seq tuple tuple_struct map struct enum identifier ignored_any
    }
}
