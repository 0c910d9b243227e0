//! The dataset's manifest: JSON Lines, one object per line — an [`ObjectGraspRequest`]
//! (`mesh` and the optional `fit_size`, `hand`, `fingers`, `kcm`, `approach`, `feed`,
//! `points`) and an optional `id` — read into [`ManifestEntry`]s with their index and key.
//!
//! ```json
//! {"mesh": "meshes/koala.obj", "fit_size": 0.14}
//! {"mesh": "meshes/boat.obj", "fit_size": 0.14, "fingers": 4, "id": "boat-4"}
//! ```
//!
//! Relative `mesh` and `hand` paths are taken from the manifest's folder. Blank lines and
//! lines starting with `#` are skipped (they have no index).

use std::io::BufRead;
use std::path::{Path, PathBuf};

use grasp_reports::ObjectGraspRequest;
use serde_json::{Map, Value};

use crate::error::DatasetError;

/// Most bytes of one manifest line.
pub const MAX_MANIFEST_LINE_BYTES: usize = 64 * 1024;

/// One object of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct ManifestEntry {
    /// Its position among the manifest's objects (0-based; blank and comment lines do not
    /// count): the order of the merged results and the shard it belongs to.
    pub index: usize,
    /// What identifies it across runs, shards and merges: the line's `id`, or else a
    /// 64-bit FNV-1a hash (16 hex digits) of its request as written (paths as in the
    /// manifest, so the key does not depend on where the manifest is read from) with every
    /// default filled in: two lines asking for the same thing are one object.
    pub key: String,
    /// The index of the first line with this key (`index` itself for the first): a repeated
    /// object is planned once, by the shard of its first line.
    pub first_index: usize,
    /// The request, paths resolved against the manifest's folder.
    pub request: ObjectGraspRequest,
    /// The line's fields as written (repeated in the result line).
    pub fields: Map<String, Value>,
}

/// Reads every object of the manifest at `path` (the whole file is checked: a bad line is
/// an error that names it, before any object is planned).
pub fn read_manifest(path: &Path) -> Result<Vec<ManifestEntry>, DatasetError> {
    let file = std::fs::File::open(path).map_err(DatasetError::io(path))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut entries: Vec<ManifestEntry> = Vec::new();
    // key -> (first index, its line number, its request as JSON)
    let mut seen: std::collections::HashMap<String, (usize, usize, String)> = Default::default();
    for (n, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(DatasetError::io(path))?;
        let text = line.trim().trim_start_matches('\u{feff}');
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let bad = |message: String| DatasetError::Manifest {
            path: path.to_path_buf(),
            line: n + 1,
            message,
        };
        if text.len() > MAX_MANIFEST_LINE_BYTES {
            return Err(bad(format!(
                "{} bytes; a manifest line is at most {MAX_MANIFEST_LINE_BYTES}",
                text.len()
            )));
        }
        let mut entry = parse_entry(text, entries.len(), &base).map_err(bad)?;
        let request = serde_json::to_string(&entry.request).unwrap_or_default();
        match seen.get(&entry.key) {
            Some((first, first_line, first_request)) => {
                if *first_request != request {
                    return Err(bad(format!(
                        "id {:?} is also on line {first_line} with another request; an id \
                         names one object (its result folder): give each object its own",
                        entry.key
                    )));
                }
                entry.first_index = *first;
            }
            None => {
                seen.insert(entry.key.clone(), (entry.index, n + 1, request));
            }
        }
        entries.push(entry);
    }
    Ok(entries)
}

/// One manifest line (`text`) as the entry of index `index`, paths resolved against `base`.
pub fn parse_entry(text: &str, index: usize, base: &Path) -> Result<ManifestEntry, String> {
    let value: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let Value::Object(fields) = value else {
        return Err("expected a JSON object such as {\"mesh\": \"objects/koala.obj\"}".into());
    };
    let mut request_fields = fields.clone();
    let id = match request_fields.remove("id") {
        None => None,
        Some(Value::String(id)) if valid_id(&id) => Some(id),
        Some(other) => {
            return Err(format!(
                "id {other}: expected a string of 1 to 128 letters, digits, '-', '_' or '.' \
                 (it names the object's result folder)"
            ));
        }
    };
    let mut request: ObjectGraspRequest =
        serde_json::from_value(Value::Object(request_fields)).map_err(|e| e.to_string())?;
    let key = match id {
        Some(id) => id,
        None => request_key(&request),
    };
    request.mesh = resolve(base, &request.mesh);
    request.hand = request.hand.as_deref().map(|h| resolve(base, h));
    Ok(ManifestEntry {
        index,
        key,
        first_index: index,
        request,
        fields,
    })
}

fn valid_id(id: &str) -> bool {
    (1..=128).contains(&id.len())
        && id != "."
        && id != ".."
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    }
}

/// The key of a request without `id`: FNV-1a (64 bits) of its JSON (paths as written in
/// the manifest) with every default filled in, as 16 hex digits.
pub fn request_key(request: &ObjectGraspRequest) -> String {
    // Serialising a plain struct of paths and numbers cannot fail.
    let canonical = serde_json::to_string(request).unwrap_or_default();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in canonical.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_filled_in_and_paths_resolved() {
        let e = parse_entry(
            r#"{"mesh": "m/koala.obj", "fit_size": 0.14}"#,
            3,
            Path::new("/d"),
        )
        .unwrap();
        assert_eq!(e.index, 3);
        assert_eq!(e.request.mesh, PathBuf::from("/d/m/koala.obj"));
        assert_eq!(e.request.fingers, 3);
        assert_eq!(e.key.len(), 16);
        // The same request written with its defaults is the same object.
        let same = parse_entry(
            r#"{"fit_size": 0.14, "mesh": "m/koala.obj", "fingers": 3, "kcm": 1.0}"#,
            0,
            Path::new("/d"),
        )
        .unwrap();
        assert_eq!(same.key, e.key);
        let other = parse_entry(r#"{"mesh": "m/koala.obj"}"#, 0, Path::new("/d")).unwrap();
        assert_ne!(other.key, e.key);
        // Wherever the manifest is read from, the key is the same.
        let moved = parse_entry(
            r#"{"mesh": "m/koala.obj", "fit_size": 0.14}"#,
            3,
            Path::new("/mnt/x"),
        )
        .unwrap();
        assert_eq!(moved.key, e.key);
    }

    #[test]
    fn bad_lines_name_the_field() {
        let base = Path::new("/d");
        let e = parse_entry(r#"{"mesh": "a.obj", "finger": 3}"#, 0, base).unwrap_err();
        assert!(e.contains("finger"), "{e}");
        let e = parse_entry(r#"{"fit_size": 0.1}"#, 0, base).unwrap_err();
        assert!(e.contains("mesh"), "{e}");
        let e = parse_entry(r#"{"mesh": "a.obj", "id": "../up"}"#, 0, base).unwrap_err();
        assert!(e.contains("id"), "{e}");
        let e = parse_entry("[1, 2]", 0, base).unwrap_err();
        assert!(e.contains("JSON object"), "{e}");
        let e = parse_entry(r#"{"mesh": "a.obj", "approach": "diagonal"}"#, 0, base).unwrap_err();
        assert!(e.contains("parallel"), "{e}");
        let e = parse_entry(r#"{"mesh": "a.obj", "id": "koala"}"#, 0, base).unwrap();
        assert_eq!(e.key, "koala");
    }
}

#[cfg(test)]
mod manifest_file_tests {
    use super::*;

    fn manifest(name: &str, text: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("grasp_manifest_{}_{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("objects.jsonl");
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn repeated_objects_point_at_their_first_line() {
        let path = manifest(
            "repeat",
            "# a comment\n{\"mesh\": \"a.obj\"}\n\n{\"mesh\": \"b.obj\"}\n{\"mesh\": \"a.obj\", \"fingers\": 3}\n",
        );
        let e = read_manifest(&path).unwrap();
        assert_eq!(e.iter().map(|x| x.index).collect::<Vec<_>>(), [0, 1, 2]);
        assert_eq!(
            e.iter().map(|x| x.first_index).collect::<Vec<_>>(),
            [0, 1, 0]
        );
        assert_eq!(e[2].key, e[0].key);
    }

    #[test]
    fn an_id_names_one_object() {
        let path = manifest(
            "id",
            "{\"mesh\": \"a.obj\", \"id\": \"x\"}\n{\"mesh\": \"b.obj\", \"id\": \"x\"}\n",
        );
        let err = read_manifest(&path).unwrap_err().to_string();
        assert!(err.contains(":2:") && err.contains("line 1"), "{err}");
    }
}
