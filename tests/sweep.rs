//! The sweep harness end to end, on `marble-run-bench` with call budgets (so every row's result
//! is deterministic): three shards in parallel processes, one killed mid-row and left with a
//! half-written last line, resumed from Slurm's array variables, merged; the merged rows equal
//! a single-process run of the same sweep.

use pylic_cases::sweep::record::result_part;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BENCH: &str = env!("CARGO_BIN_EXE_marble-run-bench");
const SWEEP: &str = env!("CARGO_BIN_EXE_sweep");

/// Six rows (3 tasks x 2 methods), each a fraction of a second, deterministic on one thread.
const ROWS: [&str; 13] = [
    "--tasks",
    "1,2,3",
    "--methods",
    "cmaes,cem",
    "--calls",
    "1500",
    "--budget",
    "600",
    "--threads",
    "1",
    "--quiet",
    "--seed",
    "3",
];

const SCHEDULER_VARS: [&str; 9] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "AWS_BATCH_JOB_ARRAY_INDEX",
    "AWS_BATCH_JOB_ARRAY_SIZE",
    "BATCH_TASK_INDEX",
    "BATCH_TASK_COUNT",
];

fn bench(extra: &[&str]) -> Command {
    let mut c = Command::new(BENCH);
    c.args(ROWS).args(extra);
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    c
}

fn ok(out: Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "failed: {stderr}");
    stderr
}

fn lines(path: &Path) -> Vec<Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pylic-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn three_shards_killed_resumed_and_merged_equal_one_process() {
    let d = dir("shards");
    let single = d.join("single.jsonl");
    ok(bench(&["--out", single.to_str().unwrap()])
        .output()
        .unwrap());
    let single_lines = lines(&single);
    assert_eq!(single_lines.len(), 6);

    let pattern = d.join("part.{shard}.jsonl");
    let pattern = pattern.to_str().unwrap();
    let mut shards: Vec<_> = (0..3)
        .map(|k| {
            bench(&["--shard", &format!("{k}/3"), "--out", pattern])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    // kill shard 1 as soon as its first row is written: it is then running its second row
    let killed = d.join("part.1-of-3.jsonl");
    let start = Instant::now();
    while !std::fs::read_to_string(&killed).is_ok_and(|t| t.lines().count() >= 1) {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "shard 1 wrote nothing"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    shards[1].kill().unwrap();
    shards[1].wait().unwrap();
    for (k, s) in shards.iter_mut().enumerate() {
        if k != 1 {
            assert!(s.wait().unwrap().success(), "shard {k}");
        }
    }
    assert_eq!(lines(&killed).len(), 1, "killed mid-row, one row kept");
    // a kill while writing leaves half a line: simulate it
    let mut text = std::fs::read_to_string(&killed).unwrap();
    text.push_str("{\"task\":2,\"method\":\"cem\",\"se");
    std::fs::write(&killed, text).unwrap();

    // the retried array task: shard 1 of 3 from Slurm's variables
    let stderr = ok(bench(&["--out", pattern])
        .env("SLURM_ARRAY_TASK_ID", "11")
        .env("SLURM_ARRAY_TASK_MIN", "10")
        .env("SLURM_ARRAY_TASK_STEP", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap());
    assert!(stderr.contains("half-written last line"), "{stderr}");
    assert!(stderr.contains("shard 1/3 (from Slurm"), "{stderr}");
    assert!(
        stderr.contains("1 already in") && stderr.contains("1 to run"),
        "{stderr}"
    );
    assert_eq!(lines(&killed).len(), 2);

    // running a finished shard again runs nothing and writes nothing
    let done = d.join("part.0-of-3.jsonl");
    let before = std::fs::read(&done).unwrap();
    let stderr = ok(bench(&["--shard", "0/3", "--out", pattern])
        .output()
        .unwrap());
    assert!(stderr.contains("0 to run"), "{stderr}");
    assert_eq!(std::fs::read(&done).unwrap(), before);

    let list = bench(&["--list"]).output().unwrap();
    assert!(list.status.success());
    let rows = d.join("rows.txt");
    std::fs::write(&rows, &list.stdout).unwrap();
    assert_eq!(String::from_utf8_lossy(&list.stdout).lines().count(), 6);
    let merged = d.join("merged.jsonl");
    let parts: Vec<String> = (0..3)
        .map(|k| {
            d.join(format!("part.{k}-of-3.jsonl"))
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    let out = Command::new(SWEEP)
        .args([
            "merge",
            "--rows",
            rows.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ])
        .args(&parts)
        .args([&parts[0]]) // a shard file given twice: its rows are duplicates, dropped
        .output()
        .unwrap();
    let stderr = ok(out);
    assert!(stderr.contains("6 rows, 2 duplicates dropped"), "{stderr}");

    let merged_lines = lines(&merged);
    assert_eq!(merged_lines.len(), single_lines.len());
    for (m, s) in merged_lines.iter().zip(&single_lines) {
        assert_eq!(
            result_part(m),
            result_part(s),
            "merged row differs from one process"
        );
        assert_eq!(s["shard"], "0/1");
        for field in [
            "host",
            "cpu_s",
            "wall_s",
            "load_start",
            "load_end",
            "config",
        ] {
            assert!(!m[field].is_null(), "{field} missing in {m}");
        }
    }
    let shards_seen: Vec<&str> = merged_lines
        .iter()
        .map(|m| m["shard"].as_str().unwrap())
        .collect();
    assert_eq!(shards_seen, ["0/3", "1/3", "2/3", "0/3", "1/3", "2/3"]);
    // the merged file reads back as the sweep's table, with no row missing
    let table = bench(&["--table", "--out", merged.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = ok(table);
    assert!(!stderr.contains("not in"), "{stderr}");

    // a missing row is listed, and the exit status says so
    let out = Command::new(SWEEP)
        .args([
            "merge",
            "--rows",
            rows.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ])
        .args(&parts[..2])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("2 rows are missing"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_sharded_sweep_needs_a_file_per_shard_and_a_good_path() {
    let d = dir("paths").join("bad");
    std::fs::create_dir_all(&d).unwrap();
    let one = d.join("one.jsonl");
    let out = bench(&["--shard", "1/2", "--out", one.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("{shard}"));
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("r.jsonl");
    let out = bench(&["--out", under.to_str().unwrap()]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("is a file, not a folder"),
        "{stderr}"
    );
    let out = bench(&["--shard", "3/3", "--out", one.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("not below the count"));
    // a results file from before the harness is not appended to
    let old = d.join("old.jsonl");
    std::fs::write(
        &old,
        "{\"maze\": 1, \"solved\": true, \"elapsed_s\": 1.0}\n",
    )
    .unwrap();
    let out = bench(&["--out", old.to_str().unwrap()]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("before the sweep harness"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&old).unwrap().lines().count(), 1);
    let _ = std::fs::remove_dir_all(d.parent().unwrap());
}
