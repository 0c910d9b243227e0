//! The result logs of an output folder: one JSON Lines file per writer
//! (`part-shard-0003-of-0008.jsonl` for a `grasp batch` shard, `part-ray.jsonl` for the Ray
//! driver), each line one [`ObjectResult`] written whole with one `write` and flushed to
//! disk before the next object starts. A run killed mid-way leaves at most one torn line at
//! the end of its log: readers ignore it and [`ResultLog::open`] cuts it off, so a
//! half-written result is never counted and the object is planned again.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::DatasetError;
use crate::object_result::ObjectResult;

/// Prefix of the result logs' file names.
pub const PART_PREFIX: &str = "part-";

/// The log of writer `writer` in `dir`.
pub fn part_path(dir: &Path, writer: &str) -> PathBuf {
    dir.join(format!("{PART_PREFIX}{writer}.jsonl"))
}

/// One writer's result log, held (an exclusive file lock) while it is open.
#[derive(Debug)]
pub struct ResultLog {
    path: PathBuf,
    file: File,
}

impl ResultLog {
    /// Opens (or creates) writer `writer`'s log in `dir` (created if needed), cuts off a torn
    /// last line, and returns it with the results it already holds. Another process holding
    /// the same log is [`DatasetError::Busy`]; a valid writer name is 1 to 64 letters,
    /// digits, `-` or `_`.
    pub fn open(dir: &Path, writer: &str) -> Result<(ResultLog, Vec<ObjectResult>), DatasetError> {
        if !(1..=64).contains(&writer.len())
            || !writer
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(DatasetError::Shard {
                spec: writer.to_string(),
                reason: "a writer name is 1 to 64 letters, digits, '-' or '_'".into(),
            });
        }
        std::fs::create_dir_all(dir).map_err(DatasetError::io(dir))?;
        let path = part_path(dir, writer);
        let mut file = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(DatasetError::io(&path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => return Err(DatasetError::Busy { path }),
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(DatasetError::Io { path, source: e });
            }
        }
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(DatasetError::io(&path))?;
        let (results, complete) = parse_log(&path, &bytes)?;
        if complete < bytes.len() {
            file.set_len(complete as u64)
                .map_err(DatasetError::io(&path))?;
        }
        file.seek(SeekFrom::Start(complete as u64))
            .map_err(DatasetError::io(&path))?;
        Ok((ResultLog { path, file }, results))
    }

    /// The log's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `result` as one line and flushes it to disk.
    pub fn append(&mut self, result: &ObjectResult) -> Result<(), DatasetError> {
        let mut line = serde_json::to_string(result).map_err(|e| DatasetError::Result {
            path: self.path.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        line.push('\n');
        self.append_line(&line)
    }

    /// Appends one result line already serialised (`line`, one JSON object ending in `\n`;
    /// checked) and flushes it to disk.
    pub fn append_line(&mut self, line: &str) -> Result<(), DatasetError> {
        let body = line.strip_suffix('\n').unwrap_or(line);
        if body.contains('\n') {
            return Err(DatasetError::Result {
                path: self.path.clone(),
                line: 0,
                message: "a result line holds no newline".into(),
            });
        }
        serde_json::from_str::<ObjectResult>(body).map_err(|e| DatasetError::Result {
            path: self.path.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        let mut bytes = Vec::with_capacity(body.len() + 1);
        bytes.extend_from_slice(body.as_bytes());
        bytes.push(b'\n');
        self.file
            .write_all(&bytes)
            .and_then(|()| self.file.sync_data())
            .map_err(DatasetError::io(&self.path))
    }
}

/// The complete lines of a log as results, and the length of the complete part (a torn
/// last line — no final newline — is not counted).
fn parse_log(path: &Path, bytes: &[u8]) -> Result<(Vec<ObjectResult>, usize), DatasetError> {
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    let text = std::str::from_utf8(&bytes[..complete]).map_err(|e| DatasetError::Result {
        path: path.to_path_buf(),
        line: 0,
        message: format!("not UTF-8: {e}"),
    })?;
    let mut results = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r = serde_json::from_str(line).map_err(|e| DatasetError::Result {
            path: path.to_path_buf(),
            line: n + 1,
            message: e.to_string(),
        })?;
        results.push(r);
    }
    Ok((results, complete))
}

/// Every result of every log in `dir` (complete lines only; logs in name order, lines in
/// order), with the logs read. A missing folder has none.
pub fn read_results(dir: &Path) -> Result<(Vec<ObjectResult>, Vec<PathBuf>), DatasetError> {
    let mut parts = Vec::new();
    match std::fs::read_dir(dir) {
        Ok(entries) => {
            for entry in entries {
                let entry = entry.map_err(DatasetError::io(dir))?;
                let name = entry.file_name();
                let name = name.to_string_lossy();
                if name.starts_with(PART_PREFIX) && name.ends_with(".jsonl") {
                    parts.push(entry.path());
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => {
            return Err(DatasetError::Io {
                path: dir.to_path_buf(),
                source: e,
            });
        }
    }
    parts.sort();
    let mut results = Vec::new();
    for part in &parts {
        let bytes = std::fs::read(part).map_err(DatasetError::io(part))?;
        results.extend(parse_log(part, &bytes)?.0);
    }
    Ok((results, parts))
}
