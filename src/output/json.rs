//! A small deterministic JSON writer: keys in the order given, numbers in a
//! fixed format, short arrays of numbers on one line so that a reviewer can
//! read a diff of `model.json`.

use std::fmt::Write;

/// A JSON value whose object keys keep their order.
#[derive(Clone, Debug, PartialEq)]
pub enum Json {
    /// `null`
    Null,
    /// `true` / `false`
    Bool(bool),
    /// A number, written by [`number`].
    Number(f64),
    /// An integer.
    Int(i64),
    /// A string.
    String(String),
    /// An array.
    Array(Vec<Json>),
    /// An object, keys in order.
    Object(Vec<(&'static str, Json)>),
}

/// Decimal places kept in artefacts: 1 nm at millimetre scale, far below any
/// machining or assembly tolerance, and enough to round-trip a direction.
pub const DECIMALS: i32 = 6;

/// Formats a float with at most [`DECIMALS`] decimals, at least one, no
/// negative zero: `20.0`, `0.5`, `414.503346`. Rounding is done in decimal
/// text (not by multiplying), so the result is the same on every machine.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        // Artefacts are written only from error-free solves, where every
        // number is finite; `null` keeps the file valid if one slips through.
        return "null".into();
    }
    let s = format!("{:.*}", DECIMALS as usize, v);
    let s = s.trim_end_matches('0');
    let mut s = if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_string()
    };
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s.remove(0);
    }
    s
}

fn escape(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn is_scalar(v: &Json) -> bool {
    !matches!(v, Json::Array(_) | Json::Object(_))
}

fn inline(v: &Json) -> Option<String> {
    match v {
        Json::Array(items) if items.iter().all(is_scalar) => {
            let mut s = String::from("[");
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                write_value(item, 0, &mut s);
            }
            s.push(']');
            Some(s)
        }
        _ if is_scalar(v) => {
            let mut s = String::new();
            write_value(v, 0, &mut s);
            Some(s)
        }
        _ => None,
    }
}

fn write_value(v: &Json, indent: usize, out: &mut String) {
    let pad = |n: usize| "  ".repeat(n);
    match v {
        Json::Null => out.push_str("null"),
        Json::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Json::Number(n) => out.push_str(&number(*n)),
        Json::Int(i) => {
            let _ = write!(out, "{i}");
        }
        Json::String(s) => escape(s, out),
        Json::Array(items) => {
            if let Some(s) = inline(v) {
                out.push_str(&s);
                return;
            }
            // Arrays of short arrays (a polyline) on one line when short.
            let parts: Option<Vec<String>> = items.iter().map(inline).collect();
            if let Some(parts) = parts {
                let joined = parts.join(", ");
                if joined.len() <= 100 {
                    let _ = write!(out, "[{joined}]");
                    return;
                }
            }
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad(indent + 1));
                write_value(item, indent + 1, out);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&pad(indent));
            out.push(']');
        }
        Json::Object(fields) => {
            if fields.is_empty() {
                out.push_str("{}");
                return;
            }
            out.push_str("{\n");
            for (i, (k, item)) in fields.iter().enumerate() {
                out.push_str(&pad(indent + 1));
                escape(k, out);
                out.push_str(": ");
                write_value(item, indent + 1, out);
                out.push_str(if i + 1 < fields.len() { ",\n" } else { "\n" });
            }
            out.push_str(&pad(indent));
            out.push('}');
        }
    }
}

/// The whole document, with a final newline.
pub fn to_string(v: &Json) -> String {
    let mut out = String::new();
    write_value(v, 0, &mut out);
    out.push('\n');
    out
}

/// An object written field by field into a growing text, as
/// [`to_string`] lays it out, with no value tree of the whole document:
/// small values are given as [`Json`] and written at once; a long array of
/// objects is streamed, one object at a time ([`ObjectWriter::objects`]).
pub struct ObjectWriter<'a> {
    out: &'a mut String,
    indent: usize,
    fields: usize,
}

impl<'a> ObjectWriter<'a> {
    /// Opens the document's top-level object in `out` (empty, as the
    /// document starts it).
    pub fn document(out: &'a mut String) -> ObjectWriter<'a> {
        ObjectWriter::open(out, 0)
    }

    fn open(out: &'a mut String, indent: usize) -> ObjectWriter<'a> {
        ObjectWriter {
            out,
            indent,
            fields: 0,
        }
    }

    fn key(&mut self, key: &str) {
        self.out
            .push_str(if self.fields == 0 { "{\n" } else { ",\n" });
        self.fields += 1;
        self.out.push_str(&"  ".repeat(self.indent + 1));
        escape(key, self.out);
        self.out.push_str(": ");
    }

    /// A field with a value given whole.
    pub fn field(&mut self, key: &str, value: &Json) {
        self.key(key);
        write_value(value, self.indent + 1, self.out);
    }

    /// A field whose value is an array of objects, each built by `item`
    /// only when it is written (laid out as [`to_string`] lays out an
    /// array of objects: one per line block, `[]` when there is none).
    pub fn objects<T>(
        &mut self,
        key: &str,
        items: impl IntoIterator<Item = T>,
        mut item: impl FnMut(T, &mut ObjectWriter<'_>),
    ) {
        self.key(key);
        let indent = self.indent + 1;
        let mut count = 0;
        for t in items {
            self.out.push_str(if count == 0 { "[\n" } else { ",\n" });
            count += 1;
            self.out.push_str(&"  ".repeat(indent + 1));
            let mut w = ObjectWriter::open(self.out, indent + 1);
            item(t, &mut w);
            w.close();
        }
        if count == 0 {
            self.out.push_str("[]");
        } else {
            self.out.push('\n');
            self.out.push_str(&"  ".repeat(indent));
            self.out.push(']');
        }
    }

    fn close(&mut self) {
        if self.fields == 0 {
            self.out.push_str("{}");
        } else {
            self.out.push('\n');
            self.out.push_str(&"  ".repeat(self.indent));
            self.out.push('}');
        }
    }

    /// Closes the top-level object, with the document's final newline.
    pub fn finish(mut self) {
        self.close();
        self.out.push('\n');
    }
}

/// The whole document on one line (for line-delimited JSON output).
pub fn to_compact_string(v: &Json) -> String {
    let mut out = String::new();
    write_compact(v, &mut out);
    out
}

fn write_compact(v: &Json, out: &mut String) {
    match v {
        Json::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_compact(item, out);
            }
            out.push(']');
        }
        Json::Object(fields) => {
            out.push('{');
            for (i, (k, item)) in fields.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                escape(k, out);
                out.push(':');
                write_compact(item, out);
            }
            out.push('}');
        }
        scalar => write_value(scalar, 0, out),
    }
}

/// A point or vector as a JSON array of three numbers.
pub fn xyz(x: f64, y: f64, z: f64) -> Json {
    Json::Array(vec![Json::Number(x), Json::Number(y), Json::Number(z)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_a_fixed_format() {
        assert_eq!(number(20.0), "20.0");
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(-0.0), "0.0");
        assert_eq!(number(-0.0000001), "0.0");
        assert_eq!(number(414.50334568), "414.503346");
        assert_eq!(number(1e-7), "0.0");
        assert_eq!(number(f64::NAN), "null");
    }

    /// The object writer lays a document out as `to_string` does: arrays
    /// of objects streamed (none, an empty object, nested values), fields
    /// given whole.
    #[test]
    fn the_object_writer_writes_what_to_string_writes() {
        let item = |k: usize| -> Vec<(&'static str, Json)> {
            match k {
                0 => Vec::new(),
                _ => vec![
                    ("n", Json::Int(k as i64)),
                    ("p", xyz(1.5, -0.0, 3.0)),
                    (
                        "loop",
                        Json::Array((0..k * 9).map(|i| xyz(i as f64, 0.0, 0.0)).collect()),
                    ),
                    (
                        "sub",
                        Json::Object(vec![("a", Json::Null), ("b", Json::Array(Vec::new()))]),
                    ),
                ],
            }
        };
        let tree = Json::Object(vec![
            ("format", Json::String("x \"y\"".into())),
            ("none", Json::Array(Vec::new())),
            (
                "items",
                Json::Array((0..3).map(|k| Json::Object(item(k))).collect()),
            ),
        ]);
        let mut out = String::new();
        let mut w = ObjectWriter::document(&mut out);
        w.field("format", &Json::String("x \"y\"".into()));
        w.objects("none", 0..0, |_, _| unreachable!());
        w.objects("items", 0..3, |k, o| {
            for (key, v) in item(k) {
                o.field(key, &v);
            }
        });
        w.finish();
        assert_eq!(out, to_string(&tree));
    }

    #[test]
    fn output_is_valid_json() {
        let doc = Json::Object(vec![
            ("name", Json::String("a \"b\"\n".into())),
            ("p", xyz(1.0, 2.0, 3.0)),
            (
                "loop",
                Json::Array((0..40).map(|i| xyz(i as f64, 0.0, 0.0)).collect()),
            ),
            ("none", Json::Null),
        ]);
        let s = to_string(&doc);
        let parsed: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(parsed["name"], "a \"b\"\n");
        assert_eq!(parsed["loop"][39][0], 39.0);
    }
}
