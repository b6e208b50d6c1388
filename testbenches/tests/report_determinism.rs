//! Determinism across thread counts: the same render job gives byte-identical PNG,
//! VCD, Perfetto trace and stats JSON (without the wall section) when it runs alone on the
//! main thread and when it runs beside other jobs on rayon pools of 1 and 3 threads (no global
//! or thread-local state leaks between simulations).

use rayon::prelude::*;
use testbenches::job::{run_job, JobConfig};
use testbenches::output::write_png;
use testbenches::scene::parse_str;
use testbenches::waves;

const SCENE: &str = "camera { location <0,1,-4> look_at 0 }
    light_source { <3,5,-4> color rgb 1 }
    sphere { 0, 1 pigment { color rgb <1,0.5,0> } } plane { y, -1 pigment { color rgb 0.7 } }";

/// PNG bytes, VCD, Perfetto JSON, deterministic stats JSON of one traced job.
fn outputs(format: &str) -> (Vec<u8>, String, String, String) {
    let scene = parse_str("s.pov", SCENE).unwrap();
    let config = JobConfig {
        width: 24,
        height: 18,
        format: format.parse().unwrap(),
        trace_rays: Some(5..40),
        ..JobConfig::default()
    };
    let job = run_job(&scene, &config).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("out.png");
    write_png(&png, &job.render.to_rgb8()).unwrap();
    let rec = job.accelerator.take_recorder().expect("trace_rays records");
    let elab = job.accelerator.elaboration();
    (
        std::fs::read(&png).unwrap(),
        waves::vcd(&rec, elab),
        waves::perfetto(&rec, elab),
        serde_json::to_string_pretty(&job.stats.deterministic_json()).unwrap(),
    )
}

#[test]
fn render_outputs_do_not_depend_on_threads() {
    let formats = ["q16.16", "f32", "q8.24", "q16.16"];
    let alone: Vec<_> = formats.iter().map(|f| outputs(f)).collect();
    assert!(alone[0].1.contains("$timescale"), "a VCD");
    assert_eq!(alone[0], alone[3], "two runs of the same job");
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let together: Vec<_> = pool.install(|| formats.par_iter().map(|f| outputs(f)).collect());
        for (k, (a, b)) in alone.iter().zip(&together).enumerate() {
            assert!(a.0 == b.0, "{} threads: PNG of job {k} differs", threads);
            assert!(a.1 == b.1, "{} threads: VCD of job {k} differs", threads);
            assert!(
                a.2 == b.2,
                "{} threads: Perfetto of job {k} differs",
                threads
            );
            assert_eq!(a.3, b.3, "{threads} threads: stats of job {k}");
        }
    }
}
