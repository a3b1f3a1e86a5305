//! The library's error type. Every message names what failed, where and why, on one line.

use std::fmt;

/// An error that ends a command. Domain outcomes (a miss, a singular system) are not errors.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene could not be loaded. `file` is the path as given, `message` names the element
    /// (`meshes[2].primitives[0].indices: index 9000 out of range for 24 vertices`).
    #[error("{file}: {message}")]
    Load { file: String, message: String },
    /// Bad command-line usage (exit code 2).
    #[error("{0}")]
    Usage(String),
    /// A bad input file other than a scene, such as a rays file or a script (exit code 2).
    /// `location` is `file:line` or `file:line:column`.
    #[error("{location}: {message}")]
    BadInput { location: String, message: String },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    /// A snapshot check found differences (exit code 1); the diff has been printed.
    #[error("{0}")]
    CheckFailed(String),
}

impl Error {
    /// The process exit code for this error: 1 when a scene could not be loaded or a check
    /// differed, 2 for bad usage or bad input files.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Load { .. } | Error::Io { .. } | Error::CheckFailed(_) => 1,
            Error::Usage(_) | Error::BadInput { .. } => 2,
        }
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
