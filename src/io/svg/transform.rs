//! SVG `transform` lists: `matrix`, `translate`, `scale`, `rotate`, `skewX`, `skewY`,
//! composed left to right, and `points` lists of `polyline`/`polygon`.

use super::path_data::{PathError, PathErrorKind, Scanner};
use glam::{DAffine2, DMat2, DVec2};

/// Parses a transform list into one affine map (the first transform outermost). An
/// empty list is the identity. Errors carry the byte offset inside the attribute value.
pub fn parse_transform(text: &str) -> Result<DAffine2, PathError> {
    let mut sc = Scanner::new(text);
    let mut m = DAffine2::IDENTITY;
    let err = |offset, kind| PathError { offset, kind };
    loop {
        sc.skip_comma_wsp();
        if sc.at_end() {
            return Ok(m);
        }
        let start = sc.pos;
        while sc.peek().is_some_and(|b| b.is_ascii_alphabetic()) {
            sc.pos += 1;
        }
        let name = &text[start..sc.pos];
        if name.is_empty() {
            let c = text[sc.pos..].chars().next().unwrap_or('?');
            return Err(err(sc.pos, PathErrorKind::UnexpectedChar(c)));
        }
        sc.skip_wsp();
        if sc.peek() != Some(b'(') {
            let c = text[sc.pos..].chars().next().unwrap_or('?');
            return Err(err(
                sc.pos,
                if sc.at_end() {
                    PathErrorKind::ExpectedNumber
                } else {
                    PathErrorKind::UnexpectedChar(c)
                },
            ));
        }
        sc.pos += 1;
        let mut args = [0.0f64; 6];
        let mut n = 0;
        loop {
            sc.skip_wsp();
            if sc.peek() == Some(b')') {
                sc.pos += 1;
                break;
            }
            if n == 6 {
                return Err(err(sc.pos, PathErrorKind::UnexpectedChar(')')));
            }
            args[n] = sc.number()?;
            n += 1;
            sc.skip_comma_wsp();
        }
        let a = &args[..n];
        let t = match (name, n) {
            ("matrix", 6) => DAffine2::from_cols_array(&[a[0], a[1], a[2], a[3], a[4], a[5]]),
            ("translate", 1) => DAffine2::from_translation(DVec2::new(a[0], 0.0)),
            ("translate", 2) => DAffine2::from_translation(DVec2::new(a[0], a[1])),
            ("scale", 1) => DAffine2::from_scale(DVec2::splat(a[0])),
            ("scale", 2) => DAffine2::from_scale(DVec2::new(a[0], a[1])),
            ("rotate", 1) => rotation(a[0]),
            ("rotate", 3) => {
                let c = DVec2::new(a[1], a[2]);
                DAffine2::from_translation(c) * rotation(a[0]) * DAffine2::from_translation(-c)
            }
            ("skewX", 1) => DAffine2::from_mat2(DMat2::from_cols(
                DVec2::X,
                DVec2::new(a[0].to_radians().tan(), 1.0),
            )),
            ("skewY", 1) => DAffine2::from_mat2(DMat2::from_cols(
                DVec2::new(1.0, a[0].to_radians().tan()),
                DVec2::Y,
            )),
            _ => {
                return Err(err(
                    start,
                    PathErrorKind::UnexpectedChar(name.chars().next().unwrap_or('?')),
                ));
            }
        };
        if !(t.matrix2.is_finite() && t.translation.is_finite()) {
            return Err(err(start, PathErrorKind::NumberOutOfRange));
        }
        m *= t;
    }
}

fn rotation(deg: f64) -> DAffine2 {
    let (s, c) = deg.to_radians().sin_cos();
    DAffine2::from_mat2(DMat2::from_cols(DVec2::new(c, s), DVec2::new(-s, c)))
}

/// Parses a `points` list: numbers separated by white space and commas, taken in pairs. A
/// trailing odd number is dropped and reported as the error, with the pairs before it.
pub fn parse_points(text: &str) -> (Vec<DVec2>, Option<PathError>) {
    let mut sc = Scanner::new(text);
    let mut out = Vec::new();
    loop {
        sc.skip_comma_wsp();
        if sc.at_end() {
            return (out, None);
        }
        let x = match sc.number() {
            Ok(x) => x,
            Err(e) => return (out, Some(e)),
        };
        sc.skip_comma_wsp();
        match sc.number() {
            Ok(y) => out.push(DVec2::new(x, y)),
            Err(e) => return (out, Some(e)),
        }
    }
}
