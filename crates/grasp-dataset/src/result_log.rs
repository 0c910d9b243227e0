//! The result logs of an output folder: one JSON Lines file per writer
//! (`part-shard-0003-of-0008.jsonl` for a `grasp batch` shard, `part-ray.jsonl` for the Ray
//! driver), each line one [`ObjectResult`] written whole with one `write` and flushed to
//! disk before the next object starts. A run killed mid-way leaves at most one torn line at
//! the end of its log: readers ignore it and [`ResultLog::open`] cuts it off, so a
//! half-written result is never counted and the object is planned again. A write that
//! fails is cut back off too, so the log never holds a broken complete line.

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufRead, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::DeserializeOwned;

use crate::error::DatasetError;
use crate::object_result::ObjectResult;

/// Prefix of the result logs' file names.
pub const PART_PREFIX: &str = "part-";

/// The log of writer `writer` in `dir`.
pub fn part_path(dir: &Path, writer: &str) -> PathBuf {
    dir.join(format!("{PART_PREFIX}{writer}.jsonl"))
}

/// One writer's result log, held (an exclusive file lock where the file system has them)
/// while it is open.
#[derive(Debug)]
pub struct ResultLog {
    path: PathBuf,
    file: File,
}

/// What identifies a result line, read without the rest of it.
#[derive(Debug, Deserialize)]
pub(crate) struct ResultKey {
    pub index: usize,
    pub key: String,
}

impl ResultLog {
    /// Opens (or creates) writer `writer`'s log in `dir` (created if needed), cuts off a torn
    /// last line, and returns it with the keys of the results it already holds. Another
    /// process holding the same log is [`DatasetError::Busy`]; on a file system without
    /// file locks (some cluster mounts) the log opens unlocked, with a warning. A valid
    /// writer name is 1 to 64 letters, digits, `-` or `_`.
    pub fn open(dir: &Path, writer: &str) -> Result<(ResultLog, Vec<String>), DatasetError> {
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
            Err(std::fs::TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                tracing::warn!(
                    "{}: this file system has no file locks; make sure no other run writes \
                     this shard",
                    path.display()
                );
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(DatasetError::Io { path, source: e });
            }
        }
        let mut keys = Vec::new();
        let complete = scan_lines(&path, |n, body, _| {
            keys.push(parse_line::<ResultKey>(&path, n, body)?.key);
            Ok(())
        })?;
        let length = file.metadata().map_err(DatasetError::io(&path))?.len();
        if complete < length {
            file.set_len(complete).map_err(DatasetError::io(&path))?;
        }
        file.seek(SeekFrom::Start(complete))
            .map_err(DatasetError::io(&path))?;
        Ok((ResultLog { path, file }, keys))
    }

    /// The log's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends `result` as one line and flushes it to disk.
    pub fn append(&mut self, result: &ObjectResult) -> Result<(), DatasetError> {
        let line = serde_json::to_string(result).map_err(|e| DatasetError::Result {
            path: self.path.clone(),
            line: 0,
            message: e.to_string(),
        })?;
        self.write_line(line.as_bytes())
    }

    /// Appends one result line already serialised (`line`, one JSON object, with or
    /// without its final `\n`; checked to be a result) and flushes it to disk.
    pub fn append_line(&mut self, line: &str) -> Result<(), DatasetError> {
        let body = line.strip_suffix('\n').unwrap_or(line);
        let bad = |message: String| DatasetError::Result {
            path: self.path.clone(),
            line: 0,
            message,
        };
        if body.contains('\n') {
            return Err(bad("a result line holds no newline".into()));
        }
        serde_json::from_str::<ObjectResult>(body).map_err(|e| bad(e.to_string()))?;
        self.write_line(body.as_bytes())
    }

    fn write_line(&mut self, body: &[u8]) -> Result<(), DatasetError> {
        let start = self
            .file
            .stream_position()
            .map_err(DatasetError::io(&self.path))?;
        let mut bytes = Vec::with_capacity(body.len() + 1);
        bytes.extend_from_slice(body);
        bytes.push(b'\n');
        let written = self
            .file
            .write_all(&bytes)
            .and_then(|()| self.file.sync_data());
        if let Err(e) = written {
            // Cut the partial line back off, so the log stays a list of whole results.
            let _ = self
                .file
                .set_len(start)
                .and_then(|()| self.file.seek(SeekFrom::Start(start)).map(|_| ()));
            return Err(DatasetError::Io {
                path: self.path.clone(),
                source: e,
            });
        }
        Ok(())
    }
}

/// Calls `each(line number, body, start offset)` for every complete, non-blank line of the
/// file at `path`, reading it line by line (memory: one line); returns the length of its
/// complete lines (a torn last line — no final newline — is neither passed nor counted).
fn scan_lines(
    path: &Path,
    mut each: impl FnMut(usize, &[u8], u64) -> Result<(), DatasetError>,
) -> Result<u64, DatasetError> {
    let file = File::open(path).map_err(DatasetError::io(path))?;
    let mut reader = std::io::BufReader::new(file);
    let mut line = Vec::new();
    let mut offset = 0u64;
    for n in 1.. {
        line.clear();
        let read = reader
            .read_until(b'\n', &mut line)
            .map_err(DatasetError::io(path))?;
        if read == 0 || line.last() != Some(&b'\n') {
            break;
        }
        let body = &line[..line.len() - 1];
        if !body.iter().all(u8::is_ascii_whitespace) {
            each(n, body, offset)?;
        }
        offset += read as u64;
    }
    Ok(offset)
}

fn parse_line<T: DeserializeOwned>(path: &Path, n: usize, body: &[u8]) -> Result<T, DatasetError> {
    serde_json::from_slice(body).map_err(|e| DatasetError::Result {
        path: path.to_path_buf(),
        line: n,
        message: e.to_string(),
    })
}

/// The result logs of `dir`, in name order (none for a missing folder).
pub fn result_logs(dir: &Path) -> Result<Vec<PathBuf>, DatasetError> {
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
    Ok(parts)
}

/// Where each result of a log is: (index, key, byte range of its line), complete lines
/// only, each line read for its index and key alone.
pub(crate) fn locate_results(
    path: &Path,
) -> Result<Vec<(ResultKey, std::ops::Range<u64>)>, DatasetError> {
    let mut out = Vec::new();
    scan_lines(path, |n, body, start| {
        out.push((parse_line(path, n, body)?, start..start + body.len() as u64));
        Ok(())
    })?;
    Ok(out)
}

/// The keys of every result some log of `dir` holds (complete lines only; each line read
/// for its key alone).
pub fn read_keys(dir: &Path) -> Result<HashSet<String>, DatasetError> {
    let mut keys = HashSet::new();
    for part in result_logs(dir)? {
        keys.extend(locate_results(&part)?.into_iter().map(|(k, _)| k.key));
    }
    Ok(keys)
}

/// Every result of the log at `path`, one at a time, to `each` with its line as written
/// (complete lines only).
pub fn for_each_result(
    path: &Path,
    mut each: impl FnMut(ObjectResult, &[u8]) -> Result<(), DatasetError>,
) -> Result<(), DatasetError> {
    scan_lines(path, |n, body, _| each(parse_line(path, n, body)?, body))?;
    Ok(())
}
