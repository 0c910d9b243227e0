//! The planar specialisation (3 components, `v = [ẋ, ẏ, ω]`) of the contact kinematics of
//! eqs. (4.2)–(4.9): planar charts (2-D curves), the planar grasp matrix, `J_ξ`, `J_θ`,
//! `J_η`, the extended-finger Jacobian, and the closure.

pub mod closure;
pub mod curve;
pub mod jacobians;
