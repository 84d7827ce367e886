//! OBJ's lexical layer: logical lines (continuations joined, comments removed), the fast
//! path for plain vertices, and tokens with their offsets.

use crate::io::Error;
use crate::vector::DVec4;
use std::borrow::Cow;

/// One logical line: physical lines joined at trailing backslashes, comments removed.
pub(super) struct Logical<'a> {
    pub(super) text: Cow<'a, str>,
    /// (offset in `text`, physical line, byte offset of that piece in its physical line)
    pieces: Vec<(usize, usize, usize)>,
    pub(super) line: usize,
}

impl Logical<'_> {
    /// The 1-based (line, column) of a byte offset in the logical text.
    pub(super) fn position(&self, offset: usize) -> (usize, usize) {
        let mut at = (self.line, offset + 1);
        for &(start, line, base) in &self.pieces {
            if offset >= start {
                at = (line, offset - start + base + 1);
            }
        }
        at
    }
}

pub(super) fn strip_comment(line: &str) -> &str {
    let line = line.strip_suffix('\r').unwrap_or(line);
    match line.find('#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The logical lines of a text: physical lines joined at trailing backslashes, comments
/// removed. A `v` line without comment or continuation is parsed on the spot (the hot
/// path of large files) and handed over as a vertex instead.
pub(super) enum Item<'a> {
    Line(Logical<'a>),
    Vertex(DVec4),
}

pub(super) fn for_each_line<'a>(
    text: &'a str,
    mut f: impl FnMut(Item<'a>) -> Result<(), Error>,
) -> Result<(), Error> {
    // A final newline ends the last line; it does not start an empty one.
    let body = text.strip_suffix('\n').unwrap_or(text);
    let mut pending: Option<Logical> = None;
    for (i, raw) in body.split('\n').enumerate() {
        let line_no = i + 1;
        // A comment or a continuation fails the fast path: '#' and '\\' are not numbers.
        if pending.is_none()
            && raw.starts_with("v ")
            && let Some(v) = fast_vertex(raw)
        {
            f(Item::Vertex(v))?;
            continue;
        }
        let body = strip_comment(raw);
        let trimmed = body.trim_end();
        let (content, continues) = match trimmed.strip_suffix('\\') {
            Some(c) => (c, true),
            None => (body, false),
        };
        let joined = match pending.take() {
            Some(mut p) => {
                let start = p.text.len() + 1;
                let mut s = p.text.into_owned();
                s.push(' ');
                s.push_str(content);
                p.pieces.push((start, line_no, 0));
                p.text = Cow::Owned(s);
                p
            }
            None => Logical {
                text: Cow::Borrowed(content),
                pieces: Vec::new(),
                line: line_no,
            },
        };
        if continues {
            pending = Some(joined);
        } else {
            f(Item::Line(joined))?;
        }
    }
    if let Some(p) = pending {
        let (line, column) = p.position(p.text.len());
        return Err(Error::Syntax {
            line,
            column,
            message: "a line continuation (trailing backslash) at the end of the file".into(),
        });
    }
    Ok(())
}

/// `v x y z [w]` with finite numbers, or `None` (the general path then reports the error, or
/// reads what the fast path does not: comments, continuations). The tokens are split at
/// ASCII white space, as [`str::split_ascii_whitespace`] does, without its per-character
/// searcher.
pub(super) fn fast_vertex(line: &str) -> Option<DVec4> {
    let b = line.as_bytes();
    let mut c = [0.0, 0.0, 0.0, 1.0];
    let mut n = 0;
    let mut i = 2;
    loop {
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == b.len() {
            break;
        }
        if n == 4 {
            return None;
        }
        // Most coordinates take the exact fast path (finite by construction), which scans
        // the token itself; the others are parsed in full.
        match crate::io::decimal::fast_prefix(b, i) {
            Some((x, end)) if b.get(end).is_none_or(|c| c.is_ascii_whitespace()) => {
                c[n] = x;
                i = end;
            }
            _ => {
                let start = i;
                while i < b.len() && !b[i].is_ascii_whitespace() {
                    i += 1;
                }
                c[n] = line
                    .get(start..i)?
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite())?;
            }
        }
        n += 1;
    }
    (n >= 3).then(|| DVec4::from_array(c))
}

/// Whitespace-separated tokens with their byte offsets.
pub(super) fn tokens(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i >= bytes.len() {
            return None;
        }
        let start = i;
        while i < bytes.len() && !bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        Some((start, &text[start..i]))
    })
}
