//! Cable-driven parallel robots (Su et al. 2001 and beyond).

pub mod catenary;
pub mod catenary_batch;
pub mod fixed;
pub mod fk;
pub mod kinematics;
pub mod statics;
pub mod model;

pub use model::{CableModel, CableParams};

// --- area: singularity ---
pub mod lsm;

// --- area: stiffness ---
pub mod stiffness;
