//! The library's error type. Every message names what failed, where and why, on one line.

use std::fmt;

use crate::safe::safe_line;

/// An error that ends a command. Domain outcomes (a miss, a singular system) are not errors.
///
/// Its display is one line, safe for a terminal whatever it quotes: the message is composed,
/// then every control character in it (line breaks included) is shown escaped and the line
/// is cut to [`LINE_MAX`](crate::safe::LINE_MAX) characters ([`safe_line`]). Messages quote
/// file names, URIs, extension names and fields of the input as they are; this is where they
/// are made safe, for every place an error is shown.
#[derive(Debug)]
pub enum Error {
    /// A scene could not be loaded. `file` is the path as given, `message` names the element
    /// (`meshes[2].primitives[0].indices: index 9000 out of range for 24 vertices`).
    Load { file: String, message: String },
    /// Bad command-line usage (exit code 2).
    Usage(String),
    /// A bad input file other than a scene, such as a rays file or a script (exit code 2).
    /// `location` is `file:line` or `file:line:column`.
    BadInput { location: String, message: String },
    /// Reading or writing a file failed.
    Io { path: String, source: std::io::Error },
    /// A snapshot check found differences (exit code 1); the diff has been printed.
    CheckFailed(String),
    /// A snapshot check where some snapshot could not run (its scene is gone, its header is
    /// bad): exit code 2.
    CheckBroken(String),
    /// The user cancelled (an open in the viewer, by `q`, Esc or Ctrl-C): exit code 130.
    Cancelled,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let raw = match self {
            Error::Load { file, message } => format!("{file}: {message}"),
            Error::Usage(m) | Error::CheckFailed(m) | Error::CheckBroken(m) => m.clone(),
            Error::BadInput { location, message } => format!("{location}: {message}"),
            Error::Io { path, source } => format!("{path}: {source}"),
            Error::Cancelled => "cancelled".to_string(),
        };
        f.write_str(&safe_line(&raw))
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl Error {
    /// The process exit code for this error: 1 when a scene could not be loaded or a check
    /// differed, 2 for bad usage or bad input files.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Load { .. } | Error::Io { .. } | Error::CheckFailed(_) => 1,
            Error::Usage(_) | Error::BadInput { .. } | Error::CheckBroken(_) => 2,
            Error::Cancelled => 130,
        }
    }

    /// Standard output was closed by its reader (`trisect cast … | head -1`): not a failure,
    /// the reader has what it wanted; the process ends quietly with 0, as `cat` and `rg` do.
    pub fn is_broken_pipe(&self) -> bool {
        matches!(self, Error::Io { source, .. } if source.kind() == std::io::ErrorKind::BrokenPipe)
    }

    /// An I/O error on `path`.
    pub fn io(path: impl fmt::Display, source: std::io::Error) -> Error {
        Error::Io { path: path.to_string(), source }
    }

    /// A load error on `file`.
    pub fn load(file: impl fmt::Display, message: impl Into<String>) -> Error {
        Error::Load { file: file.to_string(), message: message.into() }
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
