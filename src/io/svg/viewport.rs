//! SVG viewports: `viewBox` and `preserveAspectRatio`, mapped to an affine transform by
//! SVG 2 section 8.2 ("the equivalent transform of an SVG viewport").

use glam::{DAffine2, DVec2};

/// A `viewBox`: min-x, min-y, width, height (both sizes positive).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewBox {
    /// The top-left corner in user units.
    pub min: DVec2,
    /// The size in user units.
    pub size: DVec2,
}

/// Parses a `viewBox` value: four numbers separated by white space and/or a comma. `None`
/// for anything else, and for a width or height that is not positive (which disables
/// rendering of the element, SVG 2 section 8.6).
pub fn parse_view_box(text: &str) -> Option<ViewBox> {
    let v: Vec<f64> = text
        .split(|c: char| c == ',' || c.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()?;
    (v.len() == 4 && v[2] > 0.0 && v[3] > 0.0).then(|| ViewBox {
        min: DVec2::new(v[0], v[1]),
        size: DVec2::new(v[2], v[3]),
    })
}

/// Where a `viewBox` sits in a viewport of another aspect ratio (`preserveAspectRatio`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AspectRatio {
    /// The alignment on each axis: 0 min, 1 mid, 2 max; `None` for `none` (scale each
    /// axis on its own).
    pub align: Option<[u8; 2]>,
    /// `slice`: cover the viewport (and overflow it) rather than `meet` it.
    pub slice: bool,
}

impl Default for AspectRatio {
    /// `xMidYMid meet`, the initial value.
    fn default() -> Self {
        AspectRatio {
            align: Some([1, 1]),
            slice: false,
        }
    }
}

/// Parses `preserveAspectRatio`: `[defer] <align> [meet | slice]`. `None` when invalid
/// (the initial value then applies).
pub fn parse_aspect_ratio(text: &str) -> Option<AspectRatio> {
    let mut words = text.split_ascii_whitespace().peekable();
    if words.peek() == Some(&"defer") {
        words.next();
    }
    let align = match words.next()? {
        "none" => None,
        a if a.len() == 8 && a.starts_with('x') && a[4..].starts_with('Y') => {
            let axis = |s: &str| match s {
                "Min" => Some(0),
                "Mid" => Some(1),
                "Max" => Some(2),
                _ => None,
            };
            Some([axis(&a[1..4])?, axis(&a[5..8])?])
        }
        _ => return None,
    };
    let slice = match words.next() {
        None | Some("meet") => false,
        Some("slice") => true,
        _ => return None,
    };
    words
        .next()
        .is_none()
        .then_some(AspectRatio { align, slice })
}

/// The transform that maps the `viewBox` onto a viewport of `size` at the origin.
pub fn view_box_transform(vb: &ViewBox, ar: AspectRatio, size: DVec2) -> DAffine2 {
    let mut scale = size / vb.size;
    let mut offset = DVec2::ZERO;
    if let Some(align) = ar.align {
        let s = if ar.slice {
            scale.max_element()
        } else {
            scale.min_element()
        };
        scale = DVec2::splat(s);
        for (i, a) in align.into_iter().enumerate() {
            let spare = size[i] - vb.size[i] * s;
            offset[i] = match a {
                0 => 0.0,
                1 => spare / 2.0,
                _ => spare,
            };
        }
    }
    // x' = (x - min) * scale + offset
    DAffine2::from_scale_angle_translation(scale, 0.0, offset - vb.min * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aspect_ratio_grammar() {
        assert_eq!(parse_aspect_ratio("none").unwrap().align, None);
        let a = parse_aspect_ratio("defer xMaxYMin slice").unwrap();
        assert_eq!(a.align, Some([2, 0]));
        assert!(a.slice);
        assert!(parse_aspect_ratio("xMidYMid meet extra").is_none());
        assert!(parse_aspect_ratio("xmidymid").is_none());
        assert!(parse_view_box("0 0 -1 1").is_none());
        assert!(parse_view_box("0,0 10 nan").is_none());
    }

    #[test]
    fn meet_and_slice_centre_the_box() {
        let vb = parse_view_box("0 0 100 50").unwrap();
        let m = view_box_transform(&vb, AspectRatio::default(), DVec2::new(200.0, 200.0));
        // meet: scale 2, centred vertically (spare 100).
        assert_eq!(
            m.transform_point2(DVec2::new(0.0, 0.0)),
            DVec2::new(0.0, 50.0)
        );
        let s = AspectRatio {
            slice: true,
            ..AspectRatio::default()
        };
        let m = view_box_transform(&vb, s, DVec2::new(200.0, 200.0));
        // slice: scale 4, centred horizontally (spare -200).
        assert_eq!(
            m.transform_point2(DVec2::new(100.0, 50.0)),
            DVec2::new(300.0, 200.0)
        );
    }
}
