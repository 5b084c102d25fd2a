//! The one error type of the crate. Converted into Python exceptions in exactly one place
//! (`python/error.rs`).

/// Every failure parakin reports. Fields are structured so callers (and the Python layer)
/// can inspect them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A robot model parameter is invalid (`field` names it).
    #[error("invalid robot model: {field}: {reason}")]
    Model { field: String, reason: String },
    /// An array argument has the wrong shape.
    #[error("{name}: expected shape {expected}, got {got:?}")]
    Shape { name: String, expected: String, got: Vec<usize> },
    /// An input contains NaN or infinity.
    #[error("{name}: non-finite value at flat index {index}")]
    NonFinite { name: String, index: usize },
    /// A pose cannot be reached (chain numbers are 1-based, as in the papers).
    #[error("pose unreachable: chain {chain}: {reason}")]
    Unreachable { chain: usize, reason: String },
    /// A matrix needed by the computation is singular or too ill-conditioned.
    #[error("singular {what} (reciprocal condition number {rcond:e})")]
    Singular { what: String, rcond: f64 },
    /// An iteration did not converge.
    #[error("{what} did not converge after {iterations} iterations (residual {residual:e})")]
    Convergence { what: String, iterations: usize, residual: f64 },
    /// Anything else that is wrong with the arguments.
    #[error("{0}")]
    Invalid(String),
    /// An output (or work buffer) would need more memory than is available; checked
    /// before allocating. `bytes` is the size asked for, `available` what the system
    /// reported (None: the size overflows or exceeds the address space).
    #[error("{what} would need {} ({bytes} bytes){}", human_bytes(*.bytes), match .available { Some(a) => format!(", more than the {} available", human_bytes(*a as u128)), None => String::new() })]
    Memory { what: String, bytes: u128, available: Option<u64> },
}

/// `1536` → `"1.5 KiB"`.
pub fn human_bytes(b: u128) -> String {
    const UNITS: [&str; 7] = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut k = 0;
    while v >= 1024.0 && k + 1 < UNITS.len() {
        v /= 1024.0;
        k += 1;
    }
    if k == 0 {
        format!("{b} bytes")
    } else {
        format!("{v:.1} {}", UNITS[k])
    }
}

/// Crate-wide result alias.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::Model`].
    pub fn model(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Model { field: field.into(), reason: reason.into() }
    }
    /// Shorthand for [`Error::Shape`].
    pub fn shape(name: impl Into<String>, expected: impl Into<String>, got: &[usize]) -> Self {
        Error::Shape { name: name.into(), expected: expected.into(), got: got.to_vec() }
    }
}

/// Check that every value is finite; name the first offender.
pub fn check_finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { name: name.to_string(), index }),
        None => Ok(()),
    }
}
