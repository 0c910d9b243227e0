//! # vision
//!
//! Thesis Sec. 3.2.1–3.2.2: the acquisition stations of the eye-in-hand camera (one top
//! view and two circles, n_img = 13), images (synthetic renders of a mesh or real photos),
//! silhouettes by a self-tuned threshold and dilation/erosion, bounding boxes, the
//! least-squares triangulation of the object's centre and the visual-hull membership test.
//!
//! **Status:** this crate is scaffolding. Its stage is built by a later issue; until then
//! it holds its documentation and its error type only, and exports no algorithm.

mod error;

pub use error::VisionError;
