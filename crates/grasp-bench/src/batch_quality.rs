//! Batch grasp quality at dataset scale (`docs/bench.md`, "Batch quality"): the throughput
//! of [`grasp_quality::evaluate_batch_measures`] — JSON Lines in, one line out per grasp,
//! every core — on random 4-contact hard-finger grasps, for the dataset selection (Q1, Q2,
//! Q3, force closure) and for the full report (which adds the GWS volume's whole hull).

use std::time::Instant;

use grasp_pipeline::PipelineError;
use grasp_pipeline::grasp_quality::{QualityError, QualityMeasures, evaluate_batch_measures};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Radius (m) of the sphere the random grasps' contacts lie on.
pub const BATCH_SPHERE_RADIUS: f64 = 0.05;

/// `count` random grasps as JSON Lines, deterministic in `seed`: four hard-finger contacts
/// uniformly on a sphere of [`BATCH_SPHERE_RADIUS`] about the origin (the centre of mass),
/// outward normals, μ = 0.5, 8-edge cones — the grasps of
/// `bench/quality_batch_vs_scipy.py`'s kind (with seed 1, 14,992 of 20,000 are force closure).
pub fn random_grasp_lines(count: usize, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = String::with_capacity(count * 420);
    for _ in 0..count {
        let contacts: Vec<String> = (0..4)
            .map(|_| {
                let z: f64 = rng.random_range(-1.0..1.0);
                let t: f64 = rng.random_range(0.0..std::f64::consts::TAU);
                let r = (1.0 - z * z).sqrt();
                let n = [r * t.cos(), r * t.sin(), z];
                let p = n.map(|x| x * BATCH_SPHERE_RADIUS);
                format!(
                    r#"{{"position":[{},{},{}],"normal":[{},{},{}]}}"#,
                    p[0], p[1], p[2], n[0], n[1], n[2]
                )
            })
            .collect();
        out += &format!(
            r#"{{"contacts":[{}],"contact_model":"hard_finger","friction":0.5,"cone_edges":8}}"#,
            contacts.join(",")
        );
        out.push('\n');
    }
    out
}

/// One measured batch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatchQualityRow {
    /// The measures computed.
    pub measures: QualityMeasures,
    /// Grasps evaluated.
    pub grasps: usize,
    /// Of them force closure (when the selection decides it).
    pub force_closure: Option<usize>,
    /// Wall-clock seconds of the whole batch (parsing, evaluation, writing).
    pub seconds: f64,
}

impl BatchQualityRow {
    /// Grasps per second.
    pub fn grasps_per_second(&self) -> f64 {
        self.grasps as f64 / self.seconds
    }
}

/// Evaluates `lines` (JSON Lines of requests) once per selection of `selections`, in
/// memory, on every core; the wall-clock time of each. Errors: a request that fails (the
/// benchmark's grasps are all valid) or an I/O error of the in-memory output.
pub fn batch_quality_benchmark(
    lines: &str,
    selections: &[QualityMeasures],
) -> Result<Vec<BatchQualityRow>, PipelineError> {
    let mut rows = Vec::with_capacity(selections.len());
    for &measures in selections {
        let mut out = Vec::with_capacity(lines.len() / 2);
        let t = Instant::now();
        let summary = evaluate_batch_measures(lines.as_bytes(), &mut out, measures)?;
        let seconds = t.elapsed().as_secs_f64();
        if summary.errors > 0 {
            return Err(QualityError::InvalidInput {
                field: "batch".into(),
                reason: format!("{} of the benchmark's requests failed", summary.errors),
            }
            .into());
        }
        let text = String::from_utf8_lossy(&out);
        let force_closure = measures
            .contains(grasp_pipeline::grasp_quality::QualityMeasure::ForceClosure)
            .then(|| text.matches("\"force_closure\":true").count());
        rows.push(BatchQualityRow {
            measures,
            grasps: summary.requests,
            force_closure,
            seconds,
        });
    }
    Ok(rows)
}
