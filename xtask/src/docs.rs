//! `cargo xtask docs`: finds the generated sections in the repository's text files, runs the
//! generators they name (and the file generators), and writes the results, or with `--check`
//! compares them and reports every difference as a diff.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::generators::{self, GenFile, Make, REGISTRY};
use crate::markers::{self, Section};
use crate::tools::{self, Error, Profile, Tools};

/// How to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Compare instead of writing.
    pub check: bool,
    /// Only these generators (default: every one the files name, and the file generators).
    pub only: Option<Vec<String>>,
    /// Profile to build `rtaccel` and `psnr` with.
    pub profile: Profile,
    /// Use these binaries instead of building them: `rtaccel` and `psnr`.
    pub binaries: Option<(PathBuf, PathBuf)>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            check: false,
            only: None,
            profile: Profile::Release,
            binaries: None,
        }
    }
}

/// What a run found.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Files written (update mode).
    pub written: Vec<String>,
    /// Sections and files that differ (check mode), each with its diff.
    pub differences: Vec<String>,
    /// Generators that ran, with their wall time in seconds (runs they share are paid by
    /// the first).
    pub ran: Vec<(String, f64)>,
    /// Files with sections: (path, names).
    pub sections: Vec<(String, Vec<String>)>,
}

/// The repository's text files: tracked, and new ones not ignored (`git ls-files`); without
/// git, every file under `root` outside `target/` and dot directories.
pub fn text_files(root: &Path) -> Result<Vec<PathBuf>, Error> {
    let git = Command::new("git")
        .current_dir(root)
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .output();
    let mut files: Vec<PathBuf> = match git {
        Ok(out) if out.status.success() => out
            .stdout
            .split(|&b| b == 0)
            .filter(|p| !p.is_empty())
            .map(|p| PathBuf::from(String::from_utf8_lossy(p).into_owned()))
            .collect(),
        _ => {
            let mut v = Vec::new();
            walk(root, root, &mut v)?;
            v
        }
    };
    files.sort();
    files.dedup();
    Ok(files)
}

fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Error> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || (dir == root && (name == "target" || name == "out")) {
            continue;
        }
        if p.is_dir() {
            walk(root, &p, out)?;
        } else if let Ok(rel) = p.strip_prefix(root) {
            out.push(rel.to_path_buf());
        }
    }
    Ok(())
}

/// The file's text, if it is a text file (UTF-8, no NUL) of at most 4 MB.
fn read_text(path: &Path) -> Option<String> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > 4 << 20 {
        return None;
    }
    let bytes = std::fs::read(path).ok()?;
    if bytes.contains(&0) {
        return None;
    }
    String::from_utf8(bytes).ok()
}

fn wanted(opts: &Options, name: &str) -> bool {
    match &opts.only {
        None => true,
        Some(only) => only.iter().any(|n| n == name),
    }
}

fn diff(label: &str, old: &str, new: &str) -> String {
    let d = similar::TextDiff::from_lines(old, new);
    format!(
        "{}",
        d.unified_diff().context_radius(2).header(
            &format!("{label} (committed)"),
            &format!("{label} (generated)")
        )
    )
}

/// Runs `cargo xtask docs` on the repository at `root`.
pub fn run(root: &Path, opts: &Options) -> Result<Outcome, Error> {
    if let Some(only) = &opts.only {
        for n in only {
            if generators::find(n).is_none() {
                return Err(format!("no generator `{n}` ({})", known()));
            }
        }
    }
    // 1. Every section of every text file.
    let mut files: Vec<(PathBuf, String, Vec<Section>)> = Vec::new();
    for rel in text_files(root)? {
        let Some(text) = read_text(&root.join(&rel)) else {
            continue;
        };
        if !text.contains(markers::BEGIN) && !text.contains(markers::END) {
            continue;
        }
        let sections = markers::scan(&text).map_err(|e| format!("{}: {e}", rel.display()))?;
        for s in &sections {
            match generators::find(&s.name) {
                Some(g) if matches!(g.make, Make::Section(_)) => {}
                Some(_) => {
                    return Err(format!(
                        "{}:{}: `{}` generates files, not a section",
                        rel.display(),
                        s.begin_line,
                        s.name
                    ))
                }
                None => {
                    return Err(format!(
                        "{}:{}: no generator `{}` ({})",
                        rel.display(),
                        s.begin_line,
                        s.name,
                        known()
                    ))
                }
            }
        }
        if !sections.is_empty() {
            files.push((rel, text, sections));
        }
    }
    let named: BTreeSet<&str> = files
        .iter()
        .flat_map(|(_, _, s)| s.iter().map(|s| s.name.as_str()))
        .collect();
    let mut outcome = Outcome {
        sections: files
            .iter()
            .map(|(p, _, s)| {
                (
                    p.display().to_string(),
                    s.iter().map(|s| s.name.clone()).collect(),
                )
            })
            .collect(),
        ..Outcome::default()
    };
    let to_run: Vec<&generators::Generator> = REGISTRY
        .iter()
        .filter(|g| wanted(opts, g.name))
        .filter(|g| matches!(g.make, Make::Files { .. }) || named.contains(g.name))
        .collect();
    if to_run.is_empty() {
        return Ok(outcome);
    }
    // 2. The tools, then every generator once.
    let (rtaccel, psnr) = match &opts.binaries {
        Some(b) => b.clone(),
        None => tools::build(root, opts.profile)?,
    };
    let t = Tools::new(root, rtaccel, psnr)?;
    // Each generator on a thread of its own: they mostly wait for rtaccel, and runs they share
    // happen once.
    type Made = Result<(Option<String>, Option<Vec<GenFile>>, f64), Error>;
    let made: Vec<Made> = std::thread::scope(|scope| {
        let handles: Vec<_> = to_run
            .iter()
            .map(|g| {
                let t = &t;
                scope.spawn(move || -> Made {
                    let t0 = std::time::Instant::now();
                    let out = match &g.make {
                        Make::Section(f) => (Some(f(t)?), None),
                        Make::Files { make, .. } => (None, Some(make(t)?)),
                    };
                    Ok((out.0, out.1, t0.elapsed().as_secs_f64()))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a generator panicked".to_string()))
            })
            .collect()
    });
    let mut texts: Vec<(&str, String)> = Vec::new();
    let mut dirs: Vec<(&str, Vec<GenFile>)> = Vec::new();
    for (g, m) in to_run.iter().zip(made) {
        let (text, files, secs) = m.map_err(|e| format!("{}: {e}", g.name))?;
        if let Some(text) = text {
            texts.push((g.name, text));
        }
        if let (Some(files), Make::Files { dir, .. }) = (files, &g.make) {
            dirs.push((dir, files));
        }
        outcome.ran.push((g.name.to_string(), secs));
    }
    // 3. Sections: write or compare.
    for (rel, text, sections) in &files {
        let new = markers::replace_sections(text, sections, |s| {
            texts
                .iter()
                .find(|(n, _)| *n == s.name)
                .map(|(_, body)| markers::body(&s.prefix, body))
        });
        if new == *text {
            continue;
        }
        if opts.check {
            for s in sections {
                let Some((_, body)) = texts.iter().find(|(n, _)| *n == s.name) else {
                    continue;
                };
                let (old, fresh) = (&text[s.body.clone()], markers::body(&s.prefix, body));
                if *old != fresh {
                    let label = format!("{}:{} `{}`", rel.display(), s.begin_line, s.name);
                    outcome.differences.push(diff(&label, old, &fresh));
                }
            }
        } else {
            let p = root.join(rel);
            std::fs::write(&p, &new).map_err(|e| format!("{}: {e}", p.display()))?;
            outcome.written.push(rel.display().to_string());
        }
    }
    // 4. Generated files.
    for (dir, gen) in &dirs {
        let d = root.join(dir);
        for f in gen {
            let p = d.join(f.name);
            let old = std::fs::read(&p).unwrap_or_default();
            if old == f.bytes {
                continue;
            }
            let rel = format!("{dir}/{}", f.name);
            if opts.check {
                if f.checked {
                    outcome.differences.push(diff(
                        &rel,
                        &String::from_utf8_lossy(&old),
                        &String::from_utf8_lossy(&f.bytes),
                    ));
                }
            } else {
                std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
                std::fs::write(&p, &f.bytes).map_err(|e| format!("{}: {e}", p.display()))?;
                outcome.written.push(rel);
            }
        }
    }
    Ok(outcome)
}

fn known() -> String {
    let names: Vec<&str> = REGISTRY.iter().map(|g| g.name).collect();
    format!("known: {}", names.join(", "))
}

/// The repository root: the parent of this crate's directory.
pub fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}
