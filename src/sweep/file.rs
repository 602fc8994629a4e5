//! A shard's results file: checked before the sweep starts, read back for resuming (a
//! half-written last line is found, reported and cut off, so its row runs again), appended to
//! one line per row.

use std::io::Write;
use std::path::Path;

/// The lines of a results file that are whole.
#[derive(Debug, Default)]
pub struct Lines {
    /// `(line number, value)` of every non-blank whole line, in file order.
    pub values: Vec<(usize, serde_json::Value)>,
    /// Where the whole lines end (bytes): the file is cut here when the last line is torn.
    pub good_len: u64,
    /// A message about a half-written last line, if there was one.
    pub torn: Option<String>,
}

/// Reads `path` as JSON lines. The last line, when it has no newline at its end or does not
/// parse, is a row whose writing was cut off (a killed or pre-empted job): it is reported in
/// [`Lines::torn`], never parsed as a result. A bad line before the last is an error naming
/// `file:line` (a damaged file is not skipped in silence). A missing file has no lines.
pub fn read_lines(path: &Path) -> Result<Lines, String> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Lines::default()),
        Err(e) => return Err(format!("reading {}: {e}", path.display())),
    };
    let mut out = Lines::default();
    let mut start = 0usize;
    let mut number = 0usize;
    while start < bytes.len() {
        number += 1;
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|p| start + p);
        let piece = &bytes[start..end.unwrap_or(bytes.len())];
        let is_last = end.is_none_or(|e| e + 1 >= bytes.len());
        let text = String::from_utf8_lossy(piece);
        if !text.trim().is_empty() {
            let parsed = serde_json::from_str::<serde_json::Value>(&text);
            match (parsed, end) {
                (Ok(v), Some(_)) => out.values.push((number, v)),
                (parsed, _) if is_last => {
                    let why = match parsed {
                        Ok(_) => "no newline at its end".to_string(),
                        Err(e) => e.to_string(),
                    };
                    out.torn = Some(format!(
                        "{}:{number}: a half-written last line ({} bytes, {why}) is not a result; \
                         it is removed and its row runs again",
                        path.display(),
                        piece.len()
                    ));
                    return Ok(out);
                }
                (Err(e), _) => {
                    return Err(format!(
                        "{}:{number}: not a JSON line ({e}); only a half-written last line is \
                         redone, a bad line inside the file needs a look",
                        path.display()
                    ));
                }
                (Ok(_), None) => unreachable!("a line without a newline is the last"),
            }
        }
        start = end.map_or(bytes.len(), |e| e + 1);
        out.good_len = start as u64;
    }
    Ok(out)
}

/// Cuts `path` to `len` bytes (dropping a half-written last line).
pub fn truncate(path: &Path, len: u64) -> Result<(), String> {
    std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .and_then(|f| f.set_len(len))
        .map_err(|e| format!("cutting {} to its whole lines: {e}", path.display()))
}

/// Checks before any row runs that results can be written to `path`: its folder exists or is
/// created (said on stderr), a probe file can be written there and removed, and `path` itself,
/// if it exists, is a file that opens for appending. Errors name the path and the cause.
pub fn check_writable(path: &Path) -> Result<(), String> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if let Some(file) = dir.ancestors().find(|a| a.is_file()) {
        return Err(format!(
            "cannot write {}: {} is a file, not a folder",
            path.display(),
            file.display()
        ));
    }
    if !dir.exists() {
        std::fs::create_dir_all(&dir).map_err(|e| {
            format!(
                "cannot create the folder {} for {}: {e}",
                dir.display(),
                path.display()
            )
        })?;
        eprintln!("created the folder {}", dir.display());
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{} names no file", path.display()))?;
    let probe = dir.join(format!(".{name}.probe-{}", std::process::id()));
    std::fs::write(&probe, b"probe").map_err(|e| {
        format!(
            "cannot write in {} (for {}): {e}",
            dir.display(),
            path.display()
        )
    })?;
    std::fs::remove_file(&probe)
        .map_err(|e| format!("cannot remove the probe {}: {e}", probe.display()))?;
    if path.is_dir() {
        return Err(format!("cannot write {}: it is a folder", path.display()));
    }
    if path.exists() {
        std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| format!("cannot append to {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Appends `line` and a newline to `path` in one `write` and syncs it, so a killed run keeps
/// every line it finished and tears at most the one it was writing.
pub fn append_line(path: &Path, line: &serde_json::Value) -> Result<(), String> {
    let mut text = line.to_string();
    text.push('\n');
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .and_then(|mut f| {
            f.write_all(text.as_bytes())?;
            f.sync_data()
        })
        .map_err(|e| format!("writing {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("pylic-sweep-file-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_torn_last_line_is_reported_and_cut_off() {
        let dir = temp("torn");
        let p = dir.join("r.jsonl");
        std::fs::write(&p, "{\"a\":1}\n\n{\"a\":2}\n{\"a\":3, \"b\"").unwrap();
        let lines = read_lines(&p).unwrap();
        assert_eq!(lines.values.len(), 2);
        assert_eq!(lines.values[1].0, 3);
        let torn = lines.torn.unwrap();
        assert!(
            torn.contains("r.jsonl:4: a half-written last line"),
            "{torn}"
        );
        truncate(&p, lines.good_len).unwrap();
        assert_eq!(
            std::fs::read_to_string(&p).unwrap(),
            "{\"a\":1}\n\n{\"a\":2}\n"
        );
        // a last line that parses but lost its newline is torn too
        std::fs::write(&p, "{\"a\":1}\n{\"a\":2}").unwrap();
        let lines = read_lines(&p).unwrap();
        assert_eq!((lines.values.len(), lines.good_len), (1, 8));
        assert!(lines.torn.unwrap().contains("no newline"));
        // a bad line inside the file is an error
        std::fs::write(&p, "{\"a\":1}\nxx\n{\"a\":2}\n").unwrap();
        assert!(
            read_lines(&p)
                .unwrap_err()
                .contains("r.jsonl:2: not a JSON line")
        );
        assert!(
            read_lines(&dir.join("none.jsonl"))
                .unwrap()
                .values
                .is_empty()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn output_paths_are_checked_with_the_cause_named() {
        let dir = temp("check");
        let file = dir.join("plain");
        std::fs::write(&file, "x").unwrap();
        let e = check_writable(&file.join("sub/r.jsonl")).unwrap_err();
        assert!(e.contains("plain is a file, not a folder"), "{e}");
        let e = check_writable(&dir).unwrap_err();
        assert!(e.contains("is a folder"), "{e}");
        let fresh = dir.join("new/deeper/r.jsonl");
        check_writable(&fresh).unwrap();
        assert!(fresh.parent().unwrap().is_dir() && !fresh.exists());
        assert_eq!(
            std::fs::read_dir(fresh.parent().unwrap()).unwrap().count(),
            0,
            "probe removed"
        );
        append_line(&fresh, &serde_json::json!({"a": 1})).unwrap();
        append_line(&fresh, &serde_json::json!({"a": 2})).unwrap();
        assert_eq!(
            std::fs::read_to_string(&fresh).unwrap(),
            "{\"a\":1}\n{\"a\":2}\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
