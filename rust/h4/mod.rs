//! H4 Schoenflies-motion parallel robots (InTech chapter, §3).

pub mod fk;
pub mod kinematics;
pub mod model;

pub use model::{H4Model, H4Params};

// --- area: singularity ---
pub mod lcaa;
mod lcaa_fused;
pub mod lines;
