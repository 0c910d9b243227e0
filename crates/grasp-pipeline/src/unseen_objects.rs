//! The "unseen objects" benchmark: the visual grasp on a set of varied objects nothing was
//! tuned on, several free-running parallel runs each against the serial search on the same
//! object ([`unseen_objects_benchmark`]), and the procedural shapes of that set.
//!
//! Every object is scaled so its largest bounding-box side is [`UNSEEN_SIZE`] (about its own
//! origin) and set on the table at its lowest point, in the pose its file has; the
//! DEXMART-like hand grasps it with 3 fingers and k_cm = 1.

use std::path::Path;

use grasp_core::Point3;
use grasp_planner::TableIndex;
use hand_model::Hand;
use serde::Serialize;
use vision::TriangleMesh;

use crate::error::PipelineError;
use crate::visual_grasp::{GraspApproach, VisualGraspParams, visual_grasp};
use crate::{FeedMode, GraspStatus, bottle_like_mesh};

/// Largest bounding-box side (m) every object of the set is scaled to.
pub const UNSEEN_SIZE: f64 = 0.14;

/// A closed mesh on a `(u, v)` grid, `u` around (`nu` ≥ 3, periodic) and `v` along
/// (`nv` ≥ 1 rows of quads; periodic when `closed_v`), from `point(u, v)` with `u, v` in
/// `[0, 1)`; open `v` ends are capped with fans. Winding outward for a point function that is
/// counter-clockwise in `u` seen from `+v`'s outside.
fn grid_mesh(
    nu: usize,
    nv: usize,
    closed_v: bool,
    point: impl Fn(f64, f64) -> Point3,
) -> Result<TriangleMesh, PipelineError> {
    let rows = if closed_v { nv } else { nv + 1 };
    let mut vertices = Vec::with_capacity(nu * rows + 2);
    for j in 0..rows {
        for i in 0..nu {
            vertices.push(point(i as f64 / nu as f64, j as f64 / nv as f64));
        }
    }
    let id = |i: usize, j: usize| ((j % rows) * nu + i % nu) as u32;
    let mut triangles = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    if !closed_v {
        let centre = |j: usize| {
            let s = (0..nu).fold(Point3::origin().coords, |acc, i| {
                acc + vertices[j * nu + i].coords
            });
            Point3::from(s / nu as f64)
        };
        let (c0, c1) = (centre(0), centre(nv));
        let k0 = vertices.len() as u32;
        vertices.push(c0);
        vertices.push(c1);
        for i in 0..nu {
            triangles.push([k0, id(i + 1, 0), id(i, 0)]);
            triangles.push([k0 + 1, id(i, nv), id(i + 1, nv)]);
        }
    }
    Ok(TriangleMesh::new(vertices, triangles)?)
}

/// An axis-aligned box with half extents `h` centred at `c`, outward winding.
fn box_mesh(c: Point3, h: [f64; 3]) -> Result<TriangleMesh, PipelineError> {
    let v: Vec<Point3> = (0..8)
        .map(|k| {
            let s = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
            Point3::new(c.x + s(0) * h[0], c.y + s(1) * h[1], c.z + s(2) * h[2])
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let mut t = Vec::with_capacity(12);
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    Ok(TriangleMesh::new(v, t)?)
}

fn merged(a: TriangleMesh, b: TriangleMesh) -> Result<TriangleMesh, PipelineError> {
    let offset = a.vertices.len() as u32;
    let mut vertices = a.vertices;
    vertices.extend(b.vertices);
    let mut triangles = a.triangles;
    triangles.extend(b.triangles.iter().map(|t| t.map(|i| i + offset)));
    Ok(TriangleMesh::new(vertices, triangles)?)
}

/// The procedural shapes of the set (name, mesh at its final size on the table, z = 0 the
/// lowest point): a sphere, an egg lying down, a cylinder lying down, a tall box, a flat
/// plate lying on the table, a torus lying on the table (a hole), two separate cubes side by
/// side, and the bottle-like object of the default scene.
pub fn procedural_shapes() -> Result<Vec<(String, TriangleMesh)>, PipelineError> {
    use std::f64::consts::{PI, TAU};
    let r = UNSEEN_SIZE / 2.0;
    let mut shapes = vec![
        (
            "sphere".to_string(),
            TriangleMesh::uv_sphere(Point3::new(0.0, 0.0, 0.045), 0.045, 24, 36),
        ),
        (
            "egg lying".into(),
            grid_mesh(36, 24, false, |u, v| {
                let (t, p) = (PI * v, TAU * u);
                let x = -(t.cos()) * r;
                let w = 0.035 * t.sin() * (1.0 + 0.2 * t.cos());
                Point3::new(x, w * p.cos(), 0.035 + w * p.sin())
            })?,
        ),
        (
            "cylinder lying".into(),
            grid_mesh(32, 8, false, |u, v| {
                let p = TAU * u;
                Point3::new(r * (2.0 * v - 1.0), 0.03 * p.cos(), 0.03 + 0.03 * p.sin())
            })?,
        ),
        (
            "tall box".into(),
            box_mesh(Point3::new(0.0, 0.0, r), [0.03, 0.025, r])?,
        ),
        (
            "flat plate".into(),
            box_mesh(Point3::new(0.0, 0.0, 0.006), [r, 0.05, 0.006])?,
        ),
        (
            "torus".into(),
            grid_mesh(48, 24, true, |u, v| {
                let (a, b) = (TAU * u, -TAU * v);
                let (big, small) = (r - 0.015, 0.015);
                let rr = big + small * b.cos();
                Point3::new(rr * a.cos(), rr * a.sin(), small + small * b.sin())
            })?,
        ),
        (
            "two cubes".into(),
            merged(
                box_mesh(Point3::new(-0.045, 0.0, 0.025), [0.025; 3])?,
                box_mesh(Point3::new(0.045, 0.0, 0.025), [0.025; 3])?,
            )?,
        ),
        ("bottle-like".into(), bottle_like_mesh(64, 64)?),
    ];
    for (_, m) in &mut shapes {
        let lo = m.bounds().0.z;
        for v in &mut m.vertices {
            v.z -= lo;
        }
    }
    Ok(shapes)
}

/// The whole set: the real meshes of `fixtures/third_party` under `fixtures` (scaled to
/// [`UNSEEN_SIZE`]) and the [`procedural_shapes`].
pub fn unseen_object_set(fixtures: &Path) -> Result<Vec<(String, TriangleMesh)>, PipelineError> {
    let mut set = Vec::new();
    for (name, file) in [
        ("YCB mustard bottle", "ycb_006_mustard_bottle.obj"),
        ("koala", "koala_low_resolution.obj"),
        ("scorpion", "scorpion_low_resolution.obj"),
        ("Demosthenes bust", "demosthenes-low-res.obj"),
        ("toy boat", "boat.obj"),
        ("cube", "cube.obj"),
    ] {
        let mut mesh = TriangleMesh::load(&fixtures.join(file))?;
        mesh.fit_size(UNSEEN_SIZE)?;
        set.push((name.to_string(), mesh));
    }
    set.extend(procedural_shapes()?);
    Ok(set)
}

/// One run of one approach on one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnseenRun {
    /// `ok`, `failed`, or `None` when no grasp was planned at all (the error is in `reason`).
    pub status: Option<GraspStatus>,
    /// Planar Q3 of the grasp (0 without one).
    pub q3: f64,
    /// Total wall-clock ms.
    pub total_ms: f64,
    /// The failed checks' codes or the planning error, empty when accepted.
    pub reason: String,
    /// An accepted run whose contacts an independent [`grasp_quality::QualityRequest`]
    /// (3-D, hard fingers, μ = 0.5, about the surface's centroid) finds not force closure.
    pub false_success: bool,
}

/// Every run on one object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnseenObject {
    /// The object's name.
    pub name: String,
    /// The free-running parallel runs.
    pub parallel: Vec<UnseenRun>,
    /// The serial run.
    pub serial: UnseenRun,
}

impl UnseenObject {
    /// Serial Q3 when the serial grasp was accepted.
    pub fn serial_q3(&self) -> Option<f64> {
        (self.serial.status == Some(GraspStatus::Ok) && self.serial.q3 > 0.0)
            .then_some(self.serial.q3)
    }

    /// Parallel Q3 over serial Q3, run by run (accepted serial grasps only).
    pub fn ratios(&self) -> Vec<f64> {
        self.serial_q3()
            .map(|s| self.parallel.iter().map(|r| r.q3 / s).collect())
            .unwrap_or_default()
    }

    /// `(max − min)` of the parallel runs' Q3 over the serial Q3.
    pub fn spread(&self) -> Option<f64> {
        let s = self.serial_q3()?;
        let (lo, hi) = self
            .parallel
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.q3), hi.max(r.q3))
            });
        Some((hi - lo) / s)
    }
}

/// The 3-D hard-finger force closure of `g`'s contacts through the JSON contract of `grasp
/// quality` (the path a user would check a grasp with).
fn independently_force_closure(g: &crate::VisualGrasp) -> Result<bool, PipelineError> {
    let com = g.surface.centroid().unwrap_or(g.preshape.ellipsoid.center);
    let request = grasp_quality::QualityRequest {
        contacts: g
            .contacts
            .iter()
            .map(|(p, n)| grasp_quality::ContactSpec {
                position: [p.x, p.y, p.z],
                normal: [n.x, n.y, n.z],
            })
            .collect(),
        contact_model: "hard_finger".into(),
        friction: 0.5,
        torsional_friction: 0.0,
        cone_edges: 8,
        center: [com.x, com.y, com.z],
        object_radius: None,
        torque_scale: None,
        planar: false,
        plane_normal: [0.0, 0.0, 1.0],
        linf: false,
    };
    Ok(request
        .evaluate(&mut grasp_quality::QualityWorkspace::new())?
        .force_closure)
}

fn run_once(
    mesh: &TriangleMesh,
    hand: &Hand,
    params: &VisualGraspParams,
) -> Result<UnseenRun, PipelineError> {
    let lo = mesh.bounds().0.z;
    Ok(match visual_grasp(mesh, lo, hand, params) {
        Ok(g) => UnseenRun {
            false_success: g.acceptance.is_ok() && !independently_force_closure(&g)?,
            status: Some(g.acceptance.status),
            q3: g.quality.q3_epsilon,
            total_ms: g.timing_ms.total,
            reason: g
                .acceptance
                .reasons
                .iter()
                .map(|r| r.code.as_str())
                .collect::<Vec<_>>()
                .join(","),
        },
        Err(e @ (PipelineError::Stage { .. } | PipelineError::Planner(_))) => UnseenRun {
            status: None,
            q3: 0.0,
            total_ms: f64::NAN,
            reason: e.to_string(),
            false_success: false,
        },
        Err(e) => return Err(e),
    })
}

/// Runs every object of `set` `runs` times free-running (parallel approach, 3 fingers,
/// k_cm = 1, defaults otherwise) and once serially (global search for Q3), alternating per
/// object. A planning failure is recorded as a run without a grasp; any other error (bad
/// input) ends the benchmark.
pub fn unseen_objects_benchmark(
    set: &[(String, TriangleMesh)],
    hand: &Hand,
    runs: usize,
) -> Result<Vec<UnseenObject>, PipelineError> {
    let parallel = VisualGraspParams {
        fingers: 3,
        approach: GraspApproach::Parallel {
            feed: FeedMode::FreeRunning,
        },
        ..VisualGraspParams::default()
    };
    let serial = VisualGraspParams {
        approach: GraspApproach::Serial {
            index: TableIndex::Epsilon,
        },
        ..parallel.clone()
    };
    let mut out = Vec::with_capacity(set.len());
    for (name, mesh) in set {
        let serial_run = run_once(mesh, hand, &serial)?;
        let mut par = Vec::with_capacity(runs);
        for _ in 0..runs {
            par.push(run_once(mesh, hand, &parallel)?);
        }
        out.push(UnseenObject {
            name: name.clone(),
            parallel: par,
            serial: serial_run,
        });
    }
    Ok(out)
}
