//! Dataset throughput (`docs/bench.md`, "Datasets"): objects per minute of `grasp batch`
//! on this machine with 1 worker (one shard process) and 2 workers (two shard processes at
//! once, `--shard 0/2` and `--shard 1/2`), each run on a fresh output folder, and the
//! merge's time. The objects are the unseen-object set written as OBJ files; the `grasp`
//! binary is given (the bench runs inside it), so the measurement is of real processes,
//! as a cluster runs them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Instant;

use grasp_pipeline::PipelineError;
use grasp_reports::io_err;
use triangle_mesh::TriangleMesh;

/// One measured configuration: `workers` shard processes over the whole manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct ThroughputRun {
    /// Shard processes at once.
    pub workers: usize,
    /// Objects of the manifest.
    pub objects: usize,
    /// Wall-clock seconds until every shard finished.
    pub seconds: f64,
    /// Seconds of `grasp batch merge` afterwards.
    pub merge_seconds: f64,
}

impl ThroughputRun {
    /// Objects per minute.
    pub fn objects_per_minute(&self) -> f64 {
        self.objects as f64 / self.seconds * 60.0
    }
}

/// Writes `mesh` as a Wavefront OBJ at `path`.
fn write_obj(mesh: &TriangleMesh, path: &Path) -> Result<(), PipelineError> {
    let mut text = String::new();
    for v in &mesh.vertices {
        let _ = writeln!(text, "v {} {} {}", v.x, v.y, v.z);
    }
    for t in &mesh.triangles {
        let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(path, text).map_err(io_err(path))
}

/// Writes every object of `set` into `dir` and a manifest listing them; returns its path.
pub fn write_dataset(set: &[(String, TriangleMesh)], dir: &Path) -> Result<PathBuf, PipelineError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut manifest = String::new();
    for (k, (_, mesh)) in set.iter().enumerate() {
        let file = format!("object_{k:02}.obj");
        write_obj(mesh, &dir.join(&file))?;
        let _ = writeln!(manifest, "{{\"mesh\": \"{file}\"}}");
    }
    let path = dir.join("objects.jsonl");
    std::fs::write(&path, manifest).map_err(io_err(&path))?;
    Ok(path)
}

fn spawn(grasp: &Path, args: &[&str]) -> Result<Child, PipelineError> {
    Command::new(grasp)
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .map_err(io_err(grasp))
}

fn wait(grasp: &Path, mut child: Child) -> Result<(), PipelineError> {
    let status = child.wait().map_err(io_err(grasp))?;
    if !status.success() {
        return Err(PipelineError::Internal {
            what: format!("`grasp batch` exited with {status}"),
        });
    }
    Ok(())
}

/// Runs the manifest with `workers` shard processes of the `grasp` binary into `out` (which
/// must not hold results yet), then merges.
pub fn measure_throughput(
    grasp: &Path,
    manifest: &Path,
    objects: usize,
    workers: usize,
    out: &Path,
) -> Result<ThroughputRun, PipelineError> {
    let (m, o) = (manifest.to_string_lossy(), out.to_string_lossy());
    let start = Instant::now();
    let shards: Vec<String> = (0..workers).map(|i| format!("{i}/{workers}")).collect();
    let children = shards
        .iter()
        .map(|s| {
            spawn(
                grasp,
                &["batch", "--manifest", &m, "--out", &o, "--shard", s],
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    for c in children {
        wait(grasp, c)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let start = Instant::now();
    wait(grasp, spawn(grasp, &["batch", "merge", "--out", &o])?)?;
    Ok(ThroughputRun {
        workers,
        objects,
        seconds,
        merge_seconds: start.elapsed().as_secs_f64(),
    })
}
