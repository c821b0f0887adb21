//! Source positions inside a flatland scene file, for error messages.
//!
//! serde_json reports line and column for syntax and shape errors, but a
//! *semantic* error found after parsing (a reflectance of 1.5, a zero-length
//! segment) has no position. This scanner walks the (already syntactically
//! valid) JSON text once and records, for every element of the top-level
//! `"segments"` array, the byte span of its object, the byte offset of each of
//! its keys, and its `"name"` string. DESIGN ("Files"): an error names the
//! file, the line and the field.

/// Where one segment object sits in the text.
#[derive(Debug, Clone, Default)]
pub(crate) struct SegmentSpan {
    /// Byte offset of the opening `{`.
    pub start: usize,
    /// Byte offset one past the closing `}` (the text length if unterminated).
    pub end: usize,
    /// `(key, byte offset of its opening quote)` for the object's own keys.
    pub keys: Vec<(String, usize)>,
    /// The raw contents of the `"name"` string, if present.
    pub name: Option<String>,
}

/// Positions of the scene's parts.
#[derive(Debug, Clone, Default)]
pub(crate) struct SceneSpans {
    /// Byte offset of the top-level `"segments"` key, if present.
    pub segments_key: Option<usize>,
    pub segments: Vec<SegmentSpan>,
}

impl SegmentSpan {
    /// Offset of key `k`, or of the object's `{` if the key is absent.
    pub fn key_offset(&self, k: &str) -> usize {
        self.keys
            .iter()
            .find(|(name, _)| name == k)
            .map(|&(_, o)| o)
            .unwrap_or(self.start)
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Ctx {
    /// An object; `segment` marks an element of the segments array.
    Obj { segment: bool },
    /// An array; `segments` marks the top-level segments array.
    Arr { segments: bool },
}

/// Scans `text`. Tolerant of malformed input (it never panics), but only
/// meaningful for valid JSON.
pub(crate) fn scan(text: &str) -> SceneSpans {
    let b = text.as_bytes();
    let mut out = SceneSpans::default();
    let mut stack: Vec<Ctx> = Vec::new();
    let mut expect_key = false;
    let mut last_top_key: Option<String> = None;
    let mut pending_name = false;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'{' => {
                let segment = matches!(stack.last(), Some(Ctx::Arr { segments: true }));
                if segment {
                    out.segments.push(SegmentSpan {
                        start: i,
                        end: b.len(),
                        ..Default::default()
                    });
                }
                stack.push(Ctx::Obj { segment });
                expect_key = true;
                pending_name = false;
            }
            b'[' => {
                let segments = stack.len() == 1
                    && matches!(stack[0], Ctx::Obj { .. })
                    && last_top_key.as_deref() == Some("segments");
                stack.push(Ctx::Arr { segments });
                expect_key = false;
                pending_name = false;
            }
            b'}' | b']' => {
                if let Some(Ctx::Obj { segment: true }) = stack.pop() {
                    if let Some(s) = out.segments.last_mut() {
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
                let mut content = String::new();
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    if i < b.len() {
                        // Raw bytes are enough for ASCII keys and names.
                        content.push(b[i] as char);
                    }
                    i += 1;
                }
                if expect_key {
                    if stack.len() == 1 {
                        if content == "segments" {
                            out.segments_key = Some(start);
                        }
                        last_top_key = Some(content.clone());
                    }
                    if let Some(Ctx::Obj { segment: true }) = stack.last() {
                        if let Some(s) = out.segments.last_mut() {
                            pending_name = content == "name";
                            s.keys.push((content, start));
                        }
                    }
                    expect_key = false;
                } else if pending_name {
                    if let (Some(Ctx::Obj { segment: true }), Some(s)) =
                        (stack.last(), out.segments.last_mut())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_segments_and_keys() {
        let t = "{\n \"segments\": [\n  {\"name\": \"a\", \"from\": [0,0]},\n  {\"to\": [1, 2], \"name\": \"b\\\"c\"}\n ]\n}";
        let s = scan(t);
        assert_eq!(s.segments.len(), 2);
        assert_eq!(s.segments[0].name.as_deref(), Some("a"));
        assert_eq!(s.segments[1].name.as_deref(), Some("b\"c"));
        assert_eq!(line_col(t, s.segments[1].key_offset("to")), (4, 4));
        assert_eq!(line_col(t, s.segments_key.unwrap()), (2, 2));
        assert_eq!(offset_of(t, 2, 2), s.segments_key.unwrap());
    }
}
