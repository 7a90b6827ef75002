//! The IBOIS polyline-pair XML (the `wood` / `compas_wood` datasets):
//! `<Polyline>` elements of `<point><x/><y/><z/></point>`, each closed by
//! repeating its first point, consecutive pairs being the two outlines of
//! one plate. The first polyline of a pair is the bottom, the second the
//! top; [`PlateGeometry::new`](crate::model::plate::PlateGeometry::new)
//! then orients them canonically.

//!
//! The document is read as a stream of `xmlparser` tokens, without a tree of
//! the whole file (issue 12): only the open elements are kept, and each
//! polyline's points as they complete. A file the stream rejects, or that
//! breaks a rule the tokenizer does not check (matching tags, namespaces,
//! entities, duplicate attributes, one root), is read again by `roxmltree`
//! for its wording and location of the error; that re-read happens on the
//! error path alone.

use std::borrow::Cow;

use roxmltree::{Document, ParsingOptions};
use xmlparser::{ElementEnd, StrSpan, Token, Tokenizer};

use super::{
    ImportError, RawPlate, drop_closing_vertex, drop_repeated_pairs, limits, line_column, scaled,
};
use crate::diagnostics::code;
use crate::geometry::Point3;
use crate::model::plate::{Loops, PlateError};

/// Reads the plates of an XML document.
pub(super) fn read(text: &str, scale: f64) -> Result<Vec<RawPlate>, ImportError> {
    match read_stream(text, scale) {
        // `xmlparser` is stricter than `roxmltree` on the XML declaration
        // (it takes `version="1.x"` only, and checks the encoding's and
        // `standalone`'s values). A declaration `roxmltree` takes is read
        // as no declaration: it holds nothing the format reads.
        Err(e) => match without_declaration(text) {
            Some(blank) if dom_accepts(text) => read_stream(&blank, scale),
            _ => Err(e),
        },
        ok => ok,
    }
}

/// `text` with its XML declaration (`<?xml … ?>`, after an optional
/// byte-order mark) replaced by as many spaces, line breaks kept, so every
/// byte after it stays where it was; `None` without a declaration.
fn without_declaration(text: &str) -> Option<String> {
    let rest = text.strip_prefix('\u{feff}').unwrap_or(text);
    let start = text.len() - rest.len();
    let after = rest.strip_prefix("<?xml")?;
    if !after.starts_with([' ', '\t', '\r', '\n']) {
        return None;
    }
    let end = start + 5 + after.find("?>")? + 2;
    let mut out = String::with_capacity(text.len());
    out.push_str(&text[..start]);
    out.extend(text.as_bytes()[start..end].iter().map(|&b| {
        if b == b'\n' || b == b'\r' {
            char::from(b)
        } else {
            ' '
        }
    }));
    out.push_str(&text[end..]);
    Some(out)
}

/// Whether `roxmltree`, with the options the reader's errors come from,
/// takes `text`.
fn dom_accepts(text: &str) -> bool {
    Document::parse_with_options(text, dom_options()).is_ok()
}

/// `roxmltree`'s options for the error path.
fn dom_options<'t>() -> ParsingOptions<'t> {
    ParsingOptions {
        // No DTD: the format has none, and entity expansion is a way to
        // blow up memory from a small file.
        allow_dtd: false,
        ..ParsingOptions::default()
    }
}

/// [`read`] by the stream alone.
fn read_stream(text: &str, scale: f64) -> Result<Vec<RawPlate>, ImportError> {
    let mut reader = Reader {
        text,
        scale,
        stack: Vec::new(),
        polylines: Vec::new(),
        count: 0,
        last_start: 0,
    };
    reader.stream()?;
    let Reader {
        polylines,
        count,
        last_start,
        ..
    } = reader;
    if count / 2 > limits::MAX_PLATES {
        return Err(ImportError::new(
            code::LIMIT_EXCEEDED,
            format!(
                "the file has {} polyline pairs, more than the limit of {} plates",
                count / 2,
                limits::MAX_PLATES
            ),
        ));
    }
    if count % 2 == 1 {
        let (l, c) = line_column(text, last_start);
        return Err(ImportError::malformed(format!(
            "the file has {count} polylines, an odd number: polylines come in pairs (bottom, top), one pair per plate, and the last one has no partner"
        ))
        .at(l, c));
    }
    // One index for the whole text: counting from the start for each plate
    // made a 10,000-plate file quadratic (16 s).
    let index = crate::line_index::LineIndex::new(text);
    let mut plates = Vec::with_capacity(count / 2);
    let mut pairs = polylines.into_iter();
    let mut k = 0;
    while let (Some(b), Some(t)) = (pairs.next(), pairs.next()) {
        let line = Some(index.line(b.start) + 1);
        plates.push(pair_plate(k, b.finish()?, t.finish()?, line));
        k += 1;
    }
    Ok(plates)
}

/// Plate `k` from its bottom and top polylines (`2k`, `2k + 1`), repeated
/// vertex pairs dropped; the two outlines must have as many vertices.
fn pair_plate(
    k: usize,
    mut bottom: Vec<Point3>,
    mut top: Vec<Point3>,
    line: Option<u32>,
) -> RawPlate {
    drop_repeated_pairs(&mut top, &mut bottom);
    let loops = if top.len() == bottom.len() {
        Ok(Loops {
            top,
            bottom,
            holes: Vec::new(),
        })
    } else {
        Err(PlateError {
            notes: Vec::new(),
            code: code::VERTEX_CORRESPONDENCE,
            message: format!(
                "plate {k}: its bottom outline (polyline {}) has {} vertices but its top outline (polyline {}) has {}: each top vertex must be joined to exactly one bottom vertex",
                2 * k,
                bottom.len(),
                2 * k + 1,
                top.len()
            ),
        })
    };
    RawPlate {
        id: None,
        line,
        loops,
    }
}

/// One `<Polyline>` as it is read: its points so far, or the first thing
/// wrong with it (reported only once the whole file has been read, as a
/// malformed file takes precedence).
struct Polyline {
    start: usize,
    points: Vec<Point3>,
    error: Option<ImportError>,
}

impl Polyline {
    fn finish(mut self) -> Result<Vec<Point3>, ImportError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        drop_closing_vertex(&mut self.points);
        Ok(self.points)
    }
}

/// One coordinate element of a point: how often it occurs, where, and the
/// text of the first one (up to its first child that is not text, as
/// `roxmltree`'s `Node::text`).
#[derive(Default)]
struct Axis<'a> {
    count: u32,
    /// Borrowed from the file unless pieced together or unescaped.
    first: Option<(usize, Cow<'a, str>)>,
    again: Option<usize>,
}

enum Role<'a> {
    Other,
    /// Polyline `n` (kept only below the plate limit).
    Polyline(Option<usize>),
    /// Point `i` of polyline `n`.
    Point {
        polyline: usize,
        i: usize,
        axes: [Axis<'a>; 3],
    },
    /// Coordinate `axis` of the point one level up; `open` while its
    /// first occurrence still takes text.
    Axis {
        axis: usize,
        open: bool,
    },
}

/// An open element.
struct Frame<'a> {
    prefix: &'a str,
    local: &'a str,
    start: usize,
    role: Role<'a>,
    /// The namespace prefixes it declares.
    ns: Vec<&'a str>,
}

struct Reader<'a> {
    text: &'a str,
    scale: f64,
    stack: Vec<Frame<'a>>,
    polylines: Vec<Polyline>,
    /// Polylines seen, kept or not.
    count: usize,
    last_start: usize,
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl<'a> Reader<'a> {
    /// Reads every token; returns the file's first syntax error.
    fn stream(&mut self) -> Result<(), ImportError> {
        let text = self.text;
        let mut pending: Option<Frame<'a>> = None;
        let mut attributes: Vec<(&'a str, &'a str, &'a str)> = Vec::new();
        let mut root_seen = false;
        for token in Tokenizer::from(text) {
            let token = token.map_err(|e| {
                let p = e.pos();
                self.reject(
                    format!("the XML is malformed: {e}"),
                    Some((p.row, p.col)),
                    None,
                )
            })?;
            match token {
                Token::DtdStart { span, .. } | Token::EmptyDtd { span, .. } => {
                    return Err(self.reject("the XML has a DTD".into(), None, Some(span)));
                }
                Token::ElementStart {
                    prefix,
                    local,
                    span,
                } => {
                    if self.stack.is_empty() && root_seen {
                        return Err(self.reject(
                            "the XML has more than one root element".into(),
                            None,
                            Some(span),
                        ));
                    }
                    root_seen = true;
                    self.close_text();
                    let role = self.role_of(local.as_str(), span.start());
                    pending = Some(Frame {
                        prefix: prefix.as_str(),
                        local: local.as_str(),
                        start: span.start(),
                        role,
                        ns: Vec::new(),
                    });
                    attributes.clear();
                }
                Token::Attribute {
                    prefix,
                    local,
                    value,
                    span,
                } => {
                    if entities(value.as_str()).is_none() {
                        return Err(self.reject(
                            "an attribute has an unknown entity".into(),
                            None,
                            Some(span),
                        ));
                    }
                    let (p, l) = (prefix.as_str(), local.as_str());
                    let declared = if p == "xmlns" {
                        Some(l)
                    } else if p.is_empty() && l == "xmlns" {
                        Some("")
                    } else {
                        None
                    };
                    if let (Some(name), Some(frame)) = (declared, pending.as_mut()) {
                        let v = value.as_str();
                        if name == "xml"
                            || name == "xmlns"
                            || v.contains("www.w3.org/XML/1998/namespace")
                            || v.contains("www.w3.org/2000/xmlns/")
                            || (!name.is_empty() && v.is_empty())
                            || frame.ns.contains(&name)
                        {
                            return Err(self.reject(
                                "a namespace declaration is not accepted".into(),
                                None,
                                Some(span),
                            ));
                        }
                        frame.ns.push(name);
                    } else {
                        attributes.push((p, l, value.as_str()));
                    }
                }
                Token::ElementEnd { end, span } => match end {
                    ElementEnd::Open | ElementEnd::Empty => {
                        let Some(frame) = pending.take() else {
                            return Err(self.reject(
                                "a tag ends where none began".into(),
                                None,
                                Some(span),
                            ));
                        };
                        self.check_names(&frame, &attributes)?;
                        self.stack.push(frame);
                        if matches!(end, ElementEnd::Empty) {
                            self.close(span)?;
                        }
                    }
                    ElementEnd::Close(prefix, local) => {
                        let matches = self.stack.last().is_some_and(|f| {
                            f.prefix == prefix.as_str() && f.local == local.as_str()
                        });
                        if !matches {
                            return Err(self.reject(
                                format!("the XML has a stray </{}>", local.as_str()),
                                None,
                                Some(span),
                            ));
                        }
                        self.close_text();
                        self.close(span)?;
                    }
                },
                Token::Text { text: t } | Token::Cdata { text: t, .. } => {
                    let cdata = matches!(token, Token::Cdata { .. });
                    if self.stack.is_empty() {
                        if cdata || !t.as_str().trim().is_empty() {
                            return Err(self.reject(
                                "the XML has text outside its root element".into(),
                                None,
                                Some(t),
                            ));
                        }
                        continue;
                    }
                    let decoded = if cdata {
                        Some(Cow::Borrowed(t.as_str()))
                    } else {
                        entities(t.as_str())
                    };
                    let Some(decoded) = decoded else {
                        return Err(self.reject(
                            "the XML has an unknown entity".into(),
                            None,
                            Some(t),
                        ));
                    };
                    self.push_text(decoded);
                }
                Token::Comment { .. } | Token::ProcessingInstruction { .. } => self.close_text(),
                Token::Declaration { .. }
                | Token::EntityDeclaration { .. }
                | Token::DtdEnd { .. } => {}
            }
        }
        if !root_seen || !self.stack.is_empty() || pending.is_some() {
            let (l, c) = line_column(text, text.len());
            return Err(self.reject(
                "the XML ends before its root element is closed".into(),
                Some((l, c)),
                None,
            ));
        }
        Ok(())
    }

    /// The role of a new element named `local`, from its parent's; a
    /// polyline's child that is not a point marks the polyline wrong.
    fn role_of(&mut self, local: &str, start: usize) -> Role<'a> {
        let parent = self.stack.last_mut().map(|f| &mut f.role);
        let mut role = Role::Other;
        match parent {
            Some(Role::Polyline(Some(n))) => {
                let n = *n;
                let pl = &mut self.polylines[n];
                if pl.error.is_none() {
                    if !local.eq_ignore_ascii_case("point") {
                        pl.error = Some(at(
                            self.text,
                            start,
                            ImportError::malformed(format!(
                                "polyline {n} contains a <{local}> element where a <point> is expected"
                            )),
                        ));
                    } else if pl.points.len() > limits::MAX_LOOP_VERTICES {
                        pl.error = Some(at(
                            self.text,
                            pl.start,
                            ImportError::new(
                                code::LIMIT_EXCEEDED,
                                format!(
                                    "polyline {n} has more than {} points, the limit for one loop",
                                    limits::MAX_LOOP_VERTICES
                                ),
                            ),
                        ));
                    } else {
                        role = Role::Point {
                            polyline: n,
                            i: pl.points.len(),
                            axes: Default::default(),
                        };
                    }
                }
            }
            Some(Role::Point { axes, .. }) => {
                if let Some(a) = AXES.iter().position(|x| local.eq_ignore_ascii_case(x)) {
                    let axis = &mut axes[a];
                    axis.count += 1;
                    match axis.count {
                        1 => {
                            axis.first = Some((start, Cow::Borrowed("")));
                            role = Role::Axis {
                                axis: a,
                                open: true,
                            };
                        }
                        2 => axis.again = Some(start),
                        _ => {}
                    }
                }
            }
            _ => {}
        }
        if local.eq_ignore_ascii_case("polyline") {
            let kept = (self.count / 2 <= limits::MAX_PLATES).then(|| {
                self.polylines.push(Polyline {
                    start,
                    points: Vec::new(),
                    error: None,
                });
                self.polylines.len() - 1
            });
            self.count += 1;
            self.last_start = start;
            role = Role::Polyline(kept);
        }
        role
    }

    /// Adds text to the coordinate being read, if any.
    fn push_text(&mut self, t: Cow<'a, str>) {
        let n = self.stack.len();
        let (
            Some(Frame {
                role: Role::Axis { axis, open: true },
                ..
            }),
            Some(point),
        ) = (
            self.stack.last(),
            n.checked_sub(2).and_then(|i| self.stack.get(i)),
        )
        else {
            return;
        };
        let axis = *axis;
        debug_assert!(matches!(point.role, Role::Point { .. }));
        if let Some(Frame {
            role: Role::Point { axes, .. },
            ..
        }) = self.stack.get_mut(n - 2)
            && let Some((_, s)) = axes[axis].first.as_mut()
        {
            let t = if t.contains('\r') {
                Cow::Owned(t.replace("\r\n", "\n").replace('\r', "\n"))
            } else {
                t
            };
            if s.is_empty() {
                *s = t;
            } else {
                s.to_mut().push_str(&t);
            }
        }
    }

    /// A child that is not text ends the text of the open coordinate.
    fn close_text(&mut self) {
        if let Some(Frame {
            role: Role::Axis { open, .. },
            ..
        }) = self.stack.last_mut()
        {
            *open = false;
        }
    }

    /// Closes the innermost element; a closed point becomes its polyline's.
    fn close(&mut self, span: StrSpan) -> Result<(), ImportError> {
        let Some(frame) = self.stack.pop() else {
            return Err(self.reject("the XML has a stray end tag".into(), None, Some(span)));
        };
        if let Role::Point { polyline, i, axes } = frame.role {
            let result = self.point(&axes, i, polyline, frame.start);
            let pl = &mut self.polylines[polyline];
            if pl.error.is_none() {
                match result {
                    Ok(p) => pl.points.push(p),
                    Err(e) => pl.error = Some(e),
                }
            }
        }
        Ok(())
    }

    /// Point `i` of polyline `index` from its coordinates, in millimetres.
    fn point(
        &self,
        axes: &[Axis<'a>; 3],
        i: usize,
        index: usize,
        start: usize,
    ) -> Result<Point3, ImportError> {
        let mut xyz = [0.0; 3];
        for ((slot, name), axis) in xyz.iter_mut().zip(AXES).zip(axes) {
            if let Some(again) = axis.again {
                return Err(at(
                    self.text,
                    again,
                    ImportError::malformed(format!(
                        "point {i} of polyline {index} has <{name}> twice; a point has one of each coordinate"
                    )),
                ));
            }
            let Some((c, raw)) = &axis.first else {
                return Err(at(
                    self.text,
                    start,
                    ImportError::malformed(format!(
                        "point {i} of polyline {index} has no <{name}> coordinate"
                    )),
                ));
            };
            let raw = raw.trim();
            let value = raw
                .parse::<f64>()
                .map_err(|_| "not a finite number")
                .and_then(|v| scaled(v, self.scale));
            *slot = value.map_err(|why| {
                at(
                    self.text,
                    *c,
                    ImportError::malformed(format!(
                        "<{name}> of point {i} of polyline {index} is `{}`, {why}",
                        shorten(raw)
                    )),
                )
            })?;
        }
        Ok(Point3::new(xyz[0], xyz[1], xyz[2]))
    }

    /// Every prefix of an element and of its attributes declared, and no
    /// attribute twice.
    fn check_names(
        &self,
        frame: &Frame<'a>,
        attributes: &[(&'a str, &'a str, &'a str)],
    ) -> Result<(), ImportError> {
        let declared = |p: &str| {
            p.is_empty()
                || p == "xml"
                || frame.ns.contains(&p)
                || self.stack.iter().any(|f| f.ns.contains(&p))
        };
        let bad_element = frame.prefix == "xmlns" || !declared(frame.prefix);
        let bad_attribute = attributes.iter().enumerate().any(|(k, (p, l, _))| {
            !declared(p) || attributes[..k].iter().any(|(p2, l2, _)| p2 == p && l2 == l)
        });
        if bad_element || bad_attribute {
            let span_start = frame.start;
            let (l, c) = line_column(self.text, span_start);
            return Err(self.reject(
                format!(
                    "the XML has an undeclared or repeated name in <{}>",
                    frame.local
                ),
                Some((l, c)),
                None,
            ));
        }
        Ok(())
    }

    /// The error for a file the stream cannot take: `roxmltree`'s own, when
    /// it rejects the file too (its wording and place are what the tests and
    /// people know), else `message` at `pos` or `span`.
    fn reject(
        &self,
        message: String,
        pos: Option<(u32, u32)>,
        span: Option<StrSpan>,
    ) -> ImportError {
        if let Err(e) = Document::parse_with_options(self.text, dom_options()) {
            return syntax_error(self.text, &e);
        }
        let (l, c) = match (pos, span) {
            (Some(p), _) => p,
            (None, Some(s)) => line_column(self.text, s.start()),
            (None, None) => (1, 1),
        };
        ImportError::malformed(message).at(l, c)
    }
}

/// `e` at byte `offset` of `text`.
fn at(text: &str, offset: usize, e: ImportError) -> ImportError {
    let (l, c) = line_column(text, offset);
    e.at(l, c)
}

/// `raw` with its entity and character references replaced, or `None` for
/// a reference XML without a DTD does not know.
fn entities(raw: &str) -> Option<Cow<'_, str>> {
    if !raw.contains('&') {
        return Some(Cow::Borrowed(raw));
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        let after = &rest[amp + 1..];
        let semi = after.find(';')?;
        let name = &after[..semi];
        let c = match name {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "apos" => '\'',
            "quot" => '"',
            _ => {
                let n = if let Some(hex) = name.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()?
                } else {
                    name.strip_prefix('#')?.parse::<u32>().ok()?
                };
                let c = char::from_u32(n)?;
                let xml_char = matches!(c, '\t' | '\n' | '\r')
                    || ('\u{20}'..='\u{D7FF}').contains(&c)
                    || ('\u{E000}'..='\u{FFFD}').contains(&c)
                    || c >= '\u{10000}';
                if !xml_char {
                    return None;
                }
                c
            }
        };
        out.push(c);
        rest = &after[semi + 1..];
    }
    out.push_str(rest);
    Some(Cow::Owned(out))
}

fn syntax_error(text: &str, e: &roxmltree::Error) -> ImportError {
    let (line, column) = match e {
        // roxmltree puts these at 1:1; the end of the text is where the
        // problem is (a truncated file).
        roxmltree::Error::UnexpectedEndOfStream | roxmltree::Error::UnclosedRootNode => {
            line_column(text, text.len())
        }
        _ => (e.pos().row, e.pos().col),
    };
    ImportError::malformed(format!("the XML is malformed: {e}")).at(line, column)
}

/// A file's text quoted in a message, cut to a readable length.
pub(crate) fn shorten(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(MAX).collect::<String>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use roxmltree::Node;

    /// The reader before issue 12, over a `roxmltree` DOM: the oracle the
    /// stream must agree with.
    fn dom_read(text: &str, scale: f64) -> Result<Vec<RawPlate>, ImportError> {
        let options = ParsingOptions {
            // No DTD: the format has none, and entity expansion is a way to
            // blow up memory from a small file.
            allow_dtd: false,
            ..ParsingOptions::default()
        };
        let doc =
            Document::parse_with_options(text, options).map_err(|e| syntax_error(text, &e))?;
        // One index for the whole text: `text_pos_at` counts from the start at
        // every call, which made a 10,000-plate file quadratic (16 s).
        let index = crate::line_index::LineIndex::new(text);
        let pos = |n: &Node| {
            let p = index.line_col(text, n.range().start);
            (p.line + 1, p.col + 1)
        };
        let polylines: Vec<Node> = doc.descendants().filter(|n| is(n, "polyline")).collect();
        if polylines.len() / 2 > limits::MAX_PLATES {
            return Err(ImportError::new(
                code::LIMIT_EXCEEDED,
                format!(
                    "the file has {} polyline pairs, more than the limit of {} plates",
                    polylines.len() / 2,
                    limits::MAX_PLATES
                ),
            ));
        }
        if polylines.len() % 2 == 1 {
            let last = polylines[polylines.len() - 1];
            let (l, c) = pos(&last);
            return Err(ImportError::malformed(format!(
                "the file has {} polylines, an odd number: polylines come in pairs (bottom, top), one pair per plate, and the last one has no partner",
                polylines.len()
            ))
            .at(l, c));
        }
        let mut plates = Vec::with_capacity(polylines.len() / 2);
        for (k, pair) in polylines.chunks_exact(2).enumerate() {
            let bottom = polyline(&doc, pair[0], 2 * k, scale)?;
            let top = polyline(&doc, pair[1], 2 * k + 1, scale)?;
            let line = Some(index.line(pair[0].range().start) + 1);
            plates.push(pair_plate(k, bottom, top, line));
        }
        Ok(plates)
    }

    /// Whether `n` is an element named `name`, ignoring ASCII case (exporters
    /// disagree on `Polyline` / `polyline`).
    fn is(n: &Node, name: &str) -> bool {
        n.is_element() && n.tag_name().name().eq_ignore_ascii_case(name)
    }

    /// The points of polyline `index`, in millimetres, without the closing
    /// repeat.
    fn polyline(
        doc: &Document,
        node: Node,
        index: usize,
        scale: f64,
    ) -> Result<Vec<Point3>, ImportError> {
        let at = |n: &Node, e: ImportError| {
            let p = doc.text_pos_at(n.range().start);
            e.at(p.row, p.col)
        };
        let mut points = Vec::new();
        for (i, point) in node.children().filter(|n| n.is_element()).enumerate() {
            if !is(&point, "point") {
                return Err(at(
                    &point,
                    ImportError::malformed(format!(
                        "polyline {index} contains a <{}> element where a <point> is expected",
                        point.tag_name().name()
                    )),
                ));
            }
            if points.len() > limits::MAX_LOOP_VERTICES {
                return Err(at(
                    &node,
                    ImportError::new(
                        code::LIMIT_EXCEEDED,
                        format!(
                            "polyline {index} has more than {} points, the limit for one loop",
                            limits::MAX_LOOP_VERTICES
                        ),
                    ),
                ));
            }
            let mut xyz = [0.0; 3];
            for (slot, axis) in xyz.iter_mut().zip(["x", "y", "z"]) {
                let mut found = point.children().filter(|n| is(n, axis));
                if let (Some(_), Some(again)) = (found.next(), found.next()) {
                    return Err(at(
                        &again,
                        ImportError::malformed(format!(
                            "point {i} of polyline {index} has <{axis}> twice; a point has one of each coordinate"
                        )),
                    ));
                }
                let Some(c) = point.children().find(|n| is(n, axis)) else {
                    return Err(at(
                        &point,
                        ImportError::malformed(format!(
                            "point {i} of polyline {index} has no <{axis}> coordinate"
                        )),
                    ));
                };
                let raw = c.text().unwrap_or("").trim();
                let value = raw
                    .parse::<f64>()
                    .map_err(|_| "not a finite number")
                    .and_then(|v| scaled(v, scale));
                *slot = value.map_err(|why| {
                    at(
                        &c,
                        ImportError::malformed(format!(
                            "<{axis}> of point {i} of polyline {index} is `{}`, {why}",
                            shorten(raw)
                        )),
                    )
                })?;
            }
            points.push(Point3::new(xyz[0], xyz[1], xyz[2]));
        }
        drop_closing_vertex(&mut points);
        Ok(points)
    }

    fn dataset(file: &str) -> String {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/ibois")
            .join(file);
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    /// Small documents exercising what the stream must handle as the DOM
    /// did: nesting, case, comments, CDATA, entities, namespaces, stray
    /// elements, duplicates.
    const ODD: &[&str] = &[
        "<a><polyline><point><x>1</x><y>&#50;</y><z><![CDATA[3]]></z></point></polyline><POLYLINE><point><x>1</x><y>2</y><z>3</z></point></POLYLINE></a>",
        "<a xmlns:p=\"u\"><p:Polyline><p:point><p:x>1<!--c-->2</p:x><y>2</y><z>3</z><q/></p:point></p:Polyline><Polyline/></a>",
        "<a><Polyline><point><x><b/>1</x><y>2</y><z>3</z></point></Polyline><Polyline/></a>",
        "<a><Polyline><point><x>1</x><x>2</x><y>2</y><z>3</z></point></Polyline><Polyline/></a>",
        "<a><Polyline><point><x> 1&amp;</x><y>2</y><z>3</z></point></Polyline><Polyline/></a>",
        "<a><Polyline><point><Polyline><point/></Polyline><x>1</x><y>2</y><z>3</z></point><p/></Polyline><Polyline/></a>",
        "<a><Polyline><point><x>1</x><y>&unknown;</y><z>3</z></point></Polyline></a>",
        "<a><Polyline><point><x>1</x><y>2</y><z>3</z></point></Polyline></a><b/>",
        "<!DOCTYPE a [<!ENTITY e \"1\">]><a/>",
        "<a x=\"1\" x=\"2\"/>",
        "<p:a/>",
        "<a></b>",
        "",
        "text",
        "<a b='&#0;'/>",
        "<a><Polyline><point><x>1\r\n2</x><y>2</y><z>3</z></point></Polyline><Polyline/></a>",
    ];

    #[test]
    fn the_stream_reads_as_the_dom_did() {
        for text in ODD {
            assert_eq!(read(text, 1.0), dom_read(text, 1.0), "{text}");
        }
        for file in [
            "type_plates_name_top_to_side_box.xml",
            "type_plates_name_cross_vda_hexshell.xml",
        ] {
            let text = dataset(file);
            assert_eq!(read(&text, 1.0), dom_read(&text, 1.0), "{file}");
        }
    }

    /// A declaration `roxmltree` takes and `xmlparser` does not (the
    /// proptest's seed `version="2.0"`), or neither takes.
    #[test]
    fn a_declaration_only_the_dom_takes_reads_as_the_dom_did() {
        let file = dataset("type_plates_name_top_to_side_box.xml");
        for (from, to) in [
            ("version=\"1.0\"", "version=\"2.0\""),
            ("encoding=\"utf-8\"", "encoding=\"u f\""),
            ("version=\"1.0\"", "versio=\"1.0\""),
        ] {
            assert!(file.contains(from));
            let text = file.replacen(from, to, 1);
            assert_eq!(read(&text, 1.0), dom_read(&text, 1.0), "{to}");
        }
        assert!(read(&file.replacen("1.0", "2.0", 1), 1.0).is_ok());
        // Any whitespace may follow `<?xml` by the grammar; `roxmltree`
        // takes a space only. The stream follows the grammar.
        let line_break = file.replacen("<?xml version", "<?xml\nversion", 1);
        let loops = |text: &str| {
            read(text, 1.0).map(|ps| ps.into_iter().map(|p| p.loops).collect::<Vec<_>>())
        };
        assert_eq!(loops(&line_break), loops(&file));
        assert!(dom_read(&line_break, 1.0).is_err());
    }

    proptest! {
        #![proptest_config(crate::proptest_support::config(300))]
        #[test]
        fn mutated_files_read_as_the_dom_did(
            edits in proptest::collection::vec(
                (any::<usize>(), proptest::sample::select(b"0123456789-.e /<>&;!?x:\"'\n#".to_vec())),
                1..6,
            ),
            cut in any::<usize>(),
            truncate in any::<bool>(),
        ) {
            let mut bytes = dataset("type_plates_name_top_to_side_box.xml").into_bytes();
            for (at, b) in edits {
                let i = at % bytes.len();
                bytes[i] = b;
            }
            if truncate {
                bytes.truncate(cut % (bytes.len() + 1));
            }
            let text = String::from_utf8_lossy(&bytes);
            // `roxmltree` takes `<?xml` followed by a space only, and reads
            // `<?xml` and a tab or line break as a processing instruction
            // with a reserved name; the grammar allows any whitespace there
            // (`VersionInfo ::= S 'version' …`), as the stream does
            // (`a_declaration_only_the_dom_takes_reads_as_the_dom_did`).
            let declaration = text.trim_start_matches('\u{feff}');
            prop_assume!(
                !declaration.starts_with("<?xml")
                    || !declaration[5..].starts_with(['\t', '\r', '\n'])
            );
            prop_assert_eq!(read(&text, 1.0), dom_read(&text, 1.0));
        }
    }

    fn doc(polylines: &[&[(f64, f64, f64)]]) -> String {
        let mut s =
            String::from("\u{feff}<?xml version=\"1.0\" encoding=\"utf-8\"?><input_polylines>");
        for pl in polylines {
            s.push_str("<Polyline>");
            for (x, y, z) in pl.iter() {
                s.push_str(&format!("<point><x>{x}</x><y>{y}</y><z>{z}</z></point>"));
            }
            s.push_str("</Polyline>");
        }
        s.push_str("</input_polylines>");
        s
    }

    const SQ0: &[(f64, f64, f64)] = &[
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        (1.0, 1.0, 0.0),
        (0.0, 0.0, 0.0),
    ];
    const SQ1: &[(f64, f64, f64)] = &[
        (0.0, 0.0, 2.0),
        (1.0, 0.0, 2.0),
        (1.0, 1.0, 2.0),
        (0.0, 0.0, 2.0),
    ];

    #[test]
    fn pairs_become_plates_bottom_first() {
        let text = doc(&[SQ0, SQ1, SQ0, &SQ1[..3]]);
        let plates = read(&text, 10.0).unwrap();
        assert_eq!(plates.len(), 2);
        let l = plates[0].loops.as_ref().unwrap();
        assert_eq!(l.bottom.len(), 3);
        assert_eq!(l.top[0], Point3::new(0.0, 0.0, 20.0));
        assert_eq!(l.bottom[1], Point3::new(10.0, 0.0, 0.0));
        // The second pair lacks the closing repeat on its top: tolerated.
        assert!(plates[1].loops.is_ok());
        assert_eq!(plates[0].line, Some(1));
    }

    #[test]
    fn unequal_pairs_are_a_plate_error() {
        let four = &[
            (0.0, 0.0, 2.0),
            (1.0, 0.0, 2.0),
            (1.0, 1.0, 2.0),
            (0.0, 1.0, 2.0),
            (0.0, 0.0, 2.0),
        ];
        let plates = read(&doc(&[SQ0, four]), 1.0).unwrap();
        let e = plates[0].loops.as_ref().unwrap_err();
        assert_eq!(e.code, code::VERTEX_CORRESPONDENCE);
        assert!(
            e.message.contains("3 vertices") && e.message.contains("has 4"),
            "{}",
            e.message
        );
    }

    #[test]
    fn file_errors_have_positions() {
        let e = read(&doc(&[SQ0]), 1.0).unwrap_err();
        assert!(e.message.contains("odd number"), "{}", e.message);
        let text = doc(&[SQ0, SQ1]);
        let e = read(&text[..text.len() / 2], 1.0).unwrap_err();
        assert_eq!(e.code, code::GEOMETRY_MALFORMED);
        assert!(e.line.is_some() && e.column.is_some());
        let bad = text.replacen("<y>1</y>", "<y>1,5</y>", 1);
        let e = read(&bad, 1.0).unwrap_err();
        assert!(
            e.message.contains("`1,5`, not a finite number"),
            "{}",
            e.message
        );
        assert_eq!(e.line, Some(1));
        let missing = text.replacen("<z>0</z>", "", 1);
        let e = read(&missing, 1.0).unwrap_err();
        assert!(
            e.message.contains("point 0 of polyline 0 has no <z>"),
            "{}",
            e.message
        );
        let inf = text.replacen("<x>1</x>", "<x>1e308</x>", 1);
        assert!(read(&inf, 1000.0).is_err());
        let multi = "<a>\n<Polyline>\n<point><x>1</x><y>2</y>\n<q/></point>";
        let e = read(multi, 1.0).unwrap_err();
        assert_eq!((e.line, e.column), (Some(4), Some(13)), "{e}");
    }
}
