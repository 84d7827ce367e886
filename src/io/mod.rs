//! Layer 6: readers and writers, one module per format. They translate between a file and
//! the model in [`crate::path`]; no geometry algorithm lives here.

pub mod gltf;
pub mod obj;
pub mod svg;

use crate::path::Path;
use core::fmt;

/// What a reader returns: the paths, and what it passed over or could not keep.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Document {
    /// The curves, in file order.
    pub paths: Vec<Path>,
    /// Statements skipped or not supported, with their line where there is one.
    pub warnings: Vec<Warning>,
}

/// Something a reader or writer passed over.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// The 1-based line, where the warning is about one place in the file.
    pub line: Option<usize>,
    /// What was passed over and why.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{l}: {}", self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

/// Why reading or writing failed.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// The input breaks the format's rules at a place in the file.
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters of the line, counted in bytes).
        column: usize,
        /// What was expected, what was found, and which rule was broken.
        message: String,
    },
    /// A path cannot be written in the requested form.
    Unrepresentable {
        /// The index of the path in the document.
        path: usize,
        /// What is in the way.
        message: String,
    },
    /// A structured file (glTF) breaks a rule at an object named by its JSON path, such as
    /// `accessors[3].count` or `animations[0].samplers[1].output`.
    Invalid {
        /// The JSON path of the offending object (`""` for the file as a whole).
        json_path: String,
        /// What was expected, what was found, and which rule was broken.
        message: String,
    },
    /// Reading or writing the underlying stream failed.
    Io(std::io::Error),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Syntax {
                line,
                column,
                message,
            } => write!(f, "{line}:{column}: {message}"),
            Error::Unrepresentable { path, message } => write!(f, "path {path}: {message}"),
            Error::Invalid { json_path, message } if json_path.is_empty() => write!(f, "{message}"),
            Error::Invalid { json_path, message } => write!(f, "{json_path}: {message}"),
            Error::Io(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e)
    }
}

/// Formats a number so that it reads back as the same f64, in the shortest form: plain
/// digits for ordinary magnitudes, an exponent for very large or small ones.
pub(crate) fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
