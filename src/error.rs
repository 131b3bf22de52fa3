//! One error type for everything a user can get wrong.
//!
//! Every message names the file, the field and what is allowed, on one line,
//! so that a sweep log or a CI failure points straight at the fix.

use std::fmt;
use std::path::{Path, PathBuf};

/// A problem with user input: a scenario, a CSV file, a command-line value.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the problem is in, or `None` for command-line values.
    pub file: Option<PathBuf>,
    /// Where in the file: a dotted key (`fleet.robots`) or `line 12`.
    pub field: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl InputError {
    pub fn new(file: Option<&Path>, field: Option<&str>, message: impl Into<String>) -> Self {
        Self {
            file: file.map(Path::to_path_buf),
            field: field.map(str::to_string),
            message: one_line(&message.into()),
        }
    }

    pub fn in_file(file: &Path, field: impl AsRef<str>, message: impl Into<String>) -> Self {
        Self::new(Some(file), Some(field.as_ref()), message)
    }

    pub fn io(file: &Path, err: &std::io::Error) -> Self {
        let message = match err.kind() {
            std::io::ErrorKind::NotFound => "file not found".to_string(),
            _ => err.to_string(),
        };
        Self::new(Some(file), None, message)
    }

    /// An error about a command-line option.
    pub fn arg(option: &str, message: impl Into<String>) -> Self {
        Self::new(None, Some(option), message)
    }

    /// Re-home an error raised without a file (e.g. by a validator) into `file`.
    pub fn with_file(mut self, file: &Path) -> Self {
        if self.file.is_none() {
            self.file = Some(file.to_path_buf());
        }
        self
    }

    /// Prefix the field with a section name: `robots` becomes `fleet.robots`.
    pub fn within(mut self, section: &str) -> Self {
        self.field = Some(match self.field.take() {
            Some(f) => format!("{section}.{f}"),
            None => section.to_string(),
        });
        self
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(file) = &self.file {
            write!(f, "{}: ", file.display())?;
        }
        if let Some(field) = &self.field {
            write!(f, "{field}: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for InputError {}

pub type InputResult<T> = Result<T, InputError>;

/// Check that a number is finite and within `[lo, hi]`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> InputResult<()> {
    if !value.is_finite() || value < lo || value > hi {
        return Err(InputError::new(
            None,
            Some(field),
            format!("must be a number between {lo} and {hi} (got {value})"),
        ));
    }
    Ok(())
}

/// Check that a number is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> InputResult<()> {
    if !value.is_finite() || value <= 0.0 {
        return Err(InputError::new(None, Some(field), format!("must be a positive number (got {value})")));
    }
    Ok(())
}

/// Check that an integer lies within `[lo, hi]`.
pub fn check_count(field: &str, value: i64, lo: i64, hi: i64) -> InputResult<usize> {
    if value < lo || value > hi {
        return Err(InputError::new(
            None,
            Some(field),
            format!("must be an integer between {lo} and {hi} (got {value})"),
        ));
    }
    Ok(value as usize)
}

/// Read a CSV file's header line. An empty file, and a name given twice (whose later
/// column would silently replace the earlier one), are errors. `wanted` describes the
/// file's layout for the empty-file message.
pub fn csv_header<R: std::io::Read>(
    rdr: &mut csv::Reader<R>,
    path: &Path,
    wanted: &str,
) -> InputResult<csv::StringRecord> {
    let headers = rdr
        .headers()
        .map_err(|e| InputError::in_file(path, "line 1", format!("cannot read the header: {e}")))?
        .clone();
    if headers.iter().all(str::is_empty) {
        return Err(InputError::new(Some(path), None, format!("the file is empty; expected {wanted}")));
    }
    for (j, name) in headers.iter().enumerate() {
        if headers.iter().take(j).any(|n| n == name) {
            return Err(InputError::in_file(
                path,
                "line 1",
                format!("column `{name}` appears twice; each column may appear only once"),
            ));
        }
    }
    Ok(headers)
}
