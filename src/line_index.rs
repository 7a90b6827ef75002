//! Byte offsets ↔ lines and columns. One index per text, built once.
//!
//! Two coordinate systems, deliberately two types: [`LineCol`] counts
//! columns in Unicode scalar values (what the terminal and the JSON output
//! show), [`WideLineCol`] in UTF-16 code units (what most editors count).

/// A 0-based line and a 0-based column in Unicode scalar values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LineCol {
    /// 0-based line.
    pub line: u32,
    /// 0-based column, in Unicode scalar values.
    pub col: u32,
}

/// A 0-based line and a 0-based column in UTF-16 code units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct WideLineCol {
    /// 0-based line.
    pub line: u32,
    /// 0-based column, in UTF-16 code units.
    pub col: u32,
}

/// The start offset of every line of a text.
#[derive(Clone, Debug)]
pub struct LineIndex {
    starts: Vec<usize>,
    len: usize,
}

impl LineIndex {
    /// Indexes `text`. Lines end at `\n`, `\r\n` or a lone `\r`, as the
    /// grammar's comments and the Language Server Protocol have them.
    pub fn new(text: &str) -> LineIndex {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        starts.extend(
            bytes
                .iter()
                .enumerate()
                .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')))
                .map(|(i, _)| i + 1),
        );
        LineIndex {
            starts,
            len: text.len(),
        }
    }

    fn line_of(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.len);
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        (line, self.starts[line])
    }

    /// The 0-based line of a byte offset (clamped to the text), in O(log n).
    pub fn line(&self, offset: usize) -> u32 {
        self.line_of(offset).0 as u32
    }

    /// The position of a byte offset (clamped to the text, and moved back to a
    /// character boundary).
    pub fn line_col(&self, text: &str, offset: usize) -> LineCol {
        let (line, start) = self.line_of(offset);
        let mut end = offset.min(text.len());
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        LineCol {
            line: line as u32,
            col: text[start..end].chars().count() as u32,
        }
    }

    /// The UTF-16 position of a byte offset.
    pub fn wide_line_col(&self, text: &str, offset: usize) -> WideLineCol {
        let (line, start) = self.line_of(offset);
        let mut end = offset.min(text.len());
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        WideLineCol {
            line: line as u32,
            col: text[start..end].encode_utf16().count() as u32,
        }
    }

    /// The byte offset of a UTF-16 position (clamped to its line).
    pub fn offset_of_wide(&self, text: &str, pos: WideLineCol) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |&e| e);
        let mut units = 0u32;
        for (i, ch) in text[start..end].char_indices() {
            if units >= pos.col || ch == '\n' || ch == '\r' {
                return start + i;
            }
            units += ch.len_utf16() as u32;
        }
        end
    }

    /// The byte range of 0-based `line`, its line break included; `None`
    /// past the last line.
    pub fn line_range(&self, line: usize) -> Option<std::ops::Range<usize>> {
        let start = *self.starts.get(line)?;
        Some(start..self.starts.get(line + 1).map_or(self.len, |&e| e))
    }

    /// How many lines the text has (one more than its line breaks).
    pub fn line_count(&self) -> usize {
        self.starts.len()
    }

    /// The byte offset of a UTF-8 position (line, column in bytes), clamped.
    pub fn offset_of_utf8(&self, text: &str, line: u32, col: u32) -> usize {
        let Some(&start) = self.starts.get(line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(line as usize + 1)
            .map_or(text.len(), |&e| e);
        let mut o = (start + col as usize).min(end);
        while !text.is_char_boundary(o) {
            o -= 1;
        }
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_count_scalar_values_and_utf16_units() {
        let text = "a\n// é𝄞x\nz";
        let idx = LineIndex::new(text);
        let x = text.find('x').unwrap();
        assert_eq!(idx.line_col(text, x), LineCol { line: 1, col: 5 });
        assert_eq!(idx.wide_line_col(text, x), WideLineCol { line: 1, col: 6 });
        assert_eq!(idx.offset_of_wide(text, WideLineCol { line: 1, col: 6 }), x);
        assert_eq!(idx.line_col(text, text.len()), LineCol { line: 2, col: 1 });
    }

    #[test]
    fn a_lone_cr_is_a_line_break_and_crlf_one() {
        let text = "a\rb\r\nc\nd";
        let idx = LineIndex::new(text);
        let at = |c: char| idx.line_col(text, text.find(c).unwrap());
        assert_eq!(at('b'), LineCol { line: 1, col: 0 });
        assert_eq!(at('c'), LineCol { line: 2, col: 0 });
        assert_eq!(at('d'), LineCol { line: 3, col: 0 });
        assert_eq!(idx.line_count(), 4);
        assert_eq!(idx.line_range(1), Some(2..5));
        // A column past the end of a line stops before its `\r`.
        assert_eq!(idx.offset_of_wide(text, WideLineCol { line: 0, col: 9 }), 1);
    }

    #[test]
    fn offsets_inside_a_character_move_back() {
        let text = "é";
        let idx = LineIndex::new(text);
        assert_eq!(idx.line_col(text, 1), LineCol { line: 0, col: 0 });
        assert_eq!(idx.offset_of_utf8(text, 0, 1), 0);
    }
}
