//! The `vsr` binary as a user runs it: good input works, bad input gets one line and exit code 2.

use std::process::{Command, Output};

fn vsr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vsr"))
        .args(args)
        .output()
        .expect("run vsr")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn assert_input_error(args: &[&str], needle: &str) {
    let o = vsr(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    // Every error, ours or clap's usage errors, is exactly one line naming the problem.
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: '{err}'");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}: nothing on stdout");
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn eval_prints_the_outcome() {
    let o = vsr(&["eval", "--terrain", "flat", "--duration", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    for key in ["fitness", "ΔX", "squish", "wobble", "steps 121", "wall"] {
        assert!(out.contains(key), "missing {key}: {out}");
    }
}

#[test]
fn eval_json_lines_in_input_order() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("genes.txt");
    std::fs::write(
        &file,
        "# three genomes\n0.87,0.77,0.18,0.10,0.41\n\n0.2,0.5,0.1,0.9,0.3\n0.5 0.5 0.5 0.5 0.5\n",
    )
    .unwrap();
    let o = vsr(&[
        "eval",
        "--terrain",
        "spiky",
        "--duration",
        "2",
        "--genes-file",
        file.to_str().unwrap(),
        "--json",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[1]["genes"][0], 0.2);
    for l in &lines {
        for key in ["fitness", "delta_x", "squish", "wobble", "steps"] {
            assert!(l.get(key).is_some(), "{key} in {l}");
        }
        assert_eq!(l["steps"], 121);
    }
    // The same genome alone gives the same numbers (parallel = serial).
    let single = vsr(&[
        "eval",
        "--terrain",
        "spiky",
        "--duration",
        "2",
        "--genes",
        "0.2,0.5,0.1,0.9,0.3",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&single.stdout).unwrap();
    assert_eq!(v["fitness"], lines[1]["fitness"]);
    assert_eq!(v["squish"], lines[1]["squish"]);
}

#[test]
fn eval_writes_a_trace() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.csv");
    let o = vsr(&[
        "eval",
        "--duration",
        "1",
        "--trace",
        trace.to_str().unwrap(),
        "--trace-every",
        "6",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("t_s,voxel,centre_x"));
    // 61 steps, every 6th kept from t = 0: 11 frames × 5 voxels.
    assert_eq!(lines.count(), 11 * 5);
}

#[test]
fn custom_terrains() {
    let o = vsr(&[
        "eval",
        "--duration",
        "1",
        "--terrain",
        "triangles:period=3,height=0.4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("ground.csv");
    std::fs::write(&pts, "-50,0\n0,0.2\n50,0\n").unwrap();
    let o = vsr(&[
        "eval",
        "--duration",
        "1",
        "--terrain-file",
        pts.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = vsr(&["terrains"]);
    let out = String::from_utf8_lossy(&o.stdout);
    for t in [
        "flat",
        "spiky",
        "longspikes",
        "longerspikes",
        "sparsespike",
        "valley",
        "triangles:",
    ] {
        assert!(out.contains(t), "{t}");
    }
}

#[test]
fn bad_eval_input_is_one_line_and_exit_2() {
    assert_input_error(&["eval", "--genes", "0.1,0.2,0.3,0.4,1.5"], "gene");
    assert_input_error(&["eval", "--genes", "0.1,0.2,0.3"], "gene");
    assert_input_error(&["eval", "--genes", "0.1,0.2,0.3,0.4,NaN"], "gene");
    assert_input_error(&["eval", "--genes", "0.1,0.2,0.3,0.4,abc"], "gene 4");
    assert_input_error(&["eval", "--terrain", "lava"], "lava");
    assert_input_error(
        &["eval", "--terrain", "triangles:period=-1,height=0.4"],
        "triangles",
    );
    assert_input_error(&["eval", "--terrain", "triangles:perod=1"], "triangles");
    assert_input_error(
        &["eval", "--terrain-file", "/nonexistent/x.csv"],
        "terrain file",
    );
    assert_input_error(&["eval", "--duration", "-3"], "duration");
    assert_input_error(&["eval", "--threads", "0"], "threads");
    assert_input_error(
        &["eval", "--genes-file", "/nonexistent/g.txt"],
        "genes file",
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "0,0\nnot,a number\n").unwrap();
    assert_input_error(
        &["eval", "--terrain-file", bad.to_str().unwrap()],
        "terrain file",
    );
    let genes = dir.path().join("g.txt");
    std::fs::write(&genes, "0.1,0.2,0.3,0.4,0.5\n0.1,0.2\n").unwrap();
    assert_input_error(&["eval", "--genes-file", genes.to_str().unwrap()], ":2:");
}

#[test]
fn terrain_not_covering_the_start_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let pts = dir.path().join("short.csv");
    std::fs::write(&pts, "0,0\n10,0\n").unwrap();
    let file = pts.to_str().unwrap();
    for args in [
        vec!["eval", "--terrain-file", file],
        vec!["eval", "--terrain-file", file, "--duration", "1", "--json"],
    ] {
        assert_input_error(&args, "terrain file");
        let err = stderr(&vsr(&args));
        assert!(
            err.contains("short.csv") && err.contains("spans x"),
            "{err}"
        );
    }
    // with a genes file too: the check comes before the batch, so nothing is evaluated
    let genes = dir.path().join("g.txt");
    std::fs::write(&genes, "0.1,0.2,0.3,0.4,0.5\n0.5,0.5,0.5,0.5,0.5\n").unwrap();
    assert_input_error(
        &[
            "eval",
            "--terrain-file",
            file,
            "--genes-file",
            genes.to_str().unwrap(),
        ],
        "spans x",
    );
    // one that covers the start only just is fine
    let ok = dir.path().join("ok.csv");
    std::fs::write(&ok, "-5,0\n5,0\n").unwrap();
    let o = vsr(&[
        "eval",
        "--duration",
        "0.5",
        "--terrain-file",
        ok.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // a flat spec out of range is a bad spec, not a failed evaluation
    assert_input_error(&["eval", "--terrain", "flat:height=1e300"], "height");
    assert_input_error(&["bench", "--terrains", "flat:height=-51"], "height");
}

#[test]
fn usage_errors_are_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let genes = dir.path().join("g.txt");
    std::fs::write(&genes, "0.1,0.2,0.3,0.4,0.5\n").unwrap();
    let g = genes.to_str().unwrap();
    assert_input_error(&["eval", "--duration", "abc"], "--duration");
    assert_input_error(&["eval", "--threads", "-1"], "--threads");
    assert_input_error(&["eval", "--threads", "abc"], "--threads");
    assert_input_error(&["eval", "--trace-every", "-2"], "--trace-every");
    assert_input_error(
        &["eval", "--genes", "0.1,0.2,0.3,0.4,0.5", "--genes-file", g],
        "cannot be used with",
    );
    assert_input_error(
        &["eval", "--genes-file", g, "--trace", "t.csv"],
        "cannot be used with",
    );
    assert_input_error(&["eval", "--bogus"], "--bogus");
    assert_input_error(&["eval", "--terrain"], "--terrain");
    assert_input_error(&["evl"], "evl");
    assert_input_error(&["calibrate", "--samples", "many"], "--samples");
    assert_input_error(&["bench", "--evaluations", "-5"], "--evaluations");
    assert_input_error(&["bench", "--seed", "-1"], "--seed");
    assert_input_error(&["calibrate", "--threads", "-2"], "--threads");
    assert_input_error(
        &["calibrate", "--upper-percentile", "-5"],
        "--upper-percentile",
    );
    assert_input_error(&["terrains", "--json", "--json"], "--json");
    // `vsr call` parses its own words (before any DDS)
    assert_input_error(&["call", "frobnicate"], "frobnicate");
    assert_input_error(&["call", "get-gait"], "--terrain");
    assert_input_error(
        &["call", "get-gait", "--terrain", "flat", "--timeout", "abc"],
        "--timeout",
    );
}

#[test]
fn help_and_version_keep_their_full_text() {
    for args in [&["--help"][..], &["eval", "--help"], &["help", "eval"]] {
        let o = vsr(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        let out = stdout(&o);
        assert!(out.contains("Usage:") && out.lines().count() > 5, "{out}");
    }
    let o = vsr(&["eval", "--help"]);
    assert!(stdout(&o).contains("--terrain-file"));
    let o = vsr(&["--version"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).starts_with("vsr "), "{}", stdout(&o));
}

#[test]
fn genes_file_text_reports_the_batch_wall_once() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("genes.txt");
    std::fs::write(&file, "0.87,0.77,0.18,0.10,0.41\n0.2,0.5,0.1,0.9,0.3\n").unwrap();
    let o = vsr(&[
        "eval",
        "--duration",
        "1",
        "--genes-file",
        file.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let walls: Vec<&str> = out.lines().filter(|l| l.contains("wall")).collect();
    assert_eq!(walls.len(), 1, "{out}");
    assert!(walls[0].starts_with("batch: 2 genomes in "), "{out}");
    assert_eq!(out.lines().filter(|l| l.contains("fitness")).count(), 2);
}

#[test]
fn calibrate_runs_and_rejects_bad_input() {
    let o = vsr(&[
        "calibrate",
        "--samples",
        "2",
        "--duration",
        "0.5",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for key in [
        "2 random genomes per terrain (seed 1)",
        "squish (m²)",
        "wobble (rad²)",
        "valley",
        "failed evaluations: 0",
        "suggested 10×10 bounds (p95)",
        "preset bounds:             squish [0, 1.4] m², wobble [0, 0.14] rad²",
    ] {
        assert!(out.contains(key), "missing '{key}': {out}");
    }
    let o = vsr(&[
        "calibrate",
        "--samples",
        "1",
        "--duration",
        "0.5",
        "--seed",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples_per_terrain"], 1);
    assert_eq!(v["seed"], 4);
    assert_eq!(v["terrains"].as_array().unwrap().len(), 6);
    assert_eq!(v["failures"], 0);
    assert_eq!(
        v["preset_bounds"],
        serde_json::json!([[0.0, 1.4], [0.0, 0.14]])
    );

    assert_input_error(&["calibrate", "--samples", "0"], "--samples");
    assert_input_error(
        &["calibrate", "--upper-percentile", "0"],
        "--upper-percentile",
    );
    assert_input_error(
        &["calibrate", "--upper-percentile", "101"],
        "--upper-percentile",
    );
    assert_input_error(&["calibrate", "--duration", "0"], "--duration");
    assert_input_error(&["calibrate", "--threads", "0"], "--threads");
}

#[test]
fn bench_runs_and_rejects_bad_input() {
    let o = vsr(&[
        "bench",
        "--evaluations",
        "2",
        "--duration",
        "0.5",
        "--terrains",
        "flat,spiky",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["terrain"], "flat");
    assert_eq!(lines[1]["terrain"], "spiky");
    for l in &lines {
        assert_eq!(l["mode"], "pack");
        assert_eq!(l["errors"], 0);
        assert!(l["evals_per_s_per_core"].as_f64().unwrap() > 0.0, "{l}");
    }
    assert_eq!(lines[0]["ratio_to_first"], 1.0);
    let o = vsr(&[
        "bench",
        "--evaluations",
        "1",
        "--duration",
        "0.5",
        "--terrains",
        "valley",
        "--alone",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("one at a time") && out.contains("valley"),
        "{out}"
    );

    assert_input_error(&["bench", "--evaluations", "0"], "--evaluations");
    assert_input_error(&["bench", "--terrains", "lava"], "lava");
    assert_input_error(&["bench", "--duration", "-1"], "--duration");
}

#[test]
fn bad_experiment_config_fails_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    for (text, needle) in [
        ("terrains = [\"flat\", \"lava\"]", "terrains[1]"),
        ("trials = 0", "trials"),
        ("evaluations = -10", "evaluations"),
        ("[archive]\nshape = [10, 10, 10]", "archive.shape"),
        (
            "[archive]\nbounds = [[0.5, 0.1], [0.0, 0.1]]",
            "archive.bounds[0]",
        ),
        ("colour = \"blue\"", "colour"),
    ] {
        let cfg = dir.path().join("bad.toml");
        std::fs::write(&cfg, text).unwrap();
        let out = dir.path().join("out");
        let args = [
            "experiment",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        assert_input_error(&args, needle);
        assert_eq!(stderr(&vsr(&args)).lines().count(), 1, "{text}");
        assert!(!out.exists(), "{text}: no work may start");
    }
}

#[test]
fn killed_experiment_resumes_to_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("c.toml");
    std::fs::write(
        &cfg,
        "name = \"k\"\nmaster_seed = 3\ntrials = 6\nterrains = [\"flat\", \"spiky\"]\n\
         evaluations = 40\nbatch_size = 20\nepisode_s = 3.0\n",
    )
    .unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let run = |out: &std::path::Path, resume: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_vsr"));
        c.args([
            "experiment",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        if resume {
            c.arg("--resume");
        }
        c
    };
    assert!(run(&a, false).output().unwrap().status.success());

    let mut child = run(&b, false)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = b.join("checkpoints");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    loop {
        let n = std::fs::read_dir(&ckpt).map(|d| d.count()).unwrap_or(0);
        if n >= 3 || std::time::Instant::now() > deadline {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL of the process we started
    child.wait().unwrap();
    let o = run(&b, true).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(a.join("runs.csv")).unwrap(),
        std::fs::read(b.join("runs.csv")).unwrap()
    );
}
