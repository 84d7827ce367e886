//! The document frame: the unit a drawing is measured in, its page, and how the coordinates
//! a reader returns map to the model's frame (y up, in the document's unit, the page's
//! bottom-left corner at the origin).
//!
//! Readers keep the file's own coordinates and say how they map (`Frame::to_model`), so
//! that a file written back in its own format comes back bit for bit; writers of other
//! formats apply the map. SVG is y down in user units under viewports; OBJ and DXF are the
//! model frame as is; glTF is the model frame in metres.

use crate::path::Path;
use glam::{DAffine2, DAffine3, DMat3, DVec2};

/// A unit of length. The sizes are exact: 1 in = 25.4 mm = 96 px = 72 pt = 6 pc (CSS
/// Values and Units, level 3, section 6.2), 1 ft = 12 in, 1 yd = 3 ft, 1 mi = 5280 ft
/// (international yard and pound agreement, 1959), 1 au = 149,597,870,700 m (IAU 2012
/// resolution B2), 1 ly = 9,460,730,472,580,800 m (IAU: a Julian year at c).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[non_exhaustive]
pub enum Unit {
    /// No unit: numbers only (OBJ, DXF with `$INSUNITS` 0). Converting to or from it
    /// relabels the numbers without scaling them.
    #[default]
    Unitless,
    /// CSS pixel, 1/96 in.
    Px,
    /// Point, 1/72 in.
    Pt,
    /// Pica, 1/6 in.
    Pc,
    /// Inch, 25.4 mm.
    In,
    /// Foot, 12 in.
    Ft,
    /// Yard, 3 ft.
    Yd,
    /// International mile, 5280 ft.
    Mi,
    /// Mil (thou), 1/1000 in.
    Mil,
    /// Microinch, 1/1,000,000 in.
    Microinch,
    /// Angstrom, 1e-10 m.
    Angstrom,
    /// Nanometre.
    Nm,
    /// Micrometre.
    Um,
    /// Millimetre.
    Mm,
    /// Centimetre.
    Cm,
    /// Decimetre.
    Dm,
    /// Metre.
    M,
    /// Decametre.
    Dam,
    /// Hectometre.
    Hm,
    /// Kilometre.
    Km,
    /// Gigametre.
    Gm,
    /// Astronomical unit.
    Au,
    /// Light year.
    Ly,
}

impl Unit {
    /// Every unit, in the order of this enum.
    pub const ALL: [Unit; 23] = [
        Unit::Unitless,
        Unit::Px,
        Unit::Pt,
        Unit::Pc,
        Unit::In,
        Unit::Ft,
        Unit::Yd,
        Unit::Mi,
        Unit::Mil,
        Unit::Microinch,
        Unit::Angstrom,
        Unit::Nm,
        Unit::Um,
        Unit::Mm,
        Unit::Cm,
        Unit::Dm,
        Unit::M,
        Unit::Dam,
        Unit::Hm,
        Unit::Km,
        Unit::Gm,
        Unit::Au,
        Unit::Ly,
    ];

    /// The unit's size in metres as an exact fraction (numerator, denominator); `None`
    /// for [`Unit::Unitless`].
    pub fn metres(self) -> Option<(u128, u128)> {
        Some(match self {
            Unit::Unitless => return None,
            Unit::Px => (254, 960_000),
            Unit::Pt => (254, 720_000),
            Unit::Pc => (254, 60_000),
            Unit::In => (254, 10_000),
            Unit::Ft => (3_048, 10_000),
            Unit::Yd => (9_144, 10_000),
            Unit::Mi => (1_609_344, 1_000),
            Unit::Mil => (254, 10_000_000),
            Unit::Microinch => (254, 10_000_000_000),
            Unit::Angstrom => (1, 10_000_000_000),
            Unit::Nm => (1, 1_000_000_000),
            Unit::Um => (1, 1_000_000),
            Unit::Mm => (1, 1_000),
            Unit::Cm => (1, 100),
            Unit::Dm => (1, 10),
            Unit::M => (1, 1),
            Unit::Dam => (10, 1),
            Unit::Hm => (100, 1),
            Unit::Km => (1_000, 1),
            Unit::Gm => (1_000_000_000, 1),
            Unit::Au => (149_597_870_700, 1),
            Unit::Ly => (9_460_730_472_580_800, 1),
        })
    }

    /// How many `to` make one `self`, rounded once from the exact fraction (so mm to px is
    /// 96 / 25.4 correctly rounded). 1 when either is [`Unit::Unitless`].
    pub fn factor_to(self, to: Unit) -> f64 {
        let (Some((a, b)), Some((c, d))) = (self.metres(), to.metres()) else {
            return 1.0;
        };
        // self / to = (a / b) / (c / d) = a d / (b c); every product fits in u128.
        let (n, m) = (a * d, b * c);
        let g = gcd(n, m);
        let (n, m) = (n / g, m / g);
        // Exact below 2^53 (every pair but those with light years): one rounding.
        n as f64 / m as f64
    }

    /// The unit's usual symbol (`mm`, `in`, `px`...; `""` for unitless).
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Unitless => "",
            Unit::Px => "px",
            Unit::Pt => "pt",
            Unit::Pc => "pc",
            Unit::In => "in",
            Unit::Ft => "ft",
            Unit::Yd => "yd",
            Unit::Mi => "mi",
            Unit::Mil => "mil",
            Unit::Microinch => "uin",
            Unit::Angstrom => "angstrom",
            Unit::Nm => "nm",
            Unit::Um => "um",
            Unit::Mm => "mm",
            Unit::Cm => "cm",
            Unit::Dm => "dm",
            Unit::M => "m",
            Unit::Dam => "dam",
            Unit::Hm => "hm",
            Unit::Km => "km",
            Unit::Gm => "Gm",
            Unit::Au => "au",
            Unit::Ly => "ly",
        }
    }

    /// The unit a symbol names ([`Unit::symbol`]; `unitless` and `""` name
    /// [`Unit::Unitless`]).
    pub fn from_symbol(s: &str) -> Option<Unit> {
        if s == "unitless" {
            return Some(Unit::Unitless);
        }
        Unit::ALL.into_iter().find(|u| u.symbol() == s)
    }

    /// The units CSS and SVG lengths may carry: px, pt, pc, in, mm, cm (and Q is not
    /// read). `true` for these.
    pub fn is_css(self) -> bool {
        matches!(
            self,
            Unit::Px | Unit::Pt | Unit::Pc | Unit::In | Unit::Mm | Unit::Cm
        )
    }
}

fn gcd(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

/// The SVG root element's sizing attributes as the file gave them, so that an SVG read
/// and written again keeps its viewport exactly.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SvgRoot {
    /// `width`, `height`, `viewBox` and `preserveAspectRatio`, those present, in that order,
    /// with their values as read (entities expanded).
    pub attributes: Vec<(String, String)>,
}

/// Where a document's coordinates sit: see the [module documentation](self).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Frame {
    /// The document's unit: the unit of the model frame.
    pub unit: Unit,
    /// The page, `[0, w] x [0, h]` in the model frame (the SVG viewport; DXF extents).
    pub page: Option<DVec2>,
    /// From the coordinates in the document's paths to the model frame (x and y; z is
    /// kept). The identity when the paths are in the model frame already.
    pub to_model: DAffine2,
    /// Set by the SVG reader: the paths are in the user space of an SVG root with these
    /// attributes, which the SVG writer writes back.
    pub svg: Option<SvgRoot>,
}

impl Default for Frame {
    fn default() -> Self {
        Frame {
            unit: Unit::Unitless,
            page: None,
            to_model: DAffine2::IDENTITY,
            svg: None,
        }
    }
}

impl Frame {
    /// The model frame in a unit: paths in it need no mapping.
    pub fn model(unit: Unit, page: Option<DVec2>) -> Frame {
        Frame {
            unit,
            page,
            ..Frame::default()
        }
    }

    /// Whether the paths are in the model frame already.
    pub fn is_model(&self) -> bool {
        self.to_model == DAffine2::IDENTITY && self.svg.is_none()
    }

    /// The paths mapped to the model frame (borrowed when they are there already).
    pub fn model_paths<'a>(&self, paths: &'a [Path]) -> std::borrow::Cow<'a, [Path]> {
        if self.to_model == DAffine2::IDENTITY {
            std::borrow::Cow::Borrowed(paths)
        } else {
            let m = to_3d(self.to_model);
            std::borrow::Cow::Owned(paths.iter().map(|p| p.transformed(&m)).collect())
        }
    }

    /// The map from the paths' coordinates to the model frame scaled to `unit` (z scaled
    /// too), or `None` when it is the identity: what [`Frame::paths_in`] applies, for a
    /// writer that maps one path at a time (the glTF writer's).
    #[cfg(feature = "gltf")]
    pub(crate) fn map_to(&self, unit: Unit) -> Option<DAffine3> {
        let k = self.unit.factor_to(unit);
        if k == 1.0 && self.to_model == DAffine2::IDENTITY {
            return None;
        }
        let m = DAffine2::from_scale(DVec2::splat(k)) * self.to_model;
        Some(to_3d_scaled(m, k))
    }

    /// The paths in the model frame scaled to `unit` (borrowed when nothing changes), and
    /// the page in that unit.
    pub fn paths_in<'a>(
        &self,
        paths: &'a [Path],
        unit: Unit,
    ) -> (std::borrow::Cow<'a, [Path]>, Option<DVec2>) {
        let k = self.unit.factor_to(unit);
        if k == 1.0 {
            return (self.model_paths(paths), self.page);
        }
        let m = DAffine2::from_scale(DVec2::splat(k)) * self.to_model;
        let m3 = to_3d_scaled(m, k);
        (
            std::borrow::Cow::Owned(paths.iter().map(|p| p.transformed(&m3)).collect()),
            self.page.map(|p| p * k),
        )
    }
}

/// A 2D affine map as a 3D one that keeps z.
pub(crate) fn to_3d(m: DAffine2) -> DAffine3 {
    to_3d_scaled(m, 1.0)
}

/// A 2D affine map as a 3D one that scales z by `kz`.
fn to_3d_scaled(m: DAffine2, kz: f64) -> DAffine3 {
    let a = m.matrix2;
    DAffine3::from_mat3_translation(
        DMat3::from_cols(
            a.x_axis.extend(0.0),
            a.y_axis.extend(0.0),
            glam::DVec3::new(0.0, 0.0, kz),
        ),
        m.translation.extend(0.0),
    )
}

impl super::Document {
    /// Maps the paths to the model frame (y up, in the document's unit) and forgets the
    /// file's own coordinates. Nothing moves when they are there already.
    pub fn to_model(&mut self) {
        self.to_unit(self.frame.unit);
    }

    /// Maps the paths to the model frame in `unit` (scaling z too), the page with them.
    /// Converting from or to [`Unit::Unitless`] relabels without scaling.
    pub fn to_unit(&mut self, unit: Unit) {
        let (paths, page) = self.frame.paths_in(&self.paths, unit);
        if let std::borrow::Cow::Owned(p) = paths {
            self.paths = p;
        }
        self.frame = Frame::model(unit, page);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_are_the_exact_ratios_rounded_once() {
        assert_eq!(Unit::In.factor_to(Unit::Px), 96.0);
        assert_eq!(Unit::In.factor_to(Unit::Mm), 25.4);
        // 96 / 25.4 = 480 / 127 exactly; 96.0 / 25.4 in f64 rounds twice (25.4 is inexact).
        assert_eq!(Unit::Mm.factor_to(Unit::Px), 480.0 / 127.0);
        assert_eq!(Unit::Pc.factor_to(Unit::Pt), 12.0);
        assert_eq!(Unit::Mi.factor_to(Unit::Ft), 5280.0);
        assert_eq!(Unit::Yd.factor_to(Unit::In), 36.0);
        assert_eq!(Unit::M.factor_to(Unit::Mm), 1000.0);
        assert_eq!(Unit::Mm.factor_to(Unit::M), 0.001);
        assert_eq!(Unit::Unitless.factor_to(Unit::Mm), 1.0);
        for u in Unit::ALL {
            assert_eq!(u.factor_to(u), 1.0);
            assert_eq!(Unit::from_symbol(u.symbol()), Some(u));
        }
    }
}
