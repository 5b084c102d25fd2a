//! Per-pose status codes of batched calls. The numeric values are part of the public API
//! (mirrored by `parakin.Status` in Python); never renumber, only append.

/// Status of a row that was not evaluated because the call was interrupted (Ctrl-C /
/// a cancellation check): a fill value, not a [`Status`] (the same code as
/// `parakin.workspace_scan.NOT_EVALUATED`).
pub const NOT_EVALUATED: u8 = 255;

/// Outcome of one row of a batched computation.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// Computed normally.
    Ok = 0,
    /// The pose (or actuator vector) cannot be reached; affected outputs are NaN.
    Unreachable = 1,
    /// A matrix needed was singular / too ill-conditioned; affected outputs are NaN.
    Singular = 2,
    /// An iteration did not converge; outputs hold the last iterate.
    NotConverged = 3,
    /// At least one cable is slack or drooping (H ≤ 0, or V ≤ 0 at the platform end).
    Slack = 4,
    /// The input row holds NaN/inf; outputs are NaN.
    InvalidInput = 5,
    /// A tension (or other bounded quantity) lies outside its bounds.
    OutOfBounds = 6,
    /// No admissible solution exists (e.g. the wrench cannot be balanced with f ≥ 0).
    Infeasible = 7,
}

impl Status {
    /// The numeric code.
    pub fn code(self) -> u8 {
        self as u8
    }
    /// Name used in documentation and Python.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "OK",
            Status::Unreachable => "UNREACHABLE",
            Status::Singular => "SINGULAR",
            Status::NotConverged => "NOT_CONVERGED",
            Status::Slack => "SLACK",
            Status::InvalidInput => "INVALID_INPUT",
            Status::OutOfBounds => "OUT_OF_BOUNDS",
            Status::Infeasible => "INFEASIBLE",
        }
    }
    /// All codes, in numeric order.
    pub const ALL: [Status; 8] = [
        Status::Ok,
        Status::Unreachable,
        Status::Singular,
        Status::NotConverged,
        Status::Slack,
        Status::InvalidInput,
        Status::OutOfBounds,
        Status::Infeasible,
    ];
}
