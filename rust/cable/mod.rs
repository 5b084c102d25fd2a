//! Cable-driven parallel robots (Su et al. 2001 and beyond).

pub mod kinematics;
pub mod model;

pub use model::{CableModel, CableParams};

// --- area: singularity ---
pub mod lsm;
