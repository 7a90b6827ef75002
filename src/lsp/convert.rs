//! The one place where byte spans meet editor positions, and file paths meet
//! URIs.
//!
//! The pipeline speaks byte offsets ([`Span`]); the editor speaks lines and
//! columns in the encoding negotiated at `initialize` (UTF-8 bytes when the
//! client offers it, else UTF-16 code units, the protocol's default). Each
//! encoding has its own column type ([`Utf8LineCol`] here,
//! [`WideLineCol`] in `line_index`), so that a column of one can never be
//! passed as the other; [`Positions`] is the only code that turns one into
//! an LSP [`Position`].
//!
//! The answers of [`crate::ide`] (platesd's own types, located by byte spans
//! of the editor's current text) become LSP types here too, one function a
//! request family: `ide` never sees a `Position`, a `Uri` or a protocol
//! struct. Solves made from an older text are mapped onto the current one
//! by [`crate::ide::Rebase`], in `ide`.

use std::path::{Component, Path, PathBuf};
use std::str::FromStr;

use std::collections::HashMap;

use tower_lsp_server::ls_types::{
    self as lsp, CodeAction, CodeActionKind, CodeActionOrCommand, CompletionItem,
    CompletionItemKind, CompletionResponse, DocumentLink, DocumentSymbol, Documentation,
    HoverContents, InlayHintLabel, InlayHintTooltip, Location, MarkupContent, MarkupKind,
    ParameterInformation, ParameterLabel, Position, PositionEncodingKind, Range, SemanticToken,
    SemanticTokenModifier, SemanticTokenType, SemanticTokens, SemanticTokensLegend, SignatureHelp,
    SignatureInformation, SymbolKind, TextEdit, Uri, WorkspaceEdit,
};

use crate::diagnostics::Span;
use crate::ide::{self, Edit};
use crate::line_index::{LineIndex, WideLineCol};
use crate::lsp::analysis::Analysis;

/// How the client counts columns.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Encoding {
    /// UTF-8 code units (bytes).
    Utf8,
    /// UTF-16 code units: the protocol's default, for clients that offer
    /// nothing else.
    #[default]
    Utf16,
}

impl Encoding {
    /// The encoding to use, given what the client offers
    /// (`general.positionEncodings`): UTF-8 when offered, since it is what
    /// our spans count and costs no conversion; otherwise UTF-16, which
    /// every client must support.
    pub fn negotiate(offered: Option<&[PositionEncodingKind]>) -> Encoding {
        match offered {
            Some(kinds) if kinds.contains(&PositionEncodingKind::UTF8) => Encoding::Utf8,
            _ => Encoding::Utf16,
        }
    }

    /// The protocol's name for it, for the server capabilities.
    pub fn kind(self) -> PositionEncodingKind {
        match self {
            Encoding::Utf8 => PositionEncodingKind::UTF8,
            Encoding::Utf16 => PositionEncodingKind::UTF16,
        }
    }
}

/// A 0-based line and a 0-based column in UTF-8 code units (bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Utf8LineCol {
    /// 0-based line.
    pub line: u32,
    /// 0-based column, in bytes from the line's start.
    pub col: u32,
}

/// A text with its line index, as the server keeps every version it solves
/// or answers from.
#[derive(Debug)]
pub struct SourceText {
    /// The text.
    pub text: String,
    /// Its line starts.
    pub index: LineIndex,
}

impl SourceText {
    /// Indexes `text`.
    pub fn new(text: String) -> SourceText {
        let index = LineIndex::new(&text);
        SourceText { text, index }
    }

    /// Converts positions of this text in `encoding`.
    pub fn positions(&self, encoding: Encoding) -> Positions<'_> {
        Positions {
            text: &self.text,
            index: &self.index,
            encoding,
        }
    }
}

/// Byte offsets of one text ↔ LSP positions in one encoding.
#[derive(Clone, Copy, Debug)]
pub struct Positions<'a> {
    text: &'a str,
    index: &'a LineIndex,
    encoding: Encoding,
}

impl Positions<'_> {
    /// The start and end (exclusive of its line break) of `line`, or `None`
    /// past the last line.
    fn line_bounds(&self, line: u32) -> Option<(usize, usize)> {
        let start = self.index.offset_of_utf8(self.text, line, 0);
        if self.index.line(start) != line {
            return None;
        }
        let rest = &self.text[start..];
        let end = start + rest.find(['\n', '\r']).unwrap_or(rest.len());
        Some((start, end))
    }

    fn utf8_line_col(&self, offset: usize) -> Utf8LineCol {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.index.line(offset);
        let start = self.index.offset_of_utf8(self.text, line, 0);
        Utf8LineCol {
            line,
            col: (offset - start) as u32,
        }
    }

    fn offset_of_utf8(&self, pos: Utf8LineCol) -> usize {
        let Some((start, end)) = self.line_bounds(pos.line) else {
            return self.text.len();
        };
        let mut offset = (start + pos.col as usize).min(end);
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        offset
    }

    /// The position of a byte offset (clamped to the text).
    pub fn position(&self, offset: usize) -> Position {
        match self.encoding {
            Encoding::Utf8 => {
                let p = self.utf8_line_col(offset);
                Position::new(p.line, p.col)
            }
            Encoding::Utf16 => {
                let p = self.index.wide_line_col(self.text, offset);
                Position::new(p.line, p.col)
            }
        }
    }

    /// The range of a span.
    pub fn range(&self, span: Span) -> Range {
        Range::new(self.position(span.start), self.position(span.end))
    }

    /// The byte offset of a position. A column past the end of its line
    /// means the end of the line, a line past the end of the text the end
    /// of the text (as the protocol asks), and a column inside a character
    /// its start.
    pub fn offset(&self, position: Position) -> usize {
        match self.encoding {
            Encoding::Utf8 => self.offset_of_utf8(Utf8LineCol {
                line: position.line,
                col: position.character,
            }),
            Encoding::Utf16 => {
                if self.line_bounds(position.line).is_none() {
                    return self.text.len();
                }
                self.index.offset_of_wide(
                    self.text,
                    WideLineCol {
                        line: position.line,
                        col: position.character,
                    },
                )
            }
        }
    }

    /// The span of a range (start and end ordered).
    pub fn span(&self, range: Range) -> Span {
        let (a, b) = (self.offset(range.start), self.offset(range.end));
        Span::new(a.min(b), a.max(b))
    }
}

/// The file a URI names, when it is a `file:` URI.
pub fn uri_to_path(uri: &Uri) -> Option<PathBuf> {
    let is_file = uri.scheme().as_str().eq_ignore_ascii_case("file");
    if !is_file {
        return None;
    }
    uri.to_file_path().map(|p| normalize(&p))
}

/// The `file:` URI of an absolute path.
pub fn path_to_uri(path: &Path) -> Option<Uri> {
    Uri::from_file_path(path).or_else(|| Uri::from_str(&format!("file://{}", path.display())).ok())
}

/// `path` with `.` and `..` resolved lexically (without touching the disk:
/// the file may not exist yet), so that the same file named two ways
/// compares equal.
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// A hover.
pub fn hover(a: &Analysis, h: ide::hover::Hover) -> lsp::Hover {
    lsp::Hover {
        contents: HoverContents::Markup(markdown(h.markdown)),
        range: h.span.map(|s| a.range(s)),
    }
}

fn markdown(value: String) -> MarkupContent {
    MarkupContent {
        kind: MarkupKind::Markdown,
        value,
    }
}

/// A definition: in this document, or in a geometry file at the start of a
/// line.
pub fn definition(a: &Analysis, target: ide::navigation::Target) -> Option<Location> {
    match target {
        ide::navigation::Target::Here(span) => Some(Location::new(a.uri.clone(), a.range(span))),
        ide::navigation::Target::File { path, line } => {
            let uri = path_to_uri(&normalize(&path))?;
            let at = Position::new(line, 0);
            Some(Location::new(uri, Range::new(at, at)))
        }
    }
}

/// Spans of this document as locations.
pub fn locations(a: &Analysis, spans: Vec<Span>) -> Vec<Location> {
    spans
        .into_iter()
        .map(|s| Location::new(a.uri.clone(), a.range(s)))
        .collect()
}

/// The outline.
pub fn symbols(a: &Analysis, symbols: Vec<ide::navigation::Symbol>) -> Vec<DocumentSymbol> {
    use ide::navigation::SymbolKind as K;
    symbols
        .into_iter()
        .map(|s| {
            #[expect(deprecated, reason = "`deprecated` is a required field of the type")]
            DocumentSymbol {
                name: s.name,
                detail: s.detail,
                kind: match s.kind {
                    K::Import => SymbolKind::NAMESPACE,
                    K::Plate => SymbolKind::STRUCT,
                    K::Module => SymbolKind::MODULE,
                    K::Sequence => SymbolKind::ARRAY,
                    K::Setup => SymbolKind::OBJECT,
                    K::Contact => SymbolKind::EVENT,
                },
                tags: None,
                deprecated: None,
                range: a.range(s.span),
                selection_range: a.range(s.selection),
                children: None,
            }
        })
        .collect()
}

/// Each import's link to its geometry file.
pub fn links(a: &Analysis, links: Vec<ide::navigation::Link>) -> Vec<DocumentLink> {
    links
        .into_iter()
        .filter_map(|l| {
            let path = normalize(&l.path);
            Some(DocumentLink {
                range: a.range(l.span),
                target: Some(path_to_uri(&path)?),
                tooltip: Some(format!("open {}", path.display())),
                data: None,
            })
        })
        .collect()
}

/// Completions.
pub fn completion(items: Vec<ide::completion::Item>) -> CompletionResponse {
    use ide::completion::Kind as K;
    CompletionResponse::Array(
        items
            .into_iter()
            .map(|it| CompletionItem {
                label: it.label,
                kind: Some(match it.kind {
                    K::Keyword => CompletionItemKind::KEYWORD,
                    K::Choice => CompletionItemKind::ENUM_MEMBER,
                    K::Function => CompletionItemKind::FUNCTION,
                    K::Module => CompletionItemKind::MODULE,
                    K::Unit => CompletionItemKind::UNIT,
                    K::Plate => CompletionItemKind::STRUCT,
                    K::Parameter => CompletionItemKind::PROPERTY,
                }),
                detail: Some(it.detail),
                insert_text: it.insert,
                documentation: it
                    .documentation
                    .map(|d| Documentation::MarkupContent(markdown(d))),
                ..CompletionItem::default()
            })
            .collect(),
    )
}

/// A signature.
pub fn signature(s: ide::signature::Signature) -> SignatureHelp {
    let parameters = s
        .parameters
        .into_iter()
        .map(|(label, doc)| ParameterInformation {
            label: ParameterLabel::Simple(label),
            documentation: Some(Documentation::MarkupContent(markdown(doc))),
        })
        .collect();
    SignatureHelp {
        signatures: vec![SignatureInformation {
            label: s.label,
            documentation: None,
            parameters: Some(parameters),
            active_parameter: s.active,
        }],
        active_signature: Some(0),
        active_parameter: s.active,
    }
}

/// Inlay hints.
pub fn inlay_hints(a: &Analysis, hints: Vec<ide::inlay::InlayHint>) -> Vec<lsp::InlayHint> {
    let positions = a.positions();
    hints
        .into_iter()
        .map(|h| lsp::InlayHint {
            position: positions.position(h.offset),
            label: InlayHintLabel::String(h.label),
            kind: None,
            text_edits: None,
            tooltip: Some(InlayHintTooltip::String(h.tooltip)),
            padding_left: None,
            padding_right: None,
            data: None,
        })
        .collect()
}

/// Edits of the current text.
pub fn edits(a: &Analysis, edits: Vec<Edit>) -> Vec<TextEdit> {
    edits
        .into_iter()
        .map(|e| TextEdit::new(a.range(e.span), e.text))
        .collect()
}

/// Edits of this document as a workspace edit; none as the empty edit.
pub fn workspace_edit(a: &Analysis, list: Vec<Edit>) -> WorkspaceEdit {
    if list.is_empty() {
        return WorkspaceEdit::default();
    }
    WorkspaceEdit {
        changes: Some(HashMap::from([(a.uri.clone(), edits(a, list))])),
        ..WorkspaceEdit::default()
    }
}

/// Code actions; their diagnostics located in the latest solve's text, as
/// they were published.
pub fn code_actions(a: &Analysis, actions: Vec<ide::actions::Action>) -> Vec<CodeActionOrCommand> {
    let published = a.latest.solved.source.positions(a.encoding);
    actions
        .into_iter()
        .map(|action| {
            CodeActionOrCommand::CodeAction(CodeAction {
                title: action.title,
                kind: Some(match action.kind {
                    ide::actions::ActionKind::QuickFix => CodeActionKind::QUICKFIX,
                    ide::actions::ActionKind::Rewrite => CodeActionKind::REFACTOR_REWRITE,
                }),
                diagnostics: Some(
                    action
                        .diagnostics
                        .iter()
                        .map(|d| crate::lsp::diagnostics::to_lsp(d, &a.uri, &published))
                        .collect(),
                ),
                edit: Some(WorkspaceEdit {
                    changes: Some(HashMap::from([(a.uri.clone(), edits(a, action.edits))])),
                    ..WorkspaceEdit::default()
                }),
                is_preferred: action.preferred.then_some(true),
                ..CodeAction::default()
            })
        })
        .collect()
}

/// The custom token type of unresolved names.
pub const UNRESOLVED: &str = "unresolvedReference";

/// The token types and modifiers the server uses, in the index order of
/// [`ide::tokens::Kind`].
pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: vec![
            SemanticTokenType::STRUCT,
            SemanticTokenType::TYPE,
            SemanticTokenType::NAMESPACE,
            SemanticTokenType::new(UNRESOLVED),
        ],
        token_modifiers: vec![SemanticTokenModifier::DECLARATION],
    }
}

/// The tokens of the whole document, in the negotiated encoding, each
/// relative to the previous one. Tokens may not overlap, and a token is on
/// one line: others are left out.
pub fn semantic_tokens(a: &Analysis, tokens: Vec<ide::tokens::Token>) -> SemanticTokens {
    let positions = a.positions();
    let mut data = Vec::with_capacity(tokens.len());
    let (mut line, mut column) = (0, 0);
    let mut end_of_last = 0;
    for t in tokens {
        if t.span.start < end_of_last {
            continue;
        }
        let range = positions.range(t.span);
        if range.start.line != range.end.line {
            continue;
        }
        let delta_line = range.start.line - line;
        let delta_start = if delta_line == 0 {
            range.start.character - column
        } else {
            range.start.character
        };
        data.push(SemanticToken {
            delta_line,
            delta_start,
            length: range.end.character - range.start.character,
            token_type: t.kind as u32,
            token_modifiers_bitset: u32::from(t.decl),
        });
        (line, column) = (range.start.line, range.start.character);
        end_of_last = t.span.end;
    }
    SemanticTokens {
        result_id: None,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_in_both_encodings_round_trip() {
        let t = SourceText::new("a\n/* é𝄞 */ x\nlast".into());
        let x = t.text.find('x').unwrap();
        let p8 = t.positions(Encoding::Utf8);
        let p16 = t.positions(Encoding::Utf16);
        // `/* ` 3, `é` 2 bytes or 1 unit, `𝄞` 4 bytes or 2 units, ` */ ` 4.
        assert_eq!(p8.position(x), Position::new(1, 13));
        assert_eq!(p16.position(x), Position::new(1, 10));
        assert_eq!(p8.offset(Position::new(1, 13)), x);
        assert_eq!(p16.offset(Position::new(1, 10)), x);
        // Past the end of a line: the end of the line; past the last line:
        // the end of the text.
        assert_eq!(p8.offset(Position::new(0, 40)), 1);
        assert_eq!(p16.offset(Position::new(0, 40)), 1);
        assert_eq!(p8.offset(Position::new(9, 0)), t.text.len());
        assert_eq!(p16.offset(Position::new(9, 0)), t.text.len());
        // Inside a character: its start.
        let e = t.text.find('é').unwrap();
        assert_eq!(p8.offset(Position::new(1, 4)), e);
        assert_eq!(p8.position(t.text.len()), Position::new(2, 4));
    }

    #[test]
    fn semantic_tokens_are_encoded_relative_to_the_previous_one() {
        let text = "plate a = extrude(outline: [(0,0,0), (100,0,0), (100,100,0), (0,100,0)], thickness: 10);
module m = [a, b];
sequence [m];
";
        let a = Analysis::of_text(text);
        let tokens = semantic_tokens(&a, ide::tokens::semantic_tokens(&a.ide())).data;
        let got: Vec<(u32, u32, u32, u32, u32)> = tokens
            .iter()
            .map(|t| {
                (
                    t.delta_line,
                    t.delta_start,
                    t.length,
                    t.token_type,
                    t.token_modifiers_bitset,
                )
            })
            .collect();
        use ide::tokens::Kind;
        assert_eq!(
            got,
            [
                (0, 6, 1, Kind::Plate as u32, 1),
                (1, 7, 1, Kind::Module as u32, 1),
                (0, 5, 1, Kind::Plate as u32, 0),
                (0, 3, 1, Kind::Unresolved as u32, 0),
                (1, 10, 1, Kind::Module as u32, 0),
            ]
        );
        assert_eq!(
            legend().token_types[Kind::Unresolved as usize].as_str(),
            UNRESOLVED
        );
    }

    #[test]
    fn a_link_is_a_file_uri_of_the_normalised_path() {
        let text = "import \"./parts/../parts/g.json\" as g;\n";
        let a = Analysis::of_text(text);
        let links = links(&a, ide::navigation::document_links(&a.ide()));
        assert_eq!(links.len(), 1);
        let target = links[0].target.as_ref().unwrap().as_str();
        assert!(
            target.starts_with("file://")
                && target.ends_with("/parts/g.json")
                && !target.contains(".."),
            "{target}"
        );
    }

    #[test]
    fn paths_are_normalised_lexically() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d.xml")),
            PathBuf::from("/a/c/d.xml")
        );
    }
}
