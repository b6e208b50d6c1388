//! Directed tests of the accelerator model, with cycle counts derived by hand.
//!
//! Cycle rules (see `modules::accel`): a ray delivered at cycle `a`; ray register 1 cycle;
//! test `k` issued at `a + 1 + k`; stage 1 one cycle; stages 2-5 their base cycles or their
//! units' latencies; the collector takes results in issue order, one per cycle, and answers
//! one cycle after the last. q16.16 units (DS530 / DS249 via `modules::units`): divider and
//! square root 36 cycles, iterative (II 32) in the seed's presets; the seed's products are
//! combinational (1 cycle); `seed-parallel` splits stage 3 into 2 cycles.

use glam::DVec3;
use modules::accel::{
    AccelConfig, AccelStats, Accelerator, Design, ElabError, Fault, Fidelity, RunError,
};
use modules::geom::{Ray, Shape, ShapeTag};
use tlm::SimError;

#[path = "support/rng.rs"]
mod rng;
use rng::Rng;

fn sphere(z: f64, r: f64) -> Shape {
    Shape::Sphere {
        center: DVec3::new(0.0, 0.0, z),
        radius: r,
    }
}

fn plane_z(d: f64) -> Shape {
    Shape::Plane {
        normal: DVec3::Z,
        distance: d,
    }
}

/// A sphere of radius 0.5 to 3 centred within 8 of the origin.
fn random_sphere(rng: &mut Rng) -> Shape {
    Shape::Sphere {
        center: rng.vec(8.0),
        radius: rng.range(0.5, 3.0),
    }
}

/// A plane of any orientation within 5 of the origin.
fn random_plane(rng: &mut Rng) -> Shape {
    Shape::Plane {
        normal: rng.vec(1.0).normalize(),
        distance: rng.range(-5.0, 5.0),
    }
}

fn ray_z() -> Ray {
    Ray::new(DVec3::ZERO, DVec3::Z)
}

/// Elaborate, send `rays` in one batch, return the answers and the cycle count, and check
/// that `Lt` and `Untimed` give the same answers (and `Lt` the same cycles).
/// Elaborate `config` for `shapes` and send `rays`: the answers and the run's stats.
fn answers(
    config: AccelConfig,
    shapes: &[Shape],
    rays: &[Ray],
) -> (Vec<Option<modules::accel::BestHit>>, AccelStats) {
    let mut acc = Accelerator::elaborate(config, shapes).unwrap();
    let hits = acc.find_intersections(rays).unwrap();
    (hits, acc.stats())
}

fn run(
    preset: Design,
    shapes: &[Shape],
    rays: &[Ray],
) -> (Vec<Option<modules::accel::BestHit>>, u64) {
    let config = AccelConfig::new(preset);
    let mut at = Accelerator::elaborate(config.clone(), shapes).unwrap();
    let hits = at.find_intersections(rays).unwrap();
    let cycles = at.stats().cycles;
    for fidelity in [Fidelity::Lt, Fidelity::Untimed] {
        let mut other = Accelerator::elaborate(
            AccelConfig {
                fidelity,
                ..config.clone()
            },
            shapes,
        )
        .unwrap();
        assert_eq!(other.find_intersections(rays).unwrap(), hits, "{fidelity}");
        if fidelity == Fidelity::Lt {
            assert_eq!(other.stats().cycles, cycles, "lt cycles");
        }
    }
    (hits, cycles)
}

/// One ray, one sphere, a hit at t = 8.
/// seed-parallel: issue a+1, s1 -> a+2, s2 (dots, 1) -> a+3, s3 (2) -> a+5, sqrt (36) -> a+41,
/// s5 (point, 1) -> a+42, collected at a+42, answer a+43: 43 cycles.
/// seed-shared: s3 takes 1 cycle: 42. pipelined: s1 a+2, s2 (dot 8) a+10, s3 (b², 6) a+16,
/// sqrt (36) a+52, s5 (scale 7) a+59, answer a+60: 60.
#[test]
fn one_ray_one_sphere() {
    for (preset, cycles) in [
        (Design::seed_parallel(), 43),
        (Design::seed_shared(), 42),
        (Design::pipelined(), 60),
    ] {
        let (hits, c) = run(preset, &[sphere(10.0, 2.0)], &[ray_z()]);
        let b = hits[0].unwrap();
        assert_eq!((b.object, b.hit.t, b.hit.shape), (0, 8.0, ShapeTag::Sphere));
        assert_eq!(c, cycles, "{preset}");
    }
}

/// One ray, one plane z = 4, a hit at t = 4.
/// seed-parallel: the plane path has one dot unit: N·D at a+2 (done a+3), N·O at a+3 (done
/// a+4); s3 (2) -> a+6; divider (36) -> a+42; s5 point on the same dot unit -> a+43; answer
/// a+44: 44. seed-shared: two dot units in parallel, s3 1: s2 a+3, s3 a+4, div a+40, s5 a+41,
/// answer a+42.
#[test]
fn one_ray_one_plane() {
    for (preset, cycles) in [(Design::seed_parallel(), 44), (Design::seed_shared(), 42)] {
        let (hits, c) = run(preset, &[plane_z(4.0)], &[ray_z()]);
        let b = hits[0].unwrap();
        assert_eq!((b.object, b.hit.t, b.hit.shape), (0, 4.0, ShapeTag::Plane));
        assert_eq!(c, cycles, "{preset}");
    }
}

/// Both: sphere (object 0, t = 8) and plane z = 20 (object 1, t = 20); the sphere is nearer.
/// seed-parallel: the sphere as alone (result at a+42); the plane issued one cycle later,
/// result at a+44; collected a+42 and a+44; answer a+45.
/// seed-shared (one test per stage): the sphere holds s4 (sqrt) from a+4 to a+40; the plane
/// waits in s3 and enters s4 at a+40: divider to a+76, s5 a+77, answer a+78.
#[test]
fn one_ray_sphere_and_plane() {
    for (preset, cycles) in [(Design::seed_parallel(), 45), (Design::seed_shared(), 78)] {
        let (hits, c) = run(preset, &[sphere(10.0, 2.0), plane_z(20.0)], &[ray_z()]);
        let b = hits[0].unwrap();
        assert_eq!((b.object, b.hit.t), (0, 8.0));
        assert_eq!(c, cycles, "{preset}");
    }
}

/// A miss: the sphere is behind the ray (c > 0 and b > 0), decided in s3, where the test
/// leaves the pipeline. seed-parallel: s1 a+2, s2 a+3, s3 (2) a+5, collected a+5, answer a+6.
#[test]
fn a_miss() {
    let (hits, c) = run(Design::seed_parallel(), &[sphere(-10.0, 2.0)], &[ray_z()]);
    assert_eq!(hits, vec![None]);
    assert_eq!(c, 6);
}

/// IdFifo full: two spheres behind the ray (misses) with an IdFifo of one entry, seed-shared.
/// Test 0: issue a+1, s1 a+2, s2 a+3, s3 a+4 (miss: done), collected (and its id dequeued) at
/// a+4. Test 1 waits for the IdFifo until a+4: s1 a+5, s2 a+6, s3 a+7, collected a+7, answer
/// a+8: 8 cycles. With the default depth (8) test 1 is issued at a+2, done at a+5, collected
/// at a+5 and the answer leaves at a+6.
#[test]
fn id_fifo_full_stops_the_issue() {
    let scene = [sphere(-10.0, 2.0), sphere(-20.0, 2.0)];
    for (depth, cycles) in [(Some(1), 8), (None, 6)] {
        let config = AccelConfig {
            id_fifo_capacity: depth,
            ..AccelConfig::new(Design::seed_shared())
        };
        let mut acc = Accelerator::elaborate(config, &scene).unwrap();
        assert_eq!(acc.find_intersections(&[ray_z()]).unwrap(), vec![None]);
        assert_eq!(acc.stats().cycles, cycles, "depth {depth:?}");
    }
}

/// A new scene replaces the old one: the cache is cleared and reloaded, each ray is tested
/// against the new objects only (object ids restart at 0), and time goes on.
#[test]
fn cache_reset_between_scenes() {
    let mut acc = Accelerator::elaborate(
        AccelConfig::new(Design::seed_parallel()),
        &[sphere(10.0, 2.0), plane_z(4.0)],
    )
    .unwrap();
    let a = acc.find_intersections(&[ray_z()]).unwrap();
    assert_eq!((a[0].unwrap().object, a[0].unwrap().hit.t), (1, 4.0));
    let t_before = acc.stats().sim_time_ns;
    acc.load_scene(&[sphere(30.0, 1.0)]).unwrap();
    let b = acc.find_intersections(&[ray_z(), ray_z()]).unwrap();
    assert_eq!((b[0].unwrap().object, b[0].unwrap().hit.t), (0, 29.0));
    let s = acc.stats();
    assert_eq!((s.rays, s.intersection_tests), (3, 2 + 2));
    assert!(s.sim_time_ns > t_before);
    // A path that was not elaborated cannot appear in a later scene.
    let mut spheres = Accelerator::elaborate(
        AccelConfig::new(Design::seed_parallel()),
        &[sphere(5.0, 1.0)],
    )
    .unwrap();
    assert_eq!(
        spheres.load_scene(&[plane_z(1.0)]),
        Err(ElabError::MissingPath(ShapeTag::Plane))
    );
}

/// More objects than slots is an error naming the limit and the option, never a truncation.
#[test]
fn too_many_objects() {
    let scene = [sphere(5.0, 1.0), sphere(10.0, 1.0), sphere(15.0, 1.0)];
    let config = AccelConfig {
        cache_capacity: 2,
        ..AccelConfig::new(Design::seed_shared())
    };
    let err = Accelerator::elaborate(config.clone(), &scene)
        .err()
        .unwrap();
    assert_eq!(
        err,
        ElabError::TooManyObjects {
            objects: 3,
            capacity: 2
        }
    );
    let msg = err.to_string();
    assert!(
        msg.contains("2 slots") && msg.contains("cache_capacity"),
        "{msg}"
    );
    let mut ok = Accelerator::elaborate(
        AccelConfig {
            cache_capacity: 3,
            ..config
        },
        &scene,
    )
    .unwrap();
    assert_eq!(
        ok.find_intersections(&[ray_z()]).unwrap()[0]
            .unwrap()
            .object,
        0
    );
}

/// The multiplier count comes from the instantiated units: the seed's 32 and 44 DSP48E slices
/// for a plane and a sphere; a sphere-only scene instantiates no plane path.
#[test]
fn multipliers_follow_the_scene() {
    let both = [sphere(5.0, 1.0), plane_z(1.0)];
    let dsp = |preset, scene: &[Shape]| {
        let config = AccelConfig {
            check_device: false,
            ..AccelConfig::new(preset)
        };
        let e = Accelerator::elaborate(config, scene).unwrap();
        (e.elaboration().multipliers, e.elaboration().dsp48e)
    };
    assert_eq!(dsp(Design::seed_shared(), &both), (8, 32));
    assert_eq!(dsp(Design::seed_parallel(), &both), (11, 44));
    assert_eq!(dsp(Design::seed_naive(), &both), (20, 80));
    assert_eq!(dsp(Design::seed_parallel(), &both[..1]), (8, 32));
    assert_eq!(dsp(Design::seed_parallel(), &both[1..]), (3, 12));
    // seed-naive: all the seed's multipliers and more; it does not fit the XC5VLX110T.
    let err = Accelerator::elaborate(AccelConfig::new(Design::seed_naive()), &both)
        .err()
        .unwrap();
    assert!(matches!(err, ElabError::DoesNotFit { resources, .. } if resources.dsp == 80));
    assert!(err.to_string().contains("64"), "{err}");
    // Sphere only, it fits.
    assert!(Accelerator::elaborate(AccelConfig::new(Design::seed_naive()), &both[..1]).is_ok());
}

/// Private multiplier counts per path match the arithmetic's product counts.
#[test]
fn per_operation_units_match_the_product_counts() {
    use modules::units::intersect_products;
    use modules::Algorithm;
    for algorithm in Algorithm::ALL {
        for (scene, tag) in [
            (vec![sphere(5.0, 1.0)], ShapeTag::Sphere),
            (vec![plane_z(1.0)], ShapeTag::Plane),
        ] {
            let config = AccelConfig {
                algorithm,
                ..AccelConfig::new(Design::pipelined())
            };
            let e = Accelerator::elaborate(config, &scene).unwrap();
            assert_eq!(
                e.elaboration().multipliers,
                intersect_products(tag, algorithm),
                "{algorithm} {tag:?}"
            );
        }
    }
}

/// A hung unit: the run ends with the host blocked; the deadlock report names every blocked
/// process and what it waits on (the stage on the unit's `done` event).
#[test]
fn stuck_unit_is_reported_as_a_deadlock() {
    let config = AccelConfig {
        fault: Some(Fault::StuckUnit {
            unit: "top.accel.pipe.sphere.sqrt".into(),
            after_ops: 1,
        }),
        ..AccelConfig::new(Design::seed_parallel())
    };
    let mut acc = Accelerator::elaborate(config, &[sphere(10.0, 2.0)]).unwrap();
    // The first ray completes (one square root), the second hangs.
    let err = acc.find_intersections(&[ray_z(), ray_z()]).unwrap_err();
    let RunError::Sim(SimError::Deadlock { blocked, .. }) = &err else {
        panic!("{err}")
    };
    let find = |p: &str| {
        blocked
            .iter()
            .find(|b| b.process == p)
            .map(|b| b.waiting_on.as_str())
    };
    assert_eq!(find("top.host"), Some("top.host.rx"));
    assert_eq!(
        find("top.accel.pipe.sphere.s4"),
        Some("top.accel.pipe.sphere.sqrt.done")
    );
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("modules_accel_deadlock_stuck_unit", err.to_string().replace("; ", "\n"));
    });
}

/// A FIFO that never drains: the collector never reads the IdFifo, the issue fills it.
#[test]
fn stalled_fifo_is_reported_as_a_deadlock() {
    let config = AccelConfig {
        fault: Some(Fault::StalledFifo {
            fifo: "top.accel.idfifo".into(),
        }),
        id_fifo_capacity: Some(2),
        ..AccelConfig::new(Design::seed_shared())
    };
    let scene: Vec<Shape> = (0..4)
        .map(|i| sphere(10.0 + 5.0 * f64::from(i), 1.0))
        .collect();
    let mut acc = Accelerator::elaborate(config, &scene).unwrap();
    let err = acc.find_intersections(&[ray_z()]).unwrap_err();
    let RunError::Sim(SimError::Deadlock { blocked, .. }) = &err else {
        panic!("{err}")
    };
    let find = |p: &str| {
        blocked
            .iter()
            .find(|b| b.process == p)
            .map(|b| b.waiting_on.as_str())
    };
    assert_eq!(find("top.accel"), Some("top.accel.idfifo.space"));
    assert_eq!(find("top.accel.collect"), Some("top.fault.stall"));
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("modules_accel_deadlock_stalled_fifo", err.to_string().replace("; ", "\n"));
    });
    // A fault naming nothing is refused with the names available.
    let bad = AccelConfig {
        fault: Some(Fault::StalledFifo {
            fifo: "top.nowhere".into(),
        }),
        ..AccelConfig::new(Design::seed_shared())
    };
    let e = Accelerator::elaborate(bad, &scene).err().unwrap();
    assert!(e.to_string().contains("top.accel.idfifo"), "{e}");
}

/// Random scenes and rays: the three fidelities give the same answers, for every preset and
/// both algorithms. Cycles: with units private to a stage (`seed-naive`, `pipelined`) `Lt`
/// gives `At`'s; where stages share a unit (`seed-shared`, `seed-parallel`), `At` serves a
/// same-cycle conflict in the kernel's evaluation order (a stage that has just handed a test
/// on requests before the stage that receives it), `Lt` the older test, which can cost a
/// cycle per conflict (bound 5%, as `lt_cycles_follow_at_on_random_contention_workloads`).
#[test]
fn fidelities_agree_on_random_scenes() {
    for seed in [1u64, 2, 3, 0x5eed] {
        let mut rng = Rng::new(seed);
        let n = 1 + (rng.unit() * 6.0) as usize;
        let scene: Vec<Shape> = (0..n)
            .map(|_| {
                if rng.unit() < 0.7 {
                    random_sphere(&mut rng)
                } else {
                    random_plane(&mut rng)
                }
            })
            .collect();
        let rays: Vec<Ray> = (0..40)
            .map(|_| Ray::new(rng.vec(6.0), rng.vec(1.0)))
            .collect();
        for &preset in Design::presets() {
            for algorithm in modules::Algorithm::ALL {
                let base = AccelConfig {
                    algorithm,
                    check_device: false,
                    ..AccelConfig::new(preset)
                };
                let mut out = Vec::new();
                for fidelity in [Fidelity::At, Fidelity::Lt, Fidelity::Untimed] {
                    let mut acc = Accelerator::elaborate(
                        AccelConfig {
                            fidelity,
                            ..base.clone()
                        },
                        &scene,
                    )
                    .unwrap();
                    let hits = acc.find_intersections(&rays[..20]).unwrap();
                    let more = acc.find_intersections(&rays[20..]).unwrap();
                    out.push((hits, more, acc.stats()));
                }
                let ctx = format!("seed {seed} {preset} {algorithm}");
                assert_eq!(out[0].0, out[1].0, "{ctx}");
                assert_eq!(out[0].0, out[2].0, "{ctx}");
                assert_eq!(out[0].1, out[2].1, "{ctx}");
                let (at, lt) = (out[0].2.cycles as f64, out[1].2.cycles as f64);
                let bound = match preset.name() {
                    "seed-naive" | "pipelined" => 0.0,
                    _ => 0.05,
                };
                assert!((lt / at - 1.0).abs() <= bound, "{ctx}: at {at} lt {lt}");
                assert_eq!(out[0].2.intersection_tests, (n * 40) as u64, "{ctx}");
            }
        }
    }
}

/// Several rays in flight: the pipelined preset approaches one test per cycle, the answers
/// do not change, and each ray's answer still comes back in order.
#[test]
fn rays_in_flight_fill_the_pipeline() {
    let scene = [sphere(10.0, 2.0), plane_z(20.0)];
    let rays: Vec<Ray> = (0..200)
        .map(|i| Ray::new(DVec3::ZERO, DVec3::new(0.001 * f64::from(i % 7), 0.0, 1.0)))
        .collect();
    let mut blocking =
        Accelerator::elaborate(AccelConfig::new(Design::pipelined()), &scene).unwrap();
    let expected = blocking.find_intersections(&rays).unwrap();
    let mut deep = Accelerator::elaborate(
        AccelConfig {
            rays_in_flight: 64,
            link: modules::accel::LinkPreset::Pcie.params(),
            ..AccelConfig::new(Design::pipelined())
        },
        &scene,
    )
    .unwrap();
    assert_eq!(deep.find_intersections(&rays).unwrap(), expected);
    let (b, d) = (blocking.stats(), deep.stats());
    assert_eq!(b.intersection_tests, 400);
    // Blocking: one ray at a time, 50-60 cycles per ray of two tests.
    assert!(b.cycles_per_test.unwrap() > 25.0, "{b:?}");
    // 64 in flight over PCIe: the link is now the bottleneck (24-byte rays at 200 MB/s =
    // 120 ns = 24 cycles per ray at 200 MHz), far below the blocking figure.
    assert!(
        d.end_to_end_ns < b.end_to_end_ns / 10.0,
        "{} vs {}",
        d.end_to_end_ns,
        b.end_to_end_ns
    );
}

/// Recording covers only rays A..B; the trace has the probes the model declares.
#[test]
fn trace_rays_window() {
    let scene = [sphere(10.0, 2.0), plane_z(20.0)];
    let config = AccelConfig {
        trace_rays: Some(1..2),
        ..AccelConfig::new(Design::seed_parallel())
    };
    let mut acc = Accelerator::elaborate(config, &scene).unwrap();
    acc.find_intersections(&[ray_z(), ray_z(), ray_z()])
        .unwrap();
    let rec = acc.take_recorder().unwrap();
    assert!(!rec.records.is_empty());
    let names: std::collections::BTreeSet<&str> =
        rec.records.iter().map(|r| rec.source_name(r)).collect();
    for n in [
        "top.accel.cache.index",
        "top.accel.ray",
        "top.accel.object",
        "top.accel.best_t",
        "top.accel.hit",
        "top.accel.idfifo",
        "top.accel.pipe.sphere.s4.state",
        "top.accel.pipe.sphere.sqrt.busy",
        "top.accel.pipe.plane.div.busy",
        "top.accel.pipe.sphere.s5.in",
        "top.accel.rays",
        "top.accel.tests",
    ] {
        assert!(names.contains(n), "{n} missing from {names:?}");
    }
    // Only ray 1 was recorded: one ray slice.
    let rays = rec
        .records
        .iter()
        .filter(|r| {
            matches!(r.kind, tlm::trace::RecordKind::SliceBegin { .. })
                && rec.source_name(r) == "top.accel.rays"
        })
        .count();
    assert_eq!(rays, 1);
    // The tlm sinks take the model's names: VCD scopes from the hierarchy, Perfetto slices.
    let vcd = rec.to_vcd();
    assert!(
        vcd.contains("$scope module accel $end"),
        "{}",
        &vcd[..vcd.len().min(2000)]
    );
    assert!(vcd.contains(" busy $end"));
    let perfetto = rec.to_perfetto();
    assert!(perfetto.contains("ray 1 object 1"), "{perfetto}");
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("modules_accel_trace_one_ray", rec.to_text());
    });
}

/// What `rtaccel check` prints for the seed scene, and `rtaccel presets`. The snapshot pins
/// calibrated figures (the 32 and 44 DSP48E the unit sharing was chosen to give, the clocks,
/// the stage-3 split) next to predicted ones; each line says which it is.
#[test]
fn elaboration_and_presets_listing() {
    let w = modules::accel::workload::seed(4, 3);
    let acc = Accelerator::elaborate(AccelConfig::new(Design::seed_parallel()), &w.shapes).unwrap();
    let all = modules::accel::presets("q16.16".parse().unwrap(), modules::Algorithm::Textbook);
    // The designs generating rays on the host, then those with a camera unit, apart.
    let generates = |name: &str| {
        modules::accel::Design::preset(name).unwrap().ray_generation
            == modules::accel::RayGeneration::Accelerator
    };
    let list: String = all
        .iter()
        .filter(|p| !generates(p.name))
        .map(ToString::to_string)
        .collect();
    let raygen: String = all
        .iter()
        .filter(|p| generates(p.name))
        .map(ToString::to_string)
        .collect();
    assert!(!raygen.is_empty());
    // Both serialise for `rtaccel check --json` and `--stats`.
    let json = serde_json::to_string(acc.elaboration()).unwrap();
    assert!(
        json.contains(r#""preset":"seed-parallel""#) && json.contains(r#""dsp48e":44"#),
        "{json}"
    );
    let stats = serde_json::to_string(&acc.stats()).unwrap();
    assert!(
        stats.contains(r#""multipliers":11"#) && stats.contains(r#""clock_mhz":64.0"#),
        "{stats}"
    );
    insta::with_settings!({ snapshot_path => concat!(env!("CARGO_MANIFEST_DIR"), "/../snapshots"), prepend_module_to_snapshot => false }, {
        insta::assert_snapshot!("modules_accel_elaboration_seed_parallel", acc.elaboration().to_string());
        insta::assert_snapshot!("modules_accel_presets", list);
        insta::assert_snapshot!("modules_accel_presets_raygen", raygen);
    });
}

/// The seed workload (scaled to 64x48): `Lt` cycles within 1% of `At` for the blocking host,
/// for every preset, and the same answers.
#[test]
fn lt_within_one_percent_on_the_seed_workload() {
    let w = modules::accel::workload::seed(64, 48);
    for &preset in Design::presets() {
        let mut figures = Vec::new();
        for fidelity in [Fidelity::At, Fidelity::Lt] {
            let config = AccelConfig {
                fidelity,
                check_device: false,
                ..AccelConfig::new(preset)
            };
            let mut acc = Accelerator::elaborate(config, &w.shapes).unwrap();
            let answers: Vec<_> = w
                .batches
                .iter()
                .map(|b| acc.find_intersections(b).unwrap())
                .collect();
            figures.push((answers, acc.stats().cycles));
        }
        assert_eq!(figures[0].0, figures[1].0, "{preset}");
        let (at, lt) = (figures[0].1 as f64, figures[1].1 as f64);
        assert!((lt / at - 1.0).abs() <= 0.01, "{preset}: at {at} lt {lt}");
    }
}

/// Shared units are arbitrated: where two stages want the same unit in a cycle, one waits.
/// Spheres along the ray, all hit, robust algorithm (stage 3 uses both dot-product units in
/// sequence, stage 5 uses dot0, stage 2 both): `seed-shared` loses cycles to contention,
/// `seed-naive` (a unit per operation, the same stages) loses none.
#[test]
fn shared_units_cost_cycles() {
    let scene: Vec<Shape> = (0..6)
        .map(|i| sphere(10.0 + 5.0 * f64::from(i), 1.0))
        .collect();
    let rays: Vec<Ray> = (0..4).map(|_| ray_z()).collect();
    let mut figures = Vec::new();
    for preset in [Design::seed_shared(), Design::seed_naive()] {
        let config = AccelConfig {
            algorithm: modules::Algorithm::Robust,
            check_device: false,
            ..AccelConfig::new(preset)
        };
        let mut acc = Accelerator::elaborate(config, &scene).unwrap();
        acc.find_intersections(&rays).unwrap();
        let s = acc.stats();
        let contention: u64 = s
            .units
            .iter()
            .filter(|u| !u.name.ends_with("div") && !u.name.ends_with("sqrt"))
            .map(|u| u.contention_cycles)
            .sum();
        figures.push((s.cycles, contention));
    }
    let ((shared, c_shared), (naive, c_naive)) = (figures[0], figures[1]);
    assert!(c_shared > 0, "{figures:?}");
    assert_eq!(c_naive, 0, "{figures:?}");
    assert!(shared >= naive, "{figures:?}");
}

/// An empty scene: every ray misses at once (the ray register, then the answer), at every
/// fidelity; bad configuration values are errors, not panics.
#[test]
fn empty_scene_and_bad_config() {
    for fidelity in [Fidelity::At, Fidelity::Lt, Fidelity::Untimed] {
        let config = AccelConfig {
            fidelity,
            ..AccelConfig::new(Design::seed_parallel())
        };
        let mut acc = Accelerator::elaborate(config, &[]).unwrap();
        assert_eq!(
            acc.find_intersections(&[ray_z(), ray_z()]).unwrap(),
            vec![None, None]
        );
        let s = acc.stats();
        assert_eq!((s.rays, s.intersection_tests), (2, 0), "{fidelity}");
        if fidelity != Fidelity::Untimed {
            assert_eq!(s.cycles, 2, "{fidelity}");
        }
    }
    for bad in [
        AccelConfig {
            rays_in_flight: 0,
            ..AccelConfig::default()
        },
        AccelConfig {
            cache_capacity: 0,
            ..AccelConfig::default()
        },
        AccelConfig {
            id_fifo_capacity: Some(0),
            ..AccelConfig::default()
        },
        AccelConfig {
            fidelity: Fidelity::Lt,
            fault: Some(Fault::StalledFifo {
                fifo: "top.accel.idfifo".into(),
            }),
            ..AccelConfig::default()
        },
    ] {
        assert!(matches!(
            Accelerator::elaborate(bad, &[sphere(5.0, 1.0)]),
            Err(ElabError::Config(_))
        ));
    }
}

/// Cycles of one ray against one shape (seed-parallel, q16.16 textbook), at `At` (and `Lt`,
/// which `run` checks gives the same).
fn cycles_of(shape: Shape, ray: Ray) -> u64 {
    run(Design::seed_parallel(), &[shape], &[ray]).1
}

/// The datapath's own branch times a test. A q16.16 textbook test whose discriminant the
/// format misclassifies as negative (exact and f64 arithmetic hit) is timed as an s3 miss;
/// a test whose `c = m·m − r²` overflows is timed by the branch the saturated values took
/// (here the hit branch, where f64 misses at s3).
#[test]
fn tests_are_timed_by_the_datapaths_branch() {
    use modules::datapath::{reference, Counters, Datapath, Miss};
    use modules::Algorithm;
    let dp = Datapath::new("q16.16".parse().unwrap(), Algorithm::Textbook);
    // References: a hit (s5), a miss at s3 (negative discriminant), a miss at s4 (leaving
    // the sphere from its surface: both roots at or before t_min).
    let hit = cycles_of(sphere(10.0, 2.0), ray_z());
    let s3 = cycles_of(sphere(10.0, 2.0), Ray::new(DVec3::ZERO, DVec3::X));
    let s4 = cycles_of(sphere(0.0, 1.0), Ray::new(DVec3::Z, DVec3::Z));
    assert_eq!((hit, s3, s4), (43, 6, 42));
    let stage_cycles = |m: Option<Miss>| match m.map(Miss::stage) {
        None => hit,
        Some(3) => s3,
        _ => s4,
    };
    // Misclassified: a ray near the edge of a unit sphere 100 away off the axes (seeded
    // search; the rounded direction shortens b, and b² − c cancels below zero).
    let axis = DVec3::new(0.3, 0.2, 1.0).normalize();
    let (u, w) = (
        axis.cross(DVec3::X).normalize(),
        axis.cross(axis.cross(DVec3::X).normalize()),
    );
    let far = Shape::Sphere {
        center: axis * 100.0,
        radius: 1.0,
    };
    let mut rng = Rng::new(0x05ee_d0b1);
    let seed = rng.seed();
    let ray = (0..100_000)
        .map(|_| {
            let rho = rng.range(0.5, 1.0);
            let phi = rng.range(0.0, std::f64::consts::TAU);
            Ray::new(
                DVec3::ZERO,
                axis * 100.0 + u * (rho * phi.cos()) + w * (rho * phi.sin()),
            )
        })
        .find(|r| {
            let out = dp.test_outcome(r, &far, &mut Counters::default());
            reference(r, &far, Algorithm::Textbook).is_some()
                && out.miss == Some(Miss::NegativeDiscriminant)
        })
        .unwrap_or_else(|| panic!("seed {seed:#x}: no misclassified ray found"));
    assert_eq!(cycles_of(far, ray), s3, "seed {seed:#x}: {ray:?}");
    // Overflowing: c and b² saturate in q16.16 (a sphere 200 away); f64 misses at s3.
    let (shape, ray) = (
        sphere(200.0, 1.0),
        Ray::new(DVec3::ZERO, DVec3::new(0.02, 0.0, 1.0)),
    );
    let mut c = Counters::default();
    let out = dp.test_outcome(&ray, &shape, &mut c);
    assert!(c.overflows > 0, "{c:?}");
    assert!(reference(&ray, &shape, Algorithm::Textbook).is_none());
    assert_eq!(cycles_of(shape, ray), stage_cycles(out.miss), "{out:?}");
    assert_eq!(
        out.miss, None,
        "the saturated values take the hit branch: {out:?}"
    );
}

/// A random contention workload: 2 to `max_objects + 1` objects (85% spheres in front of
/// the origin, planes), `rays` rays towards them.
fn contention_workload(rng: &mut Rng, max_objects: u64, rays: usize) -> (Vec<Shape>, Vec<Ray>) {
    let n = 2 + rng.below(max_objects) as usize;
    let scene = (0..n)
        .map(|_| {
            if rng.unit() < 0.85 {
                Shape::Sphere {
                    center: rng.vec(10.0) + DVec3::new(0.0, 0.0, 15.0),
                    radius: rng.range(0.3, 2.5),
                }
            } else {
                Shape::Plane {
                    normal: rng.dir(),
                    distance: rng.range(-20.0, 20.0),
                }
            }
        })
        .collect();
    let rays = (0..rays)
        .map(|_| Ray::new(rng.vec(2.0), rng.vec(0.4) + DVec3::Z))
        .collect();
    (scene, rays)
}

/// `Lt`'s cycles against `At`'s on random contention workloads: up to 40 objects, several
/// rays in flight, every preset, both algorithms and links (seeded; the seed is in every
/// message). `Lt` follows `At`'s rules and FIFO back-pressure; the one difference left is
/// arbitration on a shared unit when a younger test's earlier request overlaps an older
/// test's later one (`At` serves the earlier request, `Lt` the older test; see
/// `modules::accel`).
#[test]
fn lt_cycles_follow_at_on_random_contention_workloads() {
    use modules::accel::LinkPreset;
    let mut worst = (0.0f64, String::new());
    for seed in 0..24u64 {
        let mut rng = Rng::new(seed);
        let (scene, rays) = contention_workload(&mut rng, 39, 64);
        let n = scene.len();
        let config = AccelConfig {
            algorithm: modules::Algorithm::ALL[rng.below(2) as usize],
            link: [LinkPreset::Scemi, LinkPreset::Pcie][rng.below(2) as usize].params(),
            rays_in_flight: [1, 8, 64][rng.below(3) as usize],
            check_device: false,
            ..AccelConfig::new(Design::presets()[rng.below(4) as usize])
        };
        let ctx = format!(
            "seed {seed}: {} objects, {} {} {} rays in flight {}",
            n, config.preset, config.algorithm, config.link, config.rays_in_flight
        );
        let mut out = Vec::new();
        for fidelity in [Fidelity::At, Fidelity::Lt] {
            let (hits, stats) = answers(
                AccelConfig {
                    fidelity,
                    ..config.clone()
                },
                &scene,
                &rays,
            );
            out.push((hits, stats.cycles));
        }
        assert_eq!(out[0].0, out[1].0, "{ctx}");
        let err = out[1].1 as f64 / out[0].1 as f64 - 1.0;
        println!(
            "{ctx}: at {} lt {} ({:+.3}%)",
            out[0].1,
            out[1].1,
            err * 100.0
        );
        if err.abs() > worst.0.abs() {
            worst = (err, ctx);
        }
    }
    println!("worst: {:+.3}% ({})", worst.0 * 100.0, worst.1);
    assert!(
        worst.0.abs() <= 0.05,
        "{:+.3}% at {}",
        worst.0 * 100.0,
        worst.1
    );
}

/// A format per signal group runs at every fidelity on the ObjectCache designs (spheres,
/// a triangle, a plane): the answers
/// are the per-signal datapath's own (every pair tested, nearest kept), the same at `at`,
/// `lt` and untimed; narrower units take fewer cycles than `q16.16` where a recurrence or a
/// product cascade shortens; a description with every group in `q16.16` is `q16.16`.
#[test]
fn per_signal_formats_run_at_every_fidelity() {
    use modules::format::{FixedFormat, FormatChoice};
    use modules::tuning::{MixedDatapath, Signal, SignalCounters, SignalFormat, SignalFormats};
    let mut narrow = SignalFormats::uniform(FixedFormat::Q16_16);
    for (s, i, f) in [
        (Signal::Dir, 2, 16),
        (Signal::Origin, 6, 14),
        (Signal::T, 8, 14),
        (Signal::Sqrt, 6, 14),
        (Signal::Point, 8, 12),
    ] {
        narrow.set(s, SignalFormat::new(i, f).unwrap());
    }
    let seed = 0x51_6e_a1u64;
    let mut rng = Rng::new(seed);
    let scene: Vec<Shape> = (0..6)
        .map(|k| match k {
            0..4 => random_sphere(&mut rng),
            4 => Shape::Triangle {
                p1: rng.vec(6.0),
                p2: rng.vec(6.0),
                p3: rng.vec(6.0),
            },
            _ => random_plane(&mut rng),
        })
        .collect();
    let rays: Vec<Ray> = (0..40)
        .map(|_| Ray::new(rng.vec(6.0), rng.vec(1.0).normalize()))
        .collect();
    for &preset in Design::presets() {
        for algorithm in modules::Algorithm::ALL {
            let ctx = format!("seed {seed:#x} {preset} {algorithm}");
            let dp = MixedDatapath::new(narrow, algorithm)
                .with_t_min(modules::datapath::DEPTH_TOLERANCE);
            let mut c = SignalCounters::default();
            let loaded: Vec<_> = scene.iter().map(|s| dp.load_shape(s, &mut c)).collect();
            let want: Vec<_> = rays
                .iter()
                .map(|r| {
                    let r = dp.load_ray(r, &mut c);
                    let mut best = None;
                    for (i, s) in loaded.iter().enumerate() {
                        if let Some(h) = dp.intersect(&r, s, &mut c) {
                            modules::accel::keep_nearest(&mut best, i as u32, h);
                        }
                    }
                    best
                })
                .collect();
            assert!(
                want.iter().any(Option::is_some),
                "{ctx}: no hits to compare"
            );
            let base = AccelConfig {
                algorithm,
                check_device: false,
                format: FormatChoice::Signals(narrow),
                ..AccelConfig::new(preset)
            };
            let mut cycles = Vec::new();
            for fidelity in [Fidelity::At, Fidelity::Lt, Fidelity::Untimed] {
                let mut acc = Accelerator::elaborate(
                    AccelConfig {
                        fidelity,
                        ..base.clone()
                    },
                    &scene,
                )
                .unwrap();
                assert_eq!(
                    acc.find_intersections(&rays).unwrap(),
                    want,
                    "{ctx} {fidelity}"
                );
                cycles.push(acc.stats().cycles);
            }
            let q16 = |format| {
                answers(
                    AccelConfig {
                        format,
                        ..base.clone()
                    },
                    &scene,
                    &rays,
                )
            };
            let (exact, exact_stats) = q16(FormatChoice::Exact("q16.16".parse().unwrap()));
            let (uniform, uniform_stats) = q16(FormatChoice::Signals(SignalFormats::uniform(
                FixedFormat::Q16_16,
            )));
            assert_eq!(uniform, exact, "{ctx}");
            assert_eq!(uniform_stats.cycles, exact_stats.cycles, "{ctx}");
            assert!(
                cycles[0] < exact_stats.cycles,
                "{ctx}: narrow {} cycles, q16.16 {}",
                cycles[0],
                exact_stats.cycles
            );
        }
    }
}

/// Per-signal formats run on every shipped design, its camera unit and its traversal unit
/// included: every group in `q16.16` gives `q16.16`'s answers, cycles and exceptions (the
/// camera unit's rays, host rays, shadow rays through the traversal unit), and a narrow
/// description runs and hits.
#[test]
fn per_signal_formats_run_on_every_design() {
    use modules::format::{FixedFormat, FormatChoice};
    use modules::geom::Camera;
    use modules::tuning::{Signal, SignalFormat, SignalFormats};
    let mut narrow = SignalFormats::uniform(FixedFormat::Q16_16);
    for (s, i, f) in [
        (Signal::Dir, 2, 16),
        (Signal::Box, 6, 10),
        (Signal::Inv, 10, 12),
        (Signal::Slab, 8, 12),
        (Signal::Camera, 2, 14),
        (Signal::Pixel, 8, 2),
        (Signal::View, 3, 14),
        (Signal::InvLength, 2, 16),
    ] {
        narrow.set(s, SignalFormat::new(i, f).unwrap());
    }
    let cam = Camera {
        location: DVec3::new(0.0, 1.0, -6.0),
        direction: DVec3::Z,
        right: DVec3::new(1.33, 0.0, 0.0),
        up: DVec3::Y,
        width: 16,
        height: 6,
    };
    let seed = 0x5e_6a_11u64;
    let mut rng = Rng::new(seed);
    let mut scene: Vec<Shape> = (0..12).map(|_| random_sphere(&mut rng)).collect();
    scene.push(Shape::Triangle {
        p1: DVec3::new(-3.0, -1.0, 4.0),
        p2: DVec3::new(3.0, -1.0, 4.0),
        p3: DVec3::new(0.0, 3.0, 5.0),
    });
    scene.push(random_plane(&mut rng));
    let rays: Vec<Ray> = (0..30)
        .map(|_| Ray::new(rng.vec(6.0), rng.vec(1.0).normalize()))
        .collect();
    let mut kinds = (0, 0);
    for &preset in Design::shipped() {
        let spec = preset.spec();
        kinds.0 += usize::from(spec.camera.is_some());
        kinds.1 += usize::from(spec.traversal.is_some());
        let run = |format| {
            let mut acc = Accelerator::elaborate(
                AccelConfig {
                    format,
                    check_device: false,
                    ..AccelConfig::new(preset)
                },
                &scene,
            )
            .unwrap_or_else(|e| panic!("seed {seed:#x} {preset}: {e}"));
            let mut out = Vec::new();
            if acc.generates_rays() {
                for j in [0, 3, 5] {
                    out.push(acc.find_primary_intersections(&cam, j).unwrap());
                }
            }
            out.push(acc.find_intersections(&rays).unwrap());
            let st = acc.stats();
            (out, st.cycles, st.counters, st.overflows_discarded)
        };
        let exact = run(FormatChoice::Exact("q16.16".parse().unwrap()));
        let uniform = run(FormatChoice::Signals(SignalFormats::uniform(
            FixedFormat::Q16_16,
        )));
        assert_eq!(uniform, exact, "seed {seed:#x} {preset}");
        let (answers, _, _, _) = run(FormatChoice::Signals(narrow));
        assert!(
            answers.iter().flatten().any(Option::is_some),
            "seed {seed:#x} {preset}: no hits"
        );
    }
    assert!(
        kinds.0 >= 1 && kinds.1 >= 1,
        "a camera design and a traversal design are shipped"
    );
}

/// The kernel's order within a delta cycle (`DeltaOrder`) changes no cycle, answer or stat of
/// the `At` and `Lt` models: every preset, both algorithms, several rays in flight, random
/// scenes with contention (seeded; the seed is in every message). A unit several stage
/// processes share is granted by test age, not by the order the kernel runs them in.
#[test]
fn cycles_do_not_depend_on_the_kernels_delta_order() {
    use tlm::DeltaOrder;
    for seed in 0..16u64 {
        let mut rng = Rng::new(0xDE17_A000 + seed);
        let (scene, rays) = contention_workload(&mut rng, 30, 48);
        let n = scene.len();
        let config = AccelConfig {
            algorithm: modules::Algorithm::ALL[rng.below(2) as usize],
            fidelity: [Fidelity::At, Fidelity::Lt][rng.below(2) as usize],
            rays_in_flight: [1, 8][rng.below(2) as usize],
            check_device: false,
            ..AccelConfig::new(Design::presets()[(seed % 4) as usize])
        };
        let ctx = format!(
            "seed {seed}: {n} objects, {} {} {:?}, {} rays in flight",
            config.preset, config.algorithm, config.fidelity, config.rays_in_flight
        );
        let run = |delta_order| {
            answers(
                AccelConfig {
                    delta_order,
                    ..config.clone()
                },
                &scene,
                &rays,
            )
        };
        let (as_made, reference) = (run(DeltaOrder::AsMade), run(DeltaOrder::Reference));
        assert_eq!(as_made.0, reference.0, "{ctx}");
        assert_eq!(as_made.1, reference.1, "{ctx}");
    }
}
