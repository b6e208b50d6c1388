//! POV-Ray's own sample scenes as a conformance suite: every `.pov` under the examples folder
//! (Debian's `povray-examples`) parsed and rendered through rtaccel's f64 path, rendered by
//! POV-Ray 3.7 at the same size, and compared (PSNR). Writes a markdown table (scene, renders
//! or the first unsupported construct, PSNR) with a summary between the markers of the output
//! file. Used by `scripts/povray-samples.sh`, which documents the run.
//!
//! `cargo run --release -p testbenches --example povray_samples -- [--examples DIR]
//! [--size 40x30] [--renders DIR] [--out FILE] [--povray BIN] [--only SUBSTRING]`
#![forbid(unsafe_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use rayon::prelude::*;
use testbenches::render::{psnr, render, RenderOptions, SoftwareIntersector};
use testbenches::scene::{parse_file_with, ParseOptions, SceneError};

struct Args {
    examples: PathBuf,
    width: u32,
    height: u32,
    renders: PathBuf,
    out: Option<PathBuf>,
    povray: String,
    only: Option<String>,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        examples: PathBuf::from("/usr/share/doc/povray/examples"),
        width: 40,
        height: 30,
        renders: PathBuf::from("out/povray-samples"),
        out: None,
        povray: "povray".into(),
        only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut v = || it.next().ok_or(format!("{k} needs a value"));
        match k.as_str() {
            "--examples" => a.examples = PathBuf::from(v()?),
            "--size" => {
                let s = v()?;
                let (w, h) = s.split_once('x').ok_or("--size WxH")?;
                a.width = w.parse().map_err(|_| "--size WxH")?;
                a.height = h.parse().map_err(|_| "--size WxH")?;
            }
            "--renders" => a.renders = PathBuf::from(v()?),
            "--out" => a.out = Some(PathBuf::from(v()?)),
            "--povray" => a.povray = v()?,
            "--only" => a.only = Some(v()?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(a)
}

fn scenes(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            scenes(&p, out);
        } else if p.extension().is_some_and(|e| e == "pov") {
            out.push(p);
        }
    }
}

/// What happened to one scene.
enum Outcome {
    /// Parsed and rendered: PSNR against POV-Ray (None: identical; Err: no POV-Ray render).
    Rendered {
        psnr: Result<Option<f64>, String>,
        stand_ins: usize,
    },
    /// Stopped at a construct or an error.
    Stopped { construct: String, message: String },
}

/// The construct an error names (`unsupported construct `X``), or its message.
fn construct_of(e: &SceneError) -> (String, String) {
    let msg = match e {
        SceneError::At(l) => l.message.clone(),
        other => other.to_string(),
    };
    let construct = msg
        .strip_prefix("unsupported construct `")
        .and_then(|r| r.split('`').next())
        .map(str::to_string)
        .unwrap_or_else(|| "(other error)".to_string());
    let place = match e {
        SceneError::At(l) => format!("{}:{}:{}: ", short(&l.file), l.line, l.column),
        _ => String::new(),
    };
    (construct, format!("{place}{msg}"))
}

fn short(p: &str) -> String {
    p.rsplit('/').next().unwrap_or(p).to_string()
}

fn povray_render(a: &Args, scene: &Path, rel: &str) -> Result<image::RgbImage, String> {
    let png = a.renders.join(format!(
        "{}-{}x{}.png",
        rel.replace('/', "__"),
        a.width,
        a.height
    ));
    if !png.is_file() {
        std::fs::create_dir_all(&a.renders).map_err(|e| e.to_string())?;
        let dir = scene.parent().unwrap_or(Path::new("."));
        let status = Command::new("timeout")
            .arg("120")
            .arg(&a.povray)
            .arg(format!("+W{}", a.width))
            .arg(format!("+H{}", a.height))
            .args(["-D", "-A", "-P", "+WT1", "-GA"])
            .arg(format!("+I{}", scene.display()))
            .arg(format!(
                "+O{}",
                std::path::absolute(&png)
                    .map_err(|e| e.to_string())?
                    .display()
            ))
            .arg(format!("+L{}", dir.display()))
            .current_dir(dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .map_err(|e| format!("cannot run {}: {e}", a.povray))?;
        if !status.success() || !png.is_file() {
            return Err(format!("POV-Ray failed ({status})"));
        }
    }
    Ok(image::open(&png).map_err(|e| e.to_string())?.to_rgb8())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    let mut list = Vec::new();
    scenes(&a.examples, &mut list);
    if let Some(o) = &a.only {
        list.retain(|p| p.display().to_string().contains(o.as_str()));
    }
    let started = Instant::now();
    let results: Vec<(String, Outcome, Duration)> = list
        .par_iter()
        .map(|scene| {
            let rel = scene
                .strip_prefix(&a.examples)
                .unwrap_or(scene)
                .display()
                .to_string();
            let t0 = Instant::now();
            let opts = ParseOptions {
                library_paths: Vec::new(),
                povray_ini: true,
                image_width: a.width,
                image_height: a.height,
                stand_in: false,
                max_tokens: testbenches::scene::DEFAULT_MAX_TOKENS,
            };
            let outcome = match parse_file_with(scene, &opts) {
                Err(e) => {
                    let (construct, message) = construct_of(&e);
                    Outcome::Stopped { construct, message }
                }
                Ok(s) => {
                    let ro = RenderOptions {
                        width: a.width,
                        height: a.height,
                    };
                    match render(&s, &mut SoftwareIntersector::new(), &ro, &mut |_, _| {}) {
                        Err(e) => Outcome::Stopped {
                            construct: "(render error)".into(),
                            message: e.to_string(),
                        },
                        Ok(r) => {
                            let ours = r.to_rgb8();
                            let psnr = povray_render(&a, scene, &rel)
                                .and_then(|theirs| psnr(&ours, &theirs).map_err(|e| e.to_string()));
                            Outcome::Rendered {
                                psnr,
                                stand_ins: s.stand_ins.len(),
                            }
                        }
                    }
                }
            };
            (rel, outcome, t0.elapsed())
        })
        .collect();
    let total = results.len();
    let mut rendered = 0;
    let (mut db30, mut db40) = (0, 0);
    let mut blockers: BTreeMap<String, usize> = BTreeMap::new();
    let mut rows = String::new();
    for (rel, o, _) in &results {
        let (status, db) = match o {
            Outcome::Rendered { psnr, stand_ins } => {
                rendered += 1;
                let db = match psnr {
                    Ok(None) => {
                        db30 += 1;
                        db40 += 1;
                        "identical".to_string()
                    }
                    Ok(Some(v)) => {
                        db30 += usize::from(*v >= 30.0);
                        db40 += usize::from(*v >= 40.0);
                        format!("{v:.1} dB")
                    }
                    Err(e) => format!("(no POV-Ray render: {e})"),
                };
                let s = if *stand_ins > 0 {
                    format!("renders ({stand_ins} stand-ins)")
                } else {
                    "renders".to_string()
                };
                (s, db)
            }
            Outcome::Stopped { construct, message } => {
                *blockers.entry(construct.clone()).or_default() += 1;
                (
                    format!("`{}`", message.replace('|', "\\|").replace('`', "'")),
                    "-".into(),
                )
            }
        };
        rows.push_str(&format!("| `{rel}` | {status} | {db} |\n"));
    }
    let mut top: Vec<(&String, &usize)> = blockers.iter().collect();
    top.sort_by(|x, y| y.1.cmp(x.1).then(x.0.cmp(y.0)));
    let mut summary = format!(
        "{rendered} of {total} scenes render without stand-ins at {}x{}; {db30} within 30 dB of \
         POV-Ray 3.7's render, {db40} within 40 dB.\n\nWhat stops the others (scenes):\n\n",
        a.width, a.height
    );
    for (c, n) in top.iter().take(15) {
        summary.push_str(&format!("- `{c}`: {n}\n"));
    }
    let table = format!("{summary}\n| scene | rtaccel | PSNR vs POV-Ray |\n|---|---|---:|\n{rows}");
    eprintln!(
        "{rendered}/{total} render, {db30} >= 30 dB, {db40} >= 40 dB ({:.0} s)",
        started.elapsed().as_secs_f64()
    );
    match &a.out {
        Some(path) => {
            let text = std::fs::read_to_string(path)?;
            let begin = "<!-- scripts/povray-samples.sh output -->\n";
            let end = "<!-- end scripts/povray-samples.sh output -->";
            let (head, rest) = text.split_once(begin).ok_or("no begin marker in --out")?;
            let (_, tail) = rest.split_once(end).ok_or("no end marker in --out")?;
            std::fs::write(path, format!("{head}{begin}{table}{end}{tail}"))?;
        }
        None => print!("{table}"),
    }
    Ok(())
}
