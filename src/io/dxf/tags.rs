//! DXF group codes: the (code, value) pairs every DXF file is made of, read with `nom`
//! from ASCII (LF or CRLF, two lines per pair) or binary DXF (the `AutoCAD Binary DXF`
//! sentinel, then a code of one byte (R12) or two (R13 and later) and a value whose type
//! the code's range decides).

use crate::io::Error;
use nom::IResult;
use nom::Parser;
use nom::bytes::complete::{tag, take, take_till};
use nom::number::complete::{le_f64, le_i16, le_i32, le_i64, le_u8, le_u16};
use std::borrow::Cow;

/// The length of the binary sentinel at the start of `data`, if there is one: the full
/// one, or with a bare line feed (as a text-mode copy of the file leaves it).
pub(crate) fn binary_sentinel(data: &[u8]) -> Option<usize> {
    let rest = data.strip_prefix(b"AutoCAD Binary DXF")?;
    if rest.starts_with(b"\r\n\x1a\x00") {
        Some(22)
    } else if rest.starts_with(b"\n\x1a\x00") {
        Some(21)
    } else {
        None
    }
}

/// One group: its code, its value, and where it is (the 1-based line of the code in ASCII,
/// the byte offset of the code in binary files).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Tag<'a> {
    pub code: i32,
    pub value: Value<'a>,
    pub pos: usize,
}

/// A group's value: text as it stands in ASCII files, typed in binary ones.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value<'a> {
    Text(&'a [u8]),
    Real(f64),
    Int(i64),
}

impl Tag<'_> {
    /// The value as text (Latin-1 where it is not UTF-8: pre-2007 files are in the
    /// drawing's code page), with the `\U+XXXX` escapes of pre-2007 files decoded.
    pub fn text(&self) -> Cow<'_, str> {
        match &self.value {
            Value::Text(b) => {
                let b = trim_end(b);
                let s = match std::str::from_utf8(b) {
                    Ok(s) => Cow::Borrowed(s),
                    Err(_) => Cow::Owned(b.iter().map(|&c| c as char).collect()),
                };
                if s.contains("\\U+") {
                    Cow::Owned(unescape(&s))
                } else {
                    s
                }
            }
            Value::Real(x) => Cow::Owned(x.to_string()),
            Value::Int(i) => Cow::Owned(i.to_string()),
        }
    }

    /// The value as a number; `None` when it is not one (or not finite).
    pub fn real(&self) -> Option<f64> {
        let x = match &self.value {
            Value::Text(b) => parse_real(b)?,
            Value::Real(x) => *x,
            Value::Int(i) => *i as f64,
        };
        x.is_finite().then_some(x)
    }

    /// The value as an integer; `None` when it is not one.
    pub fn int(&self) -> Option<i64> {
        match &self.value {
            Value::Text(b) => std::str::from_utf8(trim(b)).ok()?.parse().ok(),
            Value::Int(i) => Some(*i),
            Value::Real(x) => (x.fract() == 0.0 && x.abs() < 9e18).then_some(*x as i64),
        }
    }

    /// Whether the value is this text (ASCII comparison, trailing spaces ignored).
    pub fn is(&self, s: &str) -> bool {
        match &self.value {
            Value::Text(b) => trim(b) == s.as_bytes(),
            _ => false,
        }
    }
}

/// Decodes `\U+XXXX` (four hex digits, a UTF-16 code unit of the Basic Multilingual
/// Plane); anything else is kept as it is.
fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(k) = rest.find("\\U+") {
        out.push_str(&rest[..k]);
        let hex = rest
            .get(k + 3..k + 7)
            .filter(|h| h.bytes().all(|c| c.is_ascii_hexdigit()));
        match hex
            .and_then(|h| u32::from_str_radix(h, 16).ok())
            .and_then(char::from_u32)
        {
            Some(c) => {
                out.push(c);
                rest = &rest[k + 7..];
            }
            None => {
                out.push_str("\\U+");
                rest = &rest[k + 3..];
            }
        }
    }
    out.push_str(rest);
    out
}

fn trim_end(b: &[u8]) -> &[u8] {
    let mut e = b.len();
    while e > 0 && matches!(b[e - 1], b' ' | b'\t' | b'\r') {
        e -= 1;
    }
    &b[..e]
}

fn trim(b: &[u8]) -> &[u8] {
    let b = trim_end(b);
    let s = b
        .iter()
        .position(|c| !matches!(c, b' ' | b'\t'))
        .unwrap_or(b.len());
    &b[s..]
}

/// A DXF real: an optional sign, digits with an optional point, an optional exponent.
fn parse_real(b: &[u8]) -> Option<f64> {
    let b = trim(b);
    // Most reals take the exact fast path: no exponent, up to 19 digits.
    if let Some(x) = crate::io::decimal::fast(b) {
        return Some(x);
    }
    let s = std::str::from_utf8(b).ok()?;
    // Rust's parser also takes "inf", "nan" and "infinity"; DXF numbers are digits.
    if s.is_empty()
        || !s
            .bytes()
            .all(|c| c.is_ascii_digit() || b"+-.eE".contains(&c))
    {
        return None;
    }
    s.parse().ok()
}

/// One line, without its line feed (and carriage return).
fn line(i: &[u8]) -> IResult<&[u8], &[u8]> {
    let (rest, l) = take_till(|c| c == b'\n').parse(i)?;
    let rest = rest.strip_prefix(b"\n").unwrap_or(rest);
    Ok((rest, l.strip_suffix(b"\r").unwrap_or(l)))
}

/// The groups of an ASCII DXF file. A code line that is not an integer is an error with
/// its line; a final code without a value line is one too.
pub(crate) fn ascii(text: &[u8]) -> Result<Vec<Tag<'_>>, Error> {
    let mut tags = Vec::with_capacity(text.len() / 12);
    let mut i = text;
    let mut line_no = 1;
    // A UTF-8 byte order mark may open the file.
    if let Some(rest) = i.strip_prefix(b"\xEF\xBB\xBF") {
        i = rest;
    }
    while !i.is_empty() {
        let (rest, code_line) = line(i).map_err(|_| eof(line_no))?;
        if rest.is_empty() && trim(code_line).is_empty() {
            break; // trailing blank line
        }
        let code: i32 = std::str::from_utf8(trim(code_line))
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| Error::Syntax {
                line: line_no,
                column: 1,
                message: format!(
                    "a group code must be an integer, found {:?}",
                    String::from_utf8_lossy(&code_line[..code_line.len().min(40)])
                ),
            })?;
        if rest.is_empty() {
            return Err(Error::Syntax {
                line: line_no,
                column: 1,
                message: format!("group code {code} has no value line: the file is truncated"),
            });
        }
        let (rest, value) = line(rest).map_err(|_| eof(line_no + 1))?;
        tags.push(Tag {
            code,
            value: Value::Text(value),
            pos: line_no,
        });
        line_no += 2;
        i = rest;
        if code == 0 && trim(value) == b"EOF" {
            break; // what follows EOF is not DXF (ezdxf ignores it too)
        }
    }
    Ok(tags)
}

fn eof(line: usize) -> Error {
    Error::Syntax {
        line,
        column: 1,
        message: "unexpected end of the file".into(),
    }
}

/// The type of a binary value, by its group code's range (DXF reference, "Group Code
/// Value Types").
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Text,
    Real,
    I16,
    I32,
    I64,
    Bool,
    Chunk,
}

fn kind(code: i32) -> Kind {
    match code {
        10..=59 | 110..=149 | 210..=239 | 460..=469 | 1010..=1059 => Kind::Real,
        60..=79 | 170..=179 | 270..=289 | 370..=389 | 400..=409 | 1060..=1070 => Kind::I16,
        90..=99 | 420..=429 | 440..=459 | 1071 => Kind::I32,
        160..=169 => Kind::I64,
        290..=299 => Kind::Bool,
        310..=319 | 1004 => Kind::Chunk,
        _ => Kind::Text,
    }
}

/// The groups of a binary DXF file (after the sentinel).
pub(crate) fn binary(data: &[u8]) -> Result<Vec<Tag<'_>>, Error> {
    let base = binary_sentinel(data).unwrap_or(0);
    let body = &data[base..];
    // R12 writes one-byte codes: the first group (0, "SECTION") is then 0x00 'S'; R13 and
    // later write two bytes: 0x00 0x00 'S'.
    let wide = body.len() >= 2 && body[0] == 0 && body[1] == 0;
    let mut tags = Vec::with_capacity(body.len() / 10);
    let mut i = body;
    while !i.is_empty() {
        let pos = base + (body.len() - i.len());
        let bad = |what: &str| Error::Syntax {
            line: 1,
            column: pos + 1,
            message: format!("binary DXF: {what} at byte {pos}"),
        };
        let (rest, code) = if wide {
            le_i16::<_, nom::error::Error<&[u8]>>
                .parse(i)
                .map(|(r, c)| (r, i32::from(c)))
                .map_err(|_| bad("a truncated group code"))?
        } else {
            let (r, c) = le_u8::<_, nom::error::Error<&[u8]>>
                .parse(i)
                .map_err(|_| bad("a truncated group code"))?;
            if c == 255 {
                le_u16::<_, nom::error::Error<&[u8]>>
                    .parse(r)
                    .map(|(r, c)| (r, i32::from(c)))
                    .map_err(|_| bad("a truncated group code"))?
            } else {
                (r, i32::from(c))
            }
        };
        let parsed: IResult<&[u8], Value> = match kind(code) {
            Kind::Text => {
                let r: IResult<&[u8], &[u8]> = take_till(|c| c == 0).parse(rest);
                r.and_then(|(r, s)| tag(&b"\0"[..]).parse(r).map(|(r, _)| (r, Value::Text(s))))
            }
            Kind::Real => le_f64.parse(rest).map(|(r, x)| (r, Value::Real(x))),
            Kind::I16 => le_i16.parse(rest).map(|(r, x)| (r, Value::Int(x.into()))),
            Kind::I32 => le_i32.parse(rest).map(|(r, x)| (r, Value::Int(x.into()))),
            Kind::I64 => le_i64.parse(rest).map(|(r, x)| (r, Value::Int(x))),
            Kind::Bool => le_u8.parse(rest).map(|(r, x)| (r, Value::Int(x.into()))),
            Kind::Chunk => le_u8
                .parse(rest)
                .and_then(|(r, n)| take(n).parse(r))
                .map(|(r, s)| (r, Value::Text(s))),
        };
        let (rest, value) =
            parsed.map_err(|_| bad(&format!("group code {code} has a truncated value")))?;
        let eof = code == 0 && value == Value::Text(b"EOF");
        tags.push(Tag { code, value, pos });
        if eof {
            break; // what follows EOF is not DXF (ezdxf ignores it too)
        }
        i = rest;
    }
    Ok(tags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_pairs_with_crlf_and_spaces() {
        let t = ascii(b"  0\r\nSECTION\r\n  2\r\nHEADER\r\n 10\r\n1.5e3\r\n").unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(
            (t[0].code, t[0].text().as_ref(), t[0].pos),
            (0, "SECTION", 1)
        );
        assert!(t[1].is("HEADER"));
        assert_eq!(t[2].real(), Some(1500.0));
        assert!(ascii(b"x\nSECTION\n").is_err());
        assert!(ascii(b"0\nSECTION\n2\n").is_err());
        assert_eq!(ascii(b"10\nnan\n").unwrap()[0].real(), None);
    }

    #[test]
    fn binary_codes_of_both_widths() {
        let mut r12 = b"AutoCAD Binary DXF\r\n\x1a\x00".to_vec();
        r12.extend(b"\x00SECTION\x00");
        r12.push(10);
        r12.extend(2.5f64.to_le_bytes());
        r12.push(255);
        r12.extend(1071u16.to_le_bytes());
        r12.extend(7i32.to_le_bytes());
        let t = binary(&r12).unwrap();
        assert!(t[0].is("SECTION"));
        assert_eq!(t[1].real(), Some(2.5));
        assert_eq!((t[2].code, t[2].int()), (1071, Some(7)));
        let mut wide = b"AutoCAD Binary DXF\r\n\x1a\x00".to_vec();
        wide.extend(b"\x00\x00SECTION\x00");
        wide.extend(70i16.to_le_bytes());
        wide.extend(3i16.to_le_bytes());
        let t = binary(&wide).unwrap();
        assert_eq!((t[1].code, t[1].int()), (70, Some(3)));
        wide.pop();
        assert!(binary(&wide).is_err());
    }
}
