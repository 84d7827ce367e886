//! glTF 2.0 (`.gltf` with external or embedded buffers, and `.glb`): line primitives as
//! polylines, translation animations as timed paths, and back. See `formats/gltf/README.md`
//! for the mapping: what is exact, what is rounded to f32 and what is approximated.
//!
//! glTF has no curve primitive. A cubic spline travels exactly as the path of a node with a
//! `CUBICSPLINE` translation animation (a Hermite spline with tangents per second); the writer
//! puts a flattened `LINE_STRIP` preview beside it so that any viewer shows the curve, and
//! records the original curve type in `extras` so that batten reads back what it wrote.

mod glb;
mod read;
mod write;

pub use read::{MAX_FILE_BYTES, MAX_ZERO_FILLED, ReadOptions, read, read_file, read_file_with};
pub(crate) use write::write_parts;
pub use write::{Layout, Output, WriteOptions, write, write_file};

/// The key under which batten keeps its own data in glTF `extras`.
pub(crate) const EXTRAS_KEY: &str = "batten";
