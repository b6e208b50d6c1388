//! Elaborations with a format per signal group: one format in every group elaborates every
//! shipped design as that format does (units, timing, block RAM, record and message sizes),
//! and widening one group of the camera unit or of the traversal unit moves that unit's
//! figures and nothing else.

use super::*;
use crate::accel::link::MessageSizes;
use crate::arith::format::FixedFormat;
use crate::arith::signals::{SignalFormat, SignalFormats};
use crate::tuning::cost::{tuned_resources, tuned_units};

const PATH_SETS: [[bool; 3]; 4] = [
    [true, true, true],
    [true, true, false],
    [true, false, false],
    [false, true, false],
];

/// What an elaboration's figures are, beyond the stage programs: every unit, the camera's
/// steps, the traversal unit's block RAM, slab latency, record and shadow-ray sizes.
#[allow(clippy::type_complexity)]
fn figures(
    m: &Micro,
) -> (
    Vec<UnitInfo>,
    Option<(Vec<Vec<OpT>>, Vec<Vec<OpT>>)>,
    Option<(u64, u64, u64, u32)>,
) {
    (
        m.all_units().cloned().collect(),
        m.camera.as_ref().map(|c| (c.first.clone(), c.next.clone())),
        m.traversal.as_ref().map(|t| {
            (
                t.bram_blocks,
                t.slab_latency,
                t.record_bytes,
                t.shadow_ray_bits,
            )
        }),
    )
}

/// The link's message sizes for `format` with triangles (`algorithm`) and the camera unit.
fn messages(format: TunedFormat, algorithm: Algorithm) -> MessageSizes {
    MessageSizes::of(format, 8)
        .with_triangles(format, 8, algorithm)
        .with_camera(format)
}

#[test]
fn uniform_formats_elaborate_as_the_uniform_design() {
    for &design in Design::shipped() {
        let dsp = design.device.dsp_kind;
        for ff in FixedFormat::ALL {
            let uniform = TunedFormat::Uniform(Format::Fixed(ff));
            let signals = TunedFormat::Signals(SignalFormats::uniform(ff));
            for alg in Algorithm::ALL {
                let what = format!("{} {ff} {alg}", design.spec().name);
                for paths in PATH_SETS {
                    let want = Micro::tuned(design, uniform, alg, paths, dsp);
                    let got = Micro::tuned(design, signals, alg, paths, dsp);
                    assert_eq!(figures(&got), figures(&want), "{what} {paths:?}");
                    assert_eq!(got.stages, want.stages, "{what} {paths:?}");
                    assert_eq!(
                        fit_per_device(design, signals, alg, paths),
                        fit_per_device(design, uniform, alg, paths),
                        "{what} {paths:?}"
                    );
                }
                assert_eq!(messages(signals, alg), messages(uniform, alg), "{what}");
            }
        }
    }
}

/// `base` with group `g` in `q26.24` (50 bits: a third DSP48E column of products).
fn widened(base: SignalFormats, g: Signal) -> SignalFormats {
    let mut f = base;
    f.set(g, SignalFormat::new(26, 24).unwrap());
    f
}

/// The units of `m` whose names start with `prefix`, and every other unit.
fn split<'a>(m: &'a Micro, prefix: &str) -> (Vec<&'a UnitInfo>, Vec<&'a UnitInfo>) {
    m.all_units().partition(|u| u.name.starts_with(prefix))
}

/// A unit's resources.
fn cost(u: &UnitInfo) -> (u32, u32, u32) {
    (u.dsp48e, u.luts, u.flip_flops)
}

/// Widening `g` from `base` on `design`: the units under `prefix` named in `moved` change
/// their resources (the others under `prefix` keep them), the units elsewhere, the stage
/// programs are unchanged, and the design's tuned resources grow. Returns the two
/// elaborations and whether the port widths `rtaccel tune` lists moved.
fn widen_moves_only(
    design: Design,
    base: SignalFormats,
    g: Signal,
    prefix: &str,
    moved: &[&str],
) -> (Micro, Micro, bool) {
    let alg = Algorithm::Textbook;
    let paths = [true, true, true];
    let dsp = design.device.dsp_kind;
    let wide = widened(base, g);
    let before = Micro::tuned(design, TunedFormat::Signals(base), alg, paths, dsp);
    let after = Micro::tuned(design, TunedFormat::Signals(wide), alg, paths, dsp);
    let (unit_before, rest_before) = split(&before, prefix);
    let (unit_after, rest_after) = split(&after, prefix);
    assert_eq!(rest_after, rest_before, "{g}: the units outside {prefix}");
    assert_eq!(after.stages, before.stages, "{g}: the stage programs");
    assert_eq!(unit_after.len(), unit_before.len());
    for (a, b) in unit_after.iter().zip(&unit_before) {
        let suffix = &a.name[prefix.len()..];
        if moved.iter().any(|m| suffix.starts_with(m)) {
            let (ca, cb) = (cost(a), cost(b));
            assert!(
                ca != cb && ca.0 >= cb.0 && ca.1 >= cb.1 && ca.2 >= cb.2,
                "{g}: {} should grow: {cb:?} -> {ca:?}",
                a.name
            );
        } else {
            assert_eq!(a, b, "{g}: {} should not move", a.name);
        }
    }
    let grown = tuned_resources(design, &wide, alg, paths);
    let was = tuned_resources(design, &base, alg, paths);
    assert!(
        grown != was && grown.dsp >= was.dsp && grown.luts >= was.luts,
        "{g}: what `rtaccel tune` costs: {was:?} -> {grown:?}"
    );
    let widths_of = |f: &SignalFormats| -> Vec<_> {
        tuned_units(design, f, alg, paths)
            .into_iter()
            .filter(|u| u.name.starts_with(prefix))
            .map(|u| u.widths)
            .collect()
    };
    let listed = widths_of(&wide) != widths_of(&base);
    (before, after, listed)
}

#[test]
fn a_camera_group_moves_the_camera_unit_and_nothing_else() {
    use Signal as G;
    let design = Design::preset("seed-raygen").unwrap();
    let base = SignalFormats::uniform(FixedFormat::Q16_16);
    let cases: [(Signal, &[&str]); 6] = [
        (G::Camera, &["dot"]),
        (G::Pixel, &["div"]),
        (G::Offset, &["dot", "div"]),
        (G::View, &["dot"]),
        (G::Length, &["div", "sqrt"]),
        (G::InvLength, &["dot", "div"]),
    ];
    for (g, moved) in cases {
        let (before, after, listed) = widen_moves_only(design, base, g, "top.accel.camera.", moved);
        assert!(listed, "{g}: the widths listed");
        let (cb, ca) = (before.camera.unwrap(), after.camera.unwrap());
        // A recurrence takes a step per bit of its quotient (`div`) or root (`sqrt`).
        let latency = |c: &CameraMicro, i: usize| c.units[i].latency_cycles;
        let div_slower = matches!(g, G::Offset | G::InvLength);
        let sqrt_slower = g == G::Length;
        assert_eq!(latency(&ca, 1) > latency(&cb, 1), div_slower, "{g}: div");
        assert_eq!(latency(&ca, 2) > latency(&cb, 2), sqrt_slower, "{g}: sqrt");
        assert_eq!(
            ca.next != cb.next,
            div_slower || sqrt_slower,
            "{g}: a ray's steps"
        );
        // The camera message carries the camera's vectors and the image size.
        let m = |f: SignalFormats| messages(TunedFormat::Signals(f), Algorithm::Textbook);
        let (mb, ma) = (m(base), m(widened(base, g)));
        assert_eq!(
            ma.camera_bits != mb.camera_bits,
            matches!(g, G::Camera | G::Pixel),
            "{g}: camera message"
        );
        assert_eq!(
            MessageSizes {
                camera_bits: None,
                ..ma
            },
            MessageSizes {
                camera_bits: None,
                ..mb
            },
            "{g}: the other messages"
        );
    }
}

#[test]
fn a_slab_group_moves_the_traversal_unit_and_nothing_else() {
    use Signal as G;
    let design = Design::preset("bvh").unwrap();
    let base = SignalFormats::uniform(FixedFormat::Q16_16);
    let cases: [(Signal, &[&str]); 3] = [
        (G::Box, &["slab"]),
        (G::Inv, &["recip", "slab"]),
        (G::Slab, &["slab"]),
    ];
    for (g, moved) in cases {
        let (before, after, listed) = widen_moves_only(design, base, g, "top.accel.trav.", moved);
        // `slab` holds no product's operand: its compares and registers moved.
        assert_eq!(listed, g != G::Slab, "{g}: the port widths listed");
        let (tb, ta) = (before.traversal.unwrap(), after.traversal.unwrap());
        assert_eq!(
            ta.units[0].latency_cycles > tb.units[0].latency_cycles,
            g == G::Inv,
            "{g}: the reciprocals take a step per bit of `inv`"
        );
        assert_eq!(
            ta.slab_latency > tb.slab_latency,
            matches!(g, G::Box | G::Inv),
            "{g}: the slab products' DSP48E cascade"
        );
        assert_eq!(
            ta.bram_blocks > tb.bram_blocks,
            g == G::Slab,
            "{g}: the stacks hold `slab` depths"
        );
        assert_eq!(
            (ta.record_bytes, ta.shadow_ray_bits),
            (tb.record_bytes, tb.shadow_ray_bits),
            "{g}: records and shadow rays hold no slab group"
        );
        let m = |f: SignalFormats| messages(TunedFormat::Signals(f), Algorithm::Robust);
        assert_eq!(m(widened(base, g)), m(base), "{g}: the link's messages");
    }
}

#[test]
fn records_shadow_rays_and_messages_take_their_groups_widths() {
    use Signal as G;
    let design = Design::preset("bvh").unwrap();
    let dsp = design.device.dsp_kind;
    let base = SignalFormats::uniform(FixedFormat::Q16_16);
    let tm = |f: SignalFormats| {
        Micro::tuned(
            design,
            TunedFormat::Signals(f),
            Algorithm::Textbook,
            [true, true, false],
            dsp,
        )
        .traversal
        .unwrap()
    };
    let t0 = tm(base);
    assert_eq!((t0.record_bytes, t0.shadow_ray_bits), (32, 224));
    // Four 48-bit shape words and the id: 28 bytes, a record of 32.
    let mut f = base;
    f.set(G::Shape, SignalFormat::new(24, 24).unwrap());
    assert_eq!(tm(f).record_bytes, 32);
    // Four 64-bit words: 36 bytes, a record of 48.
    f.set(G::Shape, SignalFormat::new(32, 32).unwrap());
    assert_eq!(tm(f).record_bytes, 48);
    // A queued or shadow ray: three origin, three dir and one t word.
    let mut f = base;
    f.set(G::T, SignalFormat::new(24, 24).unwrap());
    assert_eq!(tm(f).shadow_ray_bits, 256);
    assert!(tm(f).bram_blocks >= t0.bram_blocks);
    // A textbook triangle's message: ten shape words, three normal words, its axis.
    let mut f = base;
    f.set(G::Normal, SignalFormat::new(24, 24).unwrap());
    let m = messages(TunedFormat::Signals(f), Algorithm::Textbook);
    assert_eq!(
        m.triangle_bits,
        Some((2 + 8 + 10 * 32 + 3 * 48u32).div_ceil(32) * 32)
    );
    // A camera message: location in origin, three vectors in camera, the size in pixel.
    let mut f = base;
    f.set(G::Camera, SignalFormat::new(4, 20).unwrap());
    f.set(G::Pixel, SignalFormat::new(12, 4).unwrap());
    let m = messages(TunedFormat::Signals(f), Algorithm::Textbook);
    assert_eq!(
        m.camera_bits,
        Some((3 * 32 + 9 * 24 + 2 * 16u32).div_ceil(32) * 32)
    );
}

#[test]
fn every_unit_has_its_widths() {
    let f = SignalFormats::uniform(FixedFormat::Q16_16);
    for &design in Design::shipped() {
        for alg in Algorithm::ALL {
            for paths in PATH_SETS {
                let m = Micro::new(design, Format::Fixed(FixedFormat::Q16_16), alg, paths);
                let names: Vec<String> = m.all_units().map(|u| u.name.clone()).collect();
                let widths: Vec<String> = unit_widths(design.spec(), &f, alg, paths.into())
                    .into_iter()
                    .map(|(n, _)| n)
                    .collect();
                assert_eq!(widths, names, "{} {alg} {paths:?}", design.spec().name);
            }
        }
    }
}
