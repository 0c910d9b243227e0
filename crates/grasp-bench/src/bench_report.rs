//! The benchmark report behind `cargo xtask bench` (docs/conventions.md, Performance targets): one run computes the
//! thesis' comparisons and returns `docs/bench.md` as Markdown, writing its figures into
//! `out_dir/bench/`.
//!
//! Sections:
//! - **Table 3.1** (Sec. 3.6): local (the parallel approach, force field eq. (3.2),
//!   lock-step feed, so the numbers are deterministic) versus global (the serial search
//!   [`global_search`] over the same final surface and the same fingers) for Q1, Q2, Q3, with
//!   `k_cm = 1` (global planes through the centre of mass, grip tolerance 1 cm) and `k_cm = 0`
//!   (global planes at 5 offsets over ±50 % of the half extent), on the YCB mustard bottle
//!   (4 fingers, as is: 19 cm tall) and the koala (the teddy-bear analogue, 3 fingers, fit to
//!   20 cm, or the largest of 15 / 12 cm the hand reaches). The conventions are grasp-planner's
//!   `table_quality`: Q1 (smallest singular value) and Q2 (√det G Gᵀ) of the planar
//!   frictionless grasp matrix in the contacts' least-squares grasp plane, Q3 the planar
//!   Ferrari–Canny epsilon with μ = 0.5, torques scaled by 1/ρ. The thesis' absolute values
//!   were computed in other units and conventions, so the **local/global ratios** are what
//!   compares.
//! - **App. A.3**: the discretised Mirtich–Canny rule (Φ_CEI = 15°, Φ_EEGI = 10°) on an
//!   egg-like object and a triangular prism with rounded lateral edges, 3 fingers; the final
//!   CEI and EEGI ([`evaluate_mirtich_canny`]) beside the thesis' 13° / 2.2° and 9.9° / 1.04°.
//! - **Timing**: the bottle, 4 fingers, parallel (free-running feed) versus serial (global
//!   search for Q3) in the same run, the median of 3 repetitions per stage, beside the
//!   thesis' 1.5 s (whole grasp) and 80 ms (reconstruction) and the targets of docs/conventions.md.
//! - **Chapter 4**: the planar bimanual case study (Sec. 4.5) with and without the secondary
//!   tasks: the summary numbers and the plots of Figs. 4.5–4.7; outside quick mode also the
//!   hand scenarios (sphere, ellipsoid) with their tracking and limit figures.
//!
//! A failing object or search becomes a line of the report (with its error), not a failed
//! report; only I/O errors and the Chapter 4 scenario abort it.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp_core::{GraspQualityIndex, Point3, Unit, Vector3};
use grasp_planner::{
    FinalPass, GlobalPlannerParams, IndexMoves, LocalPlannerParams, PalmFollowing, PlaneFamily,
    TableIndex, TableQuality, global_search,
};
use grasp_quality::{MirtichCannyParams, evaluate_mirtich_canny};
use hand_model::{Hand, HandOptions};
use triangle_mesh::TriangleMesh;

use clik_scenarios::hand_object::{HandScenarioParams, run_hand_scenario};
use clik_scenarios::planar_bimanual::{
    PlanarBimanualParams, Reclosure, RunSummary, run_planar_bimanual,
};

use grasp_pipeline::{
    FailureFallback, FeedMode, GraspApproach, GraspStatus, PipelineError, PlannerRule,
    StageTimings, VisualGrasp, VisualGraspParams, report_progress, visual_grasp,
};
use grasp_reports::write_planar_bimanual_plots;

use crate::faithful_table::{FaithfulEntry, faithful_row, write_faithful_section};
use crate::reconstruction_accuracy::{
    ACCURACY_SAMPLES, HULL_GRID, reconstruction_accuracy_benchmark,
};
use crate::unseen_objects::{
    UNSEEN_SIZE, UnseenObject, UnseenRun, manipulation_tasks, unseen_object_set,
    unseen_objects_benchmark,
};

/// Options of [`bench_report`].
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BenchOptions {
    /// Shrink the work for a test: only `k_cm = 1`, 6 global plane directions instead of 24,
    /// one timing repetition instead of 3. The report says it is a quick run.
    pub quick: bool,
    /// The `grasp` binary, for the dataset section's `grasp batch` processes (the CLI gives
    /// itself); `None` leaves that section unmeasured.
    pub grasp_binary: Option<std::path::PathBuf>,
}

/// The thesis' Table 3.1: `[bottle, teddy bear] × [Q1 local, Q1 global, Q2 local, Q2 global,
/// Q3 local, Q3 global]`, for `k_cm = 1` then `k_cm = 0`.
pub const THESIS_TABLE_3_1: [[[f64; 6]; 2]; 2] = [
    [
        [0.016, 0.016, 0.091, 0.101, 0.438, 0.438],
        [0.292, 0.320, 0.536, 0.690, 0.426, 0.482],
    ],
    [
        [0.019, 0.020, 0.099, 0.112, 0.574, 0.590],
        [0.267, 0.297, 0.369, 0.413, 0.707, 0.780],
    ],
];

/// The thesis' App. A.3 results `(CEI, EEGI)` in degrees: the egg-like object, the prism.
const THESIS_A3: [(f64, f64); 2] = [(13.0, 2.2), (9.9, 1.04)];

/// The thesis' timings (s, Pentium 1.7 GHz, 2010): the whole visual grasp and the
/// reconstruction (n_s = 1500).
const THESIS_GRASP_S: f64 = 1.5;
/// See [`THESIS_GRASP_S`].
const THESIS_RECON_S: f64 = 0.080;

/// Sizes (m, largest bounding-box side) tried for the koala, in order.
const KOALA_SIZES: [f64; 3] = [0.2, 0.15, 0.12];

fn fixture(name: &str) -> PathBuf {
    repo_fixtures::fixture("third_party").join(name)
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> PipelineError + '_ {
    move |source| PipelineError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The egg-like test object of App. A.3: a unit UV sphere mapped to a 6 cm long egg lying
/// along `x` (semi-axes 3 cm along `x`, 2.3 cm across), its `+x` end blunter (the cross
/// section grows linearly with `x` by ±18 %), resting on `z = 0`. Outward-oriented.
pub fn egg_mesh() -> TriangleMesh {
    let mut m = TriangleMesh::uv_sphere(Point3::origin(), 1.0, 24, 36);
    for v in &mut m.vertices {
        let (sx, sy, sz) = (v.x, v.y, v.z);
        let widen = 1.0 + 0.18 * sx;
        *v = Point3::new(0.03 * sx, 0.023 * sy * widen, 0.023 * sz * widen);
    }
    let lo = m.bounds().0.z;
    for v in &mut m.vertices {
        v.z -= lo;
    }
    m
}

/// The prism with smooth lateral corners of App. A.3: an equilateral triangular prism,
/// 6 cm sides and 6 cm tall, standing on `z = 0` with its axis along `z`, its three lateral
/// edges rounded with radius 8 mm (the cross-section is the convex hull of three 8 mm circles;
/// 16 segments per corner). Outward-oriented, closed.
///
/// # Errors
/// Never in practice; [`PipelineError::Vision`] if the mesh were malformed.
pub fn rounded_prism_mesh() -> Result<TriangleMesh, PipelineError> {
    let (side, height, radius, per_corner) = (0.06_f64, 0.06_f64, 0.008_f64, 16usize);
    // Corner-circle centres: the triangle of side `side`, shrunk so the outline keeps `side`
    // as the distance between the tangent lines' corners; centres at inradius − radius.
    let inradius = side / (2.0 * 3f64.sqrt());
    let centre_dist = 2.0 * (inradius - radius); // circumradius of the centres' triangle
    let mut outline = Vec::with_capacity(3 * (per_corner + 1));
    for k in 0..3 {
        let a = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::TAU / 3.0;
        let c = (centre_dist * a.cos(), centre_dist * a.sin());
        // The arc spans the exterior angle (120°) centred on the corner direction.
        for j in 0..=per_corner {
            let t = a - std::f64::consts::PI / 3.0
                + (2.0 * std::f64::consts::PI / 3.0) * j as f64 / per_corner as f64;
            outline.push((c.0 + radius * t.cos(), c.1 + radius * t.sin()));
        }
    }
    let n = outline.len() as u32;
    let mut vertices: Vec<Point3> = Vec::with_capacity(2 * outline.len() + 2);
    vertices.extend(outline.iter().map(|&(x, y)| Point3::new(x, y, 0.0)));
    vertices.extend(outline.iter().map(|&(x, y)| Point3::new(x, y, height)));
    vertices.push(Point3::new(0.0, 0.0, 0.0));
    vertices.push(Point3::new(0.0, 0.0, height));
    let (cb, ct) = (2 * n, 2 * n + 1);
    let mut triangles = Vec::with_capacity(4 * n as usize);
    for j in 0..n {
        let k = (j + 1) % n;
        let (bj, bk, tj, tk) = (j, k, n + j, n + k);
        triangles.push([bj, bk, tk]);
        triangles.push([bj, tk, tj]);
        triangles.push([ct, tj, tk]);
        triangles.push([cb, bk, bj]);
    }
    Ok(TriangleMesh::new(vertices, triangles)?)
}

fn lock_step() -> GraspApproach {
    GraspApproach::Parallel {
        feed: FeedMode::LockStep { capacity: 4 },
    }
}

/// Reticulum rings of one step of the index-driven local planner rows (Table 3.1, second
/// table): the same for every object and k_cm.
pub const INDEX_DRIVEN_RINGS: usize = 2;

/// The target for every Table 3.1 local/global ratio on the bottle.
const BOTTLE_RATIO_TARGET: f64 = 0.9;

/// The same on the teddy-bear analogue.
const TEDDY_RATIO_TARGET: f64 = 0.8;

/// Step sizes (reticulum rings) of the step-size sensitivity table: the index-driven rows
/// again with each, the final pass twice as wide as the steps and the iterated local
/// search's kicks up to `kick_reach` times as far.
const SENSITIVITY_RINGS: [usize; 4] = [1, 2, 3, 4];

/// Largest centre-of-grip to centre-of-mass distance (m) for k_cm = 1, in the global search
/// and in the index-driven local planner alike.
const GRIP_TOLERANCE: f64 = 0.01;

fn local_grasp(
    mesh: &TriangleMesh,
    hand: &Hand,
    fingers: usize,
    k_cm: f64,
    rule: PlannerRule,
    index_rings: usize,
) -> Result<VisualGrasp, PipelineError> {
    // The thesis' planner: the force field's rest point as it is (no Q3 climb).
    let table_rule = matches!(rule, PlannerRule::Table { .. });
    let mut params = VisualGraspParams {
        fingers,
        approach: lock_step(),
        rule,
        refinement: None,
        // The planner's own grasp, failed or not: no global-search fallback here.
        fallback: FailureFallback::None,
        ..VisualGraspParams::default()
    };
    params.planner.force_field.k_cm = k_cm;
    if table_rule {
        params.planner.contour_rings = index_rings;
    }
    visual_grasp(mesh, mesh.bounds().0.z, hand, &params)
}

/// One object's Table 3.1 numbers for one k_cm.
struct TableNumbers {
    /// Q1–Q3 of the force-field grasp (the thesis' local column).
    force_field: [f64; 3],
    /// The global optimum per index.
    global: [Option<f64>; 3],
    /// The balanced bound: the best smallest ratio any one candidate reaches.
    balanced: Option<f64>,
    /// Q_k of the local planner driven by Q_k itself (or why it failed).
    index_driven: [Result<f64, String>; 3],
    /// The same for each step size of [`SENSITIVITY_RINGS`], in its order (empty in a quick
    /// run).
    sensitivity: Vec<[Result<f64, String>; 3]>,
}

/// One Table 3.1 row: ours or the reason it is missing.
struct TableRow {
    object: String,
    /// The target for every local/global ratio of this object.
    ratio_target: f64,
    result: Result<TableNumbers, String>,
}

fn table_row(
    name: &str,
    mesh: &TriangleMesh,
    hand: &Hand,
    fingers: usize,
    k_cm: f64,
    quick: bool,
) -> Result<TableNumbers, PipelineError> {
    let local = local_grasp(
        mesh,
        hand,
        fingers,
        k_cm,
        PlannerRule::ForceField,
        INDEX_DRIVEN_RINGS,
    )?;
    let planes = if k_cm > 0.0 {
        PlaneFamily::ThroughCenterOfMass {
            grip_tolerance: GRIP_TOLERANCE,
        }
    } else {
        PlaneFamily::Offsets {
            count: 5,
            span: 0.5,
        }
    };
    let params = GlobalPlannerParams {
        planes,
        plane_directions: if quick { 6 } else { 24 },
        ..GlobalPlannerParams::default()
    };
    let indices: [&dyn GraspQualityIndex; 3] = [
        &TableIndex::MinSingularValue,
        &TableIndex::EllipsoidVolume,
        &TableIndex::Epsilon,
    ];
    let search = global_search(
        hand,
        &local.fingers,
        &local.surface,
        &indices,
        &params,
        &|_, _| {},
    )?;
    tracing::info!(
        object = name,
        k_cm,
        candidates = search.candidates,
        "global search done"
    );
    let q: TableQuality = local.quality;
    let mut global = [None; 3];
    for (g, best) in global.iter_mut().zip(&search.best) {
        *g = Some(best.value);
    }
    let index_driven_with = |rings: usize| {
        TableIndex::ALL.map(|index| {
            let rule = PlannerRule::Table {
                index,
                grip_tolerance: (k_cm > 0.0).then_some(GRIP_TOLERANCE),
            };
            local_grasp(mesh, hand, fingers, k_cm, rule, rings)
                .map(|g| match index {
                    TableIndex::MinSingularValue => g.quality.q1_min_singular_value,
                    TableIndex::EllipsoidVolume => g.quality.q2_ellipsoid_volume,
                    TableIndex::Epsilon => g.quality.q3_epsilon,
                })
                .map_err(|e| e.to_string())
        })
    };
    let index_driven = index_driven_with(INDEX_DRIVEN_RINGS);
    let sensitivity = if quick {
        Vec::new()
    } else {
        SENSITIVITY_RINGS
            .iter()
            .map(|&rings| {
                if rings == INDEX_DRIVEN_RINGS {
                    index_driven.clone()
                } else {
                    index_driven_with(rings)
                }
            })
            .collect()
    };
    Ok(TableNumbers {
        force_field: [q.q1_min_singular_value, q.q2_ellipsoid_volume, q.q3_epsilon],
        global,
        balanced: search.balanced.map(|b| b.value),
        index_driven,
        sensitivity,
    })
}

/// Runs per object of the unseen-objects section (quick mode: 2 on 3 objects).
const UNSEEN_RUNS: usize = 5;

fn percentile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    Some(sorted[i.min(sorted.len() - 1)])
}

/// The largest `chamfer / hull chamfer` the reconstruction aims at on every object.
const RECON_HULL_TARGET: f64 = 1.25;

/// The "reconstruction accuracy" section: [`reconstruction_accuracy_benchmark`] over the
/// unseen set, per object at n_s = 1500, then the growth of accuracy with n_s against time.
fn reconstruction_accuracy_section(md: &mut String, quick: bool) -> Result<(), PipelineError> {
    let mut set = unseen_object_set(&fixture(""))?;
    let (points, grid): (&[usize], f64) = if quick {
        set.retain(|(n, _)| ["sphere", "koala"].contains(&n.as_str()));
        (&[1500], 0.002)
    } else {
        (&[1500, 6000, 20_000], HULL_GRID)
    };
    let rows = reconstruction_accuracy_benchmark(&set, points, grid)?;
    let _ = writeln!(
        md,
        "\n## Reconstruction accuracy — {} unseen objects against their visual hull\n\n\
         `grasp reconstruct` on the unseen set above (each object {:.0} cm, its lowest point on \
         the table, 13 views, the default parameters). Every distance is an area-weighted, \
         two-sided Chamfer distance ({ACCURACY_SAMPLES} samples drawn by area on each \
         surface, exact point-to-mesh distances; `recon::surface_accuracy`). The *hull* \
         column is the visual hull's own boundary against the object: marching tetrahedra on \
         a {:.1} mm grid with every vertex bisected onto the hull (`recon::hull_surface`), so \
         it is the silhouettes' limit measured, not blurred by half a voxel. *ratio* = \
         reconstruction / hull (target ≤ {RECON_HULL_TARGET}); *recon–hull* the surface \
         against the hull's boundary; *outside* the hull's boundary vertices outside the \
         preshaped ellipsoid (0: it contains the hull, as it must by construction); *lowest* \
         the lowest surface point above the table.\n",
        set.len(),
        UNSEEN_SIZE * 100.0,
        grid * 1e3,
    );
    md.push_str(
        "| object | ratio | reconstruction (mm) | hull (mm) | recon–hull (mm) | Hausdorff (mm) | \
         outside | lowest (mm) | iterations | ms |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut ratios = Vec::new();
    for row in rows.iter().filter(|r| r.requested_points == points[0]) {
        match &row.result {
            Ok(a) => {
                ratios.push((row.object.as_str(), a.ratio));
                let _ = writeln!(
                    md,
                    "| {} | {:.2}{} | {:.3} | {:.3} | {:.3} | {:.1} | {} | {:.3} | {} | {:.1} |",
                    row.object,
                    a.ratio,
                    if a.ratio > RECON_HULL_TARGET {
                        " ✗"
                    } else {
                        ""
                    },
                    a.chamfer_mm,
                    a.hull_chamfer_mm,
                    a.recon_vs_hull_mm,
                    a.hausdorff_mm,
                    a.hull_vertices_outside_preshape,
                    a.lowest_above_table_mm,
                    a.iterations,
                    a.recon_ms
                );
            }
            Err(e) => {
                let _ = writeln!(md, "| {} | refused: {e} | | | | | | | | |", row.object);
            }
        }
    }
    let within = ratios
        .iter()
        .filter(|(_, r)| *r <= RECON_HULL_TARGET)
        .count();
    let missed: Vec<String> = ratios
        .iter()
        .filter(|(_, r)| *r > RECON_HULL_TARGET)
        .map(|(n, r)| format!("{n} {r:.2}"))
        .collect();
    let _ = writeln!(
        md,
        "\n{within} of {} reconstructed objects are within {RECON_HULL_TARGET}× their hull; \
         above it: {}. The reticulum moves each point towards the centroid (Sec. 3.3), so a \
         part of the hull that no ray from the centroid reaches first — under a limb, behind \
         a head or a tail — is bridged, not followed{}.\n",
        ratios.len(),
        if missed.is_empty() {
            "none".to_string()
        } else {
            missed.join(", ")
        },
        if points.len() > 1 {
            ", and more points do not reach it (the worst ratio against n_s below)"
        } else {
            ""
        }
    );
    if points.len() > 1 {
        let ms = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.1}"));
        md.push_str(
            "| n_s | median ratio | worst ratio (object) | median ms | worst ms |\n\
             |---|---|---|---|---|\n",
        );
        for &n in points {
            let ok: Vec<(&str, &crate::ReconAccuracy)> = rows
                .iter()
                .filter(|r| r.requested_points == n)
                .filter_map(|r| r.result.as_ref().ok().map(|a| (r.object.as_str(), a)))
                .collect();
            let worst = ok.iter().max_by(|a, b| a.1.ratio.total_cmp(&b.1.ratio));
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                ok.first().map_or(0, |a| a.1.points),
                median(ok.iter().map(|a| a.1.ratio).collect())
                    .map_or("—".into(), |v| format!("{v:.2}")),
                worst.map_or("—".into(), |(n, a)| format!("{:.2} ({n})", a.ratio)),
                ms(median(ok.iter().map(|a| a.1.recon_ms).collect())),
                ms(ok.iter().map(|a| a.1.recon_ms).reduce(f64::max)),
            );
        }
    }
    Ok(())
}

/// The "unseen objects" section: [`unseen_objects_benchmark`] over [`unseen_object_set`].
fn write_unseen_objects(md: &mut String, hand: &Hand, quick: bool) -> Result<(), PipelineError> {
    let mut set = unseen_object_set(&fixture(""))?;
    let runs = if quick {
        set.retain(|(n, _)| ["sphere", "tall box", "torus"].contains(&n.as_str()));
        2
    } else {
        UNSEEN_RUNS
    };
    let results = unseen_objects_benchmark(&set, hand, runs)?;
    let _ = writeln!(
        md,
        "\n## Unseen objects — {} objects, {runs} free-running runs each against the serial search\n",
        results.len()
    );
    md.push_str(
        "Objects nothing was tuned on, each scaled to a 14 cm largest side and set on the table \
         in its file's pose: the real meshes of `fixtures/third_party` and procedural shapes \
         (`unseen_object_set`). DEXMART-like hand, 3 fingers, k_cm = 1, the defaults of \
         `grasp plan` (free-running parallel approach; the force field's rest point climbed by \
         Q3 on the final surface) against `--approach serial` (the global search for Q3). \
         **Status** is the acceptance test of `grasp.json` (reachable, collision-free \
         trajectory, contacts on the surface, planar Q3 ≥ 0.1, 3-D hard-finger force closure, \
         nothing below the table): `ok` runs exit 0, every other run exits 3 with its reasons. \
         A **false success** is an `ok` run whose contacts an independent `grasp quality` \
         request finds not force closure in 3-D. **Fallback**: runs whose own parallel grasp \
         failed the acceptance test and whose final surface's global search for Q3 \
         (`FailureFallback::GlobalSearch`, the default) gave the accepted grasp instead, with \
         the first grasp's reasons. Q3 ratio = parallel Q3 / serial Q3 of the \
         same object, over every parallel run of the objects whose serial grasp was accepted; \
         spread = (max − min Q3 of the runs) / serial Q3.\n\n\
         | object | serial Q3 (status) | parallel Q3 per run | parallel ok | fallback | Q3 ratio median | spread | parallel / serial ms (median) | reasons of the failed runs |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let mut ratios = Vec::new();
    let (mut ok, mut total, mut false_successes, mut fallbacks) = (0, 0, 0, 0);
    let (mut ok_graspable, mut total_graspable) = (0, 0);
    let mut refused = 0;
    let mut spreads = Vec::new();
    let mut time_pairs = Vec::new();
    let status = |r: &UnseenRun| match r.status {
        Some(GraspStatus::Ok) => "ok",
        Some(GraspStatus::Failed) => "failed",
        None => "no grasp",
    };
    for o in &results {
        let r = o.ratios();
        ratios.extend(&r);
        let n_ok = o
            .parallel
            .iter()
            .filter(|r| r.status == Some(GraspStatus::Ok))
            .count();
        ok += n_ok;
        total += o.parallel.len();
        refused += o.parallel.iter().filter(|r| r.status.is_none()).count();
        false_successes += o.parallel.iter().filter(|r| r.false_success).count();
        let fell_back: Vec<&str> = o
            .parallel
            .iter()
            .filter_map(|r| r.fallback.as_deref())
            .collect();
        fallbacks += fell_back.len();
        let fallback_text = match fell_back.first() {
            Some(first) => format!("{} ({first})", fell_back.len()),
            None => "—".into(),
        };
        if o.serial_q3().is_some() {
            ok_graspable += n_ok;
            total_graspable += o.parallel.len();
        }
        if let Some(s) = o.spread() {
            spreads.push(s);
        }
        let mut pt: Vec<f64> = o
            .parallel
            .iter()
            .map(|r| r.total_ms)
            .filter(|t| t.is_finite())
            .collect();
        pt.sort_by(f64::total_cmp);
        let par_ms = median(pt);
        if let Some(p) = par_ms
            && o.serial.total_ms.is_finite()
        {
            time_pairs.push(p / o.serial.total_ms);
        }
        let mut rs = r.clone();
        rs.sort_by(f64::total_cmp);
        let mut reasons: Vec<String> = o
            .parallel
            .iter()
            .filter(|r| r.status != Some(GraspStatus::Ok))
            .map(|r| {
                r.reason
                    .chars()
                    .take(90)
                    .collect::<String>()
                    .replace('|', "/")
            })
            .collect();
        reasons.dedup();
        let _ = writeln!(
            md,
            "| {} | {:.3} ({}) | {} | {n_ok} of {} | {fallback_text} | {} | {} | {} / {} | {} |",
            o.name,
            o.serial.q3,
            status(&o.serial),
            o.parallel
                .iter()
                .map(|r| format!("{:.3}", r.q3))
                .collect::<Vec<_>>()
                .join(", "),
            o.parallel.len(),
            median(rs).map_or("—".into(), |m| format!("{m:.2}")),
            o.spread().map_or("—".into(), |s| format!("{s:.2}")),
            par_ms.map_or("—".into(), |m| format!("{m:.0}")),
            if o.serial.total_ms.is_finite() {
                format!("{:.0}", o.serial.total_ms)
            } else {
                "—".into()
            },
            if reasons.is_empty() {
                "—".into()
            } else {
                reasons.join("; ")
            },
        );
    }
    ratios.sort_by(f64::total_cmp);
    spreads.sort_by(f64::total_cmp);
    time_pairs.sort_by(f64::total_cmp);
    let f2 = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.2}"));
    let _ = writeln!(
        md,
        "\n**Summary.** Accepted runs: {ok} of {total} ({:.0} %); {refused} runs planned no grasp \
         (a stage refused the object, with its reason: {ok} of the {} planned grasps accepted); \
         on the {} objects whose serial grasp was accepted: {ok_graspable} of {total_graspable}; \
         the global-search fallback gave {fallbacks} of the accepted runs. False successes: \
         {false_successes}. Q3 ratio over {} runs: median {}, 10th percentile {}, min {} \
         (targets ≥ 0.9, ≥ 0.7). Spread: median {}, largest {} (target ≤ 0.10). Parallel over \
         serial time per object (median run): median {} (target < 1).",
        100.0 * ok as f64 / total.max(1) as f64,
        total - refused,
        results.iter().filter(|o| o.serial_q3().is_some()).count(),
        ratios.len(),
        f2(percentile(&ratios, 0.5)),
        f2(percentile(&ratios, 0.1)),
        f2(ratios.first().copied()),
        f2(percentile(&spreads, 0.5)),
        f2(spreads.last().copied()),
        f2(percentile(&time_pairs, 0.5)),
    );
    write_unseen_manipulations(md, &results);
    Ok(())
}

/// The manipulations of the unseen set's accepted parallel grasps, per object and task.
fn write_unseen_manipulations(md: &mut String, results: &[UnseenObject]) {
    let tasks = manipulation_tasks();
    md.push_str(
        "\n### Manipulating the accepted grasps\n\n\
         Each accepted parallel run above is then manipulated as `grasp manipulate --grasp` \
         does (the hand seated from the trajectory's end onto quadric patches of the \
         reconstructed surface offset by the tip radius, CLIK at 1 kHz with the joint-limit and \
         manipulability tasks, the palm still), with hard fingers and, marked *sliding*, with \
         sliding contacts (`--contacts sliding`: every contact variable passive, the contacts \
         held near their planned points by the lowest-priority task, patches re-fitted as they \
         slide): `ok` = the object's pose error stays below 1e-3, no joint passes its limit by \
         more than 1e-3 rad, the chains stay closed, the object stays above the table. Failure \
         codes as in `manipulation.json`.\n\n| object |",
    );
    for (name, _, _) in &tasks {
        let _ = write!(md, " {name} ok | failures |");
    }
    md.push_str("\n|---|");
    for _ in &tasks {
        md.push_str("---|---|");
    }
    md.push('\n');
    let mut totals = vec![(0usize, 0usize); tasks.len()];
    let mut worst_error: f64 = 0.0;
    for o in results {
        let runs: Vec<&UnseenRun> = o
            .parallel
            .iter()
            .filter(|r| !r.manipulations.is_empty())
            .collect();
        if runs.is_empty() {
            continue;
        }
        let _ = write!(md, "| {} |", o.name);
        for (k, total) in totals.iter_mut().enumerate() {
            let ms: Vec<_> = runs.iter().map(|r| &r.manipulations[k]).collect();
            let n_ok = ms.iter().filter(|m| m.ok).count();
            for m in ms.iter().filter(|m| m.ok) {
                worst_error = worst_error.max(m.max_pose_error);
            }
            total.0 += n_ok;
            total.1 += ms.len();
            let mut codes: Vec<&str> = ms.iter().flat_map(|m| m.codes.iter().copied()).collect();
            codes.sort_unstable();
            codes.dedup();
            let _ = write!(
                md,
                " {n_ok} of {} | {} |",
                ms.len(),
                if codes.is_empty() {
                    "—".to_string()
                } else {
                    codes.join(", ")
                }
            );
        }
        md.push('\n');
    }
    let _ = write!(
        md,
        "
**Summary.** "
    );
    for ((name, _, _), (ok, n)) in tasks.iter().zip(&totals) {
        let _ = write!(md, "{name}: {ok} of {n} succeed. ");
    }
    let _ = writeln!(
        md,
        "Largest object pose error of a successful manipulation: {worst_error:.1e}."
    );
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.3}"))
}

fn ratio(local: f64, global: Option<f64>) -> String {
    match global {
        Some(g) if g > 0.0 => format!("{:.2}", local / g),
        _ => "—".to_string(),
    }
}

/// The index-driven planner's iterated local search (the pipeline's default
/// [`IteratedSearchParams`](grasp_planner::IteratedSearchParams)) in words, for `rings`-ring steps.
fn iterated_search_text(rings: usize) -> String {
    match LocalPlannerParams::default().iterated_search {
        Some(p) => format!(
            "then the iterated local search (kicks of one finger {}–{} rings away, the {} \
             best-scoring re-climbed, the best re-climbed grasp the hand reaches taken if it \
             raises the index, at most {} rounds)",
            2 * rings + 1,
            p.kick_reach * rings,
            p.kicks_per_round,
            p.max_rounds
        ),
        None => "no iterated local search".into(),
    }
}

fn write_table_3_1(md: &mut String, k_index: usize, k_cm: f64, rows: &[TableRow]) {
    let _ = writeln!(
        md,
        "\n**k_cm = {k_cm}** — the force-field grasp (the thesis' protocol); ours (thesis in \
         brackets); local/global ratio ours (thesis); balanced: the best smallest ratio any \
         one candidate of the global search reaches on Q1, Q2 and Q3 at once\n"
    );
    md.push_str(
        "| object | Q1 local | Q1 global | Q2 local | Q2 global | Q3 local | Q3 global | \
         Q1 l/g | Q2 l/g | Q3 l/g | balanced |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (r, row) in rows.iter().enumerate() {
        let thesis = THESIS_TABLE_3_1[k_index][r.min(1)];
        match &row.result {
            Ok(t) => {
                let _ = write!(md, "| {} ", row.object);
                for i in 0..3 {
                    let _ = write!(
                        md,
                        "| {:.3} ({:.3}) | {} ({:.3}) ",
                        t.force_field[i],
                        thesis[2 * i],
                        fmt_opt(t.global[i]),
                        thesis[2 * i + 1]
                    );
                }
                for i in 0..3 {
                    let _ = write!(
                        md,
                        "| {} ({:.2}) ",
                        ratio(t.force_field[i], t.global[i]),
                        thesis[2 * i] / thesis[2 * i + 1]
                    );
                }
                let _ = writeln!(md, "| {} |", fmt_opt(t.balanced));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {} | failed: {} | | | | | | | | | |",
                    row.object,
                    e.replace('|', "/")
                );
            }
        }
    }
    let _ = writeln!(
        md,
        "\n**k_cm = {k_cm}** — the local planner driven by each index itself (steepest ascent, \
         {INDEX_DRIVEN_RINGS}-ring steps, the palm following at a maximum for its palm, a final \
         pass with {}-ring steps, {}{}), parallel with the reconstruction, vs the global \
         search for that index\n",
        2 * INDEX_DRIVEN_RINGS,
        iterated_search_text(INDEX_DRIVEN_RINGS),
        if k_cm > 0.0 {
            ", centre of grip within 1 cm of the centre of mass as in the global search"
        } else {
            ""
        }
    );
    md.push_str(
        "| object | Q1 local | Q1 global | Q2 local | Q2 global | Q3 local | Q3 global | \
         Q1 l/g | Q2 l/g | Q3 l/g |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for row in rows {
        let Ok(t) = &row.result else {
            let _ = writeln!(md, "| {} | failed (above) | | | | | | | | |", row.object);
            continue;
        };
        let _ = write!(md, "| {} ", row.object);
        for i in 0..3 {
            let local = match &t.index_driven[i] {
                Ok(v) => format!("{v:.3}"),
                Err(e) => format!("failed: {}", e.replace('|', "/")),
            };
            let _ = write!(md, "| {local} | {} ", fmt_opt(t.global[i]));
        }
        for i in 0..3 {
            let r = match &t.index_driven[i] {
                Ok(v) => ratio(*v, t.global[i]),
                Err(_) => "—".into(),
            };
            let _ = write!(md, "| {r} ");
        }
        md.push_str("|\n");
    }
}

/// The step-size sensitivity table: the index-driven local/global ratios of every object
/// and k_cm (`tables`: k_cm and its rows) for each step size of [`SENSITIVITY_RINGS`], and
/// how many of the ratios meet their object's target per step size.
fn write_sensitivity(md: &mut String, tables: &[(f64, Vec<TableRow>)]) {
    let rows: Vec<(f64, &TableRow, &TableNumbers)> = tables
        .iter()
        .flat_map(|(k, rows)| rows.iter().map(move |r| (*k, r)))
        .filter_map(|(k, r)| r.result.as_ref().ok().map(|t| (k, r, t)))
        .filter(|(_, _, t)| !t.sensitivity.is_empty())
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = write!(
        md,
        "\n**Step-size sensitivity** — the index-driven rows again with steps of {} reticulum \
         rings (the final pass twice as wide, the kicks up to {} times as far), local/global \
         for Q1 / Q2 / Q3; the tables above \
         use {INDEX_DRIVEN_RINGS}. A local search ends on a different local maximum when its \
         steps change, so this spread, not one column, is what the planner can be trusted to \
         deliver.\n\n| object | k_cm |",
        SENSITIVITY_RINGS.map(|r| r.to_string()).join(", "),
        LocalPlannerParams::default()
            .iterated_search
            .map_or(0, |p| p.kick_reach)
    );
    for &rings in &SENSITIVITY_RINGS {
        let _ = write!(md, " {rings}-ring steps |");
    }
    md.push_str("\n|---|---|");
    md.push_str(&"---|".repeat(SENSITIVITY_RINGS.len()));
    md.push('\n');
    let mut on_target = [0usize; SENSITIVITY_RINGS.len()];
    let mut cells = 0usize;
    for (k_cm, row, t) in &rows {
        let _ = write!(md, "| {} | {k_cm} |", row.object);
        cells += 3;
        for (s, values) in t.sensitivity.iter().enumerate() {
            let mut parts = Vec::with_capacity(3);
            for (i, v) in values.iter().enumerate() {
                match (v, t.global[i]) {
                    (Ok(v), Some(g)) if g > 0.0 => {
                        if v / g >= row.ratio_target {
                            on_target[s] += 1;
                        }
                        parts.push(format!("{:.2}", v / g));
                    }
                    _ => parts.push("—".into()),
                }
            }
            let _ = write!(md, " {} |", parts.join(" / "));
        }
        md.push('\n');
    }
    let _ = write!(
        md,
        "| on target (≥ {BOTTLE_RATIO_TARGET} bottle, ≥ {TEDDY_RATIO_TARGET} teddy) | |"
    );
    for n in on_target {
        let _ = write!(md, " {n} of {cells} |");
    }
    md.push('\n');
}

/// Parallel vs serial totals compared pair by pair (run `i` of each approach ran back to
/// back, so a pair shares the machine's speed of that moment).
#[derive(Debug, Clone, PartialEq)]
struct PairedSpeedup {
    /// Pairs compared.
    pairs: usize,
    /// Pairs in which the parallel total is below the serial one.
    parallel_faster: usize,
    /// Median over the pairs of serial total / parallel total.
    median_ratio: f64,
    /// The smallest total of each approach (ms): parallel, serial.
    fastest: [f64; 2],
}

/// The parallel runs that made the same number of planner moves.
#[derive(Debug, Clone, PartialEq)]
struct MovesGroup {
    /// Planner moves.
    moves: usize,
    /// Runs with that many moves.
    runs: usize,
    /// Their median total (ms).
    median_total: f64,
}

/// The runs grouped by planner moves (`moves[i]` belongs to `timings[i]`), fewest moves
/// first.
fn runs_by_moves(moves: &[usize], timings: &[StageTimings]) -> Vec<MovesGroup> {
    let mut distinct: Vec<usize> = moves.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    distinct
        .into_iter()
        .filter_map(|m| {
            let totals: Vec<f64> = moves
                .iter()
                .zip(timings)
                .filter(|(k, _)| **k == m)
                .map(|(_, t)| t.total)
                .collect();
            let runs = totals.len();
            median(totals).map(|median_total| MovesGroup {
                moves: m,
                runs,
                median_total,
            })
        })
        .collect()
}

/// [`PairedSpeedup`] of the runs (`None` without a complete pair).
fn paired_speedup(parallel: &[StageTimings], serial: &[StageTimings]) -> Option<PairedSpeedup> {
    let pairs: Vec<(f64, f64)> = parallel
        .iter()
        .zip(serial)
        .map(|(p, s)| (p.total, s.total))
        .filter(|(p, s)| p.is_finite() && s.is_finite() && *p > 0.0)
        .collect();
    let median_ratio = median(pairs.iter().map(|(p, s)| s / p).collect())?;
    let fastest = pairs.iter().fold([f64::INFINITY; 2], |[fp, fs], (p, s)| {
        [fp.min(*p), fs.min(*s)]
    });
    Some(PairedSpeedup {
        pairs: pairs.len(),
        parallel_faster: pairs.iter().filter(|(p, s)| p < s).count(),
        median_ratio,
        fastest,
    })
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Median per stage of several runs' timings: `[vision, preshape, recon, plan,
/// trajectories, total]` (ms).
fn median_timings(runs: &[StageTimings]) -> [Option<f64>; 6] {
    let pick: [fn(&StageTimings) -> Option<f64>; 6] = [
        |t| t.vision,
        |t| t.preshape,
        |t| t.recon,
        |t| t.plan,
        |t| t.trajectories,
        |t| Some(t.total),
    ];
    pick.map(|f| median(runs.iter().filter_map(f).collect()))
}

fn contacts_split(contacts: &[(Point3, Unit<Vector3>)]) -> (Vec<Point3>, Vec<Unit<Vector3>>) {
    contacts.iter().copied().unzip()
}

fn summary_row(md: &mut String, name: &str, s: &RunSummary) {
    let _ = writeln!(
        md,
        "| {name} | {:.3e} | {:.4} | {:.4} | {} | {:.4} | {:.3e} | {:.2e} / {:.2e} |",
        s.max_pose_error,
        s.max_q3,
        s.min_tip_1_3_distance,
        if s.tips_crossed { "yes" } else { "no" },
        s.mean_contact_offset,
        s.max_closure_residual,
        s.max_closure_correction,
        s.max_step_size
    );
}

/// Computes the report of the module doc in one run, writes its figures into
/// `out_dir/bench/` and returns the Markdown (meant for `out_dir/bench.md`; figure links
/// are relative to it).
///
/// # Errors
/// [`PipelineError::Io`] when `out_dir/bench/` or a figure cannot be written;
/// [`PipelineError::Hand`] if the bundled hand does not load; [`PipelineError::Clik`] when
/// the Chapter 4 scenario fails. Grasp failures are reported in the Markdown instead.
pub fn bench_report(out_dir: &Path, opts: &BenchOptions) -> Result<String, PipelineError> {
    let t_report = Instant::now();
    let fig_dir = out_dir.join("bench");
    fs::create_dir_all(&fig_dir).map_err(io_err(&fig_dir))?;
    let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &HandOptions::default())?;
    let mut md = String::new();
    md.push_str("# floatgrasp benchmarks\n\n");
    md.push_str(
        "Generated by `cargo xtask bench` (`grasp bench`); every number below comes from one run \
         on this machine. Hand: the bundled DEXMART-like model.\n",
    );
    if opts.quick {
        md.push_str(
            "\n> **Quick run** (`--quick`): only k_cm = 1, 6 global plane directions, one timing \
             repetition — not the reference numbers.\n",
        );
    }

    let bottle = TriangleMesh::load(&fixture("ycb_006_mustard_bottle.obj"))?;
    let task = "benchmark sections";
    report_progress(task, 0, 5);
    table_3_1_section(&mut md, &hand, &bottle, opts)?;
    report_progress(task, 1, 5);
    app_a3_section(&mut md, &hand)?;
    report_progress(task, 2, 5);
    write_unseen_objects(&mut md, &hand, opts.quick)?;
    reconstruction_accuracy_section(&mut md, opts.quick)?;
    report_progress(task, 3, 5);
    timing_section(&mut md, &hand, &bottle, opts)?;
    batch_quality_section(&mut md, opts.quick)?;
    dataset_section(&mut md, opts)?;
    report_progress(task, 4, 5);
    chapter_4_section(&mut md, &fig_dir, opts)?;
    report_progress(task, 5, 5);
    let _ = writeln!(
        md,
        "\n---\nReport computed in {:.1} s.",
        t_report.elapsed().as_secs_f64()
    );
    Ok(md)
}

/// Table 3.1 (Sec. 3.6): local against global on the YCB bottle and the koala, k_cm = 1
/// and 0, then the step-size sensitivity table.
fn table_3_1_section(
    md: &mut String,
    hand: &Hand,
    bottle: &TriangleMesh,
    opts: &BenchOptions,
) -> Result<(), PipelineError> {
    md.push_str("\n## Table 3.1 — local (parallel) vs global (serial) grasp quality\n");
    let koala_src = TriangleMesh::load(&fixture("koala_low_resolution.obj"))?;
    let ks: &[f64] = if opts.quick { &[1.0] } else { &[1.0, 0.0] };
    faithful_section(md, hand, bottle, &koala_src, ks);
    md.push_str("\n### Ours — the lattice search with a palm placed per candidate\n\n");
    md.push_str(
        "Local: the parallel approach (force field, eq. (3.2); lock-step feed, deterministic). \
         Global: the serial search (Sec. 3.6) over the same final surface with the same \
         fingers, the best candidate per index (k_cm = 1: planes through the centre of mass, \
         centre of grip within 1 cm; k_cm = 0: 5 plane offsets over ±50 % of the half extent). \
         Conventions: Q1 = smallest singular value and Q2 = √det(G Gᵀ) of the planar \
         frictionless grasp matrix in the contacts' least-squares grasp plane; Q3 = planar \
         Ferrari–Canny epsilon, hard fingers with μ = 0.5; torques scaled by 1/ρ (ρ the largest \
         centre-of-mass-to-contact distance). The thesis computed its values in other units \
         and conventions, so its absolute numbers are not comparable with ours: the \
         **local/global ratios** are what compares.\n\n\
         Two readings of \"local\". The thesis' protocol judges the one force-field grasp by \
         all three indices, each against its own global optimum; the **balanced** column is \
         the best smallest ratio any one candidate *of this lattice* reaches on the three \
         indices at once, under these conventions — it bounds nothing else: the lattice is \
         not the thesis' set (it does not contain the local grasps; the index-driven rows beat \
         it), and from one palm over every combination of points the ratios are those of the \
         table above. The second table runs the parallel planner driven by each index \
         itself (`PlannerRule::Table`): local search against global search for the same \
         index, under the same constraints.\n",
    );
    let mut koala_notes: Vec<String> = Vec::new();
    let mut koala_size: Option<f64> = None;
    let mut tables: Vec<(f64, Vec<TableRow>)> = Vec::new();
    for &k_cm in ks {
        let k_index = if k_cm > 0.0 { 0 } else { 1 };
        let bottle_row = TableRow {
            object: "bottle (YCB 006, 19 cm, 4 fingers)".into(),
            ratio_target: BOTTLE_RATIO_TARGET,
            result: table_row("bottle", bottle, hand, 4, k_cm, opts.quick)
                .map_err(|e| e.to_string()),
        };
        // The koala: the first size of KOALA_SIZES the hand manages (found with k_cm = 1
        // and kept for k_cm = 0).
        let sizes: Vec<f64> = match koala_size {
            Some(s) => vec![s],
            None => KOALA_SIZES.to_vec(),
        };
        let mut koala_row = None;
        for size in sizes {
            let mut mesh = koala_src.clone();
            mesh.fit_size(size)?;
            match table_row("koala", &mesh, hand, 3, k_cm, opts.quick) {
                Ok(r) => {
                    koala_size = Some(size);
                    koala_row = Some(TableRow {
                        object: format!(
                            "teddy analogue (koala, {:.0} cm, 3 fingers)",
                            size * 100.0
                        ),
                        ratio_target: TEDDY_RATIO_TARGET,
                        result: Ok(r),
                    });
                    break;
                }
                Err(e) => {
                    koala_notes.push(format!(
                        "koala at {:.0} cm, k_cm = {k_cm}: {e}",
                        size * 100.0
                    ));
                    koala_row = Some(TableRow {
                        object: format!(
                            "teddy analogue (koala, {:.0} cm, 3 fingers)",
                            size * 100.0
                        ),
                        ratio_target: TEDDY_RATIO_TARGET,
                        result: Err(e.to_string()),
                    });
                }
            }
        }
        let rows: Vec<TableRow> = std::iter::once(bottle_row).chain(koala_row).collect();
        write_table_3_1(md, k_index, k_cm, &rows);
        tables.push((k_cm, rows));
    }
    write_sensitivity(md, &tables);
    if !koala_notes.is_empty() {
        md.push_str("\nKoala sizes that failed (the next smaller size was tried):\n\n");
        for n in &koala_notes {
            let _ = writeln!(md, "- {}", n.replace('\n', " "));
        }
    }
    Ok(())
}

/// Table 3.1 as the thesis ran it ([`crate::faithful_table`]): the thesis' small round
/// bottle (the embedded bottle-like object) and the YCB bottle with 4 fingers, and the koala
/// with 3 (the first of [`KOALA_SIZES`] the thesis' planner manages), per k_cm of
/// `ks`.
fn faithful_section(
    md: &mut String,
    hand: &Hand,
    bottle: &TriangleMesh,
    koala_src: &TriangleMesh,
    ks: &[f64],
) {
    let mut entries = Vec::new();
    // The thesis' small round bottle: the embedded bottle-like object.
    let small_bottle = triangle_mesh::bottle_like_mesh(64, 64);
    for &k_cm in ks {
        let k_index = if k_cm > 0.0 { 0 } else { 1 };
        entries.push(FaithfulEntry {
            object: "small round bottle (the embedded bottle-like object, 12 cm, 4 fingers)".into(),
            thesis_row: 0,
            k_index,
            result: small_bottle
                .as_ref()
                .map_err(|e| e.to_string())
                .and_then(|m| faithful_row(m, hand, 4, k_cm).map_err(|e| e.to_string())),
        });
        entries.push(FaithfulEntry {
            object: "bottle (YCB 006, 19 cm, 4 fingers)".into(),
            thesis_row: 0,
            k_index,
            result: faithful_row(bottle, hand, 4, k_cm).map_err(|e| e.to_string()),
        });
        let mut koala = Err("no size tried".to_string());
        let mut name = String::new();
        for size in KOALA_SIZES {
            let mut mesh = koala_src.clone();
            if let Err(e) = mesh.fit_size(size) {
                koala = Err(e.to_string());
                continue;
            }
            name = format!("teddy analogue (koala, {:.0} cm, 3 fingers)", size * 100.0);
            koala = faithful_row(&mesh, hand, 3, k_cm).map_err(|e| e.to_string());
            if koala.is_ok() {
                break;
            }
        }
        entries.push(FaithfulEntry {
            object: name,
            thesis_row: 1,
            k_index,
            result: koala,
        });
        tracing::info!(k_cm, "faithful Table 3.1 done");
    }
    write_faithful_section(md, &entries, &THESIS_TABLE_3_1);
}

/// App. A.3: the discretised Mirtich–Canny rule on an egg and a rounded prism.
fn app_a3_section(md: &mut String, hand: &Hand) -> Result<(), PipelineError> {
    md.push_str("\n## App. A.3 — discretised Mirtich–Canny index (3 fingers)\n\n");
    md.push_str(
        "The local planner driven by the discretised Mirtich–Canny index (App. A.2, \
         Φ_CEI = 15°, Φ_EEGI = 10°), under two rules. **Thesis' rule** (App. A as written, \
         `IndexMoves::AllFingersTogether`): at each step every combination of the three \
         fingers' contours (each finger at its point or one of its reachable, collision-free \
         2-ring contour points) is a candidate; those with CEI > Φ_CEI or EEGI > Φ_EEGI are \
         discarded; the largest prism among the rest is taken; a snapshot ends when the grasp \
         is unchanged or every candidate is discarded; no final pass — run without palm \
         following as the thesis' planner, and with our palm following. **Ours**: steepest \
         ascent of the index (a discarded grasp scores minus its excess over the thresholds, \
         so a climb is led toward admissibility), single then paired moves, the palm \
         following, a final pass with 4-ring steps, then the iterated local search of the \
         Table 3.1 rows. The final contacts' CEI and EEGI (`evaluate_mirtich_canny`); \
         *lowest*: the lowest contact above the table. Objects built here: an egg 6 cm long \
         lying on the table, its +x end blunter; an equilateral triangular prism (6 cm sides, \
         6 cm tall, standing) with lateral edges rounded at 8 mm.\n\n\
         | object | rule | CEI (°) | EEGI (°) | admissible | prism area (cm²) | lowest (mm) | \
         reachable | thesis CEI (°) | thesis EEGI (°) |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mc = MirtichCannyParams {
        phi_cei_deg: 15.0,
        phi_eegi_deg: 10.0,
    };
    let objects = [
        ("egg-like object", egg_mesh()),
        ("prism with smooth lateral corners", rounded_prism_mesh()?),
    ];
    let thesis_rule = |following: PalmFollowing| LocalPlannerParams {
        index_moves: IndexMoves::AllFingersTogether {
            discard_below: Some(0.0),
        },
        palm_following: following,
        final_pass: FinalPass::Off,
        ..LocalPlannerParams::default()
    };
    let rules = [
        (
            "thesis' rule, no palm following",
            thesis_rule(PalmFollowing::Off),
        ),
        (
            "thesis' rule, palm following",
            thesis_rule(PalmFollowing::BeyondReach),
        ),
        ("ours", LocalPlannerParams::default()),
    ];
    for ((name, mesh), (t_cei, t_eegi)) in objects.iter().zip(THESIS_A3) {
        for (rule, planner) in &rules {
            let params = VisualGraspParams {
                fingers: 3,
                rule: PlannerRule::MirtichCanny(mc),
                approach: lock_step(),
                fallback: FailureFallback::None,
                planner: *planner,
                ..VisualGraspParams::default()
            };
            let table = mesh.bounds().0.z;
            let result = visual_grasp(mesh, table, hand, &params).and_then(|g| {
                let (p, n) = contacts_split(&g.contacts);
                let lowest = p.iter().map(|p| p.z).fold(f64::INFINITY, f64::min) - table;
                Ok((evaluate_mirtich_canny(&mc, &p, &n)?, lowest, g.reachable))
            });
            match result {
                Ok((e, lowest, reachable)) => {
                    let _ = writeln!(
                        md,
                        "| {name} | {rule} | {:.2} | {:.2} | {} | {} | {:.1} | {} | {t_cei} | \
                         {t_eegi} |",
                        e.cei_deg,
                        e.eegi_deg,
                        if e.admissible { "yes" } else { "no" },
                        e.prism_area
                            .map_or_else(|| "—".to_string(), |a| format!("{:.2}", a * 1e4)),
                        lowest * 1e3,
                        if reachable { "yes" } else { "no" },
                    );
                }
                Err(e) => {
                    let _ = writeln!(
                        md,
                        "| {name} | {rule} | failed: {} | | | | | | {t_cei} | {t_eegi} |",
                        e.to_string().replace('|', "/")
                    );
                }
            }
        }
    }
    Ok(())
}

/// Timing: the bottle, 4 fingers, parallel against serial in the same run (medians, the
/// planner-move groups, the paired speed-up, the targets).
/// Batch quality at dataset scale: grasps per second of `grasp quality --batch` (in memory)
/// for the dataset selection and for the full report, in one run.
fn batch_quality_section(md: &mut String, quick: bool) -> Result<(), PipelineError> {
    let grasps = if quick { 2_000 } else { 20_000 };
    let lines = crate::random_grasp_lines(grasps, 1);
    let selection: grasp_quality::QualityMeasures = "q1,q2,q3,force_closure"
        .parse()
        .map_err(PipelineError::from)?;
    let rows = crate::batch_quality_benchmark(
        &lines,
        &[selection, grasp_quality::QualityMeasures::FULL_REPORT],
    )?;
    let threads = rayon::current_num_threads();
    let _ = writeln!(
        md,
        "\n## Batch quality — {grasps} random grasps, `grasp quality --batch`\n\n\
         JSON Lines in memory through `evaluate_batch_measures` (parsing, evaluation on {threads} \
         threads, writing, in input order), one run each: four hard-finger contacts uniformly \
         on a 5 cm sphere, μ = 0.5, 8-edge cones (6-D wrenches; `random_grasp_lines`, seed 1). \
         `--measures` picks what is computed; the full report adds the GWS volume, which needs \
         the whole hull. The numpy + scipy (qhull) path for the same kind of grasps is \
         measured beside the CLI by `bench/quality_batch_vs_scipy.py` (Python is not needed \
         here).\n\n\
         | measures | grasps | force closure | s | grasps/s |\n|---|---|---|---|---|"
    );
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.2} | {:.0} |",
            if r.measures == grasp_quality::QualityMeasures::FULL_REPORT {
                "full report (adds gws_volume, mirtich_canny)".to_string()
            } else {
                format!("`{}`", r.measures)
            },
            r.grasps,
            r.force_closure.map_or("—".into(), |c| c.to_string()),
            r.seconds,
            r.grasps_per_second()
        );
    }
    let (sel, full) = (rows[0].grasps_per_second(), rows[1].grasps_per_second());
    let _ = writeln!(
        md,
        "\nTarget (docs/conventions.md): Q1–Q3 and force closure of 4-contact hard-finger grasps \
         ≥ 10,000 grasps/s on 2 cores — {sel:.0}, {}. The selection is {:.1}× the full report.",
        if sel >= 10_000.0 { "met" } else { "missed" },
        sel / full
    );
    Ok(())
}

/// The "Datasets" section: `grasp batch` over the unseen-object set with 1 and 2 worker
/// processes ([`crate::measure_throughput`]), 3 runs each (1 in a quick run), and the
/// projection to a cluster.
fn dataset_section(md: &mut String, opts: &BenchOptions) -> Result<(), PipelineError> {
    let set = unseen_object_set(&fixture(""))?;
    let _ = writeln!(
        md,
        "\n## Datasets — `grasp batch` over the {} unseen objects, 1 and 2 workers\n",
        set.len()
    );
    let Some(grasp) = &opts.grasp_binary else {
        md.push_str("Not measured: the report was computed without the `grasp` binary.\n");
        return Ok(());
    };
    let dir = std::env::temp_dir().join(format!("grasp_bench_dataset_{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    let manifest = crate::write_dataset(&set, &dir.join("meshes"))?;
    let reps = if opts.quick { 1 } else { 3 };
    let mut runs: Vec<Vec<crate::ThroughputRun>> = vec![Vec::new(), Vec::new()];
    for rep in 0..reps {
        for (slot, workers) in [1usize, 2].into_iter().enumerate() {
            let out = dir.join(format!("out_{workers}_{rep}"));
            runs[slot].push(crate::measure_throughput(
                grasp,
                &manifest,
                set.len(),
                workers,
                &out,
            )?);
        }
    }
    let _ = fs::remove_dir_all(&dir);
    let _ = writeln!(
        md,
        "The unseen-object set above written as OBJ files and listed in a manifest (one line \
         per object, the defaults of `grasp plan`), planned by `grasp batch` processes on this \
         2-core machine: **1 worker** = one process over the whole manifest, **2 workers** = \
         `--shard 0/2` and `--shard 1/2` at once (every grasp already runs reconstruction and \
         planning on two threads, so two workers share the cores). Runs per configuration: {reps}, \
         alternating, a fresh output folder per run; every object's files are written \
         (`grasp.json`, trajectories, surface, pictures, `scene.glb`), every result line \
         flushed to disk. Then `grasp batch merge` (`results.jsonl`, `results.parquet`).\n\n\
         | workers | objects | s per run | objects/min (median) | objects/min (range) | merge s |\n\
         |---|---|---|---|---|---|"
    );
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut rates = Vec::new();
    for r in &runs {
        let per_min: Vec<f64> = r
            .iter()
            .map(crate::ThroughputRun::objects_per_minute)
            .collect();
        let lo = per_min.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = per_min.iter().copied().fold(0.0, f64::max);
        let m = median(per_min.clone());
        rates.push(m);
        let secs: Vec<String> = r.iter().map(|x| format!("{:.1}", x.seconds)).collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {m:.0} | {lo:.0}–{hi:.0} | {:.2} |",
            r[0].workers,
            r[0].objects,
            secs.join(", "),
            median(r.iter().map(|x| x.merge_seconds).collect())
        );
    }
    let (r1, r2) = (rates[0], rates[1]);
    let nodes = 750.0;
    let objects = 1_000_000.0;
    let _ = writeln!(
        md,
        "\n2 workers give {:.2}× the objects per minute of 1. **Projection.** Objects are \
         independent (no shared state but the output folder), so the cost grows linearly with \
         their number: N objects on M machines like this one, each with 2 workers, take about \
         N / (M × {r2:.0}) minutes — e.g. 1,000,000 objects on 750 such nodes \
         (1,500 cores, Dex-Net's scale) about {:.0} minutes, plus the merge, which reads each \
         result line once. A node with more cores runs about one worker per 2 cores at the \
         per-worker rate measured here ({:.0} objects/min for one worker alone).",
        r2 / r1,
        objects / (nodes * r2),
        r1
    );
    Ok(())
}

fn timing_section(
    md: &mut String,
    hand: &Hand,
    bottle: &TriangleMesh,
    opts: &BenchOptions,
) -> Result<(), PipelineError> {
    let reps = if opts.quick { 1 } else { 21 };
    let _ = writeln!(
        md,
        "\n## Timing — parallel vs serial (bottle, 4 fingers, median of {reps})\n"
    );
    md.push_str(
        "Wall-clock ms per stage (`timing_ms`), the median of each column over the runs; the \
         two approaches alternate run by run after one unrecorded warm-up run of each. \
         Rendering the synthetic views is outside the clock (it stands in for the camera). \
         Parallel: stages on their own threads, free-running feed (stage times overlap, so \
         they do not add up to the total; vision includes building the visual-hull oracle, \
         which overlaps the preshape). Serial: the full reconstruction, then the global search \
         for Q3.\n\n\
         | approach | vision | preshape | recon | plan | trajectories | total |\n\
         |---|---|---|---|---|---|---|\n",
    );
    let approaches = [
        (
            "parallel",
            GraspApproach::Parallel {
                feed: FeedMode::FreeRunning,
            },
        ),
        (
            "serial",
            GraspApproach::Serial {
                index: TableIndex::Epsilon,
            },
        ),
    ];
    let mut runs: [Vec<StageTimings>; 2] = [Vec::new(), Vec::new()];
    // Planner moves of each recorded parallel run (the free-running path varies).
    let mut parallel_moves: Vec<usize> = Vec::new();
    let mut failures: [Option<String>; 2] = [None, None];
    for rep in 0..=reps {
        for (a, (_, approach)) in approaches.iter().enumerate() {
            if failures[a].is_some() {
                continue;
            }
            let params = VisualGraspParams {
                fingers: 4,
                approach: *approach,
                ..VisualGraspParams::default()
            };
            match visual_grasp(bottle, bottle.bounds().0.z, hand, &params) {
                Ok(g) if rep > 0 => {
                    if a == 0 {
                        parallel_moves.push(g.iterations.moves);
                    }
                    runs[a].push(g.timing_ms);
                }
                Ok(_) => {}
                Err(e) => failures[a] = Some(e.to_string()),
            }
        }
    }
    let mut totals = [None; 2];
    let mut recon_alone = None;
    for (a, (name, _)) in approaches.iter().enumerate() {
        if let Some(e) = &failures[a] {
            let _ = writeln!(md, "| {name} | failed: {} | | | | | |", e.replace('|', "/"));
            continue;
        }
        let m = median_timings(&runs[a]);
        totals[a] = m[5];
        if a == 1 {
            recon_alone = m[2];
        }
        let cells: Vec<String> = m
            .iter()
            .map(|v| v.map_or_else(|| "—".to_string(), |v| format!("{v:.1}")))
            .collect();
        let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
    }
    for (a, (name, _)) in approaches.iter().enumerate() {
        let mut totals: Vec<f64> = runs[a].iter().map(|t| t.total).collect();
        totals.sort_by(f64::total_cmp);
        if let (Some(lo), Some(hi)) = (totals.first(), totals.last()) {
            let within = totals.iter().filter(|&&t| t <= 25.0).count();
            let _ = writeln!(
                md,
                "| {name}: total over the {} runs | | | | | | {lo:.1} – {hi:.1} ({within} ≤ 25 ms) |",
                totals.len()
            );
        }
    }
    let _ = writeln!(
        md,
        "| thesis (Pentium 1.7 GHz, 2010) | | | {:.0} | | | {:.0} |",
        THESIS_RECON_S * 1e3,
        THESIS_GRASP_S * 1e3
    );
    md.push('\n');
    match totals {
        [Some(p), Some(s)] => {
            let _ = writeln!(
                md,
                "Serial / parallel total: **{:.2}×** (the parallel approach is {} in this run).",
                s / p,
                if p < s { "faster" } else { "not faster" }
            );
        }
        _ => md.push_str("Serial / parallel total: — (a run failed).\n"),
    }
    let groups = runs_by_moves(&parallel_moves, &runs[0]);
    if groups.len() > 1 {
        let parts: Vec<String> = groups
            .iter()
            .map(|g| {
                format!(
                    "{} moves in {} run{} (median total {:.1} ms)",
                    g.moves,
                    g.runs,
                    if g.runs == 1 { "" } else { "s" },
                    g.median_total
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "\nThe free-running planner's path depends on which snapshot is newest when its start \
             ends, so the parallel runs fall into groups by the planner's moves: {}.",
            parts.join("; ")
        );
    }
    if let Some(p) = paired_speedup(&runs[0], &runs[1]) {
        let _ = writeln!(
            md,
            "\nRun by run (the approaches alternate, so each pair shares the machine's minute): \
             the parallel approach is faster in {} of {} pairs, the median pair's serial / \
             parallel ratio is **{:.2}×**; the fastest runs: {:.1} ms parallel vs {:.1} ms \
             serial ({:.2}×).",
            p.parallel_faster,
            p.pairs,
            p.median_ratio,
            p.fastest[0],
            p.fastest[1],
            p.fastest[1] / p.fastest[0]
        );
    }
    let _ = writeln!(
        md,
        "\nTargets (docs/conventions.md, Performance targets): whole parallel grasp ≤ 25 ms — {}; reconstruction ≤ 10 ms \
         (alone, as in the serial approach; in the parallel approach it shares the two cores \
         with the planner) — {}. Thesis beside ours: whole grasp {:.0} ms vs {}, \
         reconstruction {:.0} ms vs {}.",
        totals[0].map_or("—".into(), |t| format!(
            "{t:.1} ms, {}",
            if t <= 25.0 { "met" } else { "missed" }
        )),
        recon_alone.map_or("—".into(), |t| format!(
            "{t:.1} ms, {}",
            if t <= 10.0 { "met" } else { "missed" }
        )),
        THESIS_GRASP_S * 1e3,
        totals[0].map_or("—".into(), |t| format!("{t:.1} ms")),
        THESIS_RECON_S * 1e3,
        recon_alone.map_or("—".into(), |t| format!("{t:.1} ms")),
    );
    Ok(())
}

/// Chapter 4: the planar bimanual case study with its figures (into `fig_dir`); outside
/// quick mode also the hand scenarios.
fn chapter_4_section(
    md: &mut String,
    fig_dir: &Path,
    opts: &BenchOptions,
) -> Result<(), PipelineError> {
    md.push_str("\n## Chapter 4 — the planar bimanual case study (Sec. 4.5)\n\n");
    let t_clik = Instant::now();
    let run = run_planar_bimanual(&PlanarBimanualParams::default())?;
    let clik_ms = t_clik.elapsed().as_secs_f64() * 1e3;
    let figures = write_planar_bimanual_plots(&run, fig_dir)?;
    let s = &run.summary;
    let _ = writeln!(
        md,
        "Two 7-joint planar grippers holding a bar along the 44 s path, K = 100 I, dt = 1 ms, \
         with and without the secondary tasks (a) q₃ ≤ π/2, (b) d₁₃ ≥ 0.3 m, (c) sliding \
         contacts to the midpoint of contacts 2 and 4 (eq. (4.13)). Both runs took {clik_ms:.0} \
         ms together ({:.0} ms per 44 s run; target ≤ 1 s). Largest pose-error difference \
         between the runs: {:.2e}. After every Euler step a Newton re-closure puts the state \
         back on the closed-chain constraints and enforces the primary task's discrete error \
         law; the last column gives its largest correction ‖Δx‖∞ (m and rad) against the \
         largest CLIK step ‖dt ẋ‖∞. The motion is the CLIK law's (the correction is a small \
         fraction of a step), but the correction is of the order of the pose error itself, so \
         the agreement of Fig. 4.5's two curves to round-off is the re-closure's (the law \
         alone is measured below the table).\n\n\
         | run | max pose error | max q₃ (rad) | min d₁₃ (m) | tips crossed | mean contact \
         offset (m) | max closure residual | max re-closure correction / max step |\n\
         |---|---|---|---|---|---|---|---|",
        clik_ms / 2.0,
        s.max_pose_error_difference
    );
    summary_row(md, "with tasks", &s.with_tasks);
    summary_row(md, "without tasks", &s.without_tasks);
    // Fig. 4.5 from the CLIK law alone: the same pair of runs without the re-closure.
    let law = run_planar_bimanual(&PlanarBimanualParams {
        reclosure: Reclosure::Off,
        ..PlanarBimanualParams::default()
    })?;
    let l = &law.summary;
    let leak = l.max_pose_error_difference / l.without_tasks.max_pose_error;
    let _ = writeln!(
        md,
        "\n**Without the re-closure** (`Reclosure::Off`: Euler steps of eq. (4.10) only, the \
         CLIK law alone): the largest pose error is {:.3e} with the tasks and {:.3e} without; \
         their largest difference {:.2e}, {leak:.1}× the error without the tasks; the closed \
         chain drifts to a closure residual of {:.2e} / {:.2e}. {}",
        l.with_tasks.max_pose_error,
        l.without_tasks.max_pose_error,
        l.max_pose_error_difference,
        l.with_tasks.max_closure_residual,
        l.without_tasks.max_closure_residual,
        if leak > 0.1 {
            "The continuous law keeps the tasks out of the primary task (they act in its null \
             space), but each Euler step's second-order error moves the chain off its closure, \
             and the tasks' larger motion makes that error reach the pose error: Fig. 4.5's \
             equality is the law's only in continuous time; in the discrete run it is the \
             re-closure's."
        } else {
            "The law alone reproduces Fig. 4.5's equality to that fraction; the re-closure \
             takes it to round-off."
        },
    );
    // Fig. 4.7 right: where the sliding contacts end against the midpoint.
    let (o1, o3, d13) = run
        .with_tasks
        .rows
        .last()
        .map_or((f64::NAN, f64::NAN, f64::NAN), |r| {
            (
                r.contact_offsets[0],
                r.contact_offsets[1],
                r.tip_1_3_distance,
            )
        });
    let [xi2, xi4] = run.hard_contacts;
    let _ = writeln!(
        md,
        "\nπ/2 = {:.4} rad. Eq. (4.13) is used in its corrected form (Antonelli's): task (b) is \
         projected onto the kernel of the Jacobians above it, `N([J̃; J_a])`; the printed `N_iab`, \
         the kernel of `[J̃; J_a; J_b]`, would cancel task (b) itself (`J_b N_iab = 0`). \
         Fig. 4.7 right (`contact_positions.png`, all four contacts): contacts 2 and 4 are hard \
         fingers fixed at ξ₂ = {xi2:.2} m and ξ₄ = {xi4:.2} m, midpoint {:.2} m; with the tasks, \
         sliding contact 3 ends {o3:+.3} m from the midpoint and contact 1 {o1:+.3} m, the tips \
         {d13:.3} m apart. Task (b), tips 1 and 3 at least 0.3 m apart (active below 0.4 m), \
         ranks above (c), so the two sliding contacts cannot both reach the midpoint: one sits \
         on it and the other stays a tip distance away, where the thesis' figure shows both \
         near it. Figures (both runs on each):\n",
        std::f64::consts::FRAC_PI_2,
        0.5 * (xi2 + xi4)
    );
    for f in &figures {
        if let Some(name) = f.file_name().and_then(|n| n.to_str()) {
            let _ = writeln!(md, "![{name}](bench/{name})");
        }
    }
    if !opts.quick {
        md.push_str(
            "\n**Scenario 2** (beyond the thesis): the DEXMART-like hand translating and rotating \
             a sphere (3 fingers) and an ellipsoid (4 fingers), joint-limit and manipulability \
             tasks (`grasp manipulate --scenario hand-sphere|hand-ellipsoid`).\n\n\
             | scenario | run | max pose error | final pose error | limits held | min limit margin \
             (rad) | ms per run |\n|---|---|---|---|---|---|---|\n",
        );
        for (name, params) in [
            ("hand-sphere", HandScenarioParams::sphere(3)),
            ("hand-ellipsoid", HandScenarioParams::ellipsoid(4)),
        ] {
            let t = Instant::now();
            match run_hand_scenario(&params) {
                Ok(run) => {
                    let ms = 0.5 * t.elapsed().as_secs_f64() * 1e3;
                    for (label, r) in [
                        ("with tasks", &run.summary.with_tasks),
                        ("without tasks", &run.summary.without_tasks),
                    ] {
                        let _ = writeln!(
                            md,
                            "| {name} | {label} | {:.3e} | {:.3e} | {} | {:.4} | {ms:.0} |",
                            r.max_pose_error,
                            r.final_pose_error,
                            if r.joint_limits_held { "yes" } else { "no" },
                            r.min_limit_margin
                        );
                    }
                }
                Err(e) => {
                    let _ = writeln!(md, "| {name} | failed: {e} | | | | | |");
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_objects_are_closed_about_6_cm_and_rest_on_the_table() {
        let prism = rounded_prism_mesh().unwrap();
        for (mesh, long) in [(egg_mesh(), 0.06), (prism, 0.06)] {
            let (lo, hi) = mesh.bounds();
            assert!(lo.z.abs() < 1e-12, "rests on z = 0: {}", lo.z);
            let ext = hi - lo;
            assert!((ext.max() - long).abs() < 0.006, "extent {ext:?}");
            // Closed and outward: the winding number is 1 inside, 0 outside.
            let inside = Point3::new(0.0, 0.0, 0.5 * hi.z);
            assert!((mesh.winding_number(&inside) - 1.0).abs() < 1e-9);
            assert!(
                mesh.winding_number(&Point3::new(0.0, 0.0, 2.0 * hi.z))
                    .abs()
                    < 1e-9
            );
        }
    }

    #[test]
    fn the_egg_is_blunter_at_plus_x() {
        let egg = egg_mesh();
        let width_near = |x0: f64| {
            egg.vertices
                .iter()
                .filter(|v| (v.x - x0).abs() < 0.004)
                .map(|v| v.y.abs())
                .fold(0.0, f64::max)
        };
        assert!(width_near(0.02) > 1.2 * width_near(-0.02));
    }

    /// The App. A.3 egg grasp (the Mirtich–Canny rule, lock-step, no fallback) holds the
    /// ground plane: every contact and every link of the hand above the table it lies on
    /// (measured: contacts 16.5 mm and more above it, the lowest link 2.3 mm), and the
    /// acceptance test passes.
    #[test]
    fn the_egg_grasp_stays_above_the_table() {
        let hand = Hand::from_urdf_str(hand_model::DEXMART_LIKE_URDF, &Default::default()).unwrap();
        let egg = egg_mesh();
        let params = VisualGraspParams {
            fingers: 3,
            rule: PlannerRule::MirtichCanny(MirtichCannyParams {
                phi_cei_deg: 15.0,
                phi_eegi_deg: 10.0,
            }),
            approach: lock_step(),
            fallback: FailureFallback::None,
            ..VisualGraspParams::default()
        };
        let g = visual_grasp(&egg, egg.bounds().0.z, &hand, &params).unwrap();
        let checks = &g.acceptance.checks;
        assert!(g.acceptance.is_ok(), "{:?}", g.acceptance);
        assert!(checks.min_contact_height_m > 0.005, "{checks:?}");
        assert!(checks.min_link_height_m > 0.0, "{checks:?}");
    }

    #[test]
    fn the_prism_cross_section_has_the_stated_sides() {
        let prism = rounded_prism_mesh().unwrap();
        // The flat face opposite the top corner lies at y = −inradius (side 6 cm).
        let inradius = 0.06 / (2.0 * 3f64.sqrt());
        let lo_y = prism.vertices.iter().map(|v| v.y).fold(f64::MAX, f64::min);
        assert!((lo_y + inradius).abs() < 1e-12, "{lo_y} vs {}", -inradius);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(vec![]), None);
        let t = StageTimings {
            vision: Some(1.0),
            total: 5.0,
            ..StageTimings::default()
        };
        let m = median_timings(&[t.clone(), t]);
        assert_eq!(m[0], Some(1.0));
        assert_eq!(m[2], None);
        assert_eq!(m[5], Some(5.0));
    }

    #[test]
    fn ratios_need_a_positive_global_value() {
        assert_eq!(ratio(0.5, Some(1.0)), "0.50");
        assert_eq!(ratio(0.5, Some(0.0)), "—");
        assert_eq!(ratio(0.5, None), "—");
    }

    fn numbers(global: [Option<f64>; 3], by_rings: &[[Result<f64, String>; 3]]) -> TableNumbers {
        TableNumbers {
            force_field: [0.1; 3],
            global,
            balanced: None,
            index_driven: by_rings[1].clone(),
            sensitivity: by_rings.to_vec(),
        }
    }

    #[test]
    fn the_sensitivity_table_counts_ratios_on_their_objects_target() {
        let ok = |a: f64, b: f64, c: f64| [Ok(a), Ok(b), Ok(c)];
        // The bottle (target 0.9): 0.85 misses, 0.9 meets; a failed run and a missing
        // global optimum count as misses.
        let bottle = numbers(
            [Some(1.0), Some(2.0), None],
            &[
                ok(0.85, 1.8, 0.5),
                ok(0.9, 2.0, 0.5),
                [Ok(1.0), Err("no grasp".into()), Ok(0.5)],
                ok(0.95, 1.9, 0.5),
            ],
        );
        // The teddy (target 0.8): the same ratios as the bottle's first column, all on target.
        let teddy = numbers(
            [Some(1.0), Some(1.0), Some(1.0)],
            &[
                ok(0.85, 0.9, 0.8),
                ok(0.79, 0.9, 0.8),
                ok(0.8, 0.8, 0.8),
                ok(1.0, 1.0, 1.0),
            ],
        );
        let rows = vec![
            TableRow {
                object: "bottle".into(),
                ratio_target: BOTTLE_RATIO_TARGET,
                result: Ok(bottle),
            },
            TableRow {
                object: "teddy".into(),
                ratio_target: TEDDY_RATIO_TARGET,
                result: Ok(teddy),
            },
            TableRow {
                object: "failed".into(),
                ratio_target: TEDDY_RATIO_TARGET,
                result: Err("unreachable".into()),
            },
        ];
        let mut md = String::new();
        write_sensitivity(&mut md, &[(0.0, rows)]);
        assert!(md.contains("| bottle | 0 | 0.85 / 0.90 / — | 0.90 / 1.00 / — | 1.00 / — / — | 0.95 / 0.95 / — |"), "{md}");
        assert!(
            md.contains("| teddy | 0 | 0.85 / 0.90 / 0.80 | 0.79 / 0.90 / 0.80 |"),
            "{md}"
        );
        assert!(!md.contains("| failed |"), "{md}");
        assert!(md.contains("| 4 of 6 | 4 of 6 | 4 of 6 | 5 of 6 |"), "{md}");
    }

    #[test]
    fn the_sensitivity_table_is_left_out_without_sensitivity_runs() {
        let mut quick = numbers([Some(1.0); 3], &[ok3(), ok3(), ok3(), ok3()]);
        quick.sensitivity.clear();
        let rows = vec![TableRow {
            object: "bottle".into(),
            ratio_target: BOTTLE_RATIO_TARGET,
            result: Ok(quick),
        }];
        let mut md = String::new();
        write_sensitivity(&mut md, &[(1.0, rows)]);
        assert!(md.is_empty());
    }

    fn timings(total: f64) -> StageTimings {
        StageTimings {
            total,
            ..StageTimings::default()
        }
    }

    #[test]
    fn paired_speedup_compares_run_by_run() {
        let parallel: Vec<StageTimings> = [10.0, 30.0, 12.0].map(timings).to_vec();
        let serial: Vec<StageTimings> = [20.0, 27.0, 18.0, 5.0].map(timings).to_vec();
        let p = paired_speedup(&parallel, &serial).unwrap();
        assert_eq!(p.pairs, 3, "the unpaired fourth serial run is left out");
        assert_eq!(p.parallel_faster, 2);
        // Ratios 2.0, 0.9, 1.5: the median is 1.5.
        assert!((p.median_ratio - 1.5).abs() < 1e-12);
        assert_eq!(p.fastest, [10.0, 18.0]);
        assert_eq!(paired_speedup(&[], &serial), None);
    }

    #[test]
    fn runs_group_by_planner_moves_fewest_first() {
        let timings: Vec<StageTimings> = [15.0, 24.0, 16.0, 26.0, 14.0].map(timings).to_vec();
        let groups = runs_by_moves(&[5, 45, 5, 45, 5], &timings);
        assert_eq!(
            groups,
            vec![
                MovesGroup {
                    moves: 5,
                    runs: 3,
                    median_total: 15.0
                },
                MovesGroup {
                    moves: 45,
                    runs: 2,
                    median_total: 25.0
                },
            ]
        );
        assert!(runs_by_moves(&[], &[]).is_empty());
    }

    fn ok3() -> [Result<f64, String>; 3] {
        [Ok(1.0), Ok(1.0), Ok(1.0)]
    }
}
