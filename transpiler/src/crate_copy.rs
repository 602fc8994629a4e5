//! Transpiling a whole crate: walk its directory, instrument `src/**/*.rs`, rewrite the
//! manifest, copy everything else, and write the copy atomically.
//!
//! Everything is produced in memory first; when any file fails, nothing is written and every
//! error is reported. Then only files whose content changed are written, each to a temporary
//! file renamed into place (so no file is ever half-written and unchanged files keep their
//! modification times, which keeps cargo from rebuilding them), and files the copy no longer
//! has are removed. The output directory is marked as the transpiler's own with a
//! `.pylic-generated` file; a non-empty directory without that mark is never touched.

use crate::error::Error;
pub use crate::manifest::Runtime;
use crate::manifest::{self, Edit, absolute};
use crate::rules::Site;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const MARK: &str = ".pylic-generated";
const MARK_TEXT: &str =
    "This directory is written by pylic-transpiler; files here are replaced on every run.\n";

/// Transpiles a crate into an instrumented copy. See the crate docs for an example.
#[derive(Clone, Debug)]
pub struct Transpiler {
    input: PathBuf,
    output: PathBuf,
    runtime: Runtime,
    suffix: String,
    standalone: bool,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Number of Rust files instrumented.
    pub rust_files: usize,
    /// Lines of Rust source read.
    pub lines: usize,
    /// Every instrumented construct, with the file it is in (relative to the crate).
    pub sites: Vec<(PathBuf, Site)>,
    /// Files of the output whose content differs from what is on disk (written by `run`).
    pub changed: Vec<PathBuf>,
    /// Files on disk the output no longer has (removed by `run`).
    pub removed: Vec<PathBuf>,
}

impl Report {
    /// True when the copy on disk is exactly what the transpiler produces.
    pub fn is_fresh(&self) -> bool {
        self.changed.is_empty() && self.removed.is_empty()
    }
}

struct Plan {
    files: BTreeMap<PathBuf, Vec<u8>>,
    report: Report,
}

impl Transpiler {
    /// A transpiler from the crate at `input` to the copy at `output`, depending on the runtime
    /// by crates.io version (see [`Transpiler::runtime_path`]).
    pub fn new(input: impl Into<PathBuf>, output: impl Into<PathBuf>) -> Self {
        Transpiler {
            input: input.into(),
            output: output.into(),
            runtime: Runtime::Version(env!("CARGO_PKG_VERSION").to_string()),
            suffix: "-traced".to_string(),
            standalone: false,
        }
    }

    /// Depend on the runtime crate at this path (written relative to the output).
    pub fn runtime_path(mut self, path: impl Into<PathBuf>) -> Self {
        self.runtime = Runtime::Path(path.into());
        self
    }

    /// Depend on the runtime by this crates.io version requirement.
    pub fn runtime_version(mut self, version: impl Into<String>) -> Self {
        self.runtime = Runtime::Version(version.into());
        self
    }

    /// The suffix appended to the package name (default `-traced`).
    pub fn package_suffix(mut self, suffix: impl Into<String>) -> Self {
        self.suffix = suffix.into();
        self
    }

    /// Give the copy its own `[workspace]`, so it builds outside any workspace.
    pub fn standalone(mut self, yes: bool) -> Self {
        self.standalone = yes;
        self
    }

    /// Transpiles and writes the copy; returns what changed.
    pub fn run(&self) -> Result<Report, Error> {
        let plan = self.plan()?;
        self.write(plan)
    }

    /// Transpiles without writing; the report lists what `run` would change.
    pub fn check(&self) -> Result<Report, Error> {
        Ok(self.plan()?.report)
    }

    fn plan(&self) -> Result<Plan, Error> {
        let input = absolute(&self.input);
        let output = absolute(&self.output);
        if !input.join("Cargo.toml").is_file() {
            return Err(Error::Manifest {
                file: self.input.join("Cargo.toml"),
                message: "no Cargo.toml: the input must be a crate directory".to_string(),
            });
        }
        if output == input || input.starts_with(&output) {
            return Err(Error::Manifest {
                file: self.output.clone(),
                message: "the output directory must not be the input crate or contain it"
                    .to_string(),
            });
        }
        let mut files = BTreeMap::new();
        let mut report = Report::default();
        let mut errors = Vec::new();
        let mut labels: BTreeMap<String, Vec<(PathBuf, crate::Position)>> = BTreeMap::new();
        let walk = walkdir::WalkDir::new(&input)
            .sort_by_file_name()
            .into_iter()
            .filter_entry(|e| {
                let name = e.file_name().to_string_lossy();
                e.depth() == 0 || !(name == "target" || name.starts_with('.') || e.path() == output)
            });
        for entry in walk {
            let entry = entry.map_err(|e| {
                let path = e
                    .path()
                    .map(Path::to_path_buf)
                    .unwrap_or_else(|| input.clone());
                Error::io(&path, std::io::Error::other(e.to_string()))
            })?;
            if !entry.file_type().is_file() {
                continue;
            }
            let rel = entry
                .path()
                .strip_prefix(&input)
                .unwrap_or(entry.path())
                .to_path_buf();
            let shown = self.input.join(&rel);
            let bytes = std::fs::read(entry.path()).map_err(|e| Error::io(&shown, e))?;
            if rel == Path::new("Cargo.toml") {
                let text = String::from_utf8_lossy(&bytes);
                let edit = Edit {
                    input: &input,
                    output: &output,
                    runtime: &self.runtime,
                    suffix: &self.suffix,
                    standalone: self.standalone,
                    has_lib: input.join("src/lib.rs").is_file(),
                };
                match manifest::rewrite(&text, &shown, &edit) {
                    Ok(t) => {
                        files.insert(rel, t.into_bytes());
                    }
                    Err(e) => errors.push(e),
                }
            } else if rel.starts_with("src") && rel.extension().is_some_and(|x| x == "rs") {
                let Ok(source) = String::from_utf8(bytes) else {
                    errors.push(Error::source(
                        &shown,
                        crate::Position { line: 1, column: 1 },
                        "not UTF-8",
                    ));
                    continue;
                };
                report.rust_files += 1;
                report.lines += source.lines().count();
                match crate::transpile_source(&source, &shown, &module_path(&rel)) {
                    Ok(out) => {
                        for (name, pos) in out.labels {
                            labels.entry(name).or_default().push((shown.clone(), pos));
                        }
                        report
                            .sites
                            .extend(out.sites.into_iter().map(|s| (rel.clone(), s)));
                        files.insert(rel, out.text.into_bytes());
                    }
                    Err(e) => errors.push(e),
                }
            } else if rel != Path::new("Cargo.lock") {
                files.insert(rel, bytes);
            }
        }
        for (name, places) in &labels {
            if places.len() > 1 {
                let (first_file, first) = &places[0];
                for (file, pos) in &places[1..] {
                    errors.push(Error::source(
                        file,
                        *pos,
                        format!(
                            "label `{name}` is used twice in this crate (first at {}:{}:{})",
                            first_file.display(),
                            first.line,
                            first.column
                        ),
                    ));
                }
            }
        }
        Error::collect(errors)?;
        files.insert(PathBuf::from(MARK), MARK_TEXT.as_bytes().to_vec());
        for (rel, bytes) in &files {
            if std::fs::read(output.join(rel)).ok().as_deref() != Some(bytes.as_slice()) {
                report.changed.push(rel.clone());
            }
        }
        report.removed = existing_files(&output)
            .into_iter()
            .filter(|rel| !files.contains_key(rel))
            .collect();
        Ok(Plan { files, report })
    }

    fn write(&self, plan: Plan) -> Result<Report, Error> {
        let output = absolute(&self.output);
        let owned = output.join(MARK).is_file();
        let empty = std::fs::read_dir(&output)
            .map(|mut d| d.next().is_none())
            .unwrap_or(true);
        if !owned && !empty {
            return Err(Error::Manifest {
                file: self.output.clone(),
                message: format!(
                    "refusing to write into a non-empty directory that the transpiler did not create (no {MARK} file)"
                ),
            });
        }
        for rel in &plan.report.changed {
            let target = output.join(rel);
            if let Some(dir) = target.parent() {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            let tmp = target.with_file_name(format!(
                ".{}.pylic-tmp",
                target.file_name().unwrap_or_default().to_string_lossy()
            ));
            std::fs::write(&tmp, &plan.files[rel]).map_err(|e| Error::io(&tmp, e))?;
            std::fs::rename(&tmp, &target).map_err(|e| Error::io(&target, e))?;
        }
        for rel in &plan.report.removed {
            let target = output.join(rel);
            std::fs::remove_file(&target).map_err(|e| Error::io(&target, e))?;
        }
        remove_empty_dirs(&output);
        Ok(plan.report)
    }
}

/// `src/lib.rs` -> "", `src/a/mod.rs` -> "a", `src/a/b.rs` -> "a::b".
fn module_path(rel: &Path) -> String {
    let mut parts: Vec<String> = rel
        .iter()
        .skip(1)
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    let root_file = parts.len() == 1 && matches!(parts[0].as_str(), "lib" | "main");
    if root_file || parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts.join("::")
}

fn existing_files(root: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    if !root.is_dir() {
        return out;
    }
    for entry in walkdir::WalkDir::new(root)
        .sort_by_file_name()
        .into_iter()
        .flatten()
    {
        if entry.file_type().is_file() {
            if let Ok(rel) = entry.path().strip_prefix(root) {
                if !rel.to_string_lossy().ends_with(".pylic-tmp") {
                    out.insert(rel.to_path_buf());
                }
            }
        }
    }
    out
}

fn remove_empty_dirs(root: &Path) {
    let dirs: Vec<PathBuf> = walkdir::WalkDir::new(root)
        .contents_first(true)
        .into_iter()
        .flatten()
        .filter(|e| e.file_type().is_dir() && e.depth() > 0)
        .map(|e| e.into_path())
        .collect();
    for d in dirs {
        let _ = std::fs::remove_dir(d); // fails (and is kept) when not empty
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_paths() {
        assert_eq!(module_path(Path::new("src/lib.rs")), "");
        assert_eq!(module_path(Path::new("src/main.rs")), "");
        assert_eq!(module_path(Path::new("src/sim.rs")), "sim");
        assert_eq!(module_path(Path::new("src/a/mod.rs")), "a");
        assert_eq!(module_path(Path::new("src/a/b.rs")), "a::b");
        assert_eq!(module_path(Path::new("src/a/lib.rs")), "a::lib");
    }
}
