//! Resolving URDF mesh file names to paths on disk.
//!
//! Order (documented contract):
//! 1. `package://NAME/REST`: the explicit package map given in
//!    [`HandOptions::packages`](crate::HandOptions::packages) (`NAME → directory`), then every
//!    directory `D` of `ROS_PACKAGE_PATH` (`D/NAME/REST`, or `D/REST` when `D` itself is
//!    named `NAME`), then every prefix `P` of `AMENT_PREFIX_PATH` (`P/share/NAME/REST`).
//! 2. `file:///abs/path`: that absolute path.
//! 3. Anything else: relative to the URDF's directory (absolute paths as they are).
//!
//! The first candidate that exists wins; `None` means the mesh is missing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Resolves mesh file names; built from the package map, the URDF's directory and the
/// environment captured once at construction (so resolution is deterministic).
#[derive(Debug, Clone, Default)]
pub struct MeshResolver {
    packages: HashMap<String, PathBuf>,
    base_dir: Option<PathBuf>,
    ros_package_path: Vec<PathBuf>,
    ament_prefix_path: Vec<PathBuf>,
}

impl MeshResolver {
    /// A resolver with an explicit package map and the URDF's directory; reads
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` from the environment now.
    pub fn new(packages: HashMap<String, PathBuf>, base_dir: Option<PathBuf>) -> Self {
        let split = |var: &str| -> Vec<PathBuf> {
            std::env::var_os(var)
                .map(|v| {
                    std::env::split_paths(&v)
                        .filter(|p| !p.as_os_str().is_empty())
                        .collect()
                })
                .unwrap_or_default()
        };
        Self {
            packages,
            base_dir,
            ros_package_path: split("ROS_PACKAGE_PATH"),
            ament_prefix_path: split("AMENT_PREFIX_PATH"),
        }
    }

    /// The candidate paths for `filename`, in the order they are tried.
    pub fn candidates(&self, filename: &str) -> Vec<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (name, rel) = rest.split_once('/').unwrap_or((rest, ""));
            let mut out = Vec::new();
            if let Some(dir) = self.packages.get(name) {
                out.push(dir.join(rel));
            }
            for d in &self.ros_package_path {
                out.push(d.join(name).join(rel));
                if d.file_name().is_some_and(|f| f == name) {
                    out.push(d.join(rel));
                }
            }
            for p in &self.ament_prefix_path {
                out.push(p.join("share").join(name).join(rel));
            }
            out
        } else if let Some(abs) = filename.strip_prefix("file://") {
            vec![PathBuf::from(abs)]
        } else {
            let p = Path::new(filename);
            match (&self.base_dir, p.is_absolute()) {
                (Some(base), false) => vec![base.join(p)],
                _ => vec![p.to_path_buf()],
            }
        }
    }

    /// The first existing candidate for `filename`.
    pub fn resolve(&self, filename: &str) -> Option<PathBuf> {
        self.candidates(filename).into_iter().find(|p| p.is_file())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_map_comes_first_and_relative_paths_use_the_urdf_dir() {
        let mut map = HashMap::new();
        map.insert("my_hand".to_string(), PathBuf::from("/opt/hands/my_hand"));
        let r = MeshResolver {
            packages: map,
            base_dir: Some(PathBuf::from("/data/urdf")),
            ros_package_path: vec![PathBuf::from("/ros/src")],
            ament_prefix_path: vec![PathBuf::from("/ament")],
        };
        assert_eq!(
            r.candidates("package://my_hand/meshes/palm.stl"),
            vec![
                PathBuf::from("/opt/hands/my_hand/meshes/palm.stl"),
                PathBuf::from("/ros/src/my_hand/meshes/palm.stl"),
                PathBuf::from("/ament/share/my_hand/meshes/palm.stl"),
            ]
        );
        assert_eq!(
            r.candidates("meshes/a.obj"),
            vec![PathBuf::from("/data/urdf/meshes/a.obj")]
        );
        assert_eq!(
            r.candidates("file:///x/y.stl"),
            vec![PathBuf::from("/x/y.stl")]
        );
        assert_eq!(r.resolve("package://nope/x.stl"), None);
    }
}
