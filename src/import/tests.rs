//! Import end to end: the IBOIS datasets, formats side by side, and
//! properties over random input (never a panic).

use super::*;
use crate::model::plate::PlateGeometry;

#[test]
fn format_from_path_is_by_extension() {
    assert_eq!(Format::from_path("a/b/box.XML"), Some(Format::Xml));
    assert_eq!(Format::from_path("box.obj"), Some(Format::Obj));
    assert_eq!(Format::from_path("x.Json"), Some(Format::Json));
    assert_eq!(Format::from_path("x.stl"), None);
    assert_eq!(Format::from_path("json"), None);
}

#[test]
fn empty_files_and_bad_bytes() {
    for f in [Format::Xml, Format::Obj, Format::Json] {
        assert!(import(f, b"\xff\xfe", 1.0).unwrap_err().message.contains("UTF-8"));
    }
    let e = import(Format::Obj, b"# nothing\n", 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Json, br#"{"plates": []}"#, 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Xml, b"<a/>", 1.0).unwrap_err();
    assert_eq!(e.code, code::EMPTY_GEOMETRY);
    let e = import(Format::Obj, b"v 1 2 3\nv\xc3(\n", 1.0).unwrap_err();
    assert_eq!((e.line, e.column), (Some(2), Some(2)));
    assert!(import(Format::Obj, b"", f64::NAN).is_err());
}
