//! # clik-scenarios
//!
//! The manipulation scenarios of Chapter 4, built on `clik`'s laws, tasks and priorities:
//!
//! - [`planar_bimanual`] — the thesis' case study (Sec. 4.5): two planar 7-joint grippers
//!   ([`planar_gripper`]) hold a bar through sliding contacts ([`planar_contact`], a planar
//!   specialisation of eqs. (4.2)–(4.9)) and move it along line–arc–line–arc, with and
//!   without the secondary tasks of eq. (4.13);
//! - [`hand_object`] — beyond the thesis: a multi-fingered hand from `hand-model` (the
//!   DEXMART-like hand by default, or any `Hand` with any number of joints per finger)
//!   manipulating a sphere or an ellipsoid through hard-finger or sliding contacts, with
//!   joint-limit, manipulability and sliding-contact tasks in the null space;
//! - [`held_grasp`] — the same CLIK from a grasp found elsewhere (a planned grasp of a
//!   reconstructed object), each contact on its own chart;
//! - [`sliding_contact`] — contacts that slide over a reconstructed surface, their quadric
//!   patches re-fitted from the surface as they move.
//!
//! Outputs are data (histories, serde summaries); nothing here prints or opens files
//! (`grasp-reports` writes them). Errors are [`ScenarioError`], which keeps the cause
//! (`clik`, `hand-model`, `contact-kinematics`) as its source.

mod error;
mod hand_clik_params;
pub mod hand_object;
pub mod held_grasp;
mod object_motion;
pub mod planar_bimanual;
pub mod planar_contact;
pub mod planar_gripper;
mod reclosure;
pub mod sliding_contact;

pub use error::ScenarioError;
