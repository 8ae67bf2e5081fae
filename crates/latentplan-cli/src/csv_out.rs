//! The CSV files and listings the commands write, through `#[derive(Serialize)]` rows and the
//! `csv` crate: a header of the row type's field names, then one line per row, `\n`-terminated.
//!
//! Numbers keep the text the files have always had (a contract, docs/cli.md): plain integers
//! and booleans as they are, floats through [`display`] (Rust's `{}`: `1`, `0.25`, `NaN`) or
//! [`fixed`] (`{:.N}`), never the `csv` crate's own float text (`1.0`, `1e-7`).

use std::fmt::Display;

use serde::{Serialize, Serializer};

/// The rows as CSV text: a header of the row type's field names (from the first row), then one
/// line per row. Without rows there is no header to take, and no text: where there may be no
/// rows, [`text_or_header`].
pub fn text<R: Serialize>(rows: impl IntoIterator<Item = R>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row).expect("a flat row should serialise");
    }
    let bytes = w.into_inner().expect("writing to memory should not fail");
    String::from_utf8(bytes).expect("the rows are text")
}

/// [`text`], but without rows the header alone (taken from `R::default()`, whose values are
/// not written).
pub fn text_or_header<R: Serialize + Default>(rows: impl IntoIterator<Item = R>) -> String {
    let mut rows = rows.into_iter().peekable();
    if rows.peek().is_some() {
        return text(rows);
    }
    let mut s = text([R::default()]);
    s.truncate(s.find('\n').map_or(0, |i| i + 1));
    s
}

/// A field written as its `{}` text (serde's `serialize_with`).
pub fn display<T: Display, S: Serializer>(v: &T, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

/// A float written with `D` decimals, `{:.D}` (serde's `serialize_with = "fixed::<D, _>"`).
pub fn fixed<const D: usize, S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{v:.D$}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Default)]
    struct Row<'a> {
        name: &'a str,
        count: usize,
        #[serde(serialize_with = "display")]
        plain: f64,
        #[serde(serialize_with = "fixed::<3, _>")]
        three: f64,
        flag: Option<bool>,
        #[serde(rename = "fn")]
        fn_: u32,
    }

    #[test]
    fn numbers_keep_the_format_macros_text() {
        let rows = [
            Row {
                name: "a",
                count: 7,
                plain: 1.0,
                three: 0.25,
                flag: Some(true),
                fn_: 3,
            },
            Row {
                name: "b-c",
                count: 0,
                plain: 1e-7,
                three: f64::NAN,
                flag: None,
                fn_: 0,
            },
            Row {
                name: "",
                count: 1,
                plain: f64::INFINITY,
                three: -2.0 / 3.0,
                flag: Some(false),
                fn_: 1,
            },
        ];
        assert_eq!(
            text_or_header(rows),
            "name,count,plain,three,flag,fn\na,7,1,0.250,true,3\nb-c,0,0.0000001,NaN,,0\n,1,inf,-0.667,false,1\n"
        );
        assert_eq!(
            text_or_header(Vec::<Row>::new()),
            "name,count,plain,three,flag,fn\n"
        );
        assert_eq!(text(Vec::<Row>::new()), "");
    }
}
