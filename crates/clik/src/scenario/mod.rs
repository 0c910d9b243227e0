//! Worked scenarios of Ch. 4 as library code: the thesis' planar bimanual case study
//! (Sec. 4.5) and scenario 2, the DEXMART-like hand manipulating a sphere or an ellipsoid
//! ([`hand_object`]). Outputs are data (histories, serde summaries); nothing here prints or opens
//! files.

pub mod hand_object;
pub mod planar_bimanual;
pub mod planar_contact;
pub mod planar_gripper;
