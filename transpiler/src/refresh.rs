//! Self-refreshing instrumented copies.
//!
//! Cargo compiles a package's dependencies before it runs the package's build script. A copy
//! written by the build script of the package that *uses* it is therefore compiled before it is
//! rewritten: after an edit of the simulator, the first build compiles the old copy. A copy made
//! with [`Transpiler::refresh_on_build`](crate::Transpiler::refresh_on_build) instead carries a
//! build script of its own (`build.rs`, one call to [`build_script`]), which cargo runs before it
//! compiles the copy; when a file of the source changed, it re-instruments the source into the
//! copy, and cargo then compiles what was just written. So editing the simulator and running any
//! `cargo build`, `run` or `test` once compiles the freshly instrumented code.
//!
//! The build script finds its source through `[package.metadata.pylic]` in the copy's
//! `Cargo.toml` (`source`, a path relative to the copy, and the settings the copy was made
//! with), and tells cargo to run it again when the source's manifest or any file or directory at
//! the top of the source crate (`src/`, `tests/`, `examples/`, ...; not `target/` or hidden
//! ones) changes.
//!
//! Two modes follow from where the copy lives:
//! - **A checked-in copy** (`generated/<case>` in this workspace): reviewed as a diff, built by
//!   anyone, even without the transpiler's source at hand. When the source directory is not
//!   there (the copy was packaged with `cargo package`, or copied elsewhere), the build script
//!   does nothing and the copy is compiled as it is; so `cargo package` never sees the build
//!   script modify the package. CI detects a stale checked-in copy by building and then asking
//!   git whether the copy changed (`.ci/run`): the build rewrites a stale copy.
//! - **`OUT_DIR`**: for a module of one's own crate, instrumented by that crate's own build
//!   script; see [`Builder`](crate::Builder). Nothing is checked in.
//!
//! A copy's manifest is written from the source's manifest too, but cargo reads the manifest
//! before any build script runs: when the rewritten manifest differs, the build fails with an
//! error that says so, and the next build uses the new one.

use crate::error::Error;
use crate::manifest::{Dependency, absolute};
use std::path::{Path, PathBuf};
use toml_edit::DocumentMut;

/// What [`refresh`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The source was instrumented into the copy; `changed` lists the files whose content
    /// changed (relative to the copy), `watch` the paths cargo should watch.
    Refreshed {
        /// Files of the copy that were rewritten or removed.
        changed: Vec<PathBuf>,
        /// The source's manifest and top-level entries, for `cargo::rerun-if-changed`.
        watch: Vec<PathBuf>,
    },
    /// The source named in the copy's manifest is not there (a packaged or moved copy): the
    /// copy is left as it is.
    NoSource(PathBuf),
}

/// The settings recorded in a copy's `[package.metadata.pylic]`.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Settings {
    source: PathBuf,
    runtime: Dependency,
    transpiler: Dependency,
    suffix: String,
    standalone: bool,
}

fn read_settings(copy: &Path) -> Result<Settings, Error> {
    let file = copy.join("Cargo.toml");
    let text = std::fs::read_to_string(&file).map_err(|e| Error::io(&file, e))?;
    let bad = |message: &str| Error::Manifest {
        file: file.clone(),
        message: message.to_string(),
    };
    let doc: DocumentMut = text
        .parse()
        .map_err(|e| bad(&format!("not a valid manifest: {e}")))?;
    let meta = doc
        .get("package")
        .and_then(|p| p.get("metadata"))
        .and_then(|m| m.get("pylic"))
        .ok_or_else(|| {
            bad("no `[package.metadata.pylic]`: this crate was not made with refresh_on_build")
        })?;
    let dep = |key: &str| -> Result<Dependency, Error> {
        let t = meta
            .get(key)
            .and_then(|d| d.as_table_like())
            .ok_or_else(|| bad(&format!("`package.metadata.pylic.{key}` is not a table")))?;
        if let Some(p) = t.get("path").and_then(|p| p.as_str()) {
            Ok(Dependency::Path(copy.join(p)))
        } else if let Some(v) = t.get("version").and_then(|v| v.as_str()) {
            Ok(Dependency::Version(v.to_string()))
        } else {
            Err(bad(&format!(
                "`package.metadata.pylic.{key}` has neither `path` nor `version`"
            )))
        }
    };
    let source = meta
        .get("source")
        .and_then(|s| s.as_str())
        .ok_or_else(|| bad("`package.metadata.pylic.source` is missing or not a string"))?;
    Ok(Settings {
        source: absolute(&copy.join(source)),
        runtime: dep("runtime")?,
        transpiler: dep("transpiler")?,
        suffix: meta
            .get("suffix")
            .and_then(|s| s.as_str())
            .unwrap_or("-traced")
            .to_string(),
        standalone: meta
            .get("standalone")
            .and_then(|s| s.as_bool())
            .unwrap_or(false),
    })
}

/// Re-instruments the source of the self-refreshing copy at `copy` into it, with the settings
/// its manifest records. Writes only files whose content changed. An error when the source
/// does not transpile (file:line:column), and when the copy's own manifest had to be rewritten
/// (cargo has read the old one for this build).
pub fn refresh(copy: &Path) -> Result<Outcome, Error> {
    let copy = absolute(copy);
    let settings = read_settings(&copy)?;
    if !settings.source.join("Cargo.toml").is_file() {
        return Ok(Outcome::NoSource(settings.source));
    }
    let mut t = crate::Transpiler::new(&settings.source, &copy)
        .package_suffix(settings.suffix)
        .standalone(settings.standalone)
        .refresh_on_build(settings.transpiler);
    t = match settings.runtime {
        Dependency::Path(p) => t.runtime_path(p),
        Dependency::Version(v) => t.runtime_version(v),
    };
    let report = t.run()?;
    if report.changed.iter().any(|f| f == Path::new("Cargo.toml")) {
        return Err(Error::Manifest {
            file: copy.join("Cargo.toml"),
            message: format!(
                "rewritten from {}, which changed; cargo read the old manifest before this build script ran: run the build again",
                settings.source.join("Cargo.toml").display()
            ),
        });
    }
    let mut watch = vec![settings.source.join("Cargo.toml")];
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&settings.source)
        .map_err(|e| Error::io(&settings.source, e))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            let name = p.file_name().unwrap_or_default().to_string_lossy();
            !(name == "target"
                || name == "Cargo.toml"
                || name == "Cargo.lock"
                || name.starts_with('.'))
        })
        .collect();
    entries.sort();
    watch.extend(entries);
    let mut changed = report.changed;
    changed.extend(report.removed);
    Ok(Outcome::Refreshed { changed, watch })
}

/// The whole build script of a self-refreshing copy: [`refresh`] on the package cargo is
/// building, then `cargo::rerun-if-changed` for what it watches. On an error, prints every
/// problem (file:line:column for source errors) as `cargo::error=` and exits with status 1, so
/// the build fails with the transpiler's message.
pub fn build_script() {
    let Some(dir) = std::env::var_os("CARGO_MANIFEST_DIR") else {
        eprintln!("error: pylic_transpiler::refresh::build_script runs in a build script only");
        std::process::exit(1);
    };
    match refresh(Path::new(&dir)) {
        Ok(Outcome::Refreshed { watch, .. }) => {
            for w in watch {
                println!("cargo::rerun-if-changed={}", w.display());
            }
        }
        Ok(Outcome::NoSource(_)) => println!("cargo::rerun-if-changed=Cargo.toml"),
        Err(e) => crate::builder::fail_build(&e),
    }
}
