use super::*;

fn obj(text: &str) -> Result<Mesh, MeshError> {
    Mesh::from_bytes("m.obj", MeshFormat::Obj, text.as_bytes())
}

fn ply(bytes: &[u8]) -> Result<Mesh, MeshError> {
    Mesh::from_bytes("m.ply", MeshFormat::Ply, bytes)
}

fn at_line(e: &MeshError) -> Option<u64> {
    match e.at {
        Some(Location::Line(l)) => Some(l),
        _ => None,
    }
}

const CUBE_OBJ: &str = "# a cube\no cube\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\n\
v -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\nvn 0 0 -1\n\
f 1//1 2//1 3//1 4//1\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\n";

#[test]
fn obj_quads_are_fanned_and_vertices_kept_once() {
    let m = obj(CUBE_OBJ).unwrap();
    assert_eq!(m.kind, "OBJ");
    assert_eq!((m.vertices.len(), m.faces, m.triangles.len()), (8, 6, 12));
    assert!(m.dropped.is_empty());
    let v = |i: u32| m.vertices[i as usize];
    // The first face, fanned from its first vertex.
    assert_eq!(
        [
            v(m.triangles[0][0]),
            v(m.triangles[0][1]),
            v(m.triangles[0][2])
        ],
        [
            DVec3::new(-1.0, -1.0, -1.0),
            DVec3::new(1.0, -1.0, -1.0),
            DVec3::new(1.0, 1.0, -1.0)
        ]
    );
    assert_eq!(v(m.triangles[1][2]), DVec3::new(-1.0, 1.0, -1.0));
    assert_eq!(m.bounds(), Some((DVec3::splat(-1.0), DVec3::splat(1.0))));
    // 8 vertices of 24 bytes and 12 triangles of 12: 24 bytes a triangle.
    assert_eq!(
        m.host_bytes_per_triangle(),
        (8.0 * 24.0 + 12.0 * 12.0) / 12.0
    );
}

#[test]
fn obj_groups_relative_indices_polylines_and_forward_references() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\ng a\nf -3 -2 -1\nl 1 2\n\
g b\nf 1 2 4\nv 0 0 1\nv 2 2 2 2\nf 1/1 3/2 5/3\n";
    let m = obj(text).unwrap();
    // The polyline is no face; the forward reference to vertex 4 (given after the face,
    // in its group) is taken, as tobj takes it; `v 2 2 2 2` has w = 2.
    assert_eq!((m.faces, m.triangles.len()), (3, 3));
    let pts: Vec<[DVec3; 3]> = m
        .triangles
        .iter()
        .map(|t| t.map(|i| m.vertices[i as usize]))
        .collect();
    assert_eq!(pts[0], [DVec3::ZERO, DVec3::X, DVec3::Y]);
    assert_eq!(pts[1], [DVec3::ZERO, DVec3::X, DVec3::Z]);
    assert_eq!(pts[2], [DVec3::ZERO, DVec3::Y, DVec3::ONE]);
}

#[test]
fn obj_degenerate_triangles_are_dropped_with_a_warning_naming_them() {
    let text = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 1 1 4\nf 1 2 3 4\n";
    let m = obj(text).unwrap();
    assert_eq!(m.triangles.len(), 2); // face 1 and the second triangle of face 3
    let w = m.warnings();
    assert_eq!(
        w,
        vec![
            "m.obj:5: warning: degenerate triangle (face 0) dropped from the mesh",
            "m.obj:7: warning: degenerate triangle (face 2) dropped from the mesh",
            "m.obj:8: warning: degenerate triangle (face 3, triangle 0 of its fan of 2) dropped from the mesh",
        ]
    );
}

#[test]
fn many_degenerate_triangles_are_listed_up_to_a_limit() {
    let mut text = String::from("v 0 0 0\nv 1 0 0\n");
    for _ in 0..30 {
        text.push_str("f 1 2 2\n");
    }
    let m = obj(&text).unwrap();
    let w = m.warnings();
    assert_eq!(w.len(), MAX_LISTED_WARNINGS + 1);
    assert_eq!(
        w[MAX_LISTED_WARNINGS],
        "m.obj: warning: 10 more degenerate triangles dropped (30 in all)"
    );
    assert!(Framing::of(&m, 4, 3)
        .unwrap_err()
        .to_string()
        .contains("no triangles"));
}

#[test]
fn bad_obj_files_name_the_line() {
    let cases: &[(&str, u64, &str)] = &[
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
            4,
            "vertex index 4 out of range",
        ),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\ng next\nv 0 0 1\n",
            4,
            "out of range",
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",
            4,
            "index -4 out of range",
        ),
        ("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", 3, "not finite"),
        ("v 0 0 0\nv 1 inf 0\n", 2, "not finite"),
        ("v 0 0 0\nv 1e999 0 0\n", 2, "not finite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0 1e-320\n", 3, "not finite"),
        ("v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "face has 2 vertices"),
        ("v 0 0 0\nf\n", 2, "face has 0 vertices"),
        ("v 0 0 0\nv 1 0 0\nv 0 1", 3, "vertex has 2 coordinates"),
        (
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n",
            4,
            "does not start with a vertex index",
        ),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0 0\n", 3, "w is 0"),
        ("v 0 0 0\nv 1 0 0 0.5 0.5\n", 2, "color parse error"),
        ("v 0 0 0\nvn 1 0\n", 2, "normal parse error"),
    ];
    for &(text, line, what) in cases {
        let bytes = text.as_bytes();
        let e = Mesh::from_bytes("m.obj", MeshFormat::Obj, bytes).unwrap_err();
        assert_eq!(at_line(&e), Some(line), "{text:?}: {e}");
        assert!(e.to_string().starts_with(&format!("m.obj:{line}: ")), "{e}");
        assert!(e.to_string().contains(what), "{text:?}: {e}");
    }
    // Comments, material lines and names may hold other bytes than UTF-8; geometry may not.
    let latin1 =
        b"# caf\xe9\nmtllib caf\xe9.mtl\ng caf\xe9\nusemtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let m = Mesh::from_bytes("m.obj", MeshFormat::Obj, latin1).unwrap();
    assert_eq!(m.triangles.len(), 1);
    let e = Mesh::from_bytes("m.obj", MeshFormat::Obj, b"v 0 0 0\nv \xff 0 0\n").unwrap_err();
    assert_eq!(at_line(&e), Some(2), "{e}");
    assert!(e.to_string().contains("not UTF-8"), "{e}");
}

/// A PLY file of `vertices` and `faces` in `encoding`, with an extra uchar colour per vertex
/// and an `edge` element to read past.
fn ply_file(encoding: &str, vertices: &[[f32; 3]], faces: &[&[u32]]) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {encoding} 1.0\ncomment made by hand\nelement vertex {}\n\
property float x\nproperty float y\nproperty float z\nproperty uchar red\n\
element face {}\nproperty list uchar int vertex_indices\n\
element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n",
        vertices.len(),
        faces.len()
    )
    .into_bytes();
    let be = encoding == "binary_big_endian";
    let f32b = |v: f32| if be { v.to_be_bytes() } else { v.to_le_bytes() };
    let i32b = |v: i32| if be { v.to_be_bytes() } else { v.to_le_bytes() };
    if encoding == "ascii" {
        for v in vertices {
            out.extend(format!("{} {} {} 255\n", v[0], v[1], v[2]).bytes());
        }
        for f in faces {
            let ids: Vec<String> = f.iter().map(|i| i.to_string()).collect();
            out.extend(format!("{} {}\n", f.len(), ids.join(" ")).bytes());
        }
        out.extend(b"0 1\n");
    } else {
        for v in vertices {
            for c in v {
                out.extend(f32b(*c));
            }
            out.push(255);
        }
        for f in faces {
            out.push(f.len() as u8);
            for &i in *f {
                out.extend(i32b(i as i32));
            }
        }
        out.extend(i32b(0));
        out.extend(i32b(1));
    }
    out
}

const PYRAMID: [[f32; 3]; 5] = [
    [-1.0, 0.0, -1.0],
    [1.0, 0.0, -1.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [0.0, 1.5, 0.1],
];
const PYRAMID_FACES: [&[u32]; 5] = [
    &[0, 1, 2, 3],
    &[0, 4, 1],
    &[1, 4, 2],
    &[2, 4, 3],
    &[3, 4, 0],
];

#[test]
fn ply_ascii_and_both_binary_orders_read_the_same_mesh() {
    let mut meshes = Vec::new();
    for (enc, kind) in [
        ("ascii", "PLY ascii"),
        ("binary_little_endian", "PLY binary little endian"),
        ("binary_big_endian", "PLY binary big endian"),
    ] {
        let m = ply(&ply_file(enc, &PYRAMID, &PYRAMID_FACES)).unwrap();
        assert_eq!(m.kind, kind);
        assert_eq!(
            (m.vertices.len(), m.faces, m.triangles.len()),
            (5, 5, 6),
            "{enc}"
        );
        meshes.push((m.vertices, m.triangles));
    }
    assert_eq!(meshes[0], meshes[1]);
    assert_eq!(meshes[0], meshes[2]);
    assert_eq!(meshes[0].1[..2], [[0, 1, 2], [0, 2, 3]]);
    assert_eq!(meshes[0].0[4], DVec3::new(0.0, 1.5, f64::from(0.1f32)));
}

#[test]
fn ply_degenerate_faces_name_their_line_or_byte_offset() {
    let faces: [&[u32]; 2] = [&[0, 1, 2], &[0, 0, 1]];
    let m = ply(&ply_file("ascii", &PYRAMID, &faces)).unwrap();
    // 14 header lines, 5 vertex lines, then the faces.
    assert_eq!(
        m.warnings(),
        vec!["m.ply:21: warning: degenerate triangle (face 1) dropped from the mesh"]
    );
    let bytes = ply_file("binary_little_endian", &PYRAMID, &faces);
    let header = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let m = ply(&bytes).unwrap();
    let face1 = header + 5 * 13 + 13;
    assert_eq!(m.dropped[0].at, Location::Byte(face1 as u64));
    assert_eq!(
        m.warnings(),
        vec![format!("m.ply: byte offset {face1}: warning: degenerate triangle (face 1) dropped from the mesh")]
    );
}

#[test]
fn bad_ply_files_name_the_line_or_the_byte_offset() {
    let good_ascii = ply_file("ascii", &PYRAMID, &PYRAMID_FACES);
    let good_bin = ply_file("binary_little_endian", &PYRAMID, &PYRAMID_FACES);
    let header = good_bin
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let check = |bytes: &[u8], at: Option<Location>, what: &str| {
        let e = ply(bytes).unwrap_err();
        assert_eq!(e.at, at, "{e}");
        assert!(e.to_string().contains(what), "{e}");
        e
    };
    // Truncated: in the face element, past the last whole face.
    let cut = good_bin.len() - 8 - 5;
    check(
        &good_bin[..cut],
        Some(Location::Byte((cut - 8) as u64)),
        "the file ends in `face` element 4 of the 5",
    );
    let text = String::from_utf8(good_ascii.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    check(
        lines[..20].join("\n").as_bytes(),
        Some(Location::Line(21)),
        "ends in `face` element 1",
    );
    // Out of range, NaN, too few vertices, negative, not a number.
    let bad_face: [&[u32]; 1] = [&[0, 1, 9]];
    check(
        &ply_file("ascii", &PYRAMID, &bad_face),
        Some(Location::Line(20)),
        "vertex index 9 out of range (5 vertices)",
    );
    // "big" is three bytes shorter than "little" in the header.
    check(
        &ply_file("binary_big_endian", &PYRAMID, &bad_face),
        Some(Location::Byte((header - 3 + 5 * 13) as u64)),
        "vertex index 9 out of range",
    );
    let mut nan = PYRAMID;
    nan[3][1] = f32::NAN;
    check(
        &ply_file("binary_little_endian", &nan, &PYRAMID_FACES),
        Some(Location::Byte((header + 3 * 13) as u64)),
        "vertex 3 has a coordinate that is not finite",
    );
    // Rust writes an infinite f32 as `inf`, which the PLY grammar takes for no number; an
    // exponent too large for an f32 reads as infinite.
    let mut inf = PYRAMID;
    inf[0][2] = f32::INFINITY;
    check(
        &ply_file("ascii", &inf, &PYRAMID_FACES),
        Some(Location::Line(15)),
        "`vertex` element 0",
    );
    let big = text.replace("-1 0 -1 255", "-1 0 1e999 255");
    check(
        big.as_bytes(),
        Some(Location::Line(15)),
        "vertex 0 has a coordinate that is not finite",
    );
    let two: [&[u32]; 1] = [&[0, 1]];
    check(
        &ply_file("ascii", &PYRAMID, &two),
        Some(Location::Line(20)),
        "face 0 has 2 vertices",
    );
    let negative = text.replace("3 0 4 1\n", "3 0 -4 1\n");
    check(
        negative.as_bytes(),
        Some(Location::Line(21)),
        "vertex index -4 out of range",
    );
    let word = text.replace("1 0 1 255", "1 zero 1 255");
    check(
        word.as_bytes(),
        Some(Location::Line(17)),
        "`vertex` element 2",
    );
    // A header line that is no PLY.
    let garbage = text.replace("property uchar red", "propertee uchar red");
    check(
        garbage.as_bytes(),
        Some(Location::Line(8)),
        "not a PLY header line",
    );
    check(
        b"ply\nformat ascii 1.0\nelement vertex 1\n",
        Some(Location::Line(4)),
        "end_header",
    );
    check(b"", None, "PLY header");
}

#[test]
fn declared_counts_beyond_the_file_are_refused_before_reading() {
    // Four billion vertices and faces in a file of a few hundred bytes: refused from the
    // header and the file's size, nothing allocated for them.
    let huge = "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
property float x\nproperty float y\nproperty float z\nelement face 4000000000\n\
property list uchar int vertex_indices\nend_header\n";
    let mut bytes = huge.as_bytes().to_vec();
    bytes.extend([0u8; 64]);
    let e = ply(&bytes).unwrap_err();
    assert!(
        e.to_string()
            .contains("declares 4000000000 `vertex` elements (at least 12 bytes each), more than the 64 bytes"),
        "{e}"
    );
    let ascii = huge.replace("binary_little_endian", "ascii");
    let e = ply(ascii.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("at least 6 bytes each"), "{e}");
    // A face list declaring billions of indices ends at the file's end, with its offset.
    let mut one = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n"
        .as_bytes()
        .to_vec();
    let header = one.len();
    one.extend([0u8; 36]);
    one.extend(u32::MAX.to_le_bytes());
    one.extend([0u8; 8]);
    let e = ply(&one).unwrap_err();
    assert_eq!(e.at, Some(Location::Byte((header + 36) as u64)), "{e}");
    assert!(
        e.to_string().contains("the file ends in `face` element 0"),
        "{e}"
    );
}

#[test]
fn a_ply_without_vertices_or_with_float_indices_is_refused() {
    let e = ply(b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n")
        .unwrap_err();
    assert!(e.to_string().contains("no `vertex` element"), "{e}");
    let e = ply(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar float vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
        .unwrap_err();
    assert_eq!(e.at, Some(Location::Line(13)), "{e}");
}

#[test]
fn the_framing_fits_the_bounding_sphere_and_is_printed() {
    let m = obj(CUBE_OBJ).unwrap();
    for (w, h) in [(320, 240), (100, 300)] {
        let f = Framing::of(&m, w, h).unwrap();
        assert_eq!(f.centre, DVec3::ZERO);
        assert_eq!(f.radius, 3f64.sqrt());
        let c = f.camera;
        assert_eq!(c.location, DVec3::new(0.0, 0.0, -f.distance));
        // Every corner of the cube projects inside the image plane.
        for v in m.vertices.iter() {
            let d = *v - c.location;
            let x = d.x / d.z * c.direction.z;
            let y = d.y / d.z * c.direction.z;
            assert!(x.abs() <= c.right.x / 2.0 && y.abs() <= 0.5, "{w}x{h}: {v}");
        }
        // The sphere touches the narrower side's edge.
        let half = (0.5 * c.right.x.min(1.0) / c.direction.z).atan();
        assert!((f.radius / f.distance - half.sin()).abs() < 1e-15);
    }
    let (scene, f) = m.scene(320, 240).unwrap();
    assert_eq!(scene.objects.len(), 12);
    assert!(scene.objects.iter().all(|o| o.texture == 0));
    assert_eq!(scene.textures, vec![model_texture()]);
    assert_eq!(scene.lights[0].position, f.light);
    assert!(f.describe().contains("45° vertical field of view"));
}

/// Floats that need every digit: written with `{:?}` they read back to the same bits.
const AWKWARD: [[f64; 3]; 4] = [
    [0.1, -0.0, 1e-7],
    [1.0 / 3.0, 123456789.125, -2.5e-300],
    [std::f64::consts::PI, 1e21, 0.30000000000000004],
    [-7.0, 5e-324, 42.0],
];

#[test]
fn a_mesh2_include_parses_back_to_the_same_triangles_bit_for_bit() {
    let mut text = String::new();
    for v in AWKWARD {
        text.push_str(&format!("v {:?} {:?} {:?}\n", v[0], v[1], v[2]));
    }
    text.push_str("f 1 2 3 4\nf 1 1 2\n");
    let m = obj(&text).unwrap();
    assert_eq!(m.vertices[0].y.to_bits(), (-0.0f64).to_bits());
    assert_eq!((m.triangles.len(), m.dropped.len()), (2, 1));
    let mut inc = Vec::new();
    write_mesh2(&mut inc, &m, "AWKWARD", "m.obj").unwrap();
    let inc = String::from_utf8(inc).unwrap();
    assert!(
        inc.starts_with("// AWKWARD: 4 vertices, 2 triangles, written by rtaccel mesh2 from m.obj")
    );
    assert!(inc.contains("#declare AWKWARD = mesh2 {"));
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.inc"), &inc).unwrap();
    let (scene, framing) = m.scene(64, 48).unwrap();
    let mut pov = Vec::new();
    write_scene_pov(&mut pov, &framing, "m.inc", "AWKWARD", "m.obj", 64, 48).unwrap();
    let pov = String::from_utf8(pov).unwrap();
    let parsed = crate::scene::parse_str_with(
        "m.pov",
        &pov,
        Some(dir.path()),
        &crate::scene::ParseOptions::default(),
    )
    .unwrap();
    let bits = |s: &Shape| match *s {
        Shape::Triangle { p1, p2, p3 } => [p1, p2, p3].map(|p| p.to_array().map(f64::to_bits)),
        _ => panic!("not a triangle: {s:?}"),
    };
    let want: Vec<_> = scene.objects.iter().map(|o| bits(&o.shape)).collect();
    let got: Vec<_> = parsed.objects.iter().map(|o| bits(&o.shape)).collect();
    assert_eq!(got, want);
    // The scene: the same camera, light, texture and settings.
    assert_eq!(parsed.camera, scene.camera);
    assert_eq!(parsed.lights, scene.lights);
    assert_eq!(parsed.textures, scene.textures);
    assert_eq!(parsed.objects, scene.objects);
    assert!(parsed.host_objects.is_empty());
    assert_eq!(
        (
            parsed.assumed_gamma,
            parsed.ambient_light,
            parsed.max_trace_level,
            parsed.adc_bailout
        ),
        (
            scene.assumed_gamma,
            scene.ambient_light,
            scene.max_trace_level,
            scene.adc_bailout
        )
    );
    assert_eq!(
        (parsed.background, parsed.version),
        (scene.background, scene.version)
    );
}

#[test]
fn identifiers_are_povray_identifiers() {
    use std::path::Path;
    assert_eq!(identifier_for(Path::new("cube.obj")), "CUBE");
    assert_eq!(identifier_for(Path::new("a b.c.ply")), "A_B_C");
    assert_eq!(identifier_for(Path::new("_x.obj")), "MESH__X");
    assert_eq!(
        identifier_for(Path::new(&format!("{}.obj", "a".repeat(60)))).len(),
        40
    );
    assert!(is_identifier("BUNNY_2") && !is_identifier("bunny") && !is_identifier("2B"));
    assert_eq!(
        MeshFormat::of_path(Path::new("X.OBJ")),
        Some(MeshFormat::Obj)
    );
    assert_eq!(
        MeshFormat::of_path(Path::new("x.ply")),
        Some(MeshFormat::Ply)
    );
    assert_eq!(MeshFormat::of_path(Path::new("x.pov")), None);
}

/// A pyramid's four sides with a normal per corner: the apex's straight up, the base's
/// outwards and up; a fifth face whose corner normals point to both sides of it.
const SMOOTH_OBJ: &str = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1 0\n\
vn -1 1 -1\nvn 1 1 -1\nvn 1 1 1\nvn -1 1 1\nvn 0 1 0\nvn 0 -1 0\n\
f 1//1 2//2 5//5\nf 2//2 3//3 5//5\nf 3//3 4//4 5//5\nf 4//4 1//1 5//5\nf 1//6 3//5 2//6\n";

#[test]
fn obj_and_ply_normals_reach_the_scene_and_shade_smoothly() {
    let m = obj(SMOOTH_OBJ).unwrap();
    assert_eq!((m.triangles.len(), m.normal_indices.len()), (5, 5));
    // The base triangle's normals are not all on one side: its face normal at every corner.
    assert_eq!(m.flat_shaded, 1);
    assert_eq!(m.normal_indices[4], [6, 6, 6]);
    assert!(
        m.warnings()[0].contains("1 triangles shaded flat"),
        "{:?}",
        m.warnings()
    );
    let (scene, _) = m.scene(64, 48).unwrap();
    // At the apex, a side's shading normal is the apex's; the base is flat (None on the
    // scene's side means its own face normal, here given three times).
    let apex = scene.objects.smooth_normal(0, DVec3::Y).unwrap();
    assert!((apex - DVec3::Y).length() < 1e-12, "{apex}");
    let base = scene
        .objects
        .smooth_normal(4, DVec3::new(0.3, 0.0, 0.1))
        .unwrap();
    assert!((base.abs() - DVec3::Y).length() < 1e-12, "{base}");
    // The same normals from a PLY file's nx, ny, nz.
    let ply_text = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\n\
property list uchar int vertex_indices\nend_header\n0 0 0 0 0 2\n1 0 0 0 1 1\n0 1 0 1 0 1\n3 0 1 2\n";
    let p = ply(ply_text).unwrap();
    assert_eq!(*p.normal_indices, vec![[0, 1, 2]]);
    assert_eq!(p.normals[0], DVec3::Z);
    assert_eq!(p.flat_shaded, 0);
    // Without a normal on every corner, a mesh is flat.
    let flat = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 2\n").unwrap();
    assert!(flat.normals.is_empty() && flat.normal_indices.is_empty());
}

#[test]
fn a_mesh2_include_keeps_a_models_normals() {
    let m = obj(SMOOTH_OBJ).unwrap();
    let mut inc = Vec::new();
    write_mesh2(&mut inc, &m, "PYRAMID", "p.obj").unwrap();
    let inc = String::from_utf8(inc).unwrap();
    assert!(
        inc.contains("  normal_vectors {\n    7,") && inc.contains("  normal_indices {\n    5,")
    );
    let parsed = crate::scene::parse_str("p.pov", &format!("{inc}\nobject {{ PYRAMID }}")).unwrap();
    let (scene, _) = m.scene(64, 48).unwrap();
    assert_eq!(parsed.objects.len(), scene.objects.len());
    for k in 0..scene.objects.len() {
        assert_eq!(
            parsed.objects.get(k).unwrap().shape,
            scene.objects.get(k).unwrap().shape
        );
        let p = DVec3::new(0.1, 0.6, -0.2);
        let (a, b) = (
            parsed.objects.smooth_normal(k, p).unwrap(),
            scene.objects.smooth_normal(k, p).unwrap(),
        );
        assert!((a - b).length() < 1e-15, "triangle {k}: {a} against {b}");
    }
}
