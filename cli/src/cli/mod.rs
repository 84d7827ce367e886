//! The command's subcommands and what they share: reading inputs, atomic writes, errors.

pub mod convert;
pub mod inspect;
pub mod plot;

use crate::{FormatArg, LevelArg};
use batten::continuity::Continuity;
use batten::io::{self, Document, Format};
use std::fmt;
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// A failure, as the command reports it: `file:line:col: message` where the format has
/// lines, `file: message` otherwise.
#[derive(Debug)]
pub struct CliError {
    /// The file (or `-`).
    pub file: String,
    /// What went wrong, with its place in the file first when there is one.
    pub message: String,
    /// A usage error (exit code 2) rather than an input or processing error (1).
    pub usage: bool,
}

impl CliError {
    pub fn input(file: impl Into<String>, message: impl Into<String>) -> CliError {
        CliError {
            file: file.into(),
            message: message.into(),
            usage: false,
        }
    }

    pub fn usage(message: impl Into<String>) -> CliError {
        CliError {
            file: String::new(),
            message: message.into(),
            usage: true,
        }
    }

    /// From a reader's or writer's error, placed in `file`.
    pub fn from_io(file: &str, e: &io::Error) -> CliError {
        let message = match e {
            io::Error::Syntax {
                line,
                column,
                message,
            } => {
                return CliError::input(format!("{file}:{line}:{column}"), message.clone());
            }
            other => other.to_string(),
        };
        CliError::input(file, message)
    }

    pub fn exit_code(&self) -> ExitCode {
        ExitCode::from(if self.usage { 2 } else { 1 })
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.file.is_empty() {
            write!(f, "batten: {}", self.message)
        } else {
            write!(f, "{}: {}", self.file, self.message)
        }
    }
}

pub fn format_of(arg: Option<FormatArg>) -> Option<Format> {
    arg.map(|a| match a {
        FormatArg::Svg => Format::Svg,
        FormatArg::Obj => Format::Obj,
        FormatArg::Gltf => Format::Gltf,
        FormatArg::Glb => Format::Glb,
        FormatArg::Dxf => Format::Dxf,
    })
}

pub fn level_of(l: LevelArg) -> Continuity {
    match l {
        LevelArg::C0 => Continuity::C0,
        LevelArg::G1 => Continuity::G1,
        LevelArg::C1 => Continuity::C1,
    }
}

pub fn display(path: &Path) -> String {
    path.display().to_string()
}

/// Reads an input file (or standard input for `-`), the format from `from` or the
/// extension.
pub fn read_input(
    path: &Path,
    from: Option<Format>,
    strict: bool,
) -> Result<(Document, Format), CliError> {
    let name = display(path);
    let stdin = path == Path::new("-");
    let format = from
        .or_else(|| (!stdin).then(|| Format::from_path(path)).flatten())
        .ok_or_else(|| {
            if stdin {
                CliError::usage("reading standard input needs --from svg|obj|gltf|glb|dxf")
            } else {
                CliError::usage(format!(
                    "{name}: unknown format; use a .svg, .obj, .gltf, .glb or .dxf name or --from"
                ))
            }
        })?;
    let bytes = if stdin {
        let mut b = Vec::new();
        std::io::stdin()
            .take(io::MAX_INPUT_BYTES + 1)
            .read_to_end(&mut b)
            .map_err(|e| CliError::input("-", e.to_string()))?;
        b
    } else {
        let len = std::fs::metadata(path)
            .map_err(|e| CliError::input(&name, e.to_string()))?
            .len();
        if len > io::MAX_INPUT_BYTES {
            return Err(CliError::input(
                &name,
                format!("{len} bytes; at most {} are read", io::MAX_INPUT_BYTES),
            ));
        }
        std::fs::read(path).map_err(|e| CliError::input(&name, e.to_string()))?
    };
    let opts = io::ReadOptions::default()
        .with_strict(strict)
        .with_base_dir(if stdin {
            None
        } else {
            path.parent().map(|d| d.to_path_buf())
        });
    let doc = io::read_bytes(&bytes, format, &opts).map_err(|e| CliError::from_io(&name, &e))?;
    Ok((doc, format))
}

/// True when `out` names the same file as one of `inputs` (or would, once created).
fn same_file(out: &Path, inputs: &[PathBuf]) -> bool {
    let canon = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let parent = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(parent.canonicalize().ok()?.join(p.file_name()?))
    };
    let Some(o) = canon(out) else {
        return false;
    };
    inputs
        .iter()
        .filter(|i| i.as_path() != Path::new("-"))
        .any(|i| canon(i).is_some_and(|c| c == o))
}

/// Temporary files being written, removed by the interrupt handler.
static PENDING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// On Ctrl-C or SIGTERM: remove the temporary files being written and exit 130. Outputs are
/// only ever renamed into place when complete, so nothing partial remains.
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(list) = PENDING.lock() {
            for p in list.iter() {
                let _ = std::fs::remove_file(p);
            }
        }
        std::process::exit(130);
    });
}

fn pending(add: Option<&Path>, remove: Option<&Path>) {
    if let Ok(mut list) = PENDING.lock() {
        if let Some(p) = add {
            list.push(p.to_path_buf());
        }
        if let Some(p) = remove {
            list.retain(|q| q != p);
        }
    }
}

/// Writes `parts`, one after another, to `out` atomically: into a temporary file beside it, flushed to disk,
/// then renamed over `out`. An existing `out` is replaced only once the new file is
/// complete; on failure the temporary file is removed and `out` is left as it was. `-`
/// writes to standard output. Refuses to write over an input unless `force`.
pub fn write_output(
    out: &Path,
    parts: &[Vec<u8>],
    inputs: &[PathBuf],
    force: bool,
) -> Result<(), CliError> {
    let name = display(out);
    if out == Path::new("-") {
        let mut so = std::io::stdout().lock();
        return parts
            .iter()
            .try_for_each(|p| so.write_all(p))
            .and_then(|_| so.flush())
            .map_err(|e| CliError::input("-", e.to_string()));
    }
    if !force && same_file(out, inputs) {
        return Err(CliError::input(
            &name,
            "is an input; refusing to write over it (use --force)",
        ));
    }
    if out.file_name().is_none() {
        return Err(CliError::usage(format!("{name}: not a file name")));
    }
    let mut registered = None;
    let result = batten::io::write_atomic(out, |f, tmp| {
        // The interrupt handler removes it if Ctrl-C comes before the rename.
        pending(Some(tmp), None);
        registered = Some(tmp.to_path_buf());
        match fail_after() {
            Some(n) => {
                let mut left = n;
                for p in parts {
                    let k = left.min(p.len());
                    f.write_all(&p[..k])?;
                    left -= k;
                }
                return Err(std::io::Error::other(format!(
                    "injected failure after {n} bytes"
                )));
            }
            None => {
                for p in parts {
                    f.write_all(p)?;
                }
            }
        }
        pause_point();
        Ok(())
    });
    // The temporary file is renamed or removed by now.
    pending(None, registered.as_deref());
    result.map_err(|e| CliError::input(&name, format!("cannot write: {e}")))
}

/// A failure injected part-way through writing the temporary file, for the tests of the
/// loss guarantees: `BATTEN_FAIL_WRITE_AFTER=N` writes N bytes, then fails. Read only by
/// debug builds (those `cargo test` runs); a release binary has no such hook.
fn fail_after() -> Option<usize> {
    if !cfg!(debug_assertions) {
        return None;
    }
    std::env::var("BATTEN_FAIL_WRITE_AFTER").ok()?.parse().ok()
}

/// A pause between writing the temporary file and renaming it, for the interrupt test:
/// `BATTEN_PAUSE_BEFORE_RENAME_MS=N`. Debug builds only, as [`fail_after`].
fn pause_point() {
    if !cfg!(debug_assertions) {
        return;
    }
    if let Some(ms) = std::env::var("BATTEN_PAUSE_BEFORE_RENAME_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok())
    {
        std::thread::sleep(std::time::Duration::from_millis(ms));
    }
}

/// A progress bar on standard error when it is a terminal, there are several files, and
/// the user did not ask for quiet.
pub fn progress(len: usize, quiet: bool) -> Option<indicatif::ProgressBar> {
    if quiet || len < 2 || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}") {
        bar.set_style(style);
    }
    Some(bar)
}
