//! Output paths checked before a long run starts, and outputs written so that one failure does
//! not lose the others.
//!
//! [`prepare`] is called on every `--svg`/`--json` path before planning: it refuses a path that
//! is a folder or lies under a file (naming the file), creates missing parent folders (and says
//! which, on standard error), and proves the folder writable by creating, writing and removing
//! a probe file next to the output. [`write_all`] then writes every output, reports every
//! failure with its flag, path and cause, and fails only after trying them all.

use crate::output::write_atomic;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The nearest ancestor of `path` (or `path` itself) that exists.
fn existing_ancestor(path: &Path) -> Option<&Path> {
    path.ancestors()
        .find(|a| !a.as_os_str().is_empty() && a.exists())
}

/// The folder an output at `path` goes into (`.` for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks that `path` can be written, before any work is done; `flag` names the option in
/// errors (`--svg`). Missing parent folders are created; the returned note says which (for the
/// caller to print), `None` when none were missing.
pub fn prepare(flag: &str, path: &Path) -> Result<Option<String>, String> {
    let at = |cause: String| format!("{flag} {}: {cause}", path.display());
    if path.as_os_str().is_empty() {
        return Err(format!("{flag}: empty path"));
    }
    if path.is_dir() {
        return Err(at("is a folder, not a file".into()));
    }
    let folder = folder_of(path);
    let mut note = None;
    if !folder.is_dir() {
        match existing_ancestor(&folder) {
            Some(a) if !a.is_dir() => {
                return Err(at(format!(
                    "{} is a file, not a folder, so nothing can be written under it",
                    a.display()
                )));
            }
            _ => {}
        }
        std::fs::create_dir_all(&folder)
            .map_err(|e| at(format!("cannot create folder {}: {e}", folder.display())))?;
        note = Some(format!(
            "{flag}: created the missing folder {}",
            folder.display()
        ));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| at("has no file name".into()))?;
    let probe = folder.join(format!(".{name}.{}.probe", std::process::id()));
    let written = std::fs::File::create(&probe)
        .and_then(|mut f| f.write_all(b"probe"))
        .map_err(|e| at(format!("folder {} is not writable: {e}", folder.display())));
    let _ = std::fs::remove_file(&probe);
    written?;
    if path.exists() {
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| at(format!("exists and cannot be written: {e}")))?;
    }
    Ok(note)
}

/// [`prepare`] for every given `(flag, path)`, printing the notes on standard error; the first
/// error is returned after all paths were checked (all errors are in the message).
pub fn prepare_all(outputs: &[(&str, Option<&Path>)]) -> Result<(), String> {
    let mut errors = Vec::new();
    for (flag, path) in outputs {
        let Some(path) = path else { continue };
        match prepare(flag, path) {
            Ok(Some(note)) => eprintln!("{note}"),
            Ok(None) => {}
            Err(e) => errors.push(e),
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("; "))
    }
}

/// One output to write: its flag, its path, and its content (or why it could not be made).
pub struct Output<'a> {
    /// The option that asked for it (`--json`).
    pub flag: &'a str,
    /// Where it goes.
    pub path: &'a Path,
    /// The bytes, or the error that prevented making them.
    pub content: Result<Vec<u8>, String>,
}

/// Writes every output (atomically, see [`write_atomic`]), also after one has failed; errors
/// name each failed output's flag, path and cause.
pub fn write_all(outputs: Vec<Output<'_>>) -> Result<(), String> {
    let mut errors = Vec::new();
    for o in outputs {
        let result = o.content.and_then(|bytes| {
            write_atomic(o.path, &bytes).map_err(|e| format!("writing failed: {e}"))
        });
        if let Err(e) = result {
            errors.push(format!("{} {}: {e}", o.flag, o.path.display()));
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("pylic-outpaths-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_path_under_a_file_names_the_file() {
        let d = scratch("under");
        std::fs::write(d.join("f"), "x").unwrap();
        let e = prepare("--svg", &d.join("f/sub/out.svg")).unwrap_err();
        assert!(e.starts_with("--svg "), "{e}");
        assert!(
            e.contains(&format!(
                "{} is a file, not a folder",
                d.join("f").display()
            )),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn missing_folders_are_created_and_reported_and_no_probe_is_left() {
        let d = scratch("missing");
        let out = d.join("a/b/out.json");
        let note = prepare("--json", &out).unwrap().expect("a note");
        assert!(note.contains("created the missing folder"), "{note}");
        assert!(d.join("a/b").is_dir());
        assert_eq!(std::fs::read_dir(d.join("a/b")).unwrap().count(), 0);
        assert_eq!(prepare("--json", &out).unwrap(), None);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_folder_is_not_an_output_file() {
        let d = scratch("folder");
        let e = prepare("--json", &d).unwrap_err();
        assert!(e.contains("is a folder"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn every_output_is_written_even_after_one_fails() {
        let d = scratch("all");
        std::fs::write(d.join("file"), "x").unwrap();
        let bad = d.join("file/out.json");
        let good = d.join("out.svg");
        let e = write_all(vec![
            Output {
                flag: "--json",
                path: &bad,
                content: Ok(b"{}".to_vec()),
            },
            Output {
                flag: "--svg",
                path: &good,
                content: Ok(b"<svg/>".to_vec()),
            },
        ])
        .unwrap_err();
        assert!(e.starts_with(&format!("--json {}", bad.display())), "{e}");
        assert_eq!(std::fs::read_to_string(&good).unwrap(), "<svg/>");
        let e = write_all(vec![Output {
            flag: "--svg",
            path: &good,
            content: Err("rendering failed".into()),
        }])
        .unwrap_err();
        assert!(e.contains("rendering failed"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
