//! Writing the triangulated reticulum as ASCII PLY or Wavefront OBJ (docs/conventions.md, Conventions: PLY/OBJ
//! for surfaces), with per-vertex outward normals. Coordinates are written as stored
//! (world frame, metres).

use std::io::Write;

use grasp_core::{Point3, Unit, Vector3};

use crate::error::ReconError;

fn io(format: &'static str) -> impl Fn(std::io::Error) -> ReconError {
    move |source| ReconError::Io { format, source }
}

/// Writes an ASCII PLY: `element vertex N` with `x y z nx ny nz` (double), then
/// `element face F` with `list uchar int vertex_indices`. `normals` must be as long as
/// `points` (extra entries ignored; missing ones are an error).
pub fn write_ply<W: Write>(
    mut w: W,
    points: &[Point3],
    normals: &[Unit<Vector3>],
    triangles: &[[usize; 3]],
) -> Result<(), ReconError> {
    check_lengths(points, normals)?;
    let e = io("PLY");
    write!(
        w,
        "ply\nformat ascii 1.0\ncomment floatgrasp recon reticulum (world frame, m)\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         property double nx\nproperty double ny\nproperty double nz\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        points.len(),
        triangles.len()
    )
    .map_err(&e)?;
    for (p, n) in points.iter().zip(normals) {
        writeln!(w, "{} {} {} {} {} {}", p.x, p.y, p.z, n.x, n.y, n.z).map_err(&e)?;
    }
    for t in triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2]).map_err(&e)?;
    }
    w.flush().map_err(&e)
}

/// Writes a Wavefront OBJ: `v x y z` lines, `vn nx ny nz` lines, and `f a//a b//b c//c`
/// faces (1-based, counter-clockwise seen from outside).
pub fn write_obj<W: Write>(
    mut w: W,
    points: &[Point3],
    normals: &[Unit<Vector3>],
    triangles: &[[usize; 3]],
) -> Result<(), ReconError> {
    check_lengths(points, normals)?;
    let e = io("OBJ");
    writeln!(w, "# floatgrasp recon reticulum (world frame, m)").map_err(&e)?;
    for p in points {
        writeln!(w, "v {} {} {}", p.x, p.y, p.z).map_err(&e)?;
    }
    for n in normals.iter().take(points.len()) {
        writeln!(w, "vn {} {} {}", n.x, n.y, n.z).map_err(&e)?;
    }
    for t in triangles {
        let (a, b, c) = (t[0] + 1, t[1] + 1, t[2] + 1);
        writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}").map_err(&e)?;
    }
    w.flush().map_err(&e)
}

fn check_lengths(points: &[Point3], normals: &[Unit<Vector3>]) -> Result<(), ReconError> {
    if normals.len() < points.len() {
        return Err(grasp_core::CoreError::LengthMismatch {
            what: "normals",
            expected: points.len(),
            found: normals.len(),
        }
        .into());
    }
    Ok(())
}
