//! POV-Ray's scene language: directives, expressions, built-ins and POV-Ray's random
//! generator, include files on the library path, and bad input (exit kinds, locations,
//! bounded time and memory). Values marked "POV-Ray 3.7.0.10 prints" were printed by POV-Ray
//! itself (`#debug`) for the same expressions; the scenes here check them with `#error`, so a
//! mismatch is a parse error naming the line.

use std::path::Path;
use std::time::{Duration, Instant};

use testbenches::scene::{parse_file_with, parse_str, ErrorKind, ParseOptions, SceneError};

fn kind(e: &SceneError) -> Option<ErrorKind> {
    e.kind()
}

/// Parses `text` and returns the error message (`file:line:col: message`), or panics.
fn error_of(text: &str) -> String {
    match parse_str("t.pov", text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// A scene of assertions: each `Check(A, B)` stops the parse when `A` and `B` differ.
fn checks(body: &str) -> String {
    format!(
        "#macro Check(A, B) #if (abs(A - B) > 1e-9) #error concat(\"mismatch: \", str(A, 0, 12), \" != \", str(B, 0, 12)) #end #end\n\
         #macro CheckS(A, B) #if (strcmp(A, B) != 0) #error concat(\"mismatch: \", A, \" != \", B) #end #end\n\
         {body}\nsphere {{ 0, 1 }}\n"
    )
}

fn ok(text: &str) {
    if let Err(e) = parse_str("t.pov", text) {
        panic!("{e}\n{text}");
    }
}

#[test]
fn rand_is_pov_rays_generator() {
    // POV-Ray 3.7.0.10 prints, for seed(12345) drawn three times with seed(0) drawn between:
    // 0.466563684509 0.249070228834 0.000002874294 0.965876042136
    ok(&checks(
        "#declare S = seed(12345); #declare T = seed(0);
         Check(rand(S), 0.466563684509) Check(rand(S), 0.249070228834)
         Check(rand(T), 0.000002874294) Check(rand(S), 0.965876042136)",
    ));
}

#[test]
fn vector_and_float_built_ins_match_pov_ray() {
    // POV-Ray 3.7.0.10 prints vrotate(<1,2,3>, <30,45,60>) = 1.424703540,2.931760533,1.837117307;
    // vaxis_rotate(x, <1,1,1>, 120) = y; mod(-7,3) = -1; div(-7,2) = -3; int(-2.5) = -2.
    ok(&checks(
        "#declare V = vrotate(<1,2,3>, <30,45,60>);
         Check(V.x, 1.424703540) Check(V.y, 2.931760533) Check(V.z, 1.837117307)
         #declare A = vaxis_rotate(<1,0,0>, <1,1,1>, 120);
         Check(A.x, 0) Check(A.y, 1) Check(A.z, 0)
         Check(mod(-7,3), -1) Check(div(-7,2), -3) Check(select(-1,10,20), 10)
         Check(select(0,1,2,3), 2) Check(int(-2.5), -2) Check(floor(-2.5), -3)
         Check(ceil(2.1), 3) Check(pow(2,10), 1024) Check(max(1,5,3), 5) Check(min(4,2,8), 2)
         Check(vlength(<3,4,0>), 5) Check(vdot(x, y), 0) Check(vcross(x, y).z, 1)
         Check(radians(180), pi) Check(degrees(pi/2), 90) Check(atan2(1,1), pi/4)
         Check(bitwise_and(12, 10), 8) Check(bitwise_or(12, 3), 15)",
    ));
}

#[test]
fn string_built_ins_match_pov_ray() {
    // POV-Ray 3.7.0.10 prints str(7,-4,0) = 0007, str(2.5,6,1) = "   2.5", substr("povray",2,3)
    // = ovr, strupr("ab") = AB, chr(65) = A, val("12.5x") = 12.5.
    ok(&checks(
        "CheckS(str(7,-4,0), \"0007\") CheckS(str(2.5,6,1), \"   2.5\")
         CheckS(substr(\"povray\",2,3), \"ovr\") CheckS(strupr(\"ab\"), \"AB\") CheckS(chr(65), \"A\")
         Check(val(\"12.5x\"), 12.5) Check(strlen(concat(\"ab\", \"cd\")), 4) Check(asc(\"A\"), 65)
         CheckS(vstr(3, <1,2,3>, \",\", 0, 1), \"1.0,2.0,3.0\") CheckS(strlwr(\"AbC\"), \"abc\")",
    ));
}

#[test]
fn vectors_colours_and_members() {
    ok(&checks(
        "#declare V2 = <1, 2>; #declare V4 = <1, 2, 3, 4>; #declare V5 = <1, 2, 3, 4, 5>;
         Check(V2.u, 1) Check(V2.v, 2) Check(V4.t, 4) Check(V5.transmit, 5)
         #declare C = rgbft <0.1, 0.2, 0.3, 0.4, 0.5>;
         Check(C.red, 0.1) Check(C.green, 0.2) Check(C.blue, 0.3) Check(C.filter, 0.4) Check(C.transmit, 0.5)
         #declare T = rgbt <1, 1, 1, 0.7>; Check(T.transmit, 0.7) Check(T.filter, 0)
         #declare G = color red 0.5 green 0.25 blue 1 filter 0.1; Check(G.green, 0.25) Check(G.filter, 0.1)
         #declare P = <1, 2, 3> * 2 + 1; Check(P.y, 5)
         #declare Q = < -1 0 0 >; Check(Q.x, -1) Check(Q.z, 0)
         #declare F = 0.5; #declare FV = <1,1,1> * F; Check(FV.z, 0.5)
         Check((1 < 2) & (2 <= 2) & (3 != 4) & !(1 = 2), 1) Check((1 > 2) | (2 >= 3), 0)
         Check(true ? 3 : 4, 3) Check(off, 0) Check(yes, 1) Check(image_width, 320) Check(clock, 0)",
    ));
}

#[test]
fn directives_conditionals_loops_switch_and_macros() {
    ok(&checks(
        "#declare N = 0; #while (N < 10) #declare N = N + 1; #end Check(N, 10)
         #declare S = 0; #for (I, 1, 10, 2) #declare S = S + I; #end Check(S, 25)
         #if (N > 20) #error \"no\" #elseif (N = 10) #declare B = 1; #else #error \"no\" #end Check(B, 1)
         #ifdef (B) #declare D = 1; #end #ifndef (Nothing) #declare D = D + 1; #end Check(D, 2)
         #undef B #ifdef (B) #error \"undef\" #end
         #declare R = 0;
         #switch (3) #case (1) #declare R = 1; #break #range (2, 4) #declare R = R + 10; #case (5) #declare R = R + 100; #break #else #declare R = -1; #end
         Check(R, 110)
         #switch (9) #case (1) #declare R = 1; #else #declare R = 7; #end Check(R, 7)
         #macro Fact(K) #if (K <= 1) 1 #else K * Fact(K - 1) #end #end Check(Fact(6), 720)
         #macro SetLocal(V) #local Hidden = V; #declare Shown = Hidden * 2; #end
         SetLocal(21) Check(Shown, 42) #ifdef (Hidden) #error \"local leaked\" #end
         #declare A = array[2][3] { {1, 2, 3}, {4, 5, 6} }; Check(A[1][2], 6) Check(dimensions(A), 2) Check(dimension_size(A, 2), 3)
         #declare E = array[3]; #declare E[1] = 9; Check(E[1], 9) #ifdef (E[0]) #error \"unset\" #end
         #declare W = 0; #while (1) #declare W = W + 1; #if (W = 5) #break #end #end Check(W, 5)",
    ));
}

#[test]
fn items_declare_copy_and_transform() {
    let s = parse_str(
        "t.pov",
        "#declare T = texture { pigment { checker color rgb 1 color rgb 0 scale 0.5 } finish { phong 1 } }
         #declare Ball = sphere { 0, 1 texture { T } }
         #declare Pair = union { object { Ball translate -x } object { Ball translate x } }
         object { Pair rotate 90*y }
         box { -1, 1 texture { T } translate 5*z }
         difference { box { -1, 1 } sphere { 0, 1.2 } translate 10*z }
         light_source { <0, 10, -10> color rgb 1 }
         plane { y, -1 pigment { color rgb <0.5, 0.5, 0.5> } }",
    )
    .unwrap();
    // Both balls are unions' children (host), the plane goes to the accelerator.
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.host_objects.len(), 3);
    assert_eq!(s.lights.len(), 1);
}

#[test]
fn transformed_spheres_stay_accelerated_and_others_go_to_the_host() {
    let s = parse_str(
        "t.pov",
        "sphere { 0, 1 scale 2 rotate 30*y translate <1, 2, 3> }
         sphere { 0, 1 scale <1, 2, 1> }
         plane { y, 1 rotate 90*z }",
    )
    .unwrap();
    assert_eq!(
        s.objects.len(),
        2,
        "uniformly scaled sphere and rotated plane"
    );
    assert_eq!(s.host_objects.len(), 1, "the ellipsoid");
    match s.objects.get(0).unwrap().shape {
        modules::geom::Shape::Sphere { center, radius } => {
            assert!((center - glam::DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12);
            assert!((radius - 2.0).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn include_files_are_found_on_the_library_path_and_locals_stay_inside() {
    let scene_dir = tempfile::tempdir().unwrap();
    let lib = tempfile::tempdir().unwrap();
    std::fs::write(
        lib.path().join("mylib.inc"),
        "#ifndef (MyLib_Inc) #declare MyLib_Inc = 1;\n#local Secret = 3;\n#declare Radius = Secret * 2;\n#end\n",
    )
    .unwrap();
    let scene = scene_dir.path().join("s.pov");
    std::fs::write(
        &scene,
        "#include \"mylib.inc\"\n#include \"mylib\"\n#ifdef (Secret) #error \"local leaked\" #end\nsphere { 0, Radius }\n",
    )
    .unwrap();
    let opts = ParseOptions {
        library_paths: vec![lib.path().to_path_buf()],
        povray_ini: false,
        ..ParseOptions::default()
    };
    let s = parse_file_with(&scene, &opts).unwrap();
    match s.objects.get(0).unwrap().shape {
        modules::geom::Shape::Sphere { radius, .. } => assert_eq!(radius, 6.0),
        other => panic!("{other:?}"),
    }
    // Without the folder, the include is not found: an error naming it and the folders searched.
    let no_lib = ParseOptions {
        povray_ini: false,
        ..ParseOptions::default()
    };
    let e = parse_file_with(&scene, &no_lib).unwrap_err();
    assert_eq!(kind(&e), Some(ErrorKind::Io));
    let msg = e.to_string();
    assert!(
        msg.contains("s.pov:1:1: cannot find include file \"mylib.inc\""),
        "{msg}"
    );
}

#[test]
fn errors_name_the_construct_file_line_and_column() {
    assert!(
        error_of("sphere { 0, 1 }\n  julia_fractal { <0.4, 0, 0, 0> }")
            .starts_with("t.pov:2:3: unsupported construct `julia_fractal`")
    );
    assert!(error_of("sphere { 0, 1 pigment { bozo turbulence } }").contains("t.pov:1:"));
    assert!(error_of("#declare X = 1 / 0;").contains("division by zero"));
    assert!(
        error_of("#declare A = array[2]; #declare B = A[2];").contains("subscript 2 out of range")
    );
    assert!(error_of("#declare A = array[2]; #declare B = A[0];")
        .contains("used before it is assigned"));
    assert!(error_of("#if (1) sphere { 0, 1 }").contains("`#if` is not closed by `#end`"));
    assert!(error_of("sphere { 0, 1 ").contains("expected"));
    assert!(error_of("#error \"stop here\"").contains("t.pov:1:1: #error: stop here"));
    assert!(error_of("#end").contains("`#end` without an open directive"));
    assert!(error_of("#declare V = <1, 2>; sphere { V, 1 }").contains("2-component"));
    assert!(error_of("sphere { 0, 1 } Undeclared").contains("unknown identifier `Undeclared`"));
}

#[test]
fn stand_ins_are_errors_unless_asked_for_and_only_when_used() {
    let scene = "#declare Unused = finish { irid { 0.3 } }\nsphere { 0, 1 interior { media { emission 1 } } }";
    let e = parse_str("t.pov", scene).unwrap_err();
    assert_eq!(kind(&e), Some(ErrorKind::Unsupported));
    assert!(
        e.to_string()
            .contains("t.pov:2:26: unsupported construct `media`"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.pov");
    std::fs::write(&p, scene).unwrap();
    let opts = ParseOptions {
        stand_in: true,
        povray_ini: false,
        ..ParseOptions::default()
    };
    let s = parse_file_with(&p, &opts).unwrap();
    // Only the used one is listed: the declared, unused irid is not.
    assert_eq!(s.stand_ins.len(), 1, "{:?}", s.stand_ins);
    assert!(s.stand_ins[0].contains("`media`"));
}

/// Bad input stops within bounded time and memory with a located error.
fn bounded(text: &str, want: ErrorKind, needle: &str) {
    let t0 = Instant::now();
    let e = parse_str("t.pov", text).unwrap_err();
    assert!(
        t0.elapsed() < Duration::from_secs(30),
        "took {:?}",
        t0.elapsed()
    );
    assert_eq!(kind(&e), Some(want), "{e}");
    assert!(e.to_string().contains(needle), "{e}");
}

#[test]
fn runaway_input_is_stopped_with_a_located_error() {
    bounded(
        "#macro F(N) F(N + 1) #end F(0)",
        ErrorKind::Limit,
        "macro calls nested deeper than",
    );
    bounded(
        "#declare A = array[100000][100000];",
        ErrorKind::Limit,
        "array of more than",
    );
    bounded(
        &format!("#declare X = {}", "(".repeat(100_000)),
        ErrorKind::Limit,
        "nesting deeper than",
    );
    bounded(
        &"union { ".repeat(10_000),
        ErrorKind::Limit,
        "nesting deeper than",
    );
}

#[test]
fn a_loop_that_never_ends_is_stopped_at_the_token_budget() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.pov");
    std::fs::write(&p, "#declare I = 0;\n#while (1) #declare I = I + 1; #end\n").unwrap();
    let opts = ParseOptions {
        povray_ini: false,
        max_tokens: 200_000,
        ..ParseOptions::default()
    };
    let e = parse_file_with(&p, &opts).unwrap_err();
    assert_eq!(kind(&e), Some(ErrorKind::Limit));
    assert!(
        e.to_string().contains("read more than 200000 tokens"),
        "{e}"
    );
}

#[test]
fn an_include_cycle_is_stopped() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.inc"), "#include \"b.inc\"\n").unwrap();
    std::fs::write(dir.path().join("b.inc"), "#include \"a.inc\"\n").unwrap();
    let p = dir.path().join("s.pov");
    std::fs::write(&p, "#include \"a.inc\"\n").unwrap();
    let opts = ParseOptions {
        povray_ini: false,
        ..ParseOptions::default()
    };
    let e = parse_file_with(&p, &opts).unwrap_err();
    assert_eq!(kind(&e), Some(ErrorKind::Limit));
    assert!(
        e.to_string().contains("includes nested deeper than 32"),
        "{e}"
    );
    assert!(Path::new(&p).exists());
}
