//! OBJ mesh parsing on arbitrary bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(mesh) = triangle_mesh::TriangleMesh::from_bytes(data, triangle_mesh::MeshFormat::Obj) {
        let _ = mesh.bounds();
    }
});
