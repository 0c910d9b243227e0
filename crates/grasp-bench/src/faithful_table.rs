//! Table 3.1 as the thesis ran it (Sec. 3.6): the thesis' local planner against "the
//! investigation of all the possible combinations of points" from the same palm, for each
//! index separately, under several index conventions — the thesis states none, so each is
//! a hypothesis tested against the thesis' pattern of ratios.
//!
//! **Local.** The parallel approach (lock-step feed) with the thesis' planner: the force
//! field of eq. (3.2) on grid points, no sub-grid step, no palm following
//! ([`PalmFollowing::Off`]); the palm is placed for the targets at each snapshot (the
//! thesis' arm is ideal and unplanned; our placement stands in for it).
//!
//! **Global.** [`fixed_palm_search`] on the final surface from the local grasp's final palm
//! pose: every tuple of reticulum points the fingers reach, distinct points, for
//! k_cm = 1 the centre of grip within [`FAITHFUL_GRIP_TOLERANCE`] of the centre of mass.
//! When the local grasp is in that set (checked: its targets are candidates and its grip
//! is within the tolerance) every local/global ratio is ≤ 1.

use grasp_core::{GraspQualityIndex, Point3, Unit, Vector3};
use grasp_pipeline::{
    FailureFallback, FeedMode, GraspApproach, PipelineError, PlannerRule, VisualGrasp,
    VisualGraspParams, visual_grasp,
};
use grasp_planner::{
    ConventionIndex, FixedPalmSearchParams, PalmFollowing, TableConvention, TableIndex,
    fixed_palm_search, table_quality_under,
};
use hand_model::Hand;
use triangle_mesh::TriangleMesh;

/// The k_cm = 1 centre-of-grip tolerance of the faithful search (m).
pub const FAITHFUL_GRIP_TOLERANCE: f64 = 0.01;

/// The conventions the faithful table is computed under, for an object of radius `rho`
/// (m): the largest centroid-to-point distance of its final surface.
pub fn faithful_conventions(rho: f64) -> [TableConvention; 4] {
    [
        TableConvention::PlanarGraspRadius,
        TableConvention::PlanarObjectRadius { radius: rho },
        TableConvention::PlanarUnscaled,
        TableConvention::SpatialObjectRadius { radius: rho },
    ]
}

/// One convention's numbers for one object and k_cm.
#[derive(Debug, Clone)]
pub struct FaithfulCell {
    /// The convention.
    pub convention: TableConvention,
    /// Q1, Q2, Q3 of the local grasp.
    pub local: [f64; 3],
    /// The exhaustive optimum per index (`None`: no tuple passes the finger check).
    pub global: [Option<f64>; 3],
    /// Mean distance (mm) between the local and the optimal contacts, finger by finger.
    pub contacts_apart_mm: [Option<f64>; 3],
}

impl FaithfulCell {
    /// local / global per index.
    pub fn ratios(&self) -> [Option<f64>; 3] {
        std::array::from_fn(|k| {
            self.global[k]
                .filter(|g| *g > 0.0)
                .map(|g| self.local[k] / g)
        })
    }
}

/// One object and k_cm of the faithful table.
#[derive(Debug, Clone)]
pub struct FaithfulRow {
    /// Tuples in the exhaustive set.
    pub tuples: usize,
    /// Per finger, the reticulum points it reaches from the palm.
    pub candidate_sizes: Vec<usize>,
    /// Distance of the local grasp's centre of grip from the centre of mass (mm).
    pub local_grip_mm: f64,
    /// `Ok` when the local grasp is one of the set's tuples, else why not.
    pub local_in_set: Result<(), String>,
    /// One per convention of [`faithful_conventions`].
    pub cells: Vec<FaithfulCell>,
    /// Wall time of the searches (ms, every convention).
    pub search_ms: f64,
}

/// The thesis' local planner's grasp (module doc).
pub fn thesis_local_grasp(
    mesh: &TriangleMesh,
    hand: &Hand,
    fingers: usize,
    k_cm: f64,
) -> Result<VisualGrasp, PipelineError> {
    let mut params = VisualGraspParams {
        fingers,
        approach: GraspApproach::Parallel {
            feed: FeedMode::LockStep { capacity: 4 },
        },
        rule: PlannerRule::ForceField,
        refinement: None,
        fallback: FailureFallback::None,
        ..VisualGraspParams::default()
    };
    params.planner.force_field.k_cm = k_cm;
    params.planner.sub_grid = None;
    params.planner.palm_following = PalmFollowing::Off;
    visual_grasp(mesh, mesh.bounds().0.z, hand, &params)
}

/// The faithful row of `mesh` with `fingers` fingers and gain `k_cm` (k_cm > 0 asks the
/// grip tolerance).
pub fn faithful_row(
    mesh: &TriangleMesh,
    hand: &Hand,
    fingers: usize,
    k_cm: f64,
) -> Result<FaithfulRow, PipelineError> {
    let local = thesis_local_grasp(mesh, hand, fingers, k_cm)?;
    let grid = &local.surface;
    let com = grid
        .centroid()
        .ok_or_else(|| grasp_planner::PlannerError::Surface {
            reason: "the reconstructed surface is empty".into(),
        })?;
    let rho = grid
        .points
        .iter()
        .map(|p| (p - com).norm())
        .fold(0.0, f64::max);
    let n = local.contacts.len();
    let grip = local
        .contacts
        .iter()
        .fold(Vector3::zeros(), |a, (p, _)| a + p.coords)
        / n.max(1) as f64;
    let local_grip_mm = (grip - com.coords).norm() * 1e3;
    let search_params = FixedPalmSearchParams {
        grip_tolerance: (k_cm > 0.0).then_some(FAITHFUL_GRIP_TOLERANCE),
        reach: VisualGraspParams::default().planner.reach,
        ..FixedPalmSearchParams::default()
    };
    let t = std::time::Instant::now();
    let mut cells = Vec::new();
    let mut tuples = 0;
    let mut candidate_sizes = Vec::new();
    let mut local_in_set = Ok(());
    for convention in faithful_conventions(rho) {
        let q = table_quality_under(&local.contacts, com, convention)?;
        let indices: Vec<ConventionIndex> = TableIndex::ALL
            .iter()
            .map(|&index| ConventionIndex { index, convention })
            .collect();
        let dyn_indices: Vec<&dyn GraspQualityIndex> = indices
            .iter()
            .map(|i| i as &dyn GraspQualityIndex)
            .collect();
        let search = fixed_palm_search(
            hand,
            &local.fingers,
            local.palm_pose,
            &local.q,
            grid,
            &dyn_indices,
            &search_params,
        )?;
        tuples = search.tuples;
        candidate_sizes = search.candidate_points.iter().map(Vec::len).collect();
        local_in_set = in_set(
            &local.contacts,
            grid,
            &search.candidate_points,
            local_grip_mm,
            search_params.grip_tolerance,
        );
        let apart = |contacts: &[(Point3, Unit<Vector3>)]| {
            contacts
                .iter()
                .zip(&local.contacts)
                .map(|(a, b)| (a.0 - b.0).norm())
                .sum::<f64>()
                / n.max(1) as f64
                * 1e3
        };
        cells.push(FaithfulCell {
            convention,
            local: [q.q1_min_singular_value, q.q2_ellipsoid_volume, q.q3_epsilon],
            global: std::array::from_fn(|k| search.best[k].as_ref().map(|b| b.value)),
            contacts_apart_mm: std::array::from_fn(|k| {
                search.best[k].as_ref().map(|b| apart(&b.contacts))
            }),
        });
    }
    Ok(FaithfulRow {
        tuples,
        candidate_sizes,
        local_grip_mm,
        local_in_set,
        cells,
        search_ms: t.elapsed().as_secs_f64() * 1e3,
    })
}

/// Whether the local contacts are a tuple of the set (module doc).
fn in_set(
    contacts: &[(Point3, Unit<Vector3>)],
    grid: &grasp_core::SurfaceGrid,
    candidates: &[Vec<usize>],
    grip_mm: f64,
    tolerance: Option<f64>,
) -> Result<(), String> {
    let mut targets = Vec::with_capacity(contacts.len());
    for (k, (p, _)) in contacts.iter().enumerate() {
        let Some(i) = grid.points.iter().position(|g| g == p) else {
            return Err(format!("contact {k} is not a reticulum point"));
        };
        if !candidates.get(k).is_some_and(|c| c.contains(&i)) {
            return Err(format!("finger {k}'s contact is not one of its candidates"));
        }
        if targets.contains(&i) {
            return Err(format!("two fingers on point {i}"));
        }
        targets.push(i);
    }
    if let Some(tol) = tolerance
        && grip_mm > tol * 1e3
    {
        return Err(format!(
            "its centre of grip is {grip_mm:.1} mm from the centre of mass (> {:.0} mm)",
            tol * 1e3
        ));
    }
    Ok(())
}

/// The thesis' Table 3.1 ratios local/global, `[k_cm = 1, k_cm = 0][bottle, teddy][Q1, Q2,
/// Q3]`, from its printed values.
pub fn thesis_ratios(table: &[[[f64; 6]; 2]; 2]) -> [[[f64; 3]; 2]; 2] {
    table.map(|k| k.map(|o| [o[0] / o[1], o[2] / o[3], o[4] / o[5]]))
}

/// One object's faithful row for one k_cm, or why it is missing.
pub struct FaithfulEntry {
    /// The object's name in the table.
    pub object: String,
    /// 0: the bottle, 1: the teddy analogue (the thesis' row).
    pub thesis_row: usize,
    /// 0: k_cm = 1, 1: k_cm = 0.
    pub k_index: usize,
    /// The row.
    pub result: Result<FaithfulRow, String>,
}

/// Writes the faithful section (module doc) for `entries` against the thesis' `table`.
pub fn write_faithful_section(
    md: &mut String,
    entries: &[FaithfulEntry],
    table: &[[[f64; 6]; 2]; 2],
) {
    use std::fmt::Write as _;
    let thesis = thesis_ratios(table);
    let fmt = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{v:.3}"));
    md.push_str(
        "\n### As the thesis ran it — one palm, every combination of points\n\n\
         **Local**: the thesis' planner — the force field of eq. (3.2) on grid points, no \
         sub-grid step, no palm following (`PalmFollowing::Off`), lock-step feed; the palm \
         placed for the targets at each snapshot (the thesis' arm is ideal and unplanned, our \
         placement stands in for it). **Global**, per index separately: every tuple of \
         reticulum points the fingers reach from the local grasp's final palm pose \
         (`grasp_planner::fixed_palm_search`: both ends of each finger's final approach, no \
         link on the palm, distinct points, then the fingers together without contact), for \
         k_cm = 1 the centre of grip within 1 cm of the centre of mass. Nothing is \
         subsampled, so the local grasp is one of the tuples and every local/global ratio must \
         be ≤ 1. The thesis states no convention for its indices; each convention below is a \
         hypothesis (ρ: the largest centre-of-mass-to-point distance of the object's final \
         surface; 3-D: Q1 and Q2 of the 6 × 3n hard-finger grasp matrix, Q3 the 6-D epsilon, \
         μ = 0.5). *Apart*: mean distance between the local and the optimal contacts, finger \
         by finger (the thesis: \"very close\").\n",
    );
    let mut checked = 0usize;
    let mut violations: Vec<String> = Vec::new();
    let mut outside: Vec<String> = Vec::new();
    // Per convention label: per index, the |ours − thesis| of every cell.
    let mut deviations: Vec<(&'static str, [Vec<f64>; 3])> = Vec::new();
    for k_index in 0..2 {
        let rows: Vec<&FaithfulEntry> = entries.iter().filter(|e| e.k_index == k_index).collect();
        if rows.is_empty() {
            continue;
        }
        let k_cm = if k_index == 0 { 1 } else { 0 };
        let _ = writeln!(
            md,
            "\n**k_cm = {k_cm}**, exhaustive search from the local palm\n"
        );
        md.push_str(
            "| object | convention | Q1 local | Q1 global | Q2 local | Q2 global | Q3 local | \
             Q3 global | Q1 l/g | Q2 l/g | Q3 l/g | apart (mm) Q1 / Q2 / Q3 |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for e in rows {
            let t = thesis[k_index][e.thesis_row];
            let printed = table[k_index][e.thesis_row];
            match &e.result {
                Ok(r) => {
                    let label = format!(
                        "{} — {} tuples, per finger {}, grip {:.1} mm",
                        e.object,
                        r.tuples,
                        r.candidate_sizes
                            .iter()
                            .map(usize::to_string)
                            .collect::<Vec<_>>()
                            .join(" / "),
                        r.local_grip_mm
                    );
                    if let Err(why) = &r.local_in_set {
                        outside.push(format!("{}, k_cm = {k_cm}: {why}", e.object));
                    }
                    for (c, cell) in r.cells.iter().enumerate() {
                        let ratios = cell.ratios();
                        let _ = write!(
                            md,
                            "| {} | {} ",
                            if c == 0 { label.as_str() } else { "" },
                            cell.convention.label()
                        );
                        for i in 0..3 {
                            let _ = write!(md, "| {:.3} | {} ", cell.local[i], fmt(cell.global[i]));
                        }
                        for (i, ratio) in ratios.iter().enumerate() {
                            let over =
                                r.local_in_set.is_ok() && ratio.is_some_and(|x| x > 1.0 + 1e-9);
                            if r.local_in_set.is_ok() && ratio.is_some() {
                                checked += 1;
                            }
                            if over {
                                violations.push(format!(
                                    "{}, k_cm = {k_cm}, {}, Q{}",
                                    e.object,
                                    cell.convention.label(),
                                    i + 1
                                ));
                            }
                            let _ = write!(
                                md,
                                "| {}{} ",
                                ratio.map_or_else(|| "—".into(), |x| format!("{x:.2}")),
                                if over { " ✗" } else { "" }
                            );
                        }
                        let apart: Vec<String> = cell
                            .contacts_apart_mm
                            .iter()
                            .map(|d| d.map_or_else(|| "—".into(), |d| format!("{d:.0}")))
                            .collect();
                        let _ = writeln!(md, "| {} |", apart.join(" / "));
                        let slot = match deviations
                            .iter()
                            .position(|(l, _)| *l == cell.convention.label())
                        {
                            Some(s) => s,
                            None => {
                                deviations.push((cell.convention.label(), Default::default()));
                                deviations.len() - 1
                            }
                        };
                        for (i, ratio) in ratios.iter().enumerate() {
                            if let Some(x) = ratio {
                                deviations[slot].1[i].push((x - t[i]).abs());
                            }
                        }
                    }
                }
                Err(why) => {
                    let _ = writeln!(
                        md,
                        "| {} | failed: {} | | | | | | | | | | |",
                        e.object,
                        why.replace('|', "/")
                    );
                }
            }
            let _ = writeln!(
                md,
                "| | *thesis* | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | \
                 {:.2} | \"very close\" |",
                printed[0],
                printed[1],
                printed[2],
                printed[3],
                printed[4],
                printed[5],
                t[0],
                t[1],
                t[2]
            );
        }
    }
    md.push_str(
        "\n**Which convention reproduces the thesis' pattern**: the mean |ours − thesis| of the \
         local/global ratios over the cells above (0 would reproduce every ratio).\n\n\
         | convention | Q1 | Q2 | Q3 | all |\n|---|---|---|---|---|\n",
    );
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let mut best: [Option<(f64, &str)>; 3] = [None; 3];
    for (label, devs) in &deviations {
        let all: Vec<f64> = devs.iter().flatten().copied().collect();
        let _ = write!(md, "| {label} ");
        for (i, d) in devs.iter().enumerate() {
            let m = mean(d);
            if let Some(m) = m
                && best[i].is_none_or(|(b, _)| m < b)
            {
                best[i] = Some((m, label));
            }
            let _ = write!(
                md,
                "| {} ",
                m.map_or_else(|| "—".into(), |m| format!("{m:.2}"))
            );
        }
        let _ = writeln!(
            md,
            "| {} |",
            mean(&all).map_or_else(|| "—".into(), |m| format!("{m:.2}"))
        );
    }
    let closest: Vec<String> = best
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.map(|(m, l)| format!("Q{} — {l} ({m:.2})", i + 1)))
        .collect();
    let _ = writeln!(
        md,
        "\nClosest to the thesis per index: {}.",
        closest.join("; ")
    );
    let _ = writeln!(
        md,
        "\nRatios ≤ 1 where the local grasp is in the set: {} of {checked}{}.",
        checked - violations.len(),
        if violations.is_empty() {
            String::new()
        } else {
            format!(" (above 1: {})", violations.join("; "))
        }
    );
    if !outside.is_empty() {
        let _ = writeln!(
            md,
            "\nLocal grasps outside the set (no ≤ 1 check): {}.",
            outside.join("; ")
        );
    }
}
