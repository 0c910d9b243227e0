//! Synthetic scenes shared by the integration tests and the benchmark: pinhole cameras
//! looking at a target, exact bounding-box cones of boxes, spheres and ellipsoids, and
//! silhouette-boundary rays tangent to an ellipsoid. Everything in `world`, metres.
#![allow(dead_code)]

use grasp_core::{Ellipsoid, Matrix3, Point3, Vector3};
use preshape::ViewCone;

/// A pinhole camera: centre and the columns (x right, y down, z optical axis) in `world`.
#[derive(Debug, Clone, Copy)]
pub struct Cam {
    pub center: Point3,
    pub rot: Matrix3,
}

impl Cam {
    /// A camera at `center` looking at `target`; `up` is any vector not parallel to the
    /// viewing direction.
    pub fn look_at(center: Point3, target: Point3, up: Vector3) -> Self {
        let z = (target - center).normalize();
        let x = up.cross(&z).normalize();
        let y = z.cross(&x);
        Self {
            center,
            rot: Matrix3::from_columns(&[x, y, z]),
        }
    }

    /// Normalised image coordinates `(x/z, y/z)` of a world point.
    pub fn project(&self, p: &Point3) -> (f64, f64) {
        let q = self.rot.transpose() * (p - self.center);
        (q.x / q.z, q.y / q.z)
    }

    /// The world ray direction through normalised image coordinates `(u, v)`.
    pub fn ray(&self, u: f64, v: f64) -> Vector3 {
        self.rot * Vector3::new(u, v, 1.0)
    }

    /// The cone of an image-space box `[u0, u1] × [v0, v1]`, corners in order.
    pub fn box_cone(&self, u0: f64, u1: f64, v0: f64, v1: f64) -> ViewCone {
        ViewCone {
            camera_center: self.center,
            corner_rays: [
                self.ray(u0, v0),
                self.ray(u1, v0),
                self.ray(u1, v1),
                self.ray(u0, v1),
            ],
        }
    }
}

/// The exact bounding-box cone of a point set (e.g. a box's 8 corners).
pub fn points_view(cam: &Cam, pts: &[Point3]) -> ViewCone {
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        let (u, v) = cam.project(p);
        u0 = u0.min(u);
        u1 = u1.max(u);
        v0 = v0.min(v);
        v1 = v1.max(v);
    }
    cam.box_cone(u0, u1, v0, v1)
}

/// The 8 corners of an axis-aligned box.
pub fn box_corners(center: Point3, half: Vector3) -> Vec<Point3> {
    (0..8)
        .map(|s| {
            let sx = if s & 1 == 0 { -1.0 } else { 1.0 };
            let sy = if s & 2 == 0 { -1.0 } else { 1.0 };
            let sz = if s & 4 == 0 { -1.0 } else { 1.0 };
            center + Vector3::new(sx * half.x, sy * half.y, sz * half.z)
        })
        .collect()
}

/// `M = R diag(a)`: the ellipsoid is `{c + M u : ‖u‖ ≤ 1}`.
fn shape_matrix(e: &Ellipsoid) -> Matrix3 {
    e.axes * Matrix3::from_diagonal(&e.semi_axes)
}

/// The two planes through the camera centre that contain camera axis `keep` (0 = x, 1 = y)
/// and are tangent to the ellipsoid: their unit normals.
fn tangent_plane_normals(cam: &Cam, e: &Ellipsoid, keep: usize) -> [Vector3; 2] {
    let m = shape_matrix(e);
    let w = e.center - cam.center;
    let q = w * w.transpose() - m * m.transpose();
    // Basis of the normals perpendicular to the kept axis: the other image axis and z.
    let b1: Vector3 = cam.rot.column(1 - keep).into_owned();
    let b2: Vector3 = cam.rot.column(2).into_owned();
    let b = nalgebra::Matrix2::new(
        b1.dot(&(q * b1)),
        b1.dot(&(q * b2)),
        b2.dot(&(q * b1)),
        b2.dot(&(q * b2)),
    );
    let eig = b.symmetric_eigen();
    let (i_pos, i_neg) = if eig.eigenvalues[0] > 0.0 {
        (0, 1)
    } else {
        (1, 0)
    };
    let (lp, ln) = (eig.eigenvalues[i_pos], eig.eigenvalues[i_neg]);
    assert!(lp > 0.0 && ln < 0.0, "camera inside the ellipsoid");
    let (vp, vn) = (
        eig.eigenvectors.column(i_pos),
        eig.eigenvectors.column(i_neg),
    );
    [1.0, -1.0].map(|sign| {
        let c = vp * (-ln).sqrt() + vn * (sign * lp.sqrt());
        (b1 * c[0] + b2 * c[1]).normalize()
    })
}

/// The exact bounding-box cone of an ellipsoid's projection (its bounding planes are
/// tangent to the ellipsoid), corners in order around the box.
pub fn ellipsoid_view(cam: &Cam, e: &Ellipsoid) -> ViewCone {
    let nu = tangent_plane_normals(cam, e, 1);
    let nv = tangent_plane_normals(cam, e, 0);
    let z: Vector3 = cam.rot.column(2).into_owned();
    let mut corners: Vec<Vector3> = Vec::new();
    for a in &nu {
        for b in &nv {
            let mut d = a.cross(b);
            if d.dot(&z) < 0.0 {
                d = -d;
            }
            corners.push(d / d.dot(&z));
        }
    }
    let mean = corners.iter().sum::<Vector3>() / 4.0;
    let x: Vector3 = cam.rot.column(0).into_owned();
    let y: Vector3 = cam.rot.column(1).into_owned();
    corners.sort_by(|p, q| {
        let ap = (p - mean).dot(&y).atan2((p - mean).dot(&x));
        let aq = (q - mean).dot(&y).atan2((q - mean).dot(&x));
        ap.total_cmp(&aq)
    });
    ViewCone {
        camera_center: cam.center,
        corner_rays: [corners[0], corners[1], corners[2], corners[3]],
    }
}

/// `n` rays from the camera centre tangent to the ellipsoid (its silhouette boundary).
pub fn tangent_rays(cam: &Cam, e: &Ellipsoid, n: usize) -> Vec<(Point3, Vector3)> {
    let m = shape_matrix(e);
    let minv = m.try_inverse().unwrap();
    let uc = minv * (cam.center - e.center);
    let rho2 = uc.norm_squared();
    let axis = uc.normalize();
    let helper = if axis.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let b1 = axis.cross(&helper).normalize();
    let b2 = axis.cross(&b1);
    let r = (1.0 - 1.0 / rho2).sqrt();
    (0..n)
        .map(|k| {
            let psi = std::f64::consts::TAU * k as f64 / n as f64;
            let q = uc / rho2 + (b1 * psi.cos() + b2 * psi.sin()) * r;
            let x = e.center + m * q;
            (cam.center, x - cam.center)
        })
        .collect()
}

/// The thesis' 13 stations around `target` at distance `dist`: one top view, 6 on a circle
/// at 45° elevation, 6 at 20° (the lower ring offset by 30° in azimuth).
pub fn stations13(target: Point3, dist: f64) -> Vec<Cam> {
    let mut cams = vec![Cam::look_at(
        target + Vector3::z() * dist,
        target,
        Vector3::x(),
    )];
    for (elev, offset) in [(45.0_f64, 0.0_f64), (20.0, 30.0)] {
        for k in 0..6 {
            let az = (60.0 * k as f64 + offset).to_radians();
            let el = elev.to_radians();
            let dir = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            cams.push(Cam::look_at(target + dir * dist, target, Vector3::z()));
        }
    }
    cams
}

/// Views and boundary rays (`rays_per_view` per view) of an ellipsoid from `cams`.
pub fn ellipsoid_scene(
    cams: &[Cam],
    e: &Ellipsoid,
    rays_per_view: usize,
) -> (Vec<ViewCone>, Vec<(Point3, Vector3)>) {
    let views = cams.iter().map(|c| ellipsoid_view(c, e)).collect();
    let rays = cams
        .iter()
        .flat_map(|c| tangent_rays(c, e, rays_per_view))
        .collect();
    (views, rays)
}

/// A rotation from an axis-angle vector.
pub fn rotation(aa: Vector3) -> Matrix3 {
    *nalgebra::Rotation3::new(aa).matrix()
}
