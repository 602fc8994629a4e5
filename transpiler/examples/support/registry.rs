//! Finding the sources of crates in this workspace's dependency graph (in the cargo registry)
//! through `cargo metadata`, for the examples that run the transpiler on real code.

use std::path::PathBuf;
use std::process::Command;

/// The source directories of the named packages, from `cargo metadata`: the newest version of
/// each, or every version (newest first, each its own row).
pub fn crate_dirs(names: &[&str], all_versions: bool) -> Result<Vec<(String, PathBuf)>, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    let packages = meta["packages"].as_array().cloned().unwrap_or_default();
    let mut found = Vec::new();
    for name in names {
        let mut versions: Vec<(String, PathBuf)> = packages
            .iter()
            .filter(|p| p["name"] == *name)
            .filter_map(|p| {
                let manifest = PathBuf::from(p["manifest_path"].as_str()?);
                let version = p["version"].as_str()?.to_string();
                Some((version, manifest.parent()?.to_path_buf()))
            })
            .collect();
        if versions.is_empty() {
            return Err(format!(
                "`{name}` is not in this workspace's dependency graph"
            ));
        }
        versions.sort_by_key(|(v, _)| {
            v.split(['.', '-', '+'])
                .map(|n| n.parse::<u64>().unwrap_or(0))
                .collect::<Vec<_>>()
        });
        let keep = if all_versions { versions.len() } else { 1 };
        for (version, dir) in versions.into_iter().rev().take(keep) {
            found.push((format!("{name} {version}"), dir));
        }
    }
    Ok(found)
}
