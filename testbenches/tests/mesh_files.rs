//! `rtaccel render`, `check` and `mesh2` on OBJ and PLY models written by hand into a
//! temporary folder.

use std::path::Path;
use std::process::{Command, Output};

fn rtaccel(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rtaccel"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("rtaccel runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A tetrahedron, a quad base fanned, and one degenerate face.
const TETRA_OBJ: &str = "# by hand\nv 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0.5 1 0.5\n\
f 1 2 3 4\nf 1 5 2\nf 2 5 3\nf 3 5 4\nf 4 5 1\nf 1 2 2\n";

fn tetra_ply_binary() -> Vec<u8> {
    let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 5\nproperty double x\n\
property double y\nproperty double z\nelement face 5\nproperty list uchar uint vertex_indices\n\
end_header\n"
        .to_vec();
    for v in [
        [0.0f64, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.5, 1.0, 0.5],
    ] {
        for c in v {
            b.extend(c.to_be_bytes());
        }
    }
    for f in [
        &[0u32, 1, 2, 3][..],
        &[0, 4, 1],
        &[1, 4, 2],
        &[2, 4, 3],
        &[3, 4, 0],
    ] {
        b.push(f.len() as u8);
        for i in f {
            b.extend(i.to_be_bytes());
        }
    }
    b
}

#[test]
fn a_model_renders_and_checks_framed_by_its_bounds() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tetra.obj"), TETRA_OBJ).unwrap();
    std::fs::write(dir.path().join("tetra.ply"), tetra_ply_binary()).unwrap();
    let out = rtaccel(dir.path(), &["check", "tetra.obj"]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr
            .contains("tetra.obj:12: warning: degenerate triangle (face 5) dropped from the mesh"),
        "{stderr}"
    );
    assert!(
        stderr.contains("framing: bounds centre <0.5, 0.5, 0.5>"),
        "{stderr}"
    );
    assert!(stderr.contains("framing: one point light"), "{stderr}");
    assert!(
        stdout.contains("objects: 6 (spheres 0, planes 0, triangles 6)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("shape paths needed: ray-triangle"),
        "{stdout}"
    );
    // 5 vertices x 24 B + 6 triangles x 12 B over 6 triangles; q16.16 textbook's record.
    assert!(
        stdout.contains("bytes per triangle on the host: 32.00"),
        "{stdout}"
    );
    assert!(stdout.contains("bytes per triangle in the modeled memory: 56 (the triangle record of format q16.16, algorithm textbook: 448 bits"), "{stdout}");
    let out = rtaccel(
        dir.path(),
        &[
            "check",
            "tetra.ply",
            "--preset",
            "bvh",
            "--algorithm",
            "robust",
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        stdout.contains("(PLY binary big endian): 5 vertices, 5 faces, 6 triangles"),
        "{stdout}"
    );
    assert!(
        stdout.contains("bytes per triangle in the traversal unit's memory image"),
        "{stdout}"
    );

    // The OBJ and the PLY are the same model: the same image.
    for m in ["tetra.obj", "tetra.ply"] {
        let png = format!("{m}.png");
        let out = rtaccel(dir.path(), &["render", m, "--size", "32x24", "--out", &png]);
        assert!(out.status.success(), "{m}: {}", text(&out.stderr));
    }
    let a = std::fs::read(dir.path().join("tetra.obj.png")).unwrap();
    let b = std::fs::read(dir.path().join("tetra.ply.png")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn mesh2_writes_an_include_and_a_scene_that_render_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("tetra.obj"), TETRA_OBJ).unwrap();
    let out = rtaccel(
        dir.path(),
        &[
            "mesh2",
            "tetra.obj",
            "--out",
            "tetra.inc",
            "--scene",
            "tetra.pov",
            "--size",
            "32x24",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout),
        "TETRA: 5 vertices, 6 triangles\nwrote tetra.inc, tetra.pov\n"
    );
    let inc = std::fs::read_to_string(dir.path().join("tetra.inc")).unwrap();
    assert!(
        inc.starts_with(
            "// TETRA: 5 vertices, 6 triangles, written by rtaccel mesh2 from tetra.obj"
        ),
        "{inc}"
    );
    assert!(
        inc.contains("#declare TETRA = mesh2 {\n  vertex_vectors {\n    5,\n    <0.0, 0.0, 0.0>,"),
        "{inc}"
    );
    assert!(
        inc.contains("  face_indices {\n    6,\n    <0, 1, 2>,"),
        "{inc}"
    );
    let pov = std::fs::read_to_string(dir.path().join("tetra.pov")).unwrap();
    assert!(
        pov.contains("#include \"tetra.inc\"") && pov.contains("object { TETRA texture"),
        "{pov}"
    );
    for (scene, png) in [("tetra.obj", "a.png"), ("tetra.pov", "b.png")] {
        let out = rtaccel(
            dir.path(),
            &["render", scene, "--size", "32x24", "--out", png],
        );
        assert!(out.status.success(), "{scene}: {}", text(&out.stderr));
    }
    assert_eq!(
        std::fs::read(dir.path().join("a.png")).unwrap(),
        std::fs::read(dir.path().join("b.png")).unwrap()
    );
    let bad = rtaccel(dir.path(), &["mesh2", "tetra.obj", "--name", "tetra"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn bad_models_exit_2_naming_the_file_and_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &[u8], &str)] = &[
        ("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", "range.obj:4: vertex index 7 out of range"),
        ("nan.obj", b"v 0 0 0\nv NaN 0 0\n", "nan.obj:2: vertex 2 has a coordinate that is not finite"),
        ("short.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n", "short.obj:3: face has 2 vertices"),
        (
            "cut.ply",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0\0\0\0\0\0\0\0\0\0\0",
            "cut.ply: the header declares 3 `vertex` elements (at least 12 bytes each), more than the 14 bytes",
        ),
        (
            "cut2.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n",
            "cut2.ply: the header declares 3",
        ),
        (
            "trunc.ply",
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n\n\n\n\n\n\n",
            "trunc.ply:10: `vertex` element 2",
        ),
    ];
    for (name, bytes, want) in cases {
        std::fs::write(dir.path().join(name), bytes).unwrap();
        for cmd in ["check", "render"] {
            let out = rtaccel(dir.path(), &[cmd, name]);
            let stderr = text(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {name}: {stderr}");
            assert!(stderr.contains(want), "{cmd} {name}: {stderr}");
            assert!(!stderr.contains("panicked"), "{stderr}");
        }
    }
    assert!(
        !dir.path().join("out").exists(),
        "nothing written for a bad model"
    );
}
