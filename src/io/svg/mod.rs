//! SVG: paths, basic shapes and transforms read exactly in f64 (arcs stay arcs) as they are
//! drawn (viewports, CSS, `display`, `visibility`, `<switch>`, `<use>`), and paths written
//! back as standalone documents.
//!
//! The reader keeps the coordinates in the root's user space, so that a file written back
//! comes back bit for bit; [`Document::frame`](super::Document::frame) says how they map to
//! the model (y up, in the unit of the root's `width`, the page's bottom-left corner at the
//! origin). What counts as drawn, the CSS subset and the frame are described in
//! `formats/svg/README.md`.
//!
//! The library reads leniently by default: like an SVG renderer it keeps a path up to its
//! last good segment, skips a `<use>` that is cyclic, too deep or dangling, and reports the
//! problem as a [`Warning`](super::Warning). With [`ReadOptions::strict`] the first problem is an
//! [`Error::Syntax`](super::Error::Syntax) with the line and column of the attribute and the byte offset inside
//! it.

pub mod path_data;
mod style;
pub mod transform;
pub mod viewport;
mod write;

pub use write::{WriteOptions, to_string, write};

pub use read::{read, subpaths_from, user_space};

mod read;

/// How deep `<use>` references and element nesting may go before the reader skips the
/// element (a reference cycle is reported as soon as it closes).
pub const MAX_DEPTH: usize = 64;

/// The most elements the reader visits, counting each `<use>` copy again: 2^22. References
/// to references of empty groups can multiply the work without adding any point.
pub const MAX_VISITS: usize = 1 << 22;

/// The most XML nodes a document may hold (elements, attributes' text and DTD entity
/// expansions included): 2^24.
pub const MAX_NODES: u32 = 1 << 24;

const SVG_NS: &str = "http://www.w3.org/2000/svg";

/// The elements batten reads geometry from or descends into.
const DRAWN: [&str; 12] = [
    "svg", "g", "a", "switch", "use", "path", "rect", "circle", "ellipse", "line", "polyline",
    "polygon",
];
const INKSCAPE_NS: &str = "http://www.inkscape.org/namespaces/inkscape";
/// batten's attributes on the root, written where the model frame has no page:
/// `batten:origin="x y"` (where the viewBox's bottom-left corner sits in the model) and
/// `batten:unit="unitless"`.
pub(crate) const BATTEN_NS: &str = "urn:x-batten:frame";

/// Settings for [`read()`].
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Stop at the first problem instead of keeping what precedes it.
    pub strict: bool,
    /// The user's languages, which `<switch>` tests `systemLanguage` against (BCP 47 tags
    /// such as `en` or `en-US`); by default `["en"]`.
    pub languages: Vec<String>,
    /// Keep what is not drawn (`display: none`, `visibility: hidden`, no fill and no
    /// stroke, the children a `<switch>` does not choose), each such path with the metadata
    /// `svg:hidden` saying why. Definitions (`<defs>`, `<symbol>`, `<clipPath>`, `<mask>`,
    /// `<marker>`, `<pattern>`) are never read as drawings.
    pub keep_hidden: bool,
}

crate::options::setters!(ReadOptions {
    with_strict => strict: bool,
    with_languages => languages: Vec<String>,
    with_keep_hidden => keep_hidden: bool,
});

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            strict: false,
            languages: vec!["en".to_string()],
            keep_hidden: false,
        }
    }
}

impl ReadOptions {
    /// The default options, strict or not.
    pub fn strict(strict: bool) -> ReadOptions {
        ReadOptions {
            strict,
            ..ReadOptions::default()
        }
    }
}
