//! Output files written atomically: into a temporary file in the target's directory, then renamed
//! over the target, so a failed or interrupted run never leaves a half-written file nor clobbers a
//! good one; [`Staged`] renames a run's files together, at its end.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use image::codecs::png::PngEncoder;
use image::{ImageEncoder, RgbImage};
use tempfile::NamedTempFile;

/// Writes `path` through `fill`, atomically.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let mut staged = Staged::default();
    staged.stage(path, fill)?;
    staged.commit()?;
    Ok(())
}

/// Output files written into temporary files beside their targets, renamed over them together
/// by [`Staged::commit`]. Dropped without a commit, the temporary files are removed and no
/// target is touched: a run stopped before its commit leaves neither temporary files nor a part
/// of its outputs.
#[derive(Default)]
pub struct Staged {
    files: Vec<(PathBuf, NamedTempFile)>,
}

impl Staged {
    /// Writes the future contents of `path` through `fill` into a temporary file.
    pub fn stage(
        &mut self,
        path: &Path,
        fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> io::Result<()> {
        let mut tmp = temp_beside(path)?;
        {
            let mut w = BufWriter::new(tmp.as_file_mut());
            fill(&mut w)?;
            w.flush()?;
        }
        self.add(path, tmp)
    }

    /// Adds a temporary file made by [`temp_beside`] and already filled, for `path`.
    pub fn add(&mut self, path: &Path, tmp: NamedTempFile) -> io::Result<()> {
        tmp.as_file().sync_all()?;
        self.files.push((path.to_path_buf(), tmp));
        Ok(())
    }

    /// Renames every staged file over its target, in staging order; returns the targets.
    pub fn commit(self) -> io::Result<Vec<PathBuf>> {
        let mut done = Vec::with_capacity(self.files.len());
        for (path, tmp) in self.files {
            tmp.persist(&path).map_err(|e| e.error)?;
            done.push(path);
        }
        Ok(done)
    }
}

/// A temporary file (`.rtaccel-*.tmp`, mode 0644 on Unix) in the directory of `path`, created
/// if needed, so that renaming it over `path` is atomic; removed when dropped.
pub fn temp_beside(path: &Path) -> io::Result<NamedTempFile> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".rtaccel-").suffix(".tmp");
    // tempfile creates 0600 files; an output file is readable by others, as `File::create`'s.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    builder.tempfile_in(dir)
}

/// Writes an 8-bit RGB PNG atomically.
pub fn write_png(path: &Path, img: &RgbImage) -> io::Result<()> {
    write_atomic(path, |w| png(w, img))
}

/// The PNG of an 8-bit RGB image.
pub fn png(w: &mut dyn Write, img: &RgbImage) -> io::Result<()> {
    PngEncoder::new(w)
        .write_image(
            img.as_raw(),
            img.width(),
            img.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(io::Error::other)
}

/// Pretty JSON with a final newline.
pub fn json(w: &mut dyn Write, value: &impl serde::Serialize) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, value).map_err(io::Error::other)?;
    w.write_all(b"\n")
}

/// Writes pretty JSON (with a final newline) atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> io::Result<()> {
    write_atomic(path, |w| json(w, value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_keeps_the_old_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        write_json(&path, &serde_json::json!({"good": 1})).unwrap();
        let err = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("interrupted"))
        });
        assert!(err.is_err());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "{\n  \"good\": 1\n}\n"
        );
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o644, 0o644, "{mode:o}");
        }
    }

    #[test]
    fn staged_files_appear_together_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.txt"), dir.path().join("sub/b.txt"));
        let names = |d: &Path| {
            let mut n: Vec<_> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            n.sort();
            n
        };
        let mut staged = Staged::default();
        staged.stage(&a, |w| w.write_all(b"a")).unwrap();
        staged.stage(&b, |w| w.write_all(b"b")).unwrap();
        assert!(!a.exists() && !b.exists());
        drop(staged);
        assert_eq!(names(dir.path()), ["sub"]);
        assert!(names(&dir.path().join("sub")).is_empty());
        let mut staged = Staged::default();
        staged.stage(&a, |w| w.write_all(b"a")).unwrap();
        staged.stage(&b, |w| w.write_all(b"b")).unwrap();
        assert_eq!(staged.commit().unwrap(), [a.clone(), b.clone()]);
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "a");
        assert_eq!(std::fs::read_to_string(&b).unwrap(), "b");
        assert_eq!(names(dir.path()), ["a.txt", "sub"]);
    }
}
