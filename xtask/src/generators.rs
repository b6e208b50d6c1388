//! The registry of generators: NAME -> the text of a section, or the files of a directory.
//! Every figure comes from running `rtaccel` (and the `psnr` example) on the committed scenes;
//! nothing is typed in. Wall-clock figures are masked or left out, so every generated text is
//! the same on every run of the same code.

use crate::tools::{Error, Render, Tools};

/// What a generator makes.
pub enum Make {
    /// The body of every section named after the generator (Markdown, without the prefix).
    Section(fn(&Tools) -> Result<String, Error>),
    /// Files of a directory of the repository.
    Files {
        /// The directory, relative to the repository root.
        dir: &'static str,
        /// The files.
        make: fn(&Tools) -> Result<Vec<GenFile>, Error>,
    },
}

/// A generated file.
pub struct GenFile {
    /// File name inside the generator's directory.
    pub name: &'static str,
    /// Contents.
    pub bytes: Vec<u8>,
    /// Whether `--check` compares it (false for wall-clock figures and for plots, whose text
    /// depends on the machine's fonts).
    pub checked: bool,
}

/// One entry of the registry.
pub struct Generator {
    /// Name used in the markers.
    pub name: &'static str,
    /// What it generates (for `cargo xtask docs --list`).
    pub what: &'static str,
    /// How.
    pub make: Make,
}

/// Every generator, in the order they run.
pub const REGISTRY: &[Generator] = &[
    Generator {
        name: "sample-run",
        what: "stdout of `rtaccel` with no arguments (the default job), wall-clock values masked",
        make: Make::Section(sample_run),
    },
    Generator {
        name: "default-choice",
        what: "q16.16 and auto formats, textbook and robust, on five scenes (the defaults' table)",
        make: Make::Section(default_choice),
    },
    Generator {
        name: "povray",
        what: "the f64 path against the committed POV-Ray 3.7 renders at 320x240",
        make: Make::Section(povray),
    },
    Generator {
        name: "scenes",
        what: "each scene: objects, intersection tests at 320x240, PSNR against POV-Ray 3.7",
        make: Make::Section(scenes),
    },
    Generator {
        name: "report-seed",
        what: "docs/report-seed/: `rtaccel report scenes/seed.pov --size 320x240`",
        make: Make::Files {
            dir: "docs/report-seed",
            make: report_seed_files,
        },
    },
    Generator {
        name: "report-seed-at",
        what: "the at rows and the seed rows of docs/report-seed/report.md's table",
        make: Make::Section(report_seed_at),
    },
    Generator {
        name: "report-seed-pareto",
        what: "the Pareto front of docs/report-seed/report.md",
        make: Make::Section(report_seed_pareto),
    },
    Generator {
        name: "contention",
        what: "lt's cycles against at's on the contention workload (`rtaccel report --contention`'s contention.md)",
        make: Make::Section(contention),
    },
    Generator {
        name: "verify",
        what: "`rtaccel verify --seed 7 --rays 3000`",
        make: Make::Section(|t| {
            Ok(fenced(
                "text",
                &t.rtaccel_ok(&["verify", "--seed", "7", "--rays", "3000"])?,
            ))
        }),
    },
    Generator {
        name: "verify-mutants",
        what: "`rtaccel verify --list-mutants`",
        make: Make::Section(|t| Ok(fenced("text", &t.rtaccel_ok(&["verify", "--list-mutants"])?))),
    },
    Generator {
        name: "verify-mutants-bvh",
        what: "`rtaccel verify --list-mutants --preset bvh`",
        make: Make::Section(|t| {
            Ok(fenced(
                "text",
                &t.rtaccel_ok(&["verify", "--list-mutants", "--preset", "bvh"])?,
            ))
        }),
    },
    Generator {
        name: "verify-figures",
        what: "the regression's figures at seed 7 per design and format (`rtaccel verify`)",
        make: Make::Section(verify_figures),
    },
    Generator {
        name: "bvh-sizes",
        what: "the hierarchy's nodes and memory image on the many-sphere scenes (`rtaccel check --preset bvh`)",
        make: Make::Section(bvh_sizes),
    },
    Generator {
        name: "stats-json",
        what: "the --stats JSON of the default job, wall-clock values masked",
        make: Make::Section(stats_json),
    },
    Generator {
        name: "intersect-example",
        what: "`rtaccel intersect` on a sphere and a plane, in f64 and q16.16",
        make: Make::Section(intersect_example),
    },
    Generator {
        name: "exit-status",
        what: "what rtaccel prints and returns for a bad scene, a bad option, a preset that does not fit and a deadlock",
        make: Make::Section(exit_status),
    },
    Generator {
        name: "check-seed",
        what: "`rtaccel check scenes/seed.pov`",
        make: Make::Section(check_seed),
    },
    Generator {
        name: "presets",
        what: "`rtaccel presets`",
        make: Make::Section(presets),
    },
    Generator {
        name: "design-exploration",
        what: "the seed's design exploration (designs/*.toml) on scenes/seed.pov at 320x240, at",
        make: Make::Section(design_exploration),
    },
    Generator {
        name: "design-triangles",
        what: "every shipped design with triangles: scenes/mesh.pov against scenes/seed.pov at 80x60, lt",
        make: Make::Section(design_triangles),
    },
    Generator {
        name: "help",
        what: "`rtaccel --help`",
        make: Make::Section(|t| help(t, &[])),
    },
    Generator {
        name: "help-render",
        what: "`rtaccel render --help`",
        make: Make::Section(|t| help(t, &["render"])),
    },
    Generator {
        name: "help-check",
        what: "`rtaccel check --help`",
        make: Make::Section(|t| help(t, &["check"])),
    },
    Generator {
        name: "help-presets",
        what: "`rtaccel presets --help`",
        make: Make::Section(|t| help(t, &["presets"])),
    },
    Generator {
        name: "help-intersect",
        what: "`rtaccel intersect --help`",
        make: Make::Section(|t| help(t, &["intersect"])),
    },
    Generator {
        name: "help-verify",
        what: "`rtaccel verify --help`",
        make: Make::Section(|t| help(t, &["verify"])),
    },
    Generator {
        name: "help-report",
        what: "`rtaccel report --help`",
        make: Make::Section(|t| help(t, &["report"])),
    },
    Generator {
        name: "tune-scenes",
        what: "`rtaccel tune` on the shipped scenes at 160x120 (seed-parallel, robust, 50 dB): q16.16, the cheapest uniform format meeting the target, the choice",
        make: Make::Section(tune_scenes),
    },
    Generator {
        name: "help-tune",
        what: "`rtaccel tune --help`",
        make: Make::Section(|t| help(t, &["tune"])),
    },
    Generator {
        name: "help-mesh2",
        what: "`rtaccel mesh2 --help`",
        make: Make::Section(|t| help(t, &["mesh2"])),
    },
];

/// The generator named `name`.
pub fn find(name: &str) -> Option<&'static Generator> {
    REGISTRY.iter().find(|g| g.name == name)
}

/// The scenes of the tables, in order.
pub const SCENES: &[&str] = &[
    "seed", "spheres", "far", "grazing", "many", "features", "shapes", "mesh",
];

/// A fenced block. Always with a language: in a Rust doc comment an untagged block would be
/// compiled as a doctest.
fn fenced(lang: &str, body: &str) -> String {
    format!("```{lang}\n{}\n```\n", body.trim_end())
}

/// Thousands separators, as rtaccel prints them.
fn digits(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn num(stats: &serde_json::Value, key: &str) -> Result<f64, Error> {
    stats[key]
        .as_f64()
        .ok_or_else(|| format!("the stats JSON has no number `{key}`"))
}

fn int(stats: &serde_json::Value, key: &str) -> Result<u64, Error> {
    stats[key]
        .as_u64()
        .ok_or_else(|| format!("the stats JSON has no integer `{key}`"))
}

fn ok(r: Result<Render, String>, what: &str) -> Result<Render, Error> {
    r.map_err(|e| format!("rtaccel render {what} failed: {e}"))
}

/// Labels of the render summary's wall-clock lines.
const WALL_LINES: &[&str] = &["software ns per test (f64)", "simulation wall time"];

/// The summary with the wall-clock values (the last column of the [`WALL_LINES`]) replaced by
/// `(wall clock)`, right-aligned with the other rows of the table; and how many lines it
/// masked.
fn mask_wall(stdout: &str) -> (String, usize) {
    let is_wall = |l: &str| WALL_LINES.iter().any(|w| l.starts_with(w));
    // The right edge of the table: its other rows (columns are separated by 2+ spaces).
    let edge = stdout
        .lines()
        .filter(|l| !is_wall(l) && l.trim().contains("  "))
        .map(|l| l.trim_end().len())
        .max()
        .unwrap_or(0);
    let mut out = String::new();
    let mut masked = 0;
    for line in stdout.lines() {
        match line.trim_end().rfind("  ") {
            Some(gap) if is_wall(line) => {
                // Keep the label and seed columns; the value starts after the last gap.
                let keep = line[..gap].trim_end();
                let width = edge
                    .saturating_sub(keep.len())
                    .max(2 + "(wall clock)".len());
                out.push_str(&format!("{keep}{:>width$}", "(wall clock)"));
                masked += 1;
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    (out, masked)
}

/// The runs of [`verify_figures`]: the arguments after `rtaccel verify`.
const VERIFY_RUNS: &[&[&str]] = &[
    &["--seed", "7", "--rays", "3000"],
    &["--preset", "seed-naive", "--seed", "7", "--rays", "3000"],
    &["--preset", "seed-shared", "--seed", "7", "--rays", "3000"],
    &["--preset", "pipelined", "--seed", "7", "--rays", "3000"],
    &["--preset", "seed-unsplit", "--seed", "7", "--rays", "3000"],
    &[
        "--preset",
        "seed-lean-link",
        "--seed",
        "7",
        "--rays",
        "3000",
    ],
    &[
        "--preset",
        "seed-in-flight",
        "--seed",
        "7",
        "--rays",
        "3000",
    ],
    &["--preset", "seed-raygen", "--seed", "7", "--rays", "3000"],
    &["--preset", "bvh", "--seed", "7", "--rays", "3000"],
    &[
        "--preset", "bvh", "--format", "f32", "--seed", "7", "--rays", "3000",
    ],
];

/// A table of the regression's figures, one run a row, read from what `rtaccel verify`
/// prints (its first line and its coverage line).
fn verify_figures(t: &Tools) -> Result<String, Error> {
    let mut s = String::from(
        "| `rtaccel verify` | rays | tests | scenes | trace records monitored | bins hit | bins ignored |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    for args in VERIFY_RUNS {
        let mut all = vec!["verify"];
        all.extend_from_slice(args);
        let out = t.rtaccel_ok(&all)?;
        let first = out.lines().next().unwrap_or_default();
        let figures = first
            .split_once(": ")
            .map(|(_, f)| f)
            .ok_or_else(|| format!("rtaccel {}: no figures in `{first}`", all.join(" ")))?;
        let n: Vec<u64> = figures
            .split(", ")
            .filter_map(|f| f.split_whitespace().next()?.parse().ok())
            .collect();
        let cov = out
            .lines()
            .find_map(|l| l.strip_prefix("coverage: "))
            .ok_or_else(|| format!("rtaccel {}: no coverage line", all.join(" ")))?;
        // "H of C bins hit (P%), I ignored"
        let w: Vec<&str> = cov.split_whitespace().collect();
        if n.len() != 4 || w.len() < 7 {
            return Err(format!(
                "rtaccel {}: unexpected summary `{first}` / `{cov}`",
                all.join(" ")
            ));
        }
        s += &format!(
            "| `{}` | {} | {} | {} | {} | {} of {} | {} |\n",
            args.join(" "),
            digits(n[0]),
            digits(n[1]),
            digits(n[2]),
            digits(n[3]),
            w[0],
            w[2],
            w[6]
        );
    }
    Ok(s)
}

fn sample_run(t: &Tools) -> Result<String, Error> {
    // The default job, run where a user runs it: a checkout with scenes/seed.pov and no out/.
    let dir = t.fresh_dir("sample-run")?;
    std::fs::create_dir_all(dir.join("scenes")).map_err(|e| e.to_string())?;
    std::fs::copy(t.root.join("scenes/seed.pov"), dir.join("scenes/seed.pov"))
        .map_err(|e| format!("scenes/seed.pov: {e}"))?;
    let r = t.exec(&t.rtaccel, &[], &dir)?;
    if r.status != Some(0) {
        return Err(format!("rtaccel (no arguments) failed: {}", r.stderr));
    }
    let (text, masked) = mask_wall(&r.stdout);
    if masked != WALL_LINES.len() {
        return Err(format!(
            "masked {masked} wall-clock lines of the summary, expected {}: update WALL_LINES\n{}",
            WALL_LINES.len(),
            r.stdout
        ));
    }
    Ok(fenced("text", &format!("$ cargo run --release\n{text}")))
}

fn stats_json(t: &Tools) -> Result<String, Error> {
    let r = ok(t.render("scenes/seed.pov", &[])?, "scenes/seed.pov")?;
    let mut out = String::new();
    let mut in_wall = false;
    // The JSON as written (keys in the file's order), wall-clock values masked.
    for line in r.stats_text.lines() {
        let key = line.trim_start().split('"').nth(1).unwrap_or("");
        let masked = if line.trim_start().starts_with("\"sim_wall_s\"") {
            Some(line.split(':').next().unwrap_or(line).to_string() + ": \"(wall clock)\",")
        } else if in_wall && line.contains(':') {
            let comma = if line.trim_end().ends_with(',') {
                ","
            } else {
                ""
            };
            Some(format!(
                "{}: \"(wall clock)\"{comma}",
                line.split(':').next().unwrap_or(line)
            ))
        } else {
            None
        };
        if key == "wall" && line.trim_end().ends_with('{') {
            in_wall = true;
            out.push_str(line);
        } else if in_wall && line.trim_start().starts_with('}') {
            in_wall = false;
            out.push_str(line);
        } else {
            out.push_str(masked.as_deref().unwrap_or(line));
        }
        out.push('\n');
    }
    Ok(fenced("json", &out))
}

fn default_choice(t: &Tools) -> Result<String, Error> {
    let mut out = String::from(
        "| scene | algorithm | format | PSNR dB | pixels differing | misclassified | overflow pixels | ns / test |\n\
         |---|---|---|---:|---:|---:|---:|---:|\n",
    );
    for scene in ["seed", "spheres", "far", "grazing", "features"] {
        let path = format!("scenes/{scene}.pov");
        for alg in ["textbook", "robust"] {
            let check = t.rtaccel_ok(&["check", &path, "--algorithm", alg])?;
            let prefix = format!("range rule ({alg}) for the measured ray origins: ");
            let auto = check
                .lines()
                .find_map(|l| l.strip_prefix(&prefix))
                .ok_or_else(|| format!("rtaccel check {path} printed no `{prefix}`"))?
                .to_string();
            let row = |format: &str, r: &Render| -> Result<String, Error> {
                let s = &r.stats;
                let psnr = match s["psnr_db_vs_f64"].as_f64() {
                    Some(db) => format!("{db:.1}"),
                    None => "identical".to_string(),
                };
                Ok(format!(
                    "| {scene} | {alg} | {format} | {psnr} | {} | {} | {} | {:.1} |\n",
                    int(s, "pixels_differing_vs_f64")?,
                    int(s, "misclassified_primary_hits")?,
                    int(s, "pixels_touched_by_overflow")?,
                    num(s, "ns_per_test")?
                ))
            };
            let q = ok(
                t.render(&path, &["--format", "q16.16", "--algorithm", alg])?,
                &path,
            )?;
            if auto == "q16.16" {
                out.push_str(&row("q16.16 (= range rule)", &q)?);
                continue;
            }
            out.push_str(&row("q16.16", &q)?);
            match t.render(&path, &["--format", &auto, "--algorithm", alg])? {
                Ok(r) => out.push_str(&row(&format!("range rule: {auto}"), &r)?),
                Err(msg) => {
                    let dsp = msg
                        .split("need ")
                        .nth(1)
                        .and_then(|s| s.split(' ').next())
                        .filter(|_| msg.contains("does not fit"))
                        .ok_or_else(|| format!("rtaccel render {path} --format {auto}: {msg}"))?;
                    out.push_str(&format!(
                        "| {scene} | {alg} | range rule: {auto}, {dsp} DSP48E, does not fit | | | | | |\n"
                    ));
                }
            }
        }
    }
    Ok(out)
}

/// The f64 render of a scene at 320x240 against POV-Ray's: (stats, PSNR dB or identical,
/// pixels differing).
fn against_povray(t: &Tools, scene: &str) -> Result<(Render, Option<f64>, u64), Error> {
    let path = format!("scenes/{scene}.pov");
    let r = ok(
        t.render(
            &path,
            &["--format", "f64", "--fidelity", "untimed", "--allow-unfit"],
        )?,
        &path,
    )?;
    // The model in f64 draws the f64 path's picture; say so rather than assume it.
    if int(&r.stats, "pixels_differing_vs_f64")? != 0 {
        return Err(format!(
            "{path}: the f64 model render differs from the f64 path; compare the path itself"
        ));
    }
    let pov = t.root.join(format!("scenes/povray/{scene}-320x240.png"));
    let (db, px) = t.psnr(&r.png, &pov)?;
    Ok((r, db, px))
}

fn psnr_cell(db: Option<f64>) -> String {
    db.map_or("identical".to_string(), |d| format!("{d:.2} dB"))
}

fn povray(t: &Tools) -> Result<String, Error> {
    let mut out =
        String::from("| scene | PSNR vs POV-Ray 3.7 | pixels differing |\n|---|---:|---:|\n");
    for s in SCENES {
        let (_, db, px) = against_povray(t, s)?;
        out.push_str(&format!("| `{s}.pov` | {} | {px} |\n", psnr_cell(db)));
    }
    Ok(out)
}

fn scenes(t: &Tools) -> Result<String, Error> {
    let mut out = String::from(
        "| file | objects | intersection tests at 320x240 (f64) | PSNR vs POV-Ray 3.7 | pixels differing |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for s in SCENES {
        let (r, db, px) = against_povray(t, s)?;
        let tests = int(&r.stats, "intersection_tests")?;
        let mut cell = digits(tests);
        if *s == "seed" {
            let seed = r.stats["seed"]["intersection_tests"]
                .as_u64()
                .ok_or("the stats JSON has no seed.intersection_tests")?;
            let rel = (tests as f64 - seed as f64) / seed as f64 * 100.0;
            cell.push_str(&format!(" (the seed: {}, {rel:+.2}%)", digits(seed)));
        }
        out.push_str(&format!(
            "| `{s}.pov` | {} | {cell} | {} | {px} |\n",
            int(&r.stats, "objects")?,
            psnr_cell(db)
        ));
    }
    Ok(out)
}

/// Files of the seed report: the deterministic ones are checked.
fn report_seed_files(t: &Tools) -> Result<Vec<GenFile>, Error> {
    let dir = t.report_seed()?;
    let files = [
        ("report.md", true),
        ("report.csv", true),
        ("error-vs-speed.png", false),
        ("rows.json", false),
        ("wall.md", false),
        ("wall.csv", false),
        ("speed-vs-timing-error.png", false),
    ];
    files
        .iter()
        .map(|&(name, checked)| {
            let p = dir.join(name);
            let bytes = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            Ok(GenFile {
                name,
                bytes,
                checked,
            })
        })
        .collect()
}

fn report_seed_md(t: &Tools) -> Result<String, Error> {
    let p = t.report_seed()?.join("report.md");
    std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
}

/// The contention workload's table: `rtaccel report --contention` beside a one-row sweep
/// (the sweep is the command's; only contention.md is read).
fn contention(t: &Tools) -> Result<String, Error> {
    let dir = t.fresh_dir("contention")?;
    let d = dir.display().to_string();
    t.rtaccel_ok(&[
        "report",
        "scenes/seed.pov",
        "--size",
        "8x6",
        "--formats",
        "q16.16",
        "--presets",
        "seed-parallel",
        "--fidelities",
        "at",
        "--contention",
        "--out",
        &d,
    ])?;
    let p = dir.join("contention.md");
    std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
}

fn report_seed_at(t: &Tools) -> Result<String, Error> {
    at_rows(&report_seed_md(t)?)
}

/// The header, the at rows and the seed rows of a report.md's table.
fn at_rows(md: &str) -> Result<String, Error> {
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    if table.len() < 3 {
        return Err("report.md has no table".to_string());
    }
    let mut out = format!("{}\n{}\n", table[0], table[1]);
    for row in &table[2..] {
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        if cells.get(5) == Some(&"at") || cells.get(1).is_some_and(|c| c.starts_with("seed:")) {
            out.push_str(row);
            out.push('\n');
        }
    }
    Ok(out)
}

fn report_seed_pareto(t: &Tools) -> Result<String, Error> {
    pareto_list(&report_seed_md(t)?)
}

/// The Pareto front list of a report.md.
fn pareto_list(md: &str) -> Result<String, Error> {
    // The list: a line "Pareto front ...:" followed by "- " items.
    let mut lines = md
        .lines()
        .skip_while(|l| !(l.starts_with("Pareto front") && l.ends_with(':')));
    let title = lines.next().ok_or("report.md has no Pareto front list")?;
    let mut out = format!("{title}\n");
    let mut items = 0;
    for line in lines {
        if line.starts_with("- ") {
            items += 1;
        } else if items > 0 {
            break;
        }
        out.push_str(line);
        out.push('\n');
    }
    if items == 0 {
        return Err("report.md's Pareto front list is empty".to_string());
    }
    Ok(out)
}

fn intersect_example(t: &Tools) -> Result<String, Error> {
    let runs: [&[&str]; 3] = [
        &["intersect", "--ray", "0,0,0,0,0,1", "--sphere", "0,0,10,2"],
        &[
            "intersect",
            "--ray",
            "0,0,0,0,0,1",
            "--sphere",
            "0,0,10,2",
            "--format",
            "q16.16",
            "--algorithm",
            "textbook",
        ],
        &["intersect", "--ray", "0,1,0,0,-1,1", "--plane", "0,1,0,0"],
    ];
    let mut out = String::new();
    for args in runs {
        let stdout = t.rtaccel_ok(args)?;
        out.push_str(&format!("$ rtaccel {}\n{stdout}", args.join(" ")));
    }
    Ok(fenced("text", &out))
}

/// A scene with an error on line 3, for the `exit-status` examples.
const BAD_SCENE: &str = "#version 3.7;\ncamera { location <0, 1, -5> look_at <0, 0, 0> }\nsphere { <0, 1, 0>, -1 pigment { rgb 1 } }\n";

fn exit_status(t: &Tools) -> Result<String, Error> {
    // Run where the scene is, so messages name it by a relative path.
    let dir = t.fresh_dir("exit-status")?;
    std::fs::write(dir.join("bad.pov"), BAD_SCENE).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir.join("scenes")).map_err(|e| e.to_string())?;
    std::fs::copy(t.root.join("scenes/seed.pov"), dir.join("scenes/seed.pov"))
        .map_err(|e| format!("scenes/seed.pov: {e}"))?;
    let runs: [&[&str]; 4] = [
        &["check", "bad.pov"],
        &["render", "--size", "320x0"],
        &["render", "--preset", "seed-naive"],
        &[
            "render",
            "--size",
            "8x8",
            "--stall-fifo",
            "top.accel.idfifo",
        ],
    ];
    let mut out = format!("$ cat bad.pov\n{BAD_SCENE}");
    for args in runs {
        let r = t.exec(&t.rtaccel, args, &dir)?;
        let status = r
            .status
            .map_or("killed by a signal".to_string(), |s| s.to_string());
        out.push_str(&format!(
            "$ rtaccel {}\n{}{}$ echo $?\n{status}\n",
            args.join(" "),
            r.stdout,
            r.stderr
        ));
    }
    Ok(fenced("text", &out))
}

/// `rtaccel check SCENE --preset bvh` on the committed many-sphere scenes: the line naming
/// the hierarchy's nodes and the memory image, as a table.
fn bvh_sizes(t: &Tools) -> Result<String, Error> {
    let mut out = String::from(
        "| scene | objects | nodes | node bytes | memory image (nodes and object records), bytes |\n\
         |---|---:|---:|---:|---:|\n",
    );
    for scene in ["many", "many-1k", "many-10k"] {
        let path = format!("scenes/{scene}.pov");
        let stdout = t.rtaccel_ok(&["check", &path, "--preset", "bvh"])?;
        let line = stdout
            .lines()
            .find(|l| l.contains("in memory behind top.accel.trav"))
            .ok_or_else(|| format!("rtaccel check {path}: no memory line"))?;
        let word_before = |what: &str| -> Result<u64, Error> {
            let words: Vec<&str> = line
                .split([' ', ',', ':'])
                .filter(|w| !w.is_empty())
                .collect();
            words
                .windows(2)
                .find(|w| w[1] == what)
                .and_then(|w| w[0].parse().ok())
                .ok_or_else(|| format!("rtaccel check {path}: no `{what}` in {line:?}"))
        };
        let objects: u64 = line
            .strip_prefix("objects ")
            .and_then(|r| r.split(' ').next())
            .and_then(|n| n.parse().ok())
            .ok_or_else(|| format!("rtaccel check {path}: no object count in {line:?}"))?;
        let nodes = word_before("nodes")?;
        let image = line
            .rsplit("image ")
            .next()
            .and_then(|r| r.split(' ').next())
            .and_then(|n| n.parse::<u64>().ok())
            .ok_or_else(|| format!("rtaccel check {path}: no image size in {line:?}"))?;
        out.push_str(&format!(
            "| `{scene}.pov` | {} | {} | {} | {} |\n",
            digits(objects),
            digits(nodes),
            digits(nodes * 32),
            digits(image)
        ));
    }
    Ok(out)
}

fn check_seed(t: &Tools) -> Result<String, Error> {
    let stdout = t.rtaccel_ok(&["check", "scenes/seed.pov"])?;
    Ok(fenced(
        "text",
        &format!("$ rtaccel check scenes/seed.pov\n{stdout}"),
    ))
}

/// The designs of the exploration table, in order, with what each changes.
const EXPLORATION: &[(&str, &str)] = &[
    (
        "seed-parallel",
        "the seed as built: Sce-Mi, a host blocking on each ray",
    ),
    ("seed-unsplit", "stage 3 in one cycle, at 60 MHz"),
    ("seed-lean-link", "a lean PCIe link instead of Sce-Mi"),
    ("seed-in-flight", "the lean link and 16 rays in flight"),
    (
        "seed-raygen",
        "the lean link, 16 rays in flight and primary rays generated on the accelerator",
    ),
    (
        "pipelined",
        "registered, pipelined units at 200 MHz (Sce-Mi, blocking host)",
    ),
];

fn design_exploration(t: &Tools) -> Result<String, Error> {
    let mut out = String::from(
        "| design | what changes | frame ms (end to end) | accelerator ns/test | end-to-end ns/test | accelerator share | link util. | DSP48E | LUTs | flip-flops | PSNR vs f64 |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (name, what) in EXPLORATION {
        let r = ok(
            t.render("scenes/seed.pov", &["--preset", name])?,
            &format!("scenes/seed.pov --preset {name}"),
        )?;
        let tests = num(&r.stats, "intersection_tests")?;
        let accel = num(&r.stats, "ns_per_test")?;
        let e2e = num(&r.stats, "end_to_end_ns_per_test")?;
        let psnr = r.stats["psnr_db_vs_f64"]
            .as_f64()
            .map_or("identical".to_string(), |d| format!("{d:.1} dB"));
        out.push_str(&format!(
            "| `{name}` | {what} | {:.1} | {accel:.1} | {e2e:.1} | {:.1}% | {:.1}% | {} | {} | {} | {psnr} |\n",
            e2e * tests / 1e6,
            accel / e2e * 100.0,
            num(&r.stats, "link_utilisation")? * 100.0,
            int(&r.stats, "dsp48e")?,
            digits(int(&r.stats, "luts")?),
            digits(int(&r.stats, "flip_flops")?),
        ));
    }
    Ok(out)
}

/// Every shipped design, in `rtaccel presets`' order.
const DESIGNS: &[&str] = &[
    "seed-naive",
    "seed-shared",
    "seed-parallel",
    "seed-unsplit",
    "seed-lean-link",
    "seed-in-flight",
    "seed-raygen",
    "pipelined",
    "bvh",
];

/// DSP48E, LUTs and flip-flops of the units `rtaccel check` lists whose every operation is
/// the triangle path's (`... (D DSP48E, L LUTs, F flip-flops): triangle ..., triangle ...`).
fn triangle_units(check: &str) -> Result<[u64; 3], Error> {
    let mut sum = [0u64; 3];
    for line in check.lines().map(str::trim) {
        let Some((head, ops)) = line.split_once(" flip-flops): ") else {
            continue;
        };
        if !line.starts_with("top.accel.") || !ops.split(", ").all(|o| o.starts_with("triangle")) {
            continue;
        }
        let figures = head.rsplit_once('(').map_or("", |(_, f)| f);
        let n: Vec<u64> = figures
            .split(", ")
            .map(|f| f.split(' ').next().and_then(|n| n.parse().ok()))
            .collect::<Option<_>>()
            .ok_or_else(|| format!("rtaccel check: cannot read a unit's resources in `{line}`"))?;
        if n.len() != 3 {
            return Err(format!("rtaccel check: expected three figures in `{line}`"));
        }
        for (s, v) in sum.iter_mut().zip(n) {
            *s += v;
        }
    }
    Ok(sum)
}

fn design_triangles(t: &Tools) -> Result<String, Error> {
    let mut out = String::from(
        "| design | part | `seed.pov`: DSP48E / LUTs / FFs | `mesh.pov`: DSP48E / LUTs / FFs | fits | the triangle path's own units: DSP48E / LUTs / FFs | ns per test, `mesh.pov` | PSNR vs f64, `mesh.pov` |\n\
         |---|---|---:|---:|---|---:|---:|---:|\n",
    );
    let run = ["--size", "80x60", "--fidelity", "lt", "--allow-unfit"];
    for name in DESIGNS {
        let mut opts = vec!["--preset", name];
        opts.extend_from_slice(&run);
        let seed = ok(
            t.render("scenes/seed.pov", &opts)?,
            &format!("scenes/seed.pov {opts:?}"),
        )?;
        let mesh = ok(
            t.render("scenes/mesh.pov", &opts)?,
            &format!("scenes/mesh.pov {opts:?}"),
        )?;
        let check = t.rtaccel_ok(&[
            "check",
            "scenes/mesh.pov",
            "--preset",
            name,
            "--size",
            "80x60",
            "--allow-unfit",
        ])?;
        let own = triangle_units(&check)?;
        let res = |r: &Render| -> Result<String, Error> {
            Ok(format!(
                "{} / {} / {}",
                int(&r.stats, "dsp48e")?,
                digits(int(&r.stats, "luts")?),
                digits(int(&r.stats, "flip_flops")?)
            ))
        };
        let psnr = mesh.stats["psnr_db_vs_f64"]
            .as_f64()
            .map_or("identical".to_string(), |d| format!("{d:.1} dB"));
        out.push_str(&format!(
            "| `{name}` | {} | {} | {} | {} | {} / {} / {} | {:.1} | {psnr} |\n",
            mesh.stats["device"].as_str().unwrap_or("?"),
            res(&seed)?,
            res(&mesh)?,
            if mesh.stats["fits"].as_bool() == Some(true) {
                "yes"
            } else {
                "no"
            },
            own[0],
            digits(own[1]),
            digits(own[2]),
            num(&mesh.stats, "ns_per_test")?,
        ));
    }
    Ok(out)
}

fn presets(t: &Tools) -> Result<String, Error> {
    let stdout = t.rtaccel_ok(&["presets"])?;
    Ok(fenced("text", &format!("$ rtaccel presets\n{stdout}")))
}

/// The scenes of the tuning table (many.pov's 251 spheres make its search and its `at` runs
/// long in the debug build that checks the table: it is left out; mesh.pov's triangles are
/// measured through the hierarchy, a few seconds).
const TUNE_SCENES: &[&str] = &["seed", "spheres", "far", "grazing", "features", "mesh"];

/// The uniform formats `rtaccel tune` measures.
const TUNE_UNIFORM: &[&str] = &["f32", "q8.24", "q12.20", "q16.16", "q20.12", "q24.8"];

/// The fields of one CSV line (double-quoted fields may hold commas; `""` is a quote).
fn csv_fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn tune_scenes(t: &Tools) -> Result<String, Error> {
    let mut md = String::from(
        "| scene | configuration | format | PSNR dB | misclassified | DSP48E | LUTs | flip-flops | ns per test |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for scene in TUNE_SCENES {
        let dir = t.fresh_dir("tune")?;
        let d = dir.to_string_lossy().into_owned();
        let path = format!("scenes/{scene}.pov");
        t.rtaccel_ok(&["tune", &path, "--size", "160x120", "--out", &d])?;
        let csv_path = dir.join("tune.csv");
        let text = std::fs::read_to_string(&csv_path)
            .map_err(|e| format!("{}: {e}", csv_path.display()))?;
        let mut lines = text.lines();
        let head = csv_fields(lines.next().ok_or("tune.csv is empty")?);
        let col = |name: &str| {
            head.iter()
                .position(|h| h == name)
                .ok_or_else(|| format!("tune.csv has no column {name}"))
        };
        let (label, format, dsp, luts, ffs, psnr, miscl, meets, fits, chosen) = (
            col("candidate")?,
            col("format")?,
            col("dsp48e")?,
            col("luts")?,
            col("flip_flops")?,
            col("psnr_db")?,
            col("misclassified")?,
            col("meets")?,
            col("fits")?,
            col("chosen")?,
        );
        let rows: Vec<Vec<String>> = lines.map(csv_fields).collect();
        let num = |r: &Vec<String>, i: usize| r[i].parse::<u64>().unwrap_or(u64::MAX);
        let q16 = rows
            .iter()
            .find(|r| r[label] == "q16.16")
            .ok_or("tune.csv has no q16.16 row")?;
        let cheapest = rows
            .iter()
            .filter(|r| {
                TUNE_UNIFORM.contains(&r[label].as_str()) && r[meets] == "true" && r[fits] == "true"
            })
            .min_by_key(|r| (num(r, dsp), num(r, luts)));
        let choice = rows
            .iter()
            .find(|r| r[chosen] == "true")
            .ok_or("tune.csv has no chosen row")?;
        // ns per test: the `at` model of the same design rendering the scene in that format
        // (a per-signal choice through its tuned.toml).
        let ns_per_test = |r: &Vec<String>| -> Result<String, Error> {
            let per_signal = r[format].contains('=');
            let f = if per_signal {
                dir.join("tuned.toml").to_string_lossy().into_owned()
            } else {
                r[format].clone()
            };
            let stats = dir.join(format!("{}.json", r[label]));
            let png = dir.join(format!("{}.png", r[label]));
            t.rtaccel_ok(&[
                "render",
                &path,
                "--size",
                "160x120",
                "--algorithm",
                "robust",
                "--format",
                &f,
                "--stats",
                &stats.to_string_lossy(),
                "--out",
                &png.to_string_lossy(),
                "--error-map",
                &dir.join("error.png").to_string_lossy(),
            ])?;
            let text =
                std::fs::read_to_string(&stats).map_err(|e| format!("{}: {e}", stats.display()))?;
            let v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", stats.display()))?;
            let ns = v["ns_per_test"]
                .as_f64()
                .ok_or_else(|| format!("{}: no ns_per_test", stats.display()))?;
            Ok(format!("{ns:.1}"))
        };
        let line = |what: &str, r: &Vec<String>| -> Result<String, Error> {
            let f = if r[format].contains('=') {
                "per signal (tuned.toml)".to_string()
            } else {
                format!("`{}`", r[format])
            };
            Ok(format!(
                "| {scene}.pov | {what} | {f} | {} | {} | {} | {} | {} | {} |\n",
                r[psnr],
                r[miscl],
                r[dsp],
                r[luts],
                r[ffs],
                ns_per_test(r)?
            ))
        };
        md.push_str(&line("q16.16", q16)?);
        match cheapest {
            Some(r) => md.push_str(&line("cheapest uniform meeting 50 dB", r)?),
            None => md.push_str(&format!(
                "| {scene}.pov | cheapest uniform meeting 50 dB | none | | | | | | |\n"
            )),
        }
        md.push_str(&line("`rtaccel tune`'s choice", choice)?);
    }
    Ok(md)
}

fn help(t: &Tools, command: &[&str]) -> Result<String, Error> {
    let mut args = command.to_vec();
    args.push("--help");
    let stdout = t.rtaccel_ok(&args)?;
    Ok(fenced(
        "text",
        &format!("$ rtaccel {}\n{stdout}", args.join(" ")),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_valid_marker_names() {
        for (i, g) in REGISTRY.iter().enumerate() {
            assert!(
                g.name
                    .bytes()
                    .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'-'),
                "{}",
                g.name
            );
            assert!(
                REGISTRY[..i].iter().all(|h| h.name != g.name),
                "{} twice",
                g.name
            );
        }
    }

    #[test]
    fn wall_clock_values_are_masked_in_place() {
        let line = |what: &str, seed: &str, this: &str| format!("{what:<32}{seed:>14}{this:>16}");
        let text = format!(
            "{}\n{}\n{}\n",
            line("software ns per test (f64)", "525.0 ns", "10.6 ns"),
            line("accelerator ns per test", "363.0 ns", "347.3 ns"),
            line("simulation wall time", "-", "0.151 s")
        );
        let (masked, n) = mask_wall(&text);
        assert_eq!(n, 2);
        assert_eq!(
            masked,
            format!(
                "{}\n{}\n{}\n",
                line("software ns per test (f64)", "525.0 ns", "(wall clock)"),
                line("accelerator ns per test", "363.0 ns", "347.3 ns"),
                line("simulation wall time", "-", "(wall clock)")
            )
        );
        assert_eq!(digits(280112), "280,112");
        assert_eq!(digits(12), "12");
        assert_eq!(digits(1000), "1,000");
    }

    #[test]
    fn report_extracts_keep_at_rows_seed_rows_and_the_front_list() {
        let md =
            "# Report\n\n\u{2605}: on the Pareto front of ns/test against pixels (at rows).\n\n\
                  | | preset | format | algorithm | fid. | x |\n|---|---|---|---|---|---|\n\
                  |  | p | f64 | textbook | at | 1 |\n|  | p | f64 | textbook | lt | 1 |\n\
                  | seed: accelerator | p | | | | 2 |\n\n\
                  Pareto front (at, fastest first):\n\n- a: 1 ns\n- b: 2 ns\n\nMore.\n";
        let rows = at_rows(md).unwrap();
        assert_eq!(rows.lines().count(), 4, "{rows}");
        assert!(rows.contains("| at |") && !rows.contains("| lt |") && rows.contains("seed:"));
        assert_eq!(
            pareto_list(md).unwrap(),
            "Pareto front (at, fastest first):\n\n- a: 1 ns\n- b: 2 ns\n"
        );
        assert!(pareto_list("no list\n").is_err());
    }
}
