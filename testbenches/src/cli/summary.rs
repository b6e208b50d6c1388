//! The summary table printed after a render: the seed's figures beside this run's.

use crate::job::JobStats;
use crate::numbers::group_digits;

/// The summary table printed after a render: the seed's figures beside this run's.
pub fn summary(s: &JobStats) -> String {
    let ns = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1} ns"));
    let row = |t: &mut String, what: &str, seed: &str, this: &str| {
        t.push_str(&format!("{what:<32}{seed:>14}{this:>16}\n"));
    };
    let clock = s
        .clock_mhz
        .map_or("no timing closure".to_string(), |c| format!("{c} MHz"));
    let mut t = String::new();
    t.push_str(&format!(
        "{} {}x{}: preset {} ({clock}, {}), {} {}, link {}, {} ray(s) in flight\n",
        s.scene,
        s.width,
        s.height,
        s.preset,
        s.fidelity,
        s.format,
        s.algorithm,
        s.link,
        s.rays_in_flight
    ));
    row(&mut t, "", "seed (2010)", "this run");
    row(
        &mut t,
        "intersection tests",
        &group_digits(s.seed.intersection_tests),
        &group_digits(s.intersection_tests),
    );
    if s.host_tests > 0 {
        // Only for scenes with objects the accelerator has no path for (the seed's scenes
        // print as they always did).
        row(&mut t, "host tests (f64)", "-", &group_digits(s.host_tests));
        let share = s
            .accelerated_share
            .map_or("-".to_string(), |v| format!("{:.1}%", 100.0 * v));
        row(&mut t, "accelerated share of tests", "100%", &share);
    }
    row(
        &mut t,
        "rays (primary + shadow)",
        "-",
        &group_digits(s.rays),
    );
    row(
        &mut t,
        "software ns per test (f64)",
        &ns(Some(s.seed.software_ns_per_test)),
        &ns(s.wall.software_ns_per_test),
    );
    row(
        &mut t,
        "accelerator ns per test",
        &ns(Some(s.seed.accelerator_ns_per_test)),
        &ns(s.ns_per_test),
    );
    row(
        &mut t,
        "end-to-end ns per test (+link)",
        "-",
        &ns(s.end_to_end_ns_per_test),
    );
    row(
        &mut t,
        "cycles per test",
        "-",
        &s.cycles_per_test
            .map_or("-".to_string(), |c| format!("{c:.3}")),
    );
    let seed_dsp = modules::accel::Design::preset(&s.preset)
        .ok()
        .and_then(|d| d.seed_multipliers())
        .map_or("-".to_string(), |n| n.to_string());
    row(
        &mut t,
        "DSP48E slices (multipliers)",
        &seed_dsp,
        &format!("{} ({})", s.dsp48e, s.multipliers),
    );
    row(
        &mut t,
        "link utilisation",
        "-",
        &format!("{:.1}%", s.link_utilisation * 100.0),
    );
    let psnr = s
        .psnr_db_vs_f64
        .map_or("identical".to_string(), |p| format!("{p:.2} dB"));
    row(&mut t, "PSNR vs f64", "-", &psnr);
    row(
        &mut t,
        "pixels differing vs f64",
        "-",
        &group_digits(s.pixels_differing_vs_f64),
    );
    row(
        &mut t,
        "pixels touched: overflow/invalid",
        "-",
        &format!(
            "{}/{}",
            s.pixels_touched_by_overflow, s.pixels_touched_by_invalid
        ),
    );
    row(
        &mut t,
        "simulation wall time",
        "-",
        &format!("{:.3} s", s.sim_wall_s),
    );
    t
}
