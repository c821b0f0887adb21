//! Source positions inside a JSON scene file, for error messages, in both
//! worlds (flatland's `"segments"`, the 3D scenes' `"quads"`).
//!
//! serde_json reports line and column for syntax and shape errors, but a
//! *semantic* error found after parsing (a reflectance of 1.5, a zero-length
//! segment, a non-planar quad) has no position. [`scan`] walks the (already
//! syntactically valid) JSON text once and records, for every element of
//! the top-level list (`"segments"` or `"quads"`), the byte span of its
//! object, the byte offset of each of its keys, and its `"name"` string.
//! DESIGN ("Files"): an error names the file, the line and the field.

/// Where one element object of the list sits in the text.
#[derive(Debug, Clone, Default)]
pub(crate) struct ItemSpan {
    /// Byte offset of the opening `{`.
    pub start: usize,
    /// Byte offset one past the closing `}` (the text length if unterminated).
    pub end: usize,
    /// `(key, byte offset of its opening quote)` for the object's own keys.
    pub keys: Vec<(String, usize)>,
    /// The `"name"` string, decoded, if present.
    pub name: Option<String>,
}

impl ItemSpan {
    /// Offset of key `k`, or of the object's `{` if the key is absent.
    pub fn key_offset(&self, k: &str) -> usize {
        self.keys
            .iter()
            .find(|(name, _)| name == k)
            .map(|&(_, o)| o)
            .unwrap_or(self.start)
    }
}

/// Positions of the parts of a scene file.
#[derive(Debug, Clone, Default)]
pub(crate) struct Spans {
    /// Byte offset of the top-level list key, if present.
    pub list_key: Option<usize>,
    /// The list's element objects, in order.
    pub items: Vec<ItemSpan>,
}

impl Spans {
    /// Offset of key `field` in element `item`: the element's `{` when the
    /// key is absent, the list key when the element is, else the start.
    pub fn offset(&self, item: Option<usize>, field: &str) -> usize {
        match item.and_then(|i| self.items.get(i)) {
            Some(s) => s.key_offset(field),
            None => self.list_key.unwrap_or(0),
        }
    }

    /// The element whose object contains byte `offset`, with its index.
    pub fn item_at(&self, offset: usize) -> Option<(usize, &ItemSpan)> {
        self.items
            .iter()
            .enumerate()
            .find(|(_, s)| s.start <= offset && offset <= s.end)
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Ctx {
    /// An object; `item` marks an element of the list.
    Obj { item: bool },
    /// An array; `list` marks the top-level list.
    Arr { list: bool },
}

/// Scans `text` for the top-level array under key `list` and its element
/// objects. Tolerant of malformed input (it never panics), but only
/// meaningful for valid JSON.
pub(crate) fn scan(text: &str, list: &str) -> Spans {
    let b = text.as_bytes();
    let mut out = Spans::default();
    let mut stack: Vec<Ctx> = Vec::new();
    let mut expect_key = false;
    let mut last_top_key: Option<String> = None;
    let mut pending_name = false;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'{' => {
                let item = matches!(stack.last(), Some(Ctx::Arr { list: true }));
                if item {
                    out.items.push(ItemSpan {
                        start: i,
                        end: b.len(),
                        ..Default::default()
                    });
                }
                stack.push(Ctx::Obj { item });
                expect_key = true;
                pending_name = false;
            }
            b'[' => {
                let list = stack.len() == 1
                    && matches!(stack[0], Ctx::Obj { .. })
                    && last_top_key.as_deref() == Some(list);
                stack.push(Ctx::Arr { list });
                expect_key = false;
                pending_name = false;
            }
            b'}' | b']' => {
                if let Some(Ctx::Obj { item: true }) = stack.pop() {
                    if let Some(s) = out.items.last_mut() {
                        s.end = i + 1;
                    }
                }
                expect_key = false;
                pending_name = false;
            }
            b',' => {
                expect_key = matches!(stack.last(), Some(Ctx::Obj { .. }));
                pending_name = false;
            }
            b':' => expect_key = false,
            b'"' => {
                let start = i;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                let content = string_at(text, start, i);
                if expect_key {
                    if stack.len() == 1 {
                        if content == list {
                            out.list_key = Some(start);
                        }
                        last_top_key = Some(content.clone());
                    }
                    if let Some(Ctx::Obj { item: true }) = stack.last() {
                        if let Some(s) = out.items.last_mut() {
                            pending_name = content == "name";
                            s.keys.push((content, start));
                        }
                    }
                    expect_key = false;
                } else if pending_name {
                    if let (Some(Ctx::Obj { item: true }), Some(s)) =
                        (stack.last(), out.items.last_mut())
                    {
                        s.name = Some(content);
                    }
                    pending_name = false;
                }
            }
            _ => {}
        }
        i += 1;
    }
    out
}

/// The JSON string whose quotes are at bytes `open` and `close`, decoded
/// (escapes resolved); the raw text between them if it does not decode.
fn string_at(text: &str, open: usize, close: usize) -> String {
    let raw = text.get(open..=close.min(text.len().saturating_sub(1)));
    raw.and_then(|r| serde_json::from_str::<String>(r).ok())
        .unwrap_or_else(|| {
            text.get(open + 1..close.min(text.len()))
                .unwrap_or("")
                .to_string()
        })
}

/// 1-based `(line, column)` of a byte offset (column counted in characters).
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&c| c == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&c| c == b'\n')
        .map_or(0, |p| p + 1);
    let column = String::from_utf8_lossy(&before[line_start..])
        .chars()
        .count()
        + 1;
    (line, column)
}

/// The byte offset of 1-based `(line, column)` as serde_json reports it
/// (columns count bytes there); clamped to the text.
pub(crate) fn offset_of(text: &str, line: usize, column: usize) -> usize {
    let mut off = 0;
    for (n, l) in text.split_inclusive('\n').enumerate() {
        if n + 1 == line {
            return (off + column.saturating_sub(1)).min(text.len());
        }
        off += l.len();
    }
    text.len()
}

/// A `NaN`/`Infinity`-like token near `offset`, with its offset (serde_json
/// points at or just after the character it could not read).
pub(crate) fn non_finite_token(text: &str, offset: usize) -> Option<(&'static str, usize)> {
    const TOKENS: [&str; 6] = ["-Infinity", "Infinity", "-inf", "inf", "NaN", "nan"];
    let lo = offset.saturating_sub(10);
    let hi = (offset + 2).min(text.len());
    for start in lo..hi {
        if !text.is_char_boundary(start) {
            continue;
        }
        for tok in TOKENS {
            let after_value_start = text[..start].trim_end().ends_with([':', ',', '[']);
            if after_value_start && text[start..].starts_with(tok) {
                return Some((tok, start));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_items_and_keys() {
        let t = "{\n \"segments\": [\n  {\"name\": \"a\", \"from\": [0,0]},\n  {\"to\": [1, 2], \"name\": \"b\\\"c\"}\n ]\n}";
        let s = scan(t, "segments");
        assert_eq!(s.items.len(), 2);
        assert_eq!(s.items[0].name.as_deref(), Some("a"));
        assert_eq!(s.items[1].name.as_deref(), Some("b\"c"));
        assert_eq!(line_col(t, s.items[1].key_offset("to")), (4, 4));
        assert_eq!(line_col(t, s.list_key.unwrap()), (2, 2));
        assert_eq!(offset_of(t, 2, 2), s.list_key.unwrap());
        assert_eq!(s.offset(Some(7), "to"), s.list_key.unwrap());
        assert!(scan(t, "quads").items.is_empty());
    }

    #[test]
    fn names_decode_and_columns_count_characters() {
        let t = "{\"quads\": [{\"name\": \"caf\\u00e9 é\", \"emission\": -1}]}";
        let s = scan(t, "quads");
        assert_eq!(s.items[0].name.as_deref(), Some("café é"));
        let (line, column) = line_col(t, s.offset(Some(0), "emission"));
        assert_eq!((line, column), (1, 1 + t.find("\"emission").unwrap() - 1));
    }

    #[test]
    fn malformed_text_does_not_panic() {
        for t in [
            "",
            "\"",
            "{\"segments\": [{\"name\": \"a",
            "[[[{{{",
            "{\"a\\",
        ] {
            let s = scan(t, "segments");
            let _ = s.offset(Some(0), "x");
            let _ = line_col(t, t.len() + 3);
            let _ = non_finite_token(t, t.len());
        }
    }
}
