//! `bag info` / `bag play` / `bag recover` on bad input: a missing path, a non-MCAP file, a
//! truncated bag, a directory without metadata.yaml — one clear line on stderr, exit code 2.
//! Also out-of-range durations (`record --duration 1e300`, `bag play --delay 1e300`,
//! `call --timeout 1e300`: an error, never a panic). No DDS: these fail before any participant
//! is created.

use std::path::Path;
use std::process::Command;

use vsr_bag::{BagWriter, BagWriterOptions};

fn bag_cmd(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_recorder"))
        .arg("bag")
        .args(args)
        .env("VSR_RUN_SECS", "5")
        .output()
        .expect("recorder");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn run(exe: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(exe)
        .args(args)
        .env("VSR_RUN_SECS", "5")
        .output()
        .expect("run");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// One line on stderr naming `needle`, no panic, exit code `want`.
fn expect_error_line(
    what: &[&str],
    (code, _out, err): (i32, String, String),
    want: i32,
    needle: &str,
) {
    assert!(!err.contains("panicked"), "{what:?}: {err}");
    assert_eq!(code, want, "{what:?}: exit code {code}, stderr {err}");
    assert_eq!(err.lines().count(), 1, "{what:?}: not one line: {err:?}");
    assert!(err.starts_with("error: "), "{what:?}: {err}");
    assert!(err.contains(needle), "{what:?}: {err:?} lacks {needle:?}");
}

fn expect_input_error(args: &[&str], needle: &str) {
    let (code, _out, err) = bag_cmd(args);
    assert_eq!(code, 2, "{args:?}: exit code {code}, stderr {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err:?}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

fn small_bag(dir: &Path) {
    let w = BagWriter::create(dir, BagWriterOptions::default()).expect("create");
    let ch = w
        .add_topic_for::<vsr_msgs::Gait>("/vsr/gait", &[vsr_bag::QosProfile::default()])
        .expect("topic");
    for i in 0..200u64 {
        let g = vsr_msgs::Gait {
            genes: vec![0.1 * i as f64; 5],
            ..Default::default()
        };
        w.write(
            ch,
            &g,
            1_000_000_000 + i * 1_000_000,
            1_000_000_000 + i * 1_000_000,
        )
        .expect("write");
    }
    w.close().expect("close");
}

#[test]
fn bad_bags_give_one_line_errors() {
    let tmp = tempfile::tempdir().expect("tmp");
    let missing = tmp.path().join("missing");
    let m = missing.to_str().expect("utf8");
    expect_input_error(&["info", m], "no such file");
    expect_input_error(&["play", m], "no such file");
    expect_input_error(&["recover", m], "no such file");

    let junk = tmp.path().join("junk.mcap");
    std::fs::write(&junk, b"PK\x03\x04 definitely a zip, not an MCAP file").expect("write");
    let j = junk.to_str().expect("utf8");
    expect_input_error(&["info", j], "not an MCAP file");
    expect_input_error(&["play", j], "not an MCAP file");

    let good = tmp.path().join("good");
    small_bag(&good);
    let (code, out, err) = bag_cmd(&["info", good.to_str().expect("utf8")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("/vsr/gait") && out.contains("200"), "{out}");

    // Truncated: the storage file cut in half (no summary, no footer).
    let mcap = good.join("good_0.mcap");
    let bytes = std::fs::read(&mcap).expect("read");
    let cut = tmp.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let c = cut.to_str().expect("utf8");
    expect_input_error(&["info", c], "truncated");
    expect_input_error(&["play", c], "truncated");

    // A bag directory whose metadata.yaml is gone (recorder killed before close).
    std::fs::remove_file(good.join("metadata.yaml")).expect("rm");
    let g = good.to_str().expect("utf8");
    expect_input_error(&["info", g], "metadata.yaml");
    expect_input_error(&["play", g], "metadata.yaml");

    // Bad options.
    expect_input_error(&["play", j, "--rate", "abc"], "--rate");
    expect_input_error(&["frobnicate"], "frobnicate");
}

#[test]
fn bad_play_options_are_input_errors() {
    let tmp = tempfile::tempdir().expect("tmp");
    let good = tmp.path().join("b");
    small_bag(&good);
    let g = good.to_str().expect("utf8");
    expect_input_error(&["play", g, "--rate", "0"], "rate");
    expect_input_error(&["play", g, "--rate", "-1"], "rate");
    expect_input_error(&["play", g, "--delay", "-1"], "delay");
    expect_input_error(&["play", g, "--clock", "0"], "clock");
}

#[test]
fn huge_durations_are_errors_not_panics() {
    let tmp = tempfile::tempdir().expect("tmp");
    let good = tmp.path().join("b");
    small_bag(&good);
    let g = good.to_str().expect("utf8");
    // bag play --delay (was a panic in Duration::from_secs_f64)
    expect_input_error(&["play", g, "--delay", "1e300"], "--delay");
    expect_input_error(&["play", g, "--delay", "inf"], "--delay");
    expect_input_error(&["play", g, "--delay", "NaN"], "--delay");
    expect_input_error(&["play", g, "--clock", "1e300"], "clock");
    expect_input_error(&["play", g, "--clock", "5000"], "clock");
    // record --duration, by the recorder executable and by `vsr record`
    let recorder = env!("CARGO_BIN_EXE_recorder");
    let vsr = env!("CARGO_BIN_EXE_vsr");
    let out = tmp.path().join("never").to_string_lossy().into_owned();
    for d in ["1e300", "inf", "NaN", "0", "-1", "1e9"] {
        let args = ["--out", out.as_str(), "--duration", d];
        expect_error_line(&args, run(recorder, &args), 2, "--duration");
        let vargs = ["record", "--out", out.as_str(), "--duration", d];
        expect_error_line(&vargs, run(vsr, &vargs), 2, "--duration");
    }
    expect_error_line(&["--bogus"], run(recorder, &["--bogus"]), 2, "--bogus");
    expect_error_line(
        &["--ros-args", "-p"],
        run(vsr, &["record", "--ros-args", "-p"]),
        2,
        "-p",
    );
    assert!(!Path::new(&out).exists(), "no bag was created");
    // call --timeout: checked before any DDS, bad input like every other: exit code 2
    for t in ["1e300", "inf", "0"] {
        let args = ["call", "get-gait", "--terrain", "flat", "--timeout", t];
        expect_error_line(&args, run(vsr, &args), 2, "--timeout");
    }
}
