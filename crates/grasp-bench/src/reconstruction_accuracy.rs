//! The reconstruction-accuracy benchmark: `grasp reconstruct` on every object of the unseen
//! set ([`crate::unseen_object_set`]), its surface against the true mesh and against the
//! visual hull's own boundary ([`grasp_pipeline::VisualReconstruction::hull_accuracy`]),
//! both sampled by area both ways; the preshape's containment of the hull, and the table.

use std::time::Instant;

use grasp_pipeline::{PipelineError, VisualReconstructionParams, visual_reconstruction};
use serde::Serialize;
use triangle_mesh::TriangleMesh;

/// Grid spacing (m) of the visual hull's boundary the surfaces are judged against in the
/// reference report (its vertices are bisected onto the hull, so only the chord error
/// between them is left: on the YCB bottle the hull's Chamfer moves by less than 1 % from
/// a 1 mm to a 0.7 mm grid).
pub const HULL_GRID: f64 = 0.001;

/// How far below the table (m) a reconstructed point may end: the boundary search's
/// tolerance (the reticulum balances on the cut like on any part of the hull; measured at
/// most 0.02 mm below it over the unseen set).
pub const TABLE_TOLERANCE: f64 = 5e-5;

/// Area samples each way for every distance figure.
pub const ACCURACY_SAMPLES: usize = 20_000;

/// One object at one `n_s`: its figures, or why the reconstruction refused it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReconAccuracyRow {
    /// The object's name.
    pub object: String,
    /// The `n_s` asked for.
    pub requested_points: usize,
    /// The figures, or the error that refused the object (e.g. a hole through its middle).
    pub result: Result<ReconAccuracy, String>,
}

/// The figures of one reconstruction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReconAccuracy {
    /// Real reticulum points.
    pub points: usize,
    /// Reconstructed surface against the object: area-weighted Chamfer (mm).
    pub chamfer_mm: f64,
    /// The visual hull's boundary against the object (mm): the silhouettes' limit.
    pub hull_chamfer_mm: f64,
    /// `chamfer_mm / hull_chamfer_mm`.
    pub ratio: f64,
    /// Reconstructed surface against the hull's boundary (mm).
    pub recon_vs_hull_mm: f64,
    /// Hausdorff distance of the surface to the object (mm).
    pub hausdorff_mm: f64,
    /// Extra scale the reconstruction needed so that no point started inside the hull
    /// (1: the preshape wrapped it).
    pub wrap_factor: f64,
    /// Hull boundary vertices outside the preshaped ellipsoid (0: it contains the hull).
    pub hull_vertices_outside_preshape: usize,
    /// The scale the silhouettes' criterion asks of the moment ellipsoid (no margin).
    pub silhouette_factor: f64,
    /// The scale containing the hull's convex bound asks of it (no margin).
    pub containment_factor: f64,
    /// Wall time of the preshape (planes, polyhedra, moments, enlargement; ms).
    pub preshape_ms: f64,
    /// Lowest reconstructed point above the table (mm; negative: below it).
    pub lowest_above_table_mm: f64,
    /// Reconstructed points more than [`TABLE_TOLERANCE`] below the table.
    pub points_below_table: usize,
    /// Integration steps to equilibrium.
    pub iterations: usize,
    /// Whether it converged.
    pub converged: bool,
    /// Wall time of the reticulum to equilibrium, hull oracle included (ms).
    pub recon_ms: f64,
}

/// Every object of `set` (normally [`crate::unseen_object_set`]) at every `n_s` of `points` (table at each object's lowest
/// point, 13 views, the defaults otherwise), judged against the hull's boundary on a grid
/// of `hull_grid` (m).
pub fn reconstruction_accuracy_benchmark(
    set: &[(String, TriangleMesh)],
    points: &[usize],
    hull_grid: f64,
) -> Result<Vec<ReconAccuracyRow>, PipelineError> {
    let mut rows = Vec::new();
    for (name, mesh) in set {
        let table = mesh.bounds().0.z;
        for &n in points {
            let mut params = VisualReconstructionParams::default();
            params.recon.n_points = n;
            let t0 = Instant::now();
            let r = match visual_reconstruction(mesh, table, &params) {
                Ok(r) => r,
                Err(e) => {
                    rows.push(ReconAccuracyRow {
                        object: name.clone(),
                        requested_points: n,
                        result: Err(e.to_string()),
                    });
                    continue;
                }
            };
            tracing::debug!(object = %name, n, ms = t0.elapsed().as_secs_f64() * 1e3);
            let acc = r.accuracy_against(mesh, ACCURACY_SAMPLES)?;
            let hull = r.hull_accuracy(mesh, hull_grid, ACCURACY_SAMPLES)?;
            let ellipsoid = &r.preshape.preshape.ellipsoid;
            let lowest = r
                .surface
                .points
                .iter()
                .map(|p| p.z - table)
                .fold(f64::INFINITY, f64::min);
            let figures = ReconAccuracy {
                points: r.info.points,
                chamfer_mm: acc.chamfer * 1e3,
                hull_chamfer_mm: hull.hull_vs_object.chamfer * 1e3,
                ratio: acc.chamfer / hull.hull_vs_object.chamfer,
                recon_vs_hull_mm: hull.recon_vs_hull.chamfer * 1e3,
                hausdorff_mm: acc.hausdorff * 1e3,
                wrap_factor: r.wrap_factor,
                hull_vertices_outside_preshape: hull
                    .surface
                    .vertices
                    .iter()
                    .filter(|p| !ellipsoid.contains(p))
                    .count(),
                silhouette_factor: r.preshape.preshape.enlargement.silhouette_factor,
                containment_factor: r
                    .preshape
                    .preshape
                    .enlargement
                    .polyhedron_factor
                    .unwrap_or(f64::NAN),
                preshape_ms: r.timing_ms.preshape,
                lowest_above_table_mm: lowest * 1e3,
                points_below_table: r
                    .surface
                    .points
                    .iter()
                    .filter(|p| p.z < table - TABLE_TOLERANCE)
                    .count(),
                iterations: r.info.iterations,
                converged: r.info.converged,
                recon_ms: r.timing_ms.recon,
            };
            rows.push(ReconAccuracyRow {
                object: name.clone(),
                requested_points: n,
                result: Ok(figures),
            });
        }
    }
    Ok(rows)
}
