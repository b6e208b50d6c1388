//! Writes a generated scene to stdout: `scenes/many.pov` without an argument,
//! `scenes/many-1k.pov`, `scenes/many-10k.pov` or the 100,000-sphere scene with `1k`, `10k` or
//! `100k`:
//!
//! ```sh
//! cargo run -p testbenches --example gen_many > scenes/many.pov
//! cargo run -p testbenches --example gen_many -- 1k > scenes/many-1k.pov
//! cargo run -p testbenches --example gen_many -- 10k > scenes/many-10k.pov
//! ```
//!
//! Any count: `--spheres N` places `N` spheres as `scenes/many.pov` places its 250 (on its 20-unit
//! square, with its seed); `--field N` as the fields place theirs (at their spacing, the field's
//! side growing with `N`, with their seed); `--cloud N` scatters `N` spheres of mixed sizes
//! through a cube (`testbenches::scenes::cloud_of_spheres`).
#![forbid(unsafe_code)]

use std::io::Write;

use testbenches::scenes::{
    cloud_of_spheres, field, field_of_spheres, many_spheres, CLOUD_SEED, FIELDS, FIELD_SEED,
    MANY_SEED, MANY_SPHERES,
};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text = match args.as_slice() {
        [] => many_spheres(MANY_SPHERES, MANY_SEED),
        [size] => match field(&format!("many-{size}")) {
            Some(text) => text,
            None => usage(&format!("unknown size `{size}`")),
        },
        [kind, n] if ["--spheres", "--field", "--cloud"].contains(&kind.as_str()) => {
            match n.parse::<usize>() {
                Ok(n) if (1..=10_000_000).contains(&n) => match kind.as_str() {
                    "--spheres" => many_spheres(n, MANY_SEED),
                    "--field" => field_of_spheres(n, FIELD_SEED),
                    _ => cloud_of_spheres(n, CLOUD_SEED),
                },
                _ => usage(&format!("bad count `{n}` (1 to 10,000,000)")),
            }
        }
        _ => usage("expected at most one size, or --spheres N, --field N or --cloud N"),
    };
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        eprintln!("gen_many: writing the scene: {e}");
        std::process::exit(1);
    }
}

fn usage(problem: &str) -> ! {
    let sizes: Vec<&str> = FIELDS
        .iter()
        .map(|(n, _, _)| n.trim_start_matches("many-"))
        .collect();
    eprintln!(
        "gen_many: {problem}\nusage: gen_many [{}]  (no argument: scenes/many.pov)\n       \
         gen_many --spheres N  (N spheres as scenes/many.pov places them, its seed)\n       \
         gen_many --field N  (N spheres on the fields' grid, their seed)\n       \
         gen_many --cloud N  (N spheres of mixed sizes scattered through a cube)",
        sizes.join("|")
    );
    std::process::exit(2);
}
