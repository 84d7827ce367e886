//! SVG path data (`d` attributes) by the SVG 2 grammar: a byte scanner that builds each
//! number as it goes and allocates nothing per number.
//!
//! The traps, all handled as the grammar says: numbers are greedy and may start with `.`
//! (`M0.6.5` is `0.6, .5`), signs include `+`, exponents are `e`/`E` with optional sign
//! (an `e` not followed by digits ends the number), arc flags are one character each
//! (`a1 1 0 00.5.5`), extra coordinate pairs after `M` are line-tos (relative after `m`),
//! a command after `Z` starts at the subpath's start point, `S` and `T` reflect the previous
//! control point only after `C`/`S` (resp. `Q`/`T`), and an error keeps the path up to the
//! last complete segment.

use crate::io::decimal::{POW10, fast_prefix, scan_digits};
use core::fmt;

/// One path-data segment as written, relative or absolute.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum RawSegment {
    MoveTo {
        abs: bool,
        x: f64,
        y: f64,
    },
    LineTo {
        abs: bool,
        x: f64,
        y: f64,
    },
    HorizontalLineTo {
        abs: bool,
        x: f64,
    },
    VerticalLineTo {
        abs: bool,
        y: f64,
    },
    CurveTo {
        abs: bool,
        x1: f64,
        y1: f64,
        x2: f64,
        y2: f64,
        x: f64,
        y: f64,
    },
    SmoothCurveTo {
        abs: bool,
        x2: f64,
        y2: f64,
        x: f64,
        y: f64,
    },
    Quadratic {
        abs: bool,
        x1: f64,
        y1: f64,
        x: f64,
        y: f64,
    },
    SmoothQuadratic {
        abs: bool,
        x: f64,
        y: f64,
    },
    EllipticalArc {
        abs: bool,
        rx: f64,
        ry: f64,
        x_axis_rotation: f64,
        large_arc: bool,
        sweep: bool,
        x: f64,
        y: f64,
    },
    ClosePath {
        abs: bool,
    },
}

/// The kinds of [`RawSegment`], in the order of [`ARITY`]: the low four bits of an op.
const KINDS: &[u8; 10] = b"MLHVCSQTAZ";
/// How many numbers each kind takes (an arc's two flags are in its op, not among them).
const ARITY: [usize; 10] = [2, 2, 1, 1, 6, 4, 4, 2, 5, 0];
const ABS: u8 = 1 << 4;
const LARGE_ARC: u8 = 1 << 5;
const SWEEP: u8 = 1 << 6;
// The kinds by name, their places in KINDS.
const MOVE: u8 = 0;
const LINE: u8 = 1;
const HLINE: u8 = 2;
const VLINE: u8 = 3;
const CUBIC: u8 = 4;
const SMOOTH_CUBIC: u8 = 5;
const QUAD: u8 = 6;
const SMOOTH_QUAD: u8 = 7;
const ARC: u8 = 8;
const CLOSE: u8 = 9;

/// Raw segments as [`parse_raw`] stores them: one byte per segment for its command (kind,
/// absolute or relative, and an arc's flags) and all the numbers in one array, in the order
/// written. A cubic takes 49 bytes here and a lineto 17, where a `Vec<RawSegment>` spends
/// 56 on each (the size of its largest variant); [`RawPath::iter`] gives the segments back.
#[derive(Clone, Default, PartialEq)]
pub struct RawPath {
    ops: Vec<u8>,
    args: Vec<f64>,
}

impl RawPath {
    /// The number of segments.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether there are no segments.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The segments in order.
    pub fn iter(&self) -> RawIter<'_> {
        RawIter {
            ops: self.ops.iter(),
            args: &self.args,
        }
    }

    /// Appends a segment.
    pub fn push(&mut self, seg: RawSegment) {
        use RawSegment::*;
        let (kind, abs, flags, args): (u8, bool, u8, &[f64]) = match seg {
            MoveTo { abs, x, y } => (MOVE, abs, 0, &[x, y]),
            LineTo { abs, x, y } => (LINE, abs, 0, &[x, y]),
            HorizontalLineTo { abs, x } => (HLINE, abs, 0, &[x]),
            VerticalLineTo { abs, y } => (VLINE, abs, 0, &[y]),
            CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => (CUBIC, abs, 0, &[x1, y1, x2, y2, x, y]),
            SmoothCurveTo { abs, x2, y2, x, y } => (SMOOTH_CUBIC, abs, 0, &[x2, y2, x, y]),
            Quadratic { abs, x1, y1, x, y } => (QUAD, abs, 0, &[x1, y1, x, y]),
            SmoothQuadratic { abs, x, y } => (SMOOTH_QUAD, abs, 0, &[x, y]),
            EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => (
                ARC,
                abs,
                if large_arc { LARGE_ARC } else { 0 } | if sweep { SWEEP } else { 0 },
                &[rx, ry, x_axis_rotation, x, y],
            ),
            ClosePath { abs } => (CLOSE, abs, 0, &[]),
        };
        self.ops.push(kind | flags | if abs { ABS } else { 0 });
        self.args.extend_from_slice(args);
    }
}

impl fmt::Debug for RawPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl FromIterator<RawSegment> for RawPath {
    fn from_iter<I: IntoIterator<Item = RawSegment>>(segs: I) -> Self {
        let mut path = RawPath::default();
        for seg in segs {
            path.push(seg);
        }
        path
    }
}

impl<'a> IntoIterator for &'a RawPath {
    type Item = RawSegment;
    type IntoIter = RawIter<'a>;
    fn into_iter(self) -> RawIter<'a> {
        self.iter()
    }
}

/// The segments of a [`RawPath`], decoded one by one.
#[derive(Clone, Debug)]
pub struct RawIter<'a> {
    ops: std::slice::Iter<'a, u8>,
    args: &'a [f64],
}

impl Iterator for RawIter<'_> {
    type Item = RawSegment;

    #[inline]
    fn next(&mut self) -> Option<RawSegment> {
        use RawSegment::*;
        let op = *self.ops.next()?;
        let (kind, abs) = (op & 15, op & ABS != 0);
        // Every op was pushed with its numbers, so the array holds them.
        let (a, rest) = self
            .args
            .split_at(ARITY[kind as usize].min(self.args.len()));
        self.args = rest;
        let n = |i: usize| a.get(i).copied().unwrap_or(f64::NAN);
        Some(match kind {
            MOVE => MoveTo {
                abs,
                x: n(0),
                y: n(1),
            },
            LINE => LineTo {
                abs,
                x: n(0),
                y: n(1),
            },
            HLINE => HorizontalLineTo { abs, x: n(0) },
            VLINE => VerticalLineTo { abs, y: n(0) },
            CUBIC => CurveTo {
                abs,
                x1: n(0),
                y1: n(1),
                x2: n(2),
                y2: n(3),
                x: n(4),
                y: n(5),
            },
            SMOOTH_CUBIC => SmoothCurveTo {
                abs,
                x2: n(0),
                y2: n(1),
                x: n(2),
                y: n(3),
            },
            QUAD => Quadratic {
                abs,
                x1: n(0),
                y1: n(1),
                x: n(2),
                y: n(3),
            },
            SMOOTH_QUAD => SmoothQuadratic {
                abs,
                x: n(0),
                y: n(1),
            },
            ARC => EllipticalArc {
                abs,
                rx: n(0),
                ry: n(1),
                x_axis_rotation: n(2),
                large_arc: op & LARGE_ARC != 0,
                sweep: op & SWEEP != 0,
                x: n(3),
                y: n(4),
            },
            _ => ClosePath { abs },
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        self.ops.size_hint()
    }
}

impl ExactSizeIterator for RawIter<'_> {}

/// A segment in absolute coordinates with H/V turned into L and S/T expanded.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum AbsSegment {
    MoveTo([f64; 2]),
    LineTo([f64; 2]),
    CubicTo([f64; 2], [f64; 2], [f64; 2]),
    QuadTo([f64; 2], [f64; 2]),
    /// `rx ry x-axis-rotation(degrees) large-arc sweep` and the end point.
    ArcTo {
        rx: f64,
        ry: f64,
        rotation: f64,
        large_arc: bool,
        sweep: bool,
        to: [f64; 2],
    },
    ClosePath,
}

/// What is wrong in path data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathErrorKind {
    /// The data does not begin with a moveto.
    ExpectedMoveTo,
    /// A number was expected here.
    ExpectedNumber,
    /// An arc flag (`0` or `1`) was expected here.
    ExpectedFlag,
    /// A number is too large for f64.
    NumberOutOfRange,
    /// A character that is neither a command, a number nor a separator.
    UnexpectedChar(char),
    /// Numbers after `Z`/`z`, which takes none.
    NumberAfterClosePath,
}

/// An error in path data, at a byte offset inside the attribute value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathError {
    /// Byte offset inside the `d` value (0-based).
    pub offset: usize,
    /// What is wrong.
    pub kind: PathErrorKind,
}

impl fmt::Display for PathError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            PathErrorKind::ExpectedMoveTo => {
                "path data must begin with a moveto (M or m)".to_string()
            }
            PathErrorKind::ExpectedNumber => "expected a number".to_string(),
            PathErrorKind::ExpectedFlag => "expected an arc flag, 0 or 1".to_string(),
            PathErrorKind::NumberOutOfRange => "number out of the range of f64".to_string(),
            PathErrorKind::UnexpectedChar(c) => format!("unexpected character {c:?}"),
            PathErrorKind::NumberAfterClosePath => "closepath (Z) takes no numbers".to_string(),
        };
        write!(f, "{what} at offset {} of the path data", self.offset)
    }
}

impl std::error::Error for PathError {}

/// The scanner over the bytes of a path string.
pub(crate) struct Scanner<'a> {
    s: &'a [u8],
    text: &'a str,
    pub(crate) pos: usize,
    /// Whether the last separator skipped held a comma.
    comma: bool,
}

fn is_wsp(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\r' | 0x0C)
}

impl<'a> Scanner<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Scanner {
            s: text.as_bytes(),
            text,
            pos: 0,
            comma: false,
        }
    }

    pub(crate) fn peek(&self) -> Option<u8> {
        self.s.get(self.pos).copied()
    }

    pub(crate) fn at_end(&self) -> bool {
        self.pos >= self.s.len()
    }

    pub(crate) fn skip_wsp(&mut self) {
        while self.peek().is_some_and(is_wsp) {
            self.pos += 1;
        }
    }

    /// `comma_wsp?`: white space, at most one comma, white space.
    pub(crate) fn skip_comma_wsp(&mut self) {
        self.skip_wsp();
        self.comma = self.peek() == Some(b',');
        if self.comma {
            self.pos += 1;
            self.skip_wsp();
        }
    }

    fn starts_number(&self) -> bool {
        matches!(self.peek(), Some(b'0'..=b'9' | b'.' | b'-' | b'+'))
    }

    /// A number by the grammar, built while scanning and without allocation. The result is
    /// the correctly rounded f64: where the decimal mantissa has at most 19 digits (leading
    /// zeros included) and is below 2^53, and the power of ten is at most 22 in size, one
    /// multiplication or division of two exact doubles gives it (Clinger's fast path, "How
    /// to read floating point numbers accurately", PLDI 1990); otherwise the scanned text
    /// goes to `str::parse`. The digit loops do one multiply-add per digit and nothing
    /// else: a mantissa of more than 19 digits may wrap, and is then never used.
    #[inline(always)]
    pub(crate) fn number(&mut self) -> Result<f64, PathError> {
        // The common case inline: a sign, up to 19 digits with a point among them, no
        // exponent. Anything else goes to the whole grammar, out of line.
        match fast_prefix(self.s, self.pos) {
            Some((v, end)) if !matches!(self.s.get(end), Some(b'e' | b'E')) => {
                self.pos = end;
                Ok(v)
            }
            _ => self.number_in_full(),
        }
    }

    /// [`Scanner::number`] by the whole grammar (exponents, long mantissas, errors).
    #[inline(never)]
    fn number_in_full(&mut self) -> Result<f64, PathError> {
        let start = self.pos;
        let err = |kind| PathError {
            offset: start,
            kind,
        };
        let s = self.s;
        let mut i = start;
        let sign = s.get(i).copied();
        let negative = sign == Some(b'-');
        if matches!(sign, Some(b'+' | b'-')) {
            i += 1;
        }
        let digits = |i: usize, m: &mut u64| scan_digits(s, i, m);
        let mut m: u64 = 0;
        let int_end = digits(i, &mut m);
        let int_digits = int_end - i;
        i = int_end;
        let mut frac_digits = 0;
        if s.get(i) == Some(&b'.') {
            let frac_end = digits(i + 1, &mut m);
            frac_digits = frac_end - (i + 1);
            // "1." is a number; "." alone is not.
            if int_digits > 0 || frac_digits > 0 {
                i = frac_end;
            }
        }
        if int_digits + frac_digits == 0 {
            return Err(err(PathErrorKind::ExpectedNumber));
        }
        let mut exp10 = -(frac_digits.min(i32::MAX as usize) as i32);
        if matches!(s.get(i), Some(b'e' | b'E')) {
            let mut j = i + 1;
            let neg_exp = s.get(j) == Some(&b'-');
            if matches!(s.get(j), Some(b'+' | b'-')) {
                j += 1;
            }
            let exp_start = j;
            let mut e: i32 = 0;
            while let Some(&c @ b'0'..=b'9') = s.get(j) {
                e = e.saturating_mul(10).saturating_add((c - b'0') as i32);
                j += 1;
            }
            // An "e" without digits is not part of the number ("1em").
            if j > exp_start {
                exp10 = exp10.saturating_add(if neg_exp { -e } else { e });
                i = j;
            }
        }
        let x = if int_digits + frac_digits <= 19 && m < (1u64 << 53) && exp10.unsigned_abs() <= 22
        {
            let m = m as f64;
            let v = if exp10 >= 0 {
                m * POW10[exp10 as usize]
            } else {
                m / POW10[(-exp10) as usize]
            };
            if negative { -v } else { v }
        } else {
            self.text[start..i]
                .parse()
                .map_err(|_| err(PathErrorKind::ExpectedNumber))?
        };
        if !x.is_finite() {
            return Err(err(PathErrorKind::NumberOutOfRange));
        }
        self.pos = i;
        Ok(x)
    }

    fn flag(&mut self) -> Result<bool, PathError> {
        let r = match self.peek() {
            Some(b'0') => false,
            Some(b'1') => true,
            _ => {
                return Err(PathError {
                    offset: self.pos,
                    kind: PathErrorKind::ExpectedFlag,
                });
            }
        };
        self.pos += 1;
        self.skip_comma_wsp();
        Ok(r)
    }

    #[inline(always)]
    fn arg(&mut self) -> Result<f64, PathError> {
        let x = self.number()?;
        self.skip_comma_wsp();
        Ok(x)
    }
}

/// Parses one number at the start of `s` (after white space) by the SVG grammar; returns
/// it and the byte offset just past it. Trailing text is left alone (`"1em"` gives 1).
pub fn parse_number(s: &str) -> Result<(f64, usize), PathError> {
    let mut sc = Scanner::new(s);
    sc.skip_wsp();
    let x = sc.number()?;
    Ok((x, sc.pos))
}

/// Parses path data into raw segments. Returns every complete segment before the first
/// error, and the error, as SVG's error handling prescribes ("render up to the last
/// good segment"). Empty or all-white-space data is a valid empty path.
pub fn parse_raw(d: &str) -> (RawPath, Option<PathError>) {
    // Path data in the wild spends about 16 bytes a segment and 5 a number; reserving for
    // that saves the copies of growing vectors on large paths.
    let mut out = RawPath {
        ops: Vec::with_capacity(d.len() / 16 + 1),
        args: Vec::with_capacity(d.len() / 5 + 1),
    };
    if let Err(e) = parse_into(d, &mut out) {
        // Drop the numbers of the segment the error cut short.
        let whole: usize = out.ops.iter().map(|&op| ARITY[(op & 15) as usize]).sum();
        out.args.truncate(whole);
        return (out, Some(e));
    }
    (out, None)
}

fn parse_into(d: &str, out: &mut RawPath) -> Result<(), PathError> {
    let mut sc = Scanner::new(d);
    sc.skip_wsp();
    if sc.at_end() {
        return Ok(());
    }
    if !matches!(sc.peek(), Some(b'M' | b'm')) {
        return Err(PathError {
            offset: sc.pos,
            kind: PathErrorKind::ExpectedMoveTo,
        });
    }
    let mut cmd = b'M';
    loop {
        sc.skip_wsp();
        let Some(b) = sc.peek() else {
            return Ok(());
        };
        if b.is_ascii_alphabetic() {
            if !KINDS.contains(&b.to_ascii_uppercase()) {
                return Err(PathError {
                    offset: sc.pos,
                    kind: PathErrorKind::UnexpectedChar(b as char),
                });
            }
            cmd = b;
            sc.pos += 1;
            sc.skip_wsp();
        } else if sc.starts_number() {
            // An implicit repeat of the previous command; after a moveto, a lineto.
            match cmd {
                b'Z' | b'z' => {
                    return Err(PathError {
                        offset: sc.pos,
                        kind: PathErrorKind::NumberAfterClosePath,
                    });
                }
                b'M' => cmd = b'L',
                b'm' => cmd = b'l',
                _ => {}
            }
        } else {
            let c = d[sc.pos..].chars().next().unwrap_or('?');
            return Err(PathError {
                offset: sc.pos,
                kind: PathErrorKind::UnexpectedChar(c),
            });
        }
        let upper = cmd.to_ascii_uppercase();
        let kind = KINDS
            .iter()
            .position(|&k| k == upper)
            .unwrap_or(CLOSE as usize) as u8;
        let mut op = kind | if cmd.is_ascii_uppercase() { ABS } else { 0 };
        // The numbers go in as they are read; an error returns with the op not pushed, and
        // parse_raw drops the numbers it had.
        if kind == ARC {
            for _ in 0..3 {
                out.args.push(sc.arg()?);
            }
            op |= if sc.flag()? { LARGE_ARC } else { 0 };
            op |= if sc.flag()? { SWEEP } else { 0 };
            for _ in 0..2 {
                out.args.push(sc.arg()?);
            }
        } else {
            for _ in 0..ARITY[kind as usize] {
                out.args.push(sc.arg()?);
            }
        }
        out.ops.push(op);
        if kind == CLOSE {
            continue;
        }
        // A comma may separate parameter sets, but not end them before a command.
        if sc.comma && (sc.at_end() || sc.peek().is_some_and(|b| b.is_ascii_alphabetic())) {
            return Err(PathError {
                offset: sc.pos,
                kind: PathErrorKind::ExpectedNumber,
            });
        }
    }
}

/// Converts raw segments to absolute ones: relative coordinates resolved, H/V as L, S/T
/// with their reflected control points, an implicit moveto to the subpath start after a
/// closepath that is followed by another command, and repeated closepaths dropped.
pub fn absolutize(raw: &RawPath) -> Vec<AbsSegment> {
    let mut out = Vec::with_capacity(raw.len() + raw.len() / 8);
    let (mut cur, mut start) = ([0.0f64; 2], [0.0f64; 2]);
    // The control point to reflect and the kind of the previous segment.
    let mut last_cubic: Option<[f64; 2]> = None;
    let mut last_quad: Option<[f64; 2]> = None;
    let mut closed = false;
    for seg in raw {
        let rel = |abs: bool, x: f64, y: f64, cur: [f64; 2]| {
            if abs {
                [x, y]
            } else {
                [cur[0] + x, cur[1] + y]
            }
        };
        if closed
            && !matches!(
                seg,
                RawSegment::MoveTo { .. } | RawSegment::ClosePath { .. }
            )
        {
            out.push(AbsSegment::MoveTo(start));
        }
        let (mut cubic, mut quad) = (None, None);
        match seg {
            RawSegment::MoveTo { abs, x, y } => {
                cur = rel(abs, x, y, cur);
                start = cur;
                out.push(AbsSegment::MoveTo(cur));
            }
            RawSegment::LineTo { abs, x, y } => {
                cur = rel(abs, x, y, cur);
                out.push(AbsSegment::LineTo(cur));
            }
            RawSegment::HorizontalLineTo { abs, x } => {
                cur = [if abs { x } else { cur[0] + x }, cur[1]];
                out.push(AbsSegment::LineTo(cur));
            }
            RawSegment::VerticalLineTo { abs, y } => {
                cur = [cur[0], if abs { y } else { cur[1] + y }];
                out.push(AbsSegment::LineTo(cur));
            }
            RawSegment::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
                let (c1, c2, p) = (
                    rel(abs, x1, y1, cur),
                    rel(abs, x2, y2, cur),
                    rel(abs, x, y, cur),
                );
                out.push(AbsSegment::CubicTo(c1, c2, p));
                cubic = Some(c2);
                cur = p;
            }
            RawSegment::SmoothCurveTo { abs, x2, y2, x, y } => {
                let c1 = last_cubic.map_or(cur, |c| [2.0 * cur[0] - c[0], 2.0 * cur[1] - c[1]]);
                let (c2, p) = (rel(abs, x2, y2, cur), rel(abs, x, y, cur));
                out.push(AbsSegment::CubicTo(c1, c2, p));
                cubic = Some(c2);
                cur = p;
            }
            RawSegment::Quadratic { abs, x1, y1, x, y } => {
                let (c, p) = (rel(abs, x1, y1, cur), rel(abs, x, y, cur));
                out.push(AbsSegment::QuadTo(c, p));
                quad = Some(c);
                cur = p;
            }
            RawSegment::SmoothQuadratic { abs, x, y } => {
                let c = last_quad.map_or(cur, |c| [2.0 * cur[0] - c[0], 2.0 * cur[1] - c[1]]);
                let p = rel(abs, x, y, cur);
                out.push(AbsSegment::QuadTo(c, p));
                quad = Some(c);
                cur = p;
            }
            RawSegment::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => {
                let p = rel(abs, x, y, cur);
                out.push(AbsSegment::ArcTo {
                    rx,
                    ry,
                    rotation: x_axis_rotation,
                    large_arc,
                    sweep,
                    to: p,
                });
                cur = p;
            }
            RawSegment::ClosePath { .. } => {
                if !closed {
                    out.push(AbsSegment::ClosePath);
                }
                cur = start;
                closed = true;
                last_cubic = None;
                last_quad = None;
                continue;
            }
        }
        closed = false;
        last_cubic = cubic;
        last_quad = quad;
    }
    out
}

/// The index of the first segment with a coordinate that is not finite (relative
/// coordinates can add up to infinity), if any.
pub fn first_non_finite(segs: &[AbsSegment]) -> Option<usize> {
    let ok = |p: &[f64; 2]| p[0].is_finite() && p[1].is_finite();
    segs.iter().position(|s| match s {
        AbsSegment::MoveTo(p) | AbsSegment::LineTo(p) => !ok(p),
        AbsSegment::CubicTo(a, b, p) => !(ok(a) && ok(b) && ok(p)),
        AbsSegment::QuadTo(a, p) => !(ok(a) && ok(p)),
        AbsSegment::ArcTo { to, .. } => !ok(to),
        AbsSegment::ClosePath => false,
    })
}
