//! Loading meshes: broken files say what is wrong (and nothing is allocated from a forged
//! header); the committed fuzz corpora of the OBJ and STL parsers parse or give a
//! `MeshError`, never a panic.

use repo_fixtures::fuzz_corpus as corpus;
use triangle_mesh::{MAX_MESH_TRIANGLES, MeshError, MeshFormat, TriangleMesh};

#[test]
fn the_mesh_fuzz_corpora_parse_or_error() {
    for (target, format) in [("mesh_obj", MeshFormat::Obj), ("mesh_stl", MeshFormat::Stl)] {
        let mut parsed = 0;
        for bytes in corpus(target) {
            if let Ok(mesh) = TriangleMesh::from_bytes(&bytes, format) {
                let (lo, hi) = mesh.bounds();
                assert!(lo.iter().chain(hi.iter()).all(|v| v.is_finite()));
                parsed += 1;
            }
        }
        assert!(parsed >= 1, "{target}: the seeds parse");
    }
}

/// Mesh files that are not meshes: each error names what is wrong and, where there is one,
/// the fix; nothing is allocated from a forged header.
#[test]
fn broken_mesh_files_say_what_is_wrong() {
    let message = |bytes: &[u8], format| match TriangleMesh::from_bytes(bytes, format) {
        Err(MeshError::Invalid { message, .. }) => message,
        other => panic!("expected a mesh error, got {other:?}"),
    };
    assert!(message(b"", MeshFormat::Stl).contains("empty"));
    assert!(message(b"", MeshFormat::Obj).contains("empty"));
    // A binary STL cut short: the header's count against the bytes there are.
    let mut truncated = vec![0u8; 80];
    truncated.extend_from_slice(&5u32.to_le_bytes());
    truncated.extend_from_slice(&[0u8; 20]);
    let m = message(&truncated, MeshFormat::Stl);
    assert!(m.contains("truncated") && m.contains("5 triangles"), "{m}");
    // A header declaring 4 billion triangles is refused before any allocation.
    let mut forged = vec![0u8; 80];
    forged.extend_from_slice(&u32::MAX.to_le_bytes());
    let m = message(&forged, MeshFormat::Stl);
    assert!(m.contains(&MAX_MESH_TRIANGLES.to_string()), "{m}");
    assert!(message(&[1, 2, 3], MeshFormat::Stl).contains("too short"));
    // Binary garbage named .obj, and an OBJ without faces.
    let garbage: Vec<u8> = (0..=255u8).cycle().take(2560).collect();
    assert!(message(&garbage, MeshFormat::Obj).contains("not a text file"));
    assert!(message(b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::Obj).contains("no faces"));
    // A valid ASCII STL and a valid OBJ still load.
    let stl = "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";
    assert_eq!(
        TriangleMesh::from_bytes(stl.as_bytes(), MeshFormat::Stl)
            .unwrap()
            .triangles
            .len(),
        1
    );
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    assert_eq!(
        TriangleMesh::from_bytes(obj.as_bytes(), MeshFormat::Obj)
            .unwrap()
            .triangles
            .len(),
        1
    );
    // Texture and normal indices are not read: one past usize::MAX / 3 overflowed tobj's
    // index arithmetic (a fuzz finding); the positions still make the triangle.
    let huge = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/7000000000000000000 2/9000000000000000000/1 3//1\n";
    assert_eq!(
        TriangleMesh::from_bytes(huge.as_bytes(), MeshFormat::Obj)
            .unwrap()
            .triangles
            .len(),
        1
    );
    // Files: a directory, a PLY, no extension.
    let dir = std::env::temp_dir().join(format!("triangle_mesh_bad_meshes_{}", std::process::id()));
    std::fs::create_dir_all(dir.join("folder.obj")).unwrap();
    std::fs::write(dir.join("scan.ply"), "ply\nformat ascii 1.0\nend_header\n").unwrap();
    std::fs::write(dir.join("mesh"), obj).unwrap();
    let load_message = |name: &str| match TriangleMesh::load(&dir.join(name)) {
        Err(MeshError::Invalid { message, path }) => {
            assert_eq!(path, dir.join(name));
            message
        }
        other => panic!("{name}: {other:?}"),
    };
    assert!(load_message("folder.obj").contains("directory"));
    let m = load_message("scan.ply");
    assert!(m.contains(".ply") && m.contains("convert"), "{m}");
    assert!(load_message("mesh").contains("extension"));
    std::fs::remove_dir_all(&dir).ok();
}
