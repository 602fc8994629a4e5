//! The instrumented copy's `Cargo.toml`: the original manifest, renamed, depending on the
//! runtime, with relative path dependencies re-based so they still point at the same crates.
//!
//! The package becomes `<name><suffix>` (default suffix `-traced`) while the library keeps the
//! original crate name, so the copy's own tests, examples and `use` paths keep working and a
//! user depends on it with `package = "<name>-traced"` under any key.

use crate::error::Error;
use std::path::{Component, Path, PathBuf};
use toml_edit::{DocumentMut, InlineTable, Item, Table, Value};

/// How the instrumented copy depends on the runtime crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Runtime {
    /// A path to the runtime crate's directory (written relative to the output crate).
    Path(PathBuf),
    /// A crates.io version requirement.
    Version(String),
}

pub(crate) struct Edit<'a> {
    pub(crate) input: &'a Path,
    pub(crate) output: &'a Path,
    pub(crate) runtime: &'a Runtime,
    pub(crate) suffix: &'a str,
    pub(crate) standalone: bool,
    pub(crate) has_lib: bool,
}

/// `path` made absolute (against the current directory) and normalised lexically, with the
/// longest existing prefix canonicalised (the path itself need not exist).
pub(crate) fn absolute(path: &Path) -> PathBuf {
    let joined = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => out.push(c),
        }
    }
    let mut existing = out.clone();
    let mut rest = Vec::new();
    while !existing.exists() {
        match existing.file_name() {
            Some(n) => rest.push(n.to_os_string()),
            None => break,
        }
        existing.pop();
    }
    let mut base = existing.canonicalize().unwrap_or(existing);
    for n in rest.into_iter().rev() {
        base.push(n);
    }
    base
}

/// The relative path from directory `from` to `to` (both absolute), with `/` separators.
pub(crate) fn relative(from: &Path, to: &Path) -> String {
    let f: Vec<_> = from.components().collect();
    let t: Vec<_> = to.components().collect();
    let common = f.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = std::iter::repeat_n("..".to_string(), f.len() - common).collect();
    parts.extend(
        t[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    if parts.is_empty() {
        ".".to_string()
    } else {
        parts.join("/")
    }
}

fn rebase_paths(deps: &mut Item, edit: &Edit<'_>) {
    let Some(table) = deps.as_table_like_mut() else {
        return;
    };
    for (_, dep) in table.iter_mut() {
        let Some(dep) = dep.as_table_like_mut() else {
            continue;
        };
        let Some(path) = dep.get("path").and_then(|p| p.as_str()).map(str::to_string) else {
            continue;
        };
        if Path::new(&path).is_absolute() {
            continue;
        }
        let target = absolute(&edit.input.join(&path));
        let new = relative(edit.output, &target);
        dep.insert("path", Item::Value(Value::from(new)));
    }
}

/// The crate-root files (relative to the crate) of a manifest's edition-2015 package, which
/// need `extern crate pylic;`; empty for later editions. A package without `edition` is 2015;
/// an edition inherited from a workspace is taken as a later one.
pub(crate) fn edition_2015_roots(text: &str, input: &Path) -> Vec<PathBuf> {
    let Ok(doc) = text.parse::<DocumentMut>() else {
        return Vec::new();
    };
    let edition = doc.get("package").and_then(|p| p.get("edition"));
    let is_2015 = match edition {
        None => true,
        Some(e) => e.as_str() == Some("2015"),
    };
    if !is_2015 {
        return Vec::new();
    }
    let mut roots: Vec<PathBuf> = ["src/lib.rs", "src/main.rs"].map(PathBuf::from).to_vec();
    if let Ok(entries) = std::fs::read_dir(input.join("src/bin")) {
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "rs") {
                roots.push(Path::new("src/bin").join(e.file_name()));
            } else if p.join("main.rs").is_file() {
                roots.push(Path::new("src/bin").join(e.file_name()).join("main.rs"));
            }
        }
    }
    let declared = doc
        .get("lib")
        .and_then(|l| l.get("path"))
        .into_iter()
        .chain(
            doc.get("bin")
                .and_then(|b| b.as_array_of_tables())
                .into_iter()
                .flat_map(|a| a.iter().filter_map(|t| t.get("path"))),
        );
    for path in declared.filter_map(|p| p.as_str()) {
        roots.push(Path::new(path.trim_start_matches("./")).to_path_buf());
    }
    roots
}

const DEP_TABLES: [&str; 3] = ["dependencies", "dev-dependencies", "build-dependencies"];

/// Rewrites the manifest text of the input crate for the instrumented copy.
pub(crate) fn rewrite(text: &str, file: &Path, edit: &Edit<'_>) -> Result<String, Error> {
    let bad = |message: String| Error::Manifest {
        file: file.to_path_buf(),
        message,
    };
    let mut doc: DocumentMut = text
        .parse()
        .map_err(|e| bad(format!("not a valid manifest: {e}")))?;
    let name = doc
        .get("package")
        .and_then(|p| p.get("name"))
        .and_then(|n| n.as_str())
        .ok_or_else(|| bad("no `[package]` with a `name`".to_string()))?
        .to_string();
    doc["package"]["name"] = toml_edit::value(format!("{name}{}", edit.suffix));
    if edit.has_lib {
        let lib_name = name.replace('-', "_");
        if doc.get("lib").is_none() {
            doc["lib"] = Item::Table(Table::new());
        }
        if doc["lib"].get("name").is_none() {
            doc["lib"]["name"] = toml_edit::value(lib_name);
        }
    }
    for key in DEP_TABLES {
        if let Some(deps) = doc.get_mut(key) {
            rebase_paths(deps, edit);
        }
    }
    if let Some(targets) = doc.get_mut("target").and_then(|t| t.as_table_like_mut()) {
        for (_, target) in targets.iter_mut() {
            for key in DEP_TABLES {
                if let Some(deps) = target.get_mut(key) {
                    rebase_paths(deps, edit);
                }
            }
        }
    }
    let mut runtime = InlineTable::new();
    match edit.runtime {
        Runtime::Path(p) => {
            runtime.insert("path", Value::from(relative(edit.output, &absolute(p))));
        }
        Runtime::Version(v) => {
            runtime.insert("version", Value::from(v.as_str()));
        }
    }
    if doc.get("dependencies").is_none() {
        doc["dependencies"] = Item::Table(Table::new());
    }
    let deps = doc["dependencies"]
        .as_table_like_mut()
        .ok_or_else(|| bad("`dependencies` is not a table".to_string()))?;
    if deps.contains_key("pylic") {
        return Err(bad(
            "the crate already has a dependency named `pylic`".to_string()
        ));
    }
    deps.insert("pylic", Item::Value(Value::InlineTable(runtime)));
    if edit.standalone && doc.get("workspace").is_none() {
        doc["workspace"] = Item::Table(Table::new());
    }
    Ok(format!(
        "# @generated by pylic-transpiler from {}. Do not edit.\n{}",
        relative(edit.output, &edit.input.join("Cargo.toml")),
        doc
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths() {
        assert_eq!(
            relative(Path::new("/a/b/gen/x"), Path::new("/a/b/runtime")),
            "../../runtime"
        );
        assert_eq!(relative(Path::new("/a"), Path::new("/a")), ".");
    }

    #[test]
    fn rewrites_name_lib_and_dependencies() {
        let text = "[package]\nname = \"marble-maze\"\nedition = \"2024\"\n\n[dependencies]\nnalgebra = \"0.35\"\nlocal = { path = \"../local\" }\n";
        let edit = Edit {
            input: Path::new("/w/sims/marble_maze"),
            output: Path::new("/w/generated/marble_maze"),
            runtime: &Runtime::Path(PathBuf::from("/w/runtime")),
            suffix: "-traced",
            standalone: false,
            has_lib: true,
        };
        let out = rewrite(text, Path::new("Cargo.toml"), &edit).unwrap();
        assert!(out.contains("name = \"marble-maze-traced\""), "{out}");
        assert!(out.contains("[lib]\nname = \"marble_maze\""), "{out}");
        assert!(
            out.contains("local = { path = \"../../sims/local\" }"),
            "{out}"
        );
        assert!(
            out.contains("pylic = { path = \"../../runtime\" }"),
            "{out}"
        );
    }
}
