//! Acquisition stations of the eye-in-hand camera (thesis Sec. 3.2.1, Fig. 3.3).
//!
//! One view from the top, `n1` views equally spaced on a horizontal circle of radius `r1`
//! around the revolution axis `z` through the estimated centre `c`, at the height where the
//! optical axis through `c` makes the angle `α1` with `z` (`h1 = r1 / tan α1` above `c`),
//! and `n2` views likewise on `(r2, α2)`, turned by `phase2` so the two circles interleave.
//! Every optical axis passes through `c`. `n_img = 1 + n1 + n2` (13 by default).
//!
//! Camera frames are optical (z forward, x right, y down): for the circle views x is
//! horizontal (`z_cam × world z`), for the top view x is world x.

use grasp_core::{Matrix3, Point3, Pose, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::error::VisionError;

/// Where the station sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum StationKind {
    /// Above the centre, looking down.
    Top,
    /// The k-th view of the first circle.
    FirstCircle(usize),
    /// The k-th view of the second circle.
    SecondCircle(usize),
}

/// One acquisition station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Which view.
    pub kind: StationKind,
    /// `T_world_camera` (optical frame).
    pub camera_pose: Pose,
}

impl Station {
    /// The pose `T_world_palm` that puts the hand's eye-in-hand camera at this station, for
    /// a camera mounted at `camera_in_palm` = `T_palm_camera` (e.g. hand-model's
    /// `palm_camera` link pose): `T_world_palm = T_world_camera · T_palm_camera⁻¹`.
    pub fn palm_pose(&self, camera_in_palm: &Pose) -> Pose {
        self.camera_pose * camera_in_palm.inverse()
    }
}

/// Parameters of [`acquisition_stations`]; `Default` gives the documented values
/// (n_img = 13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationParams {
    /// Distance of the top view above the centre (m, default 0.4).
    pub top_distance: f64,
    /// Views on the first circle (default 6).
    pub n1: usize,
    /// First circle radius (m, default 0.3).
    pub r1: f64,
    /// Angle of the first circle's optical axes from z (rad, default 45°).
    pub alpha1: f64,
    /// Views on the second circle (default 6).
    pub n2: usize,
    /// Second circle radius (m, default 0.38).
    pub r2: f64,
    /// Angle of the second circle's optical axes from z (rad, default 70°).
    pub alpha2: f64,
    /// Azimuth offset of the second circle (rad, default 30°).
    pub phase2: f64,
}

impl Default for StationParams {
    fn default() -> Self {
        Self {
            top_distance: 0.4,
            n1: 6,
            r1: 0.3,
            alpha1: 45f64.to_radians(),
            n2: 6,
            r2: 0.38,
            alpha2: 70f64.to_radians(),
            phase2: 30f64.to_radians(),
        }
    }
}

/// A camera pose at `eye` looking at `target`, optical x horizontal when possible.
pub fn look_at(eye: &Point3, target: &Point3) -> Result<Pose, VisionError> {
    let z = target - eye;
    if z.iter().any(|v| !v.is_finite()) || z.norm() <= 1e-9 {
        return Err(VisionError::InvalidParameter {
            name: "look_at distance",
            value: z.norm(),
            expected: "eye and target distinct and finite",
        });
    }
    let z = z.normalize();
    let mut x = z.cross(&Vector3::z());
    if x.norm() < 1e-9 {
        // Looking straight down (or up): image x = world x.
        x = Vector3::x() - z * z.x;
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Ok(Pose::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&r),
    ))
}

/// Most views: 64 (the thesis takes 13; every view is rendered or loaded, segmented and
/// carved against, so the work grows with them).
pub const MAX_VIEWS: usize = 64;

/// The stations around the estimated centre `center` (`world`); errors on more than
/// [`MAX_VIEWS`] views.
///
/// ```
/// use grasp_core::Point3;
/// use vision::{acquisition_stations, StationParams};
/// let s = acquisition_stations(&Point3::new(0.0, 0.0, 0.1), &StationParams::default()).unwrap();
/// assert_eq!(s.len(), 13);
/// ```
pub fn acquisition_stations(
    center: &Point3,
    params: &StationParams,
) -> Result<Vec<Station>, VisionError> {
    for (name, value) in [
        ("top_distance", params.top_distance),
        ("r1", params.r1),
        ("r2", params.r2),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(VisionError::InvalidParameter {
                name,
                value,
                expected: "finite and > 0",
            });
        }
    }
    for (name, value) in [("alpha1", params.alpha1), ("alpha2", params.alpha2)] {
        if !(value.is_finite() && value > 0.0 && value < std::f64::consts::PI) {
            return Err(VisionError::InvalidParameter {
                name,
                value,
                expected: "in (0, π)",
            });
        }
    }
    let views = 1 + params.n1 + params.n2;
    if views > MAX_VIEWS {
        return Err(VisionError::InvalidParameter {
            name: "views (1 + n1 + n2)",
            value: views as f64,
            expected: "at most MAX_VIEWS = 64",
        });
    }
    let mut out = vec![Station {
        kind: StationKind::Top,
        camera_pose: look_at(&(center + Vector3::z() * params.top_distance), center)?,
    }];
    let circle = |n: usize,
                  r: f64,
                  alpha: f64,
                  phase: f64,
                  kind: fn(usize) -> StationKind,
                  out: &mut Vec<Station>|
     -> Result<(), VisionError> {
        let h = r / alpha.tan();
        for k in 0..n {
            let phi = phase + std::f64::consts::TAU * k as f64 / n as f64;
            let eye = center + Vector3::new(r * phi.cos(), r * phi.sin(), h);
            out.push(Station {
                kind: kind(k),
                camera_pose: look_at(&eye, center)?,
            });
        }
        Ok(())
    };
    circle(
        params.n1,
        params.r1,
        params.alpha1,
        0.0,
        StationKind::FirstCircle,
        &mut out,
    )?;
    circle(
        params.n2,
        params.r2,
        params.alpha2,
        params.phase2,
        StationKind::SecondCircle,
        &mut out,
    )?;
    Ok(out)
}
