//! STL mesh parsing (binary and ASCII) on arbitrary bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = triangle_mesh::TriangleMesh::from_bytes(data, triangle_mesh::MeshFormat::Stl) {
        let _ = mesh.bounds();
    }
});
