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
    // Our own errors are exactly one line; clap's usage errors start with one line naming it.
    assert!(
        err.lines().next().is_some_and(|l| l.starts_with("error:")),
        "{err}"
    );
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
