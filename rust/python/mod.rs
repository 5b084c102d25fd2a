//! Python bindings (`parakin._core`), compiled only with the `python` feature.
//!
//! Rules: the thin Python wrappers in `python/parakin/` validate dtype, shape and
//! finiteness and make arrays contiguous; these functions re-check shapes (never panic)
//! and do all numeric work with the GIL released (`py.detach`), touching only plain Rust
//! data inside the detached section. Every batched function goes through the one
//! helper of [`run`] (threads validated, outputs allocated from the result's field list,
//! the row driver writing straight into the numpy arrays, Ctrl-C honoured).

mod cable;
mod certify;
mod error;
mod h4;

// --- area: fk ---
mod cablefk;
mod fk;

// --- area: statics ---
mod statics;

// --- area: forces ---
mod forces;
mod tension;

// --- area: importers ---

// --- area: singularity ---
mod singularity;

// --- area: scan ---
mod scan;

// --- area: accuracy ---
mod accuracy;
mod control;

// --- area: architecture ---
mod architecture;

// --- area: stiffness ---
mod stiffness;
mod one;
pub(crate) mod run;
pub(crate) mod util;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(status_codes, m)?)?;
    cable::register(m)?;
    certify::register(m)?;
    one::register(m)?;
    h4::register(m)?;

    // --- area: fk ---
    cablefk::register(m)?;
    fk::register(m)?;

    // --- area: statics ---
    statics::register(m)?;

    // --- area: forces ---
    forces::register(m)?;
    tension::register(m)?;

    // --- area: importers ---

    // --- area: singularity ---
    singularity::register(m)?;

    // --- area: scan ---
    scan::register(m)?;

    // --- area: accuracy ---
    accuracy::register(m)?;
    control::register(m)?;

    // --- area: architecture ---
    architecture::register(m)?;

    // --- area: stiffness ---
    stiffness::register(m)?;
    Ok(())
}

/// The per-pose status codes of batched calls as a list of ``(code, name)``.
#[pyfunction]
fn status_codes() -> Vec<(u8, &'static str)> {
    crate::Status::ALL.iter().map(|s| (s.code(), s.name())).collect()
}
