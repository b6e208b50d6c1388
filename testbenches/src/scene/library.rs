//! Where `#include` files are found, as POV-Ray finds them: the scene's folder, then the `+L`
//! folders (`--library-path`), then the `Library_Path` entries of POV-Ray's configuration files
//! (`$POVINI`, the user's `~/.povray/3.7/povray.ini`, then the system's
//! `/etc/povray/3.7/povray.ini`), so an installed POV-Ray's standard include files are read
//! where they are. A name without an extension is also tried with `.inc`.

use std::path::{Path, PathBuf};

/// The folders searched, in order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Library {
    pub dirs: Vec<PathBuf>,
}

impl Library {
    /// The search list for a scene in `scene_dir`.
    pub fn new(scene_dir: Option<&Path>, library_paths: &[PathBuf], povray_ini: bool) -> Library {
        let mut dirs = Vec::new();
        if let Some(d) = scene_dir {
            dirs.push(d.to_path_buf());
        }
        dirs.extend(library_paths.iter().cloned());
        if povray_ini {
            for ini in ini_files() {
                if let Ok(text) = std::fs::read_to_string(&ini) {
                    dirs.extend(library_path_entries(&text));
                }
            }
        }
        Library { dirs }
    }

    /// The file `name` names, or the folders searched.
    pub fn find(&self, name: &str) -> Result<PathBuf, Vec<PathBuf>> {
        let candidates: Vec<String> = if Path::new(name).extension().is_some() {
            vec![name.to_string()]
        } else {
            vec![name.to_string(), format!("{name}.inc")]
        };
        let p = Path::new(name);
        if p.is_absolute() {
            for c in &candidates {
                if Path::new(c).is_file() {
                    return Ok(PathBuf::from(c));
                }
            }
            return Err(Vec::new());
        }
        for d in &self.dirs {
            for c in &candidates {
                let full = d.join(c);
                if full.is_file() {
                    return Ok(full);
                }
            }
        }
        Err(self.dirs.clone())
    }
}

/// POV-Ray's configuration files on this system, in the order they are read.
fn ini_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Some(p) = std::env::var_os("POVINI") {
        out.push(PathBuf::from(p));
    }
    if let Some(home) = std::env::var_os("HOME") {
        out.push(Path::new(&home).join(".povray/3.7/povray.ini"));
    }
    out.push(PathBuf::from("/etc/povray/3.7/povray.ini"));
    out
}

/// The `Library_Path=...` (and `+L...`) entries of an INI file's text.
pub(crate) fn library_path_entries(text: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split(';').next().unwrap_or("").trim();
        let value = if let Some((key, value)) = line.split_once('=') {
            if !key.trim().eq_ignore_ascii_case("library_path") {
                continue;
            }
            value.trim()
        } else if let Some(rest) = line.strip_prefix("+L") {
            rest.trim()
        } else {
            continue;
        };
        let value = value.trim_matches('"');
        if !value.is_empty() {
            out.push(PathBuf::from(value));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ini_entries_are_read_with_quotes_and_comments() {
        let ini = "Width = 800\n;; a comment\nLibrary_Path=\"/opt/pov/include\"\n\
                   library_path=/srv/inc ; trailing\n+L/more\n";
        assert_eq!(
            library_path_entries(ini),
            vec![
                PathBuf::from("/opt/pov/include"),
                PathBuf::from("/srv/inc"),
                PathBuf::from("/more")
            ]
        );
    }

    #[test]
    fn the_scene_folder_comes_first_and_inc_is_appended() {
        let dir = tempfile::tempdir().unwrap();
        let lib = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.inc"), "").unwrap();
        std::fs::write(lib.path().join("a.inc"), "").unwrap();
        std::fs::write(lib.path().join("b.inc"), "").unwrap();
        let l = Library::new(Some(dir.path()), &[lib.path().to_path_buf()], false);
        assert_eq!(l.find("a").unwrap(), dir.path().join("a.inc"));
        assert_eq!(l.find("b.inc").unwrap(), lib.path().join("b.inc"));
        assert_eq!(l.find("c.inc").unwrap_err().len(), 2);
    }
}
