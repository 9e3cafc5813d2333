//! `vsr render` as a user runs it: a short GIF, an animated SVG, a strobe PNG and an archive map
//! are written and are valid files (checked here by walking their block and chunk structure —
//! the library's own tests decode the pixels); bad options get one line on stderr and exit code
//! 2, before anything is simulated, and leave no file behind; and a 25-s gait renders to a GIF in
//! less than 25 s of CPU time even in this unoptimised test build (the README's figure is for
//! the release build).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vsr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vsr"))
        .arg("render")
        .args(args)
        .output()
        .expect("run vsr render")
}

fn ok(args: &[&str]) -> String {
    let o = vsr(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{args:?}: exit {:?}: {err}", o.status);
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn input_error(args: &[&str], needle: &str) {
    let o = vsr(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err:?}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A GIF's logical screen size, its frame count and the sum of the frame delays (1/100 s),
/// from its block structure; panics on anything malformed or truncated.
fn gif_info(b: &[u8]) -> (u16, u16, usize, u32) {
    assert!(
        b.starts_with(b"GIF89a") || b.starts_with(b"GIF87a"),
        "GIF header"
    );
    let u16le = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
    let (w, h) = (u16le(6), u16le(8));
    let table = |packed: u8| {
        if packed & 0x80 != 0 {
            3 << ((packed & 7) + 1)
        } else {
            0
        }
    };
    let mut i = 13 + table(b[10]);
    // skips data sub-blocks from i; returns the index after the terminator
    let sub_blocks = |mut i: usize| loop {
        let n = b[i] as usize;
        i += 1;
        if n == 0 {
            return i;
        }
        i += n;
    };
    let (mut frames, mut delay) = (0usize, 0u32);
    loop {
        match b[i] {
            0x21 => {
                if b[i + 1] == 0xF9 {
                    delay += u32::from(u16le(i + 4));
                }
                i = sub_blocks(i + 2);
            }
            0x2C => {
                let packed = b[i + 9];
                i += 10 + table(packed);
                i = sub_blocks(i + 1); // after the LZW minimum code size
                frames += 1;
            }
            0x3B => {
                assert_eq!(i + 1, b.len(), "bytes after the GIF trailer");
                return (w, h, frames, delay);
            }
            x => panic!("bad GIF block 0x{x:02x} at {i}"),
        }
    }
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &x in data {
        c ^= u32::from(x);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A PNG's size from IHDR, after checking the signature, every chunk's CRC, IDAT and IEND.
fn png_size(b: &[u8]) -> (u32, u32) {
    assert!(b.starts_with(b"\x89PNG\r\n\x1a\n"), "PNG signature");
    let u32be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    let (mut i, mut size, mut idat) = (8usize, None, 0);
    loop {
        let len = u32be(i) as usize;
        let kind = &b[i + 4..i + 8];
        let body = &b[i + 4..i + 8 + len];
        assert_eq!(crc32(body), u32be(i + 8 + len), "CRC of {kind:?}");
        match kind {
            b"IHDR" => size = Some((u32be(i + 8), u32be(i + 12))),
            b"IDAT" => idat += 1,
            b"IEND" => {
                assert_eq!(i + 12 + len, b.len(), "bytes after IEND");
                assert!(idat > 0, "no image data");
                return size.expect("IHDR first");
            }
            _ => {}
        }
        i += 12 + len;
    }
}

#[test]
fn gif_svg_strobe_and_archive_files_are_valid() {
    let tmp = tempfile::tempdir().expect("tmp");
    let p = |name: &str| tmp.path().join(name).to_string_lossy().into_owned();

    // a short GIF: 2 s at 10 fps = 20 frames of 1/10 s
    let gif = p("gait.gif");
    let out = ok(&[
        "--terrain",
        "spiky",
        "--duration",
        "2",
        "--fps",
        "10",
        "--out",
        &gif,
    ]);
    assert!(out.contains("20 frames at 10 fps"), "{out}");
    let (w, h, frames, delay) = gif_info(&std::fs::read(&gif).expect("gif"));
    assert_eq!((w, h, frames, delay), (320, 200, 20, 200));

    // the default --fps is 30
    let gif30 = p("default-fps.gif");
    ok(&["--duration", "1", "--colour", "control", "--out", &gif30]);
    let (_, _, frames, delay) = gif_info(&std::fs::read(&gif30).expect("gif"));
    assert_eq!(frames, 30, "default --fps 30");
    assert!(
        (90..=110).contains(&delay),
        "delays add up to ~1 s: {delay}"
    );

    // an animated SVG (SMIL), 640 x 400 by default
    let svg = p("gait.svg");
    ok(&[
        "--terrain",
        "flat",
        "--duration",
        "2",
        "--fps",
        "10",
        "--out",
        &svg,
    ]);
    let text = std::fs::read_to_string(&svg).expect("svg");
    let start = text.find("<svg").expect("an <svg> element");
    assert!(text[..start].trim().is_empty() || text[..start].trim_start().starts_with("<?xml"));
    assert!(text.trim_end().ends_with("</svg>"), "svg closed");
    assert!(text.contains("<animate"), "SMIL animation");
    assert!(
        text[start..]
            .split('>')
            .next()
            .is_some_and(|t| t.contains("640")),
        "default width 640"
    );

    // a strobe PNG, 1200 px wide by default, an outline every second
    let png = p("strobe.png");
    let out = ok(&[
        "--terrain",
        "spiky",
        "--duration",
        "4",
        "--every",
        "1",
        "--out",
        &png,
    ]);
    assert!(out.contains("an outline every 1 s"), "{out}");
    let (w, h) = png_size(&std::fs::read(&png).expect("png"));
    assert_eq!(w, 1200);
    assert!((64..=4096).contains(&h), "{w}x{h}");

    // an archive of the paper run as a heat map with strobes of its best elites
    let archive = root().join("results/paper/archives/map-elites__flat__000.json");
    let grid = p("grid.png");
    let out = ok(&[
        "--archive",
        archive.to_str().expect("utf8"),
        "--terrain",
        "flat",
        "--duration",
        "2",
        "--top",
        "3",
        "--out",
        &grid,
    ]);
    assert!(out.contains("top 3 re-simulated on flat"), "{out}");
    assert_eq!(
        png_size(&std::fs::read(&grid).expect("grid")),
        (1200, 640),
        "default archive map size"
    );
    let (w, h) = {
        let g2 = p("grid-small.png");
        ok(&[
            "--archive",
            archive.to_str().expect("utf8"),
            "--duration",
            "1",
            "--width",
            "600",
            "--height",
            "300",
            "--out",
            &g2,
        ]);
        png_size(&std::fs::read(&g2).expect("grid"))
    };
    assert_eq!((w, h), (600, 300));
}

#[test]
fn bad_options_are_one_line_errors_and_leave_no_file() {
    let tmp = tempfile::tempdir().expect("tmp");
    let p = |name: &str| tmp.path().join(name).to_string_lossy().into_owned();
    let archive = root().join("results/paper/archives/map-elites__flat__000.json");
    let a = archive.to_str().expect("utf8");
    let (png, gif, svg) = (p("x.png"), p("x.gif"), p("x.svg"));
    let t = std::time::Instant::now();
    // ground that does not reach under the robot's start
    let short = p("short.csv");
    std::fs::write(&short, "0,0\n10,0\n").expect("write");
    input_error(&["--terrain-file", &short, "--out", &gif], "robot starts");
    // --every: at least one simulation step, at most 2000 outlines (was: a hang)
    input_error(&["--every", "1e-12", "--out", &png], "--every");
    input_error(&["--every", "0", "--out", &png], "1/60 s");
    input_error(&["--every", "-1", "--out", &png], "1/60 s");
    input_error(&["--every", "NaN", "--out", &png], "--every");
    input_error(
        &["--every", "0.02", "--duration", "3600", "--out", &png],
        "outlines",
    );
    input_error(
        &["--archive", a, "--every", "1e-12", "--out", &png],
        "--every",
    );
    // sizes and the rest, checked before simulating
    input_error(&["--width", "10", "--out", &png], "width");
    input_error(&["--width", "100000", "--out", &png], "width");
    input_error(&["--width", "0", "--out", &gif], "size");
    input_error(&["--height", "5", "--out", &svg], "size");
    input_error(&["--archive", a, "--width", "50", "--out", &png], "size");
    input_error(&["--archive", a, "--top", "50", "--out", &png], "strobes");
    input_error(&["--fps", "0", "--out", &gif], "fps");
    input_error(&["--fps", "500", "--out", &svg], "fps");
    input_error(&["--view", "-3", "--out", &gif], "view");
    input_error(&["--duration", "0", "--out", &gif], "--duration");
    input_error(&["--duration", "1e300", "--out", &png], "--duration");
    input_error(&["--out", &p("x.jpg")], "unknown picture type");
    input_error(&["--genes", "2,0,0,0,0", "--out", &gif], "gene");
    input_error(&["--terrain", "nowhere", "--out", &gif], "nowhere");
    input_error(&["--archive", a, "--out", &gif], "must end in .png");
    input_error(
        &["--archive", &p("missing.json"), "--out", &png],
        "cannot read archive",
    );
    let junk = p("junk.json");
    std::fs::write(&junk, "{\"not\": \"an archive\"}").expect("write");
    input_error(&["--archive", &junk, "--out", &png], "bad archive");
    let nowhere = tmp.path().join("no/such/dir/x.gif");
    input_error(
        &["--duration", "0.5", "--out", &nowhere.to_string_lossy()],
        "cannot write",
    );
    // clap's own errors (unknown flag, bad number) are exit code 2 too
    let o = vsr(&["--fps", "fast", "--out", &gif]);
    assert_eq!(o.status.code(), Some(2));
    // nothing was simulated for long, and no output file was created
    assert!(
        t.elapsed() < std::time::Duration::from_secs(60),
        "{:?}",
        t.elapsed()
    );
    for f in [&png, &gif, &svg] {
        assert!(!Path::new(f).exists(), "{f} was created");
    }
}

/// "Faster than real time" in CI: a 25-s gait (the default --duration) rendered to a 15-fps GIF
/// (375 frames) must take less than 25 s. This test build is unoptimised (about 15× slower than
/// the release build the README's figure is for) and shares two cores with the other tests, so
/// the bound is on the renderer's CPU time (user + system, from bash's `time`), which load does
/// not inflate; wall time is printed. Measured: ≈ 6 s CPU, so the margin is about 4×.
#[test]
fn a_25_s_gait_renders_to_gif_in_less_cpu_time_than_it_lasts() {
    let tmp = tempfile::tempdir().expect("tmp");
    let gif = tmp.path().join("25s.gif");
    let o = Command::new("bash")
        .args([
            "-c",
            "TIMEFORMAT='CPU %U %S WALL %R'; time \"$@\" >/dev/null",
            "bash",
            env!("CARGO_BIN_EXE_vsr"),
            "render",
            "--terrain",
            "spiky",
            "--fps",
            "15",
            "--out",
            gif.to_str().expect("utf8"),
        ])
        .output()
        .expect("bash");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("CPU "))
        .expect("time output");
    let f: Vec<f64> = line
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    let (cpu, wall) = (f[0] + f[1], f[2]);
    println!(
        "25-s gait, 15 fps GIF: {cpu:.2} s CPU, {wall:.2} s wall (debug build) = {:.3} × real time in CPU",
        cpu / 25.0
    );
    let (_, _, frames, delay) = gif_info(&std::fs::read(&gif).expect("gif"));
    assert_eq!(frames, 375, "default --duration 25 s at 15 fps");
    assert!(
        (2450..=2550).contains(&delay),
        "delays add up to 25 s: {delay}"
    );
    assert!(
        cpu < 25.0,
        "rendering a 25-s gait took {cpu:.1} s of CPU, longer than the gait"
    );
}
