//! Frames, poses and sign conventions (mirrors `CONVENTIONS.md`; keep them in sync).
//!
//! # Cable robot
//! - World frame: z up, gravity along −z, g = 9.80665 m/s² unless a robot file says otherwise.
//! - Base anchors `a_i` in the world frame, shape (m, 3); platform anchors `b_i` in the
//!   platform frame, shape (m, 3); m ≥ 6.
//! - Pose `[x, y, z, α, β, γ]`: position of the platform reference point p in the world
//!   frame and `R = Rz(α)·Ry(β)·Rx(γ)` (Su et al. 2001, Eq. 11). Rates `[ṗ, ω]`, ω the
//!   angular velocity in the world frame.
//! - Cable vector `l_i = p + R b_i − a_i` (Eq. 9), straight length `|l_i|` (Eq. 12), unit
//!   vector `u_i = l_i / |l_i|` from the base anchor to the platform anchor.
//! - Jacobian (m × 6): row i = `[u_iᵀ, ((R b_i) × u_i)ᵀ]`, so `l̇ = J [ṗ; ω]`.
//! - Statics: tensions `f ≥ 0` pull the platform along −u_i; with the external wrench
//!   `w = [F; M]` (about p) equilibrium reads `Jᵀ f = w`.
//!
//! # H4 robot (chapter §3)
//! - Pose `[x, y, z, θ]`; θ is the nacelle rotation about v = +z, counter-clockwise.
//! - Ball-joint centres, Eq. (12): `B_i = [x + h E1i cos θ, y + h E1i sin θ + d E2i, z]`
//!   with E1 = (−1, −1, 1, 1), E2 = (−1, 1, 1, −1). Revolute centres
//!   `C1 = B + h(−cos θ, −sin θ, 0)`, `C2 = B + h(cos θ, sin θ, 0)`; chains 1, 2 hang from
//!   C1, chains 3, 4 from C2.
//! - Actuators `A_i = P_i + q_i z_i`; inverse kinematics Eq. (11)
//!   `q_i = d_i·z_i + s_i √((d_i·z_i)² + M_i² − |d_i|²)`, `d_i = B_i − P_i`, branch
//!   `s_i = ±1` (+1: actuator above its ball joint for rails along +z, the chapter's Eq. 33).
//! - Velocities, Eq. (34): `J_q q̇ = J_x ẋ`, `J_q = diag(A_iB_i · z_i)`, row i of `J_x` =
//!   `[A_iB_i, A_iB_i · ∂B_i/∂θ]` where `∂B_i/∂θ = v × BC_k = (−h E1i sin θ, h E1i cos θ, 0)`
//!   is the velocity of B_i for a unit θ̇ (B_i = C_k + (0, d E2i, 0) moves with C_k).
//!   The chapter prints the 4th column as `(A_iB_i × BC_k)·v`, which is the opposite sign
//!   for a counter-clockwise θ; parakin follows the definition (checked by finite
//!   differences of the inverse kinematics) and the reproduction report shows both.
//!   Inverse Jacobian `J⁻¹ = J_q⁻¹ J_x` (Eq. 35), Jacobian `J = J_x⁻¹ J_q` (Eq. 36).
