//! Errors of the CLI: every one names the file, and where it can, the line and the key.

use std::path::PathBuf;

/// What went wrong, with enough context for the user to fix it.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A config file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A config file is not valid TOML or does not match the schema. `rendered` carries the
    /// line, column, source snippet and message from the TOML parser.
    #[error("{path}:{line}:{column}: {key}{message}\n{rendered}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// `key `x.y`: ` prefix, or empty when the error is not at a key.
        key: String,
        /// The parser's message.
        message: String,
        /// The parser's rendering with the source line.
        rendered: String,
    },
    /// A value that parses but is not acceptable (non-physical, inconsistent).
    #[error("{path}:{line}: experiment `{experiment}`, key `{key}`: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// 1-based line of the key (or of the experiment when the key is absent).
        line: usize,
        /// The experiment name.
        experiment: String,
        /// Dotted key path, for example `optimise.population`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// An experiment failed while running.
    #[error("experiment `{experiment}`: {message}")]
    Run {
        /// The experiment name.
        experiment: String,
        /// What failed.
        message: String,
    },
    /// Writing results failed.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl CliError {
    /// A run-time failure of experiment `experiment`.
    pub fn run(experiment: &str, message: impl std::fmt::Display) -> Self {
        Self::Run {
            experiment: experiment.to_string(),
            message: message.to_string(),
        }
    }
}
