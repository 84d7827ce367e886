//! Wavefront OBJ: polylines (`l`) and free-form curves (`cstype [rat] bezier | bspline |
//! cardinal | taylor | bmatrix`), read and written exactly.
//!
//! The rules follow the OBJ specification (Wavefront, Advanced Visualizer appendix B1; a
//! text copy is in `shared/reference/obj_spec.txt`). Each curve becomes one [`Path`](crate::Path) of
//! Bezier (or rational Bezier) segments with the `parm` values as knots, and remembers its
//! original type in [`Path::source`](crate::Path::source) so that [`write()`] can give it back in the same form.
//!
//! Where the specification contradicts itself, batten follows the version that is
//! consistent with its own examples:
//! - cardinal curves of `K` control points have `K - 3` segments and `K - 2` parameter
//!   values (the specification's "K - n + 2" is one too many: its own example has 6
//!   points and 4 values);
//! - basis-matrix curves of degree `n` and step `s` have `(K - n - 1) / s + 1` segments and
//!   one parameter value more than that;
//! - `bmat` lists the matrix with the column index fastest, row `i` for control point `i`,
//!   column `j` for `t^j`. (The specification's Hermite example lists its rows in the
//!   order p0, p1, t0, t1, which does not fit its own step of 2; batten writes Hermite
//!   curves with rows p0, t0, p1, t1.)
//!
//! Faces and other mesh statements are skipped and counted in the warnings (tobj is the
//! crate for meshes); surfaces (`surf`, `trim`, `hole`, `scrv`, `sp`) are reported as
//! unsupported with their line.

mod lex;
mod read;
mod write;

#[cfg(feature = "fill")]
pub use write::mesh_to_string;
pub use write::{to_string, write};

use super::{Document, Error};

/// The highest degree the specification allows.
pub const MAX_DEGREE: usize = 20;

/// How to read an OBJ file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Stop at the first statement that breaks a rule. By default (lenient) such a
    /// statement is passed over with a warning naming its line: a curve whose `curv`,
    /// `parm` or `end` breaks a rule is dropped whole, a vertex that does not parse keeps
    /// its index (so that later indices still mean what the file says) and every element
    /// that uses it is passed over too. Limits on the work (`MAX_CONTROL_POINTS`) are
    /// errors either way.
    pub strict: bool,
}

crate::options::setters!(ReadOptions {
    with_strict => strict: bool,
});

impl ReadOptions {
    /// Strict (`true`) or lenient reading.
    pub fn strict(strict: bool) -> Self {
        ReadOptions { strict }
    }
}

/// Reads an OBJ file's text, leniently (see [`ReadOptions`]).
pub fn read(text: &str) -> Result<Document, Error> {
    read_with(text, &ReadOptions::default())
}

/// Reads an OBJ file's text with options.
pub fn read_with(text: &str, opts: &ReadOptions) -> Result<Document, Error> {
    read::read_text(text, opts.strict)
}

/// The comment that records the document frame (OBJ has no unit of its own):
/// `#batten:frame unit mm page 100 50`.
const FRAME_COMMENT: &str = "#batten:frame";

/// Reads OBJ bytes, which must be UTF-8 (ASCII in practice), leniently.
pub fn read_bytes(bytes: &[u8]) -> Result<Document, Error> {
    read_bytes_with(bytes, &ReadOptions::default())
}

/// Reads OBJ bytes with options.
pub fn read_bytes_with(bytes: &[u8], opts: &ReadOptions) -> Result<Document, Error> {
    match std::str::from_utf8(bytes) {
        Ok(t) => read_with(t, opts),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|b| **b == b'\n').count() + 1;
            let column =
                good.len() - good.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1) + 1;
            Err(Error::Syntax {
                line,
                column,
                message: "the file is not valid UTF-8".into(),
            })
        }
    }
}

/// The curve type [`write()`] produces.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum CurveType {
    /// Each path's own type from [`Path::source`](crate::Path::source) (Bezier where there is none).
    Source,
    /// `cstype bezier` (the default).
    #[default]
    Bezier,
    /// `cstype cardinal`: only where the path is exactly a Catmull-Rom spline; otherwise an
    /// error names the joint.
    Cardinal,
    /// `cstype taylor`: monomial coefficients per segment.
    Taylor,
    /// `cstype bmatrix` with the Hermite matrix (rows p0, t0, p1, t1) and step 2: only where
    /// the path is C1 in each segment's own parameter.
    Hermite,
    /// `cstype bmatrix` with any matrix in OBJ layout and a step.
    BasisMatrix {
        /// `(n + 1)^2` entries, column index fastest (row = control point, column = power).
        matrix: Vec<f64>,
        /// The step.
        step: usize,
    },
    /// `cstype bspline`: a B-spline segment as it is (its degree, knots, weights and
    /// control points); other curves as one B-spline through their pieces with the minimal
    /// knot vector (knots removed where the joints' continuity allows, within the
    /// tolerance).
    BSpline,
}

/// The OBJ Hermite basis matrix (rows p0, t0, p1, t1; columns 1, t, t^2, t^3).
pub const HERMITE_BMAT: [f64; 16] = [
    1.0, 0.0, -3.0, 2.0, //
    0.0, 1.0, -2.0, 1.0, //
    0.0, 0.0, 3.0, -2.0, //
    0.0, 0.0, -1.0, 1.0,
];

/// Settings for [`write()`].
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct WriteOptions {
    /// The curve type.
    pub curve_type: CurveType,
    /// Relative tolerance (times the path's size, not a distance) for deciding that
    /// control points shared by neighbouring segments agree, for the types that share
    /// them. Default 1e-9.
    pub relative_tolerance: f64,
    /// Also write each closed planar path as a triangle mesh (`v` and `f` under `o
    /// NAME_fill`, even-odd fill, see [`crate::fill`]), its curves flattened within this
    /// distance. Default `None`: curves only.
    #[cfg(feature = "fill")]
    pub fill: Option<f64>,
}

crate::options::setters!(WriteOptions {
    with_curve_type => curve_type: CurveType,
    with_relative_tolerance => relative_tolerance: f64,
    #[cfg(feature = "fill")]
    with_fill => fill: Option<f64>,
});

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            curve_type: CurveType::Bezier,
            relative_tolerance: 1e-9,
            #[cfg(feature = "fill")]
            fill: None,
        }
    }
}
