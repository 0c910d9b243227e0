//! The flat table of a dataset's results ([`FlatRow`], one per object) and its Parquet file
//! ([`write_parquet`]): the manifest's options with their defaults, status and reason
//! codes, the Table 3.1 indices, the stage times — what one filters and plots without
//! reading the JSON. The full results stay in the JSON Lines.
//!
//! Columns (all nullable where marked ?): `index` u64, `key` utf8, `mesh` utf8,
//! `fit_size`? f64, `hand`? utf8, `fingers` u32, `kcm` f64, `approach` utf8, `feed` utf8,
//! `points` u32, `status` utf8 (`ok`, `failed`, `error`), `reason_codes` utf8 (`;`-joined,
//! empty when `ok`), `message`? utf8 (the first reason's), `fingers_used`? utf8
//! (`,`-joined names), `q1`? `q2`? `q3`? f64 (planar Q1–Q3 of `grasp.json`), `fallback`?
//! bool (the global-search fallback gave the grasp), `recon_ms`? `plan_ms`? `total_ms`?
//! f64 (the pipeline's stage times), `elapsed_ms` f64 (the object's wall-clock time),
//! `folder` utf8.

use std::path::Path;
use std::sync::Arc;

use arrow_array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use grasp_reports::ObjectGraspRequest;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use serde_json::Value;

use crate::error::DatasetError;
use crate::object_result::ObjectResult;

/// Rows per Parquet row group (and per Arrow batch in memory).
pub const ROWS_PER_GROUP: usize = 8192;

/// One object's row of the flat table.
#[derive(Debug, Clone, PartialEq)]
pub struct FlatRow {
    /// Manifest index.
    pub index: u64,
    /// Object key.
    pub key: String,
    /// `mesh` as written in the manifest.
    pub mesh: String,
    /// `fit_size` (m).
    pub fit_size: Option<f64>,
    /// `hand` as written.
    pub hand: Option<String>,
    /// Fingers asked for.
    pub fingers: u32,
    /// k_cm.
    pub kcm: f64,
    /// `parallel` or `serial`.
    pub approach: String,
    /// `free-running` or `lock-step`.
    pub feed: String,
    /// n_s.
    pub points: u32,
    /// `ok`, `failed` or `error`.
    pub status: String,
    /// The reasons' codes, `;`-joined.
    pub reason_codes: String,
    /// The first reason's message.
    pub message: Option<String>,
    /// The fingers of the grasp, `,`-joined.
    pub fingers_used: Option<String>,
    /// Planar Q1.
    pub q1: Option<f64>,
    /// Planar Q2.
    pub q2: Option<f64>,
    /// Planar Q3.
    pub q3: Option<f64>,
    /// Whether the global-search fallback gave the grasp.
    pub fallback: Option<bool>,
    /// Reconstruction time (ms).
    pub recon_ms: Option<f64>,
    /// Planning time (ms).
    pub plan_ms: Option<f64>,
    /// The pipeline's total (ms).
    pub total_ms: Option<f64>,
    /// The object's wall-clock time (ms).
    pub elapsed_ms: f64,
    /// The grasp folder, relative to the output folder.
    pub folder: String,
}

fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(Value::as_f64)
}

impl FlatRow {
    /// The row of `r`.
    pub fn of(r: &ObjectResult) -> FlatRow {
        let mut fields = r.fields.clone();
        fields.remove("id");
        let request: Option<ObjectGraspRequest> =
            serde_json::from_value(Value::Object(fields)).ok();
        let text = |v: Value| match v {
            Value::String(s) => s,
            other => other.to_string(),
        };
        let (mesh, fit_size, hand, fingers, kcm, approach, feed, points) = match &request {
            Some(q) => (
                q.mesh.display().to_string(),
                q.fit_size,
                q.hand.as_ref().map(|h| h.display().to_string()),
                q.fingers as u32,
                q.kcm,
                text(serde_json::to_value(q.approach).unwrap_or_default()),
                text(serde_json::to_value(q.feed).unwrap_or_default()),
                q.points as u32,
            ),
            None => (
                r.fields.get("mesh").cloned().map(text).unwrap_or_default(),
                None,
                None,
                0,
                f64::NAN,
                String::new(),
                String::new(),
                0,
            ),
        };
        let grasp = r.grasp.as_ref();
        let quality = grasp.and_then(|g| g.get("quality"));
        let timing = grasp.and_then(|g| g.get("timing_ms"));
        FlatRow {
            index: r.index as u64,
            key: r.key.clone(),
            mesh,
            fit_size,
            hand,
            fingers,
            kcm,
            approach,
            feed,
            points,
            status: r.status.as_str().to_string(),
            reason_codes: r
                .reasons
                .iter()
                .map(|x| x.code.as_str())
                .collect::<Vec<_>>()
                .join(";"),
            message: r.reasons.first().map(|x| x.message.clone()),
            fingers_used: grasp.and_then(|g| g.get("fingers")).and_then(|f| {
                f.as_array().map(|a| {
                    a.iter()
                        .filter_map(Value::as_str)
                        .collect::<Vec<_>>()
                        .join(",")
                })
            }),
            q1: number(quality.and_then(|q| q.get("q1_min_singular_value"))),
            q2: number(quality.and_then(|q| q.get("q2_ellipsoid_volume"))),
            q3: number(quality.and_then(|q| q.get("q3_epsilon"))),
            fallback: grasp
                .filter(|g| g.get("quality").is_some())
                .map(|g| g.get("fallback").is_some_and(|f| !f.is_null())),
            recon_ms: number(timing.and_then(|t| t.get("recon"))),
            plan_ms: number(timing.and_then(|t| t.get("plan"))),
            total_ms: number(timing.and_then(|t| t.get("total"))),
            elapsed_ms: r.elapsed_ms,
            folder: r.folder.clone(),
        }
    }
}

/// The table's schema.
pub fn schema() -> Schema {
    let f = |name: &str, t: DataType, nullable: bool| Field::new(name, t, nullable);
    Schema::new(vec![
        f("index", DataType::UInt64, false),
        f("key", DataType::Utf8, false),
        f("mesh", DataType::Utf8, false),
        f("fit_size", DataType::Float64, true),
        f("hand", DataType::Utf8, true),
        f("fingers", DataType::UInt32, false),
        f("kcm", DataType::Float64, false),
        f("approach", DataType::Utf8, false),
        f("feed", DataType::Utf8, false),
        f("points", DataType::UInt32, false),
        f("status", DataType::Utf8, false),
        f("reason_codes", DataType::Utf8, false),
        f("message", DataType::Utf8, true),
        f("fingers_used", DataType::Utf8, true),
        f("q1", DataType::Float64, true),
        f("q2", DataType::Float64, true),
        f("q3", DataType::Float64, true),
        f("fallback", DataType::Boolean, true),
        f("recon_ms", DataType::Float64, true),
        f("plan_ms", DataType::Float64, true),
        f("total_ms", DataType::Float64, true),
        f("elapsed_ms", DataType::Float64, false),
        f("folder", DataType::Utf8, false),
    ])
}

fn batch(schema: &Arc<Schema>, rows: &[FlatRow]) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let strings = |get: &dyn Fn(&FlatRow) -> Option<&str>| -> ArrayRef {
        Arc::new(rows.iter().map(get).collect::<StringArray>())
    };
    let floats = |get: &dyn Fn(&FlatRow) -> Option<f64>| -> ArrayRef {
        Arc::new(rows.iter().map(get).collect::<Float64Array>())
    };
    let u32s = |get: &dyn Fn(&FlatRow) -> u32| -> ArrayRef {
        Arc::new(rows.iter().map(|r| Some(get(r))).collect::<UInt32Array>())
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(rows.iter().map(|r| Some(r.index)).collect::<UInt64Array>()),
        strings(&|r| Some(&r.key)),
        strings(&|r| Some(&r.mesh)),
        floats(&|r| r.fit_size),
        strings(&|r| r.hand.as_deref()),
        u32s(&|r| r.fingers),
        floats(&|r| Some(r.kcm)),
        strings(&|r| Some(&r.approach)),
        strings(&|r| Some(&r.feed)),
        u32s(&|r| r.points),
        strings(&|r| Some(&r.status)),
        strings(&|r| Some(&r.reason_codes)),
        strings(&|r| r.message.as_deref()),
        strings(&|r| r.fingers_used.as_deref()),
        floats(&|r| r.q1),
        floats(&|r| r.q2),
        floats(&|r| r.q3),
        Arc::new(rows.iter().map(|r| r.fallback).collect::<BooleanArray>()),
        floats(&|r| r.recon_ms),
        floats(&|r| r.plan_ms),
        floats(&|r| r.total_ms),
        floats(&|r| Some(r.elapsed_ms)),
        strings(&|r| Some(&r.folder)),
    ];
    RecordBatch::try_new(schema.clone(), columns)
}

/// Writes `rows` as a Parquet file at `path` (Snappy, [`ROWS_PER_GROUP`] rows per row
/// group), through a temporary file renamed into place, so a reader never sees half a
/// table.
pub fn write_parquet(rows: &[FlatRow], path: &Path) -> Result<(), DatasetError> {
    let fail = |message: String| DatasetError::Parquet {
        path: path.to_path_buf(),
        message,
    };
    let tmp = path.with_extension("parquet.tmp");
    let file = std::fs::File::create(&tmp).map_err(DatasetError::io(&tmp))?;
    let schema = Arc::new(schema());
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(ROWS_PER_GROUP))
        .build();
    let mut writer =
        ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(|e| fail(e.to_string()))?;
    for chunk in rows.chunks(ROWS_PER_GROUP) {
        let b = batch(&schema, chunk).map_err(|e| fail(e.to_string()))?;
        writer.write(&b).map_err(|e| fail(e.to_string()))?;
    }
    writer.close().map_err(|e| fail(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(DatasetError::io(path))
}
