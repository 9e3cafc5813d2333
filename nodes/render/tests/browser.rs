//! The animated SVG in a real browser: headless Chromium (Debian's `chromium`) loads it, pauses
//! it at two times and takes a screenshot of each; the shots differ and each shows the voxels
//! where the trace says they are at that time. Fails, never skips, when Chromium is missing
//! (CI: `apt-get update && apt-get install -y chromium`).

mod common;

use std::path::Path;
use std::process::Command;

use common::{decode_png, pixel, trace};
use sim_core::Terrain;
use vsr_render::{cameras, frame_at, value_colour, RenderOptions};

#[test]
fn chromium_plays_the_svg_and_shows_the_robot_moving() {
    let terrain = Terrain::parse("spiky").unwrap();
    let tr = trace(&terrain, 6.0);
    let o = RenderOptions {
        width: 640,
        height: 400,
        fps: 15.0,
        duration_s: Some(6.0),
        ..RenderOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("gait.svg");
    std::fs::write(&svg, vsr_render::svg(&tr, &terrain, &o).unwrap()).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/render/svg_in_chromium.sh");
    // frame times (k / fps) where the SVG's interpolation meets the trace exactly
    let times = [(9usize, "0.6"), (75usize, "5")];
    let out = Command::new("bash")
        .arg(&script)
        .arg(&svg)
        .arg(dir.path())
        .args(["640", "400"])
        .args(times.iter().map(|t| t.1))
        .output()
        .expect("bash runs");
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}{}",
        script.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let cams = cameras(&tr, &o);
    let mut shots = Vec::new();
    for (k, t) in times {
        let (w, h, rgb) =
            decode_png(&std::fs::read(dir.path().join(format!("shot_{t}.png"))).unwrap());
        assert_eq!((w, h), (640, 400), "screenshot at {t} s");
        let f = frame_at(&tr, k as f64 / o.fps).unwrap();
        for (i, v) in f.voxels.iter().enumerate() {
            let (x, y) = cams[k].project(v.centre);
            let got = pixel(&rgb, w as usize, x, y);
            let want = value_colour(v.area_ratio, o.colour_by.range());
            let close = (0..3).all(|c| (got[c] as i32 - want[c] as i32).abs() <= 8);
            assert!(
                close,
                "t = {t} s, voxel {i} at ({x:.0}, {y:.0}): {got:?}, want {want:?}"
            );
        }
        shots.push(rgb);
    }
    let differing = shots[0]
        .chunks_exact(3)
        .zip(shots[1].chunks_exact(3))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differing > 2000,
        "only {differing} pixels differ between 0.6 s and 5 s"
    );
}
