//! parakin: analysis of parallel manipulators — sagging-cable robots (Su et al. 2001,
//! the FAST feed cabin) and H4 Schoenflies robots (InTech chapter "A Novel 4-DOF Parallel
//! Manipulator H4", 2008).
//!
//! Layout (model / data / algorithm, as in Pinocchio):
//! - immutable robot parameters ([`cable::CableModel`], [`h4::H4Model`]), validated on
//!   construction;
//! - per-thread scratch (`*Data` structs) created once per worker by the row driver
//!   [`batch::run`] (see `docs/row_driver.md`);
//! - free functions such as [`cable::kinematics::inverse_kinematics`] for one pose and
//!   `*_batch` functions for many poses (row-major `(N, k)` slices), which run on rayon and
//!   give results identical to the serial path (rows are independent and computed by the
//!   same code whatever the thread count).
//!
//! Conventions (frames, poses, signs) are documented once in [`conventions`] and match the
//! project's `CONVENTIONS.md`. Units: SI inside (m, N, kg, s, rad); pure kinematics is
//! unit-consistent.
//!
//! Errors: one enum, [`error::Error`]; per-pose outcomes of batched calls are
//! [`status::Status`] codes. No function reachable from user input panics.

pub mod batch;
pub mod cable;
pub mod certify;
pub mod conventions;
pub mod error;
pub mod geometry;
pub mod lanes;
pub(crate) mod lane_num;
pub mod interval;
pub mod h4;
pub mod small;
pub mod status;

// --- area: fk ---
pub mod roots;
pub mod real_roots;

// --- area: statics ---

// --- area: forces ---
pub mod forces;

// --- area: importers ---

// --- area: singularity ---

// --- area: scan ---
pub mod scan;

// --- area: accuracy ---
pub mod accuracy;
pub mod control;

// --- area: architecture ---
pub mod h4_architecture;

#[cfg(feature = "python")]
mod python;

#[cfg(test)]
pub(crate) mod testutil;

pub use error::{Error, Result};
pub use status::Status;
