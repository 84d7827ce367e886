//! # batten
//!
//! Exact curve conversion for CAD, vector-graphics and 3D pipelines: cubic bases with the
//! classical matrices (monomial, Hermite, Bezier, Catmull-Rom, cardinal, uniform B-spline),
//! Bezier curves of any degree with de Casteljau's algorithms, rational Bezier curves and
//! Lagrange interpolation. Everything is f64 and generic over 2D and 3D points.
//!
//! Convert a Catmull-Rom segment to Bezier form, then subdivide it:
//!
//! ```
//! use batten::{Basis, Conversion, CubicBez, DVec2};
//!
//! // Four Catmull-Rom control points: the segment runs from c1 to c2.
//! let cr = [
//!     DVec2::new(0.0, 0.0),
//!     DVec2::new(1.0, 1.0),
//!     DVec2::new(2.0, 1.0),
//!     DVec2::new(3.0, 0.0),
//! ];
//! let bez = CubicBez {
//!     points: Conversion::new(&Basis::CatmullRom, &Basis::Bezier).apply(&cr),
//! };
//! // b1 = c1 + (c2 - c0) / 6
//! assert_eq!(bez.points[0], cr[1]);
//! assert!((bez.points[1] - DVec2::new(4.0 / 3.0, 7.0 / 6.0)).length() < 1e-15);
//! assert_eq!(bez.points[3], cr[2]);
//!
//! // Both bases describe the same curve.
//! let p = Basis::CatmullRom.eval(&cr, 0.3);
//! assert!((bez.eval(0.3) - p).length() < 1e-14);
//!
//! // Split at t = 0.25: the left piece is the curve over [0, 0.25].
//! let (left, right) = bez.subdivide(0.25);
//! assert!((left.eval(0.5) - bez.eval(0.125)).length() < 1e-14);
//! assert_eq!(left.points[3], right.points[0]);
//! ```
//!
//! The layers, each using only those above it in this list:
//!
//! - [`vector`]: the [`Vector`] trait over glam's `DVec2`, `DVec3`, `DVec4`;
//! - [`basis`]: 4x4 basis matrices, the lecture's `T_BH` and `T_CH`, and [`Conversion`];
//! - [`bezier`]: [`Bezier`] (any degree), [`CubicBez`], [`RationalBezier`];
//! - [`bspline`]: [`BSpline`], B-splines and NURBS on any knot vector;
//! - [`lagrange`]: [`Lagrange`] interpolation;
//! - [`path`]: the interchange model, [`Path`], [`Subpath`], [`Segment`], [`Arc`];
//! - [`spline`]: spline construction through points and conversion between spline forms;
//! - [`curve`] and [`measure`]: the curve traits ([`curve::ParamCurve`] and its family)
//!   over every curve type above, 2D and 3D, and the algorithms behind them (arc length,
//!   nearest point, bounds, flattening);
//! - [`continuity`]: joint analysis and enforcement;
//! - [`fit`] and [`clean`]: fitting noisy polylines, simplification, snapping, and the
//!   clean-up pipeline;
//! - [`io`]: the formats.

#![warn(missing_docs)]
// Dev-dependencies are linked into the unit tests too, so the lint is off there.
#![cfg_attr(not(test), warn(unused_crate_dependencies))]
// `!(x > 0.0)` is deliberate where it appears: unlike `x <= 0.0` it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod basis;
pub mod bezier;
pub mod bspline;
pub mod clean;
pub mod continuity;
pub mod curve;
mod dd;
pub mod error;
#[cfg(feature = "fill")]
pub mod fill;
pub mod fit;
pub mod io;
pub mod lagrange;
mod linalg;
pub mod measure;
mod options;
pub mod path;
pub mod spline;
pub mod vector;

pub use basis::{Basis, Conversion, CustomBasis, Matrix4, T_BH, T_CH, Tension};
pub use bezier::{Bezier, CubicBez, RationalBezier};
pub use bspline::BSpline;
pub use error::{Error, Result};
/// The f64 vector library batten's types are built on.
pub use glam;
pub use lagrange::Lagrange;
pub use path::{Arc, CurveKind, CurveSource, Path, Segment, Subpath};
pub use vector::{DVec2, DVec3, DVec4, Homogeneous, Vector};

// The README's examples are compiled and run as doctests, so the README stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
