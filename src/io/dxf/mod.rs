//! DXF, the CAD interchange format: ASCII (LF or CRLF) and binary files, read to the model
//! in world coordinates. The group codes are read with `nom` (module `tags`); the reader
//! ([`read()`]) takes the HEADER's `$INSUNITS` as the document unit, the LAYER table's
//! states, BLOCKS, and the curve entities of ENTITIES: LINE, LWPOLYLINE and POLYLINE (bulges
//! as exact circular arcs), ARC, CIRCLE, ELLIPSE (exact elliptic arcs), SPLINE (the
//! B-spline or NURBS as it is: degree, knots, weights, control points), INSERT (blocks
//! expanded, nested, with MINSERT arrays). The writer ([`to_string`], [`write()`]) gives
//! R2000 or R12 files with every curve kept as the entity that holds it exactly (R12's
//! missing SPLINE and ELLIPSE within a tolerance). See `formats/dxf/README.md`.

mod read;
pub(crate) mod tags;
mod write;

pub use read::read;
pub use write::{MAX_R12_VERTICES, Version, WriteOptions, to_string, write};

/// How deep block references may nest before the reader skips one (a cycle is found as
/// soon as it closes).
pub const MAX_DEPTH: usize = 64;

/// The most block references a document may expand, MINSERT array copies included: 2^20.
pub const MAX_INSERTS: usize = 1 << 20;

/// Settings for [`read()`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct ReadOptions {
    /// Stop at the first problem instead of skipping what breaks a rule with a warning.
    pub strict: bool,
    /// Read paper-space entities (group 67 = 1) too; by default only the model space is
    /// read, and a warning counts what was passed over.
    pub paper_space: bool,
}

crate::options::setters!(ReadOptions {
    with_strict => strict: bool,
    with_paper_space => paper_space: bool,
});
