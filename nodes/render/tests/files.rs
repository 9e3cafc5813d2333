//! The files are valid (GIF frames and delays, SVG animation elements, PNG sizes) and the GIF
//! shows the robot where the trace says it is.

mod common;

use common::{decode_gif, decode_png, inside, pixel, trace};
use optim::{CellRule, GridArchive};
use sim_core::{EvalConfig, Terrain};
use vsr_render::{
    cameras, colours, frame_at, value_colour, voxel_palette, ArchiveOptions, CameraMode, ColourBy,
    RenderError, RenderOptions, StrobeOptions,
};

fn opts(fps: f64, seconds: f64) -> RenderOptions {
    RenderOptions {
        fps,
        duration_s: Some(seconds),
        ..RenderOptions::default()
    }
}

#[test]
fn gif_has_fps_times_duration_frames_and_plays_in_real_time() {
    let terrain = Terrain::parse("spiky").unwrap();
    let tr = trace(&terrain, 2.0);
    for (fps, expected) in [(10.0, 20usize), (15.0, 30), (30.0, 60)] {
        let mut bytes = Vec::new();
        let n = vsr_render::gif(&tr, &terrain, &opts(fps, 2.0), &mut bytes).unwrap();
        assert_eq!(n, expected);
        let g = decode_gif(&bytes);
        assert_eq!((g.width, g.height), (320, 200));
        assert_eq!(g.frames.len(), expected, "{fps} fps");
        let total: u32 = g.delays.iter().map(|&d| d as u32).sum();
        assert_eq!(total, 200, "{fps} fps: delays add up to 2 s");
    }
}

#[test]
fn gif_frames_show_the_robot_where_the_trace_says() {
    let terrain = Terrain::parse("spiky").unwrap();
    let tr = trace(&terrain, 3.0);
    for (camera, colour_by) in [
        (CameraMode::Page, ColourBy::AreaRatio),
        (CameraMode::Follow, ColourBy::Control),
    ] {
        let o = RenderOptions {
            camera,
            colour_by,
            ..opts(10.0, 3.0)
        };
        let mut bytes = Vec::new();
        vsr_render::gif(&tr, &terrain, &o, &mut bytes).unwrap();
        let g = decode_gif(&bytes);
        let cams = cameras(&tr, &o);
        let palette = voxel_palette();
        let mut centre_checks = 0;
        for k in [0usize, 9, 17, 29] {
            let f = frame_at(&tr, k as f64 / o.fps).unwrap();
            let cam = cams[k];
            let img = &g.frames[k];
            for (i, v) in f.voxels.iter().enumerate() {
                // the pixel at each voxel's centre has exactly that voxel's colour
                let (x, y) = cam.project(v.centre);
                let want = value_colour(colour_by.value(v), colour_by.range());
                assert_eq!(
                    pixel(img, g.width, x, y),
                    want,
                    "{camera:?} frame {k} voxel {i} at ({x:.1}, {y:.1})"
                );
            }
            // the pixel at the robot's centre is a voxel colour wherever that point is inside a
            // voxel (the biped's centre lies near the bottom of its top-middle voxel)
            let c = f.centre;
            if let Some(v) = f
                .voxels
                .iter()
                .find(|v| inside(&v.corners, c, 2.0 / cam.px_per_m))
            {
                let (x, y) = cam.project(c);
                let got = pixel(img, g.width, x, y);
                assert!(palette.contains(&got), "frame {k}: {got:?} at the centre");
                assert_eq!(got, value_colour(colour_by.value(v), colour_by.range()));
                centre_checks += 1;
            }
            // and well above the robot is sky
            let top = f
                .voxels
                .iter()
                .flat_map(|v| v.corners.iter().map(|p| p[1]))
                .fold(f64::NEG_INFINITY, f64::max);
            let (x, y) = cam.project([c[0], top + 1.0]);
            assert_eq!(
                pixel(img, g.width, x, y),
                colours::SKY,
                "frame {k} above the robot"
            );
        }
        assert!(
            centre_checks >= 1,
            "the robot centre was inside a voxel in no checked frame"
        );
    }
}

#[test]
fn the_paging_camera_keeps_the_robot_in_view() {
    let terrain = Terrain::parse("flat").unwrap();
    let tr = trace(&terrain, 25.0);
    let o = RenderOptions::default();
    let cams = cameras(&tr, &o);
    assert_eq!(cams.len(), o.frame_count(&tr) + 1);
    let mut jumps = 0;
    for (k, cam) in cams.iter().enumerate() {
        let f = frame_at(&tr, k as f64 / o.fps).unwrap();
        let (x, y) = cam.project(f.centre);
        assert!(
            (0.25 * 320.0..=0.75 * 320.0).contains(&x),
            "frame {k}: x {x}"
        );
        assert!((0.3 * 200.0..=0.8 * 200.0).contains(&y), "frame {k}: y {y}");
        if k > 0 && cams[k - 1] != *cam {
            jumps += 1;
        }
    }
    // ≈ 19 m over a 30 m view: the camera must have moved, but only a few times
    assert!((1..=6).contains(&jumps), "{jumps} jumps");
}

#[test]
fn svg_parses_and_animates_every_voxel_and_the_camera() {
    let terrain = Terrain::parse("spiky").unwrap();
    let tr = trace(&terrain, 2.0);
    let o = RenderOptions {
        width: 640,
        height: 400,
        ..opts(15.0, 2.0)
    };
    let text = vsr_render::svg(&tr, &terrain, &o).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(
        root.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    assert_eq!(root.attribute("width"), Some("640"));
    assert_eq!(root.attribute("height"), Some("400"));
    let n = o.frame_count(&tr);
    assert_eq!(n, 30);
    let voxels: Vec<_> = doc
        .descendants()
        .filter(|e| e.has_tag_name("polygon") && e.attribute("class") == Some("voxel"))
        .collect();
    assert_eq!(voxels.len(), 5);
    for v in &voxels {
        let anims: Vec<_> = v.children().filter(|c| c.has_tag_name("animate")).collect();
        let points = anims
            .iter()
            .find(|a| a.attribute("attributeName") == Some("points"))
            .expect("a points animation");
        assert_eq!(points.attribute("dur"), Some("2s"));
        assert_eq!(points.attribute("repeatCount"), Some("indefinite"));
        let values: Vec<&str> = points.attribute("values").unwrap().split(';').collect();
        assert_eq!(values.len(), n + 1);
        for val in &values {
            let pts: Vec<f64> = val
                .split([' ', ','])
                .map(|x| x.parse().expect("a number"))
                .collect();
            assert_eq!(pts.len(), 8, "4 corners");
        }
        assert_ne!(values[0], values[n], "the voxel moves");
        let fill = anims
            .iter()
            .find(|a| a.attribute("attributeName") == Some("fill"))
            .expect("a fill animation");
        assert_eq!(fill.attribute("values").unwrap().split(';').count(), n + 1);
    }
    let cam = doc
        .descendants()
        .find(|e| e.has_tag_name("animateTransform"))
        .expect("a camera animation");
    assert_eq!(cam.attribute("type"), Some("translate"));
    assert_eq!(cam.attribute("values").unwrap().split(';').count(), n + 1);
    let clock = doc
        .descendants()
        .filter(|e| e.attribute("class") == Some("clock"))
        .count();
    assert_eq!(clock, 4, "a label every 0.5 s");
    assert!(doc
        .descendants()
        .any(|e| e.attribute("id") == Some("ground")));
}

#[test]
fn strobe_png_has_the_size_it_reports() {
    let terrain = Terrain::parse("spiky").unwrap();
    let tr = trace(&terrain, 5.0);
    for width in [400u32, 1200] {
        let mut bytes = Vec::new();
        let o = StrobeOptions {
            width,
            every_s: 1.0,
            title: None,
        };
        let (w, h) = vsr_render::strobe_png(&tr, &terrain, &o, &mut bytes).unwrap();
        let (pw, ph, rgb) = decode_png(&bytes);
        assert_eq!((pw, ph), (w, h));
        assert_eq!(w, width);
        assert!(h >= 64 && h < w, "{w}x{h}");
        // sky and ground are in the picture, and outlines and labels (neither)
        let n = rgb.len() / 3;
        let count = |c: [u8; 3]| rgb.chunks_exact(3).filter(|p| *p == c).count();
        assert!(count(colours::SKY) > n / 4);
        assert!(count(colours::GROUND) > n / 20);
        assert!(count(colours::SKY) + count(colours::GROUND) < n);
    }
}

fn small_archive() -> GridArchive {
    let mut a = GridArchive::new(&[10, 10], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap();
    let genomes = [
        ([0.8708, 0.7708, 0.1789, 0.0995, 0.4145], 0.85, [0.15, 0.25]),
        ([0.5, 0.5, 0.5, 0.5, 0.5], 0.30, [0.55, 0.45]),
        ([0.9, 0.2, 0.1, 0.6, 0.3], 0.60, [0.75, 0.85]),
    ];
    for (i, (g, f, d)) in genomes.iter().enumerate() {
        a.add(g, *f, d, i as u64).unwrap();
    }
    a
}

#[test]
fn archive_png_has_the_requested_size() {
    let a = small_archive();
    let o = ArchiveOptions {
        width: 900,
        height: 480,
        top: 2,
        eval: EvalConfig {
            duration_s: 2.0,
            ..EvalConfig::default()
        },
        ..ArchiveOptions::default()
    };
    let mut bytes = Vec::new();
    let size =
        vsr_render::archive_png(&a, &Terrain::parse("flat").unwrap(), &o, &mut bytes).unwrap();
    assert_eq!(size, (900, 480));
    let (w, h, rgb) = decode_png(&bytes);
    assert_eq!((w, h), (900, 480));
    // the heat map and the strobes' sky are both there
    assert!(rgb.chunks_exact(3).any(|p| p == colours::SKY));
    assert!(rgb.chunks_exact(3).any(|p| p == vsr_render::viridis(1.0)));
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let terrain = Terrain::parse("flat").unwrap();
    let tr = trace(&terrain, 1.0);
    let mut sink = Vec::new();
    for bad in [
        RenderOptions {
            fps: 0.0,
            ..RenderOptions::default()
        },
        RenderOptions {
            fps: 60.0,
            ..RenderOptions::default()
        },
        RenderOptions {
            width: 0,
            ..RenderOptions::default()
        },
        RenderOptions {
            duration_s: Some(f64::NAN),
            ..RenderOptions::default()
        },
        RenderOptions {
            view_width_m: -1.0,
            ..RenderOptions::default()
        },
    ] {
        assert!(matches!(
            vsr_render::gif(&tr, &terrain, &bad, &mut sink),
            Err(RenderError::Options(_))
        ));
        assert!(matches!(
            vsr_render::svg(&tr, &terrain, &bad),
            Err(RenderError::Options(_))
        ));
    }
    let empty = sim_core::Trace {
        every_steps: 1,
        frames: Vec::new(),
    };
    let o = RenderOptions::default();
    assert!(matches!(
        vsr_render::gif(&empty, &terrain, &o, &mut sink),
        Err(RenderError::EmptyTrace)
    ));
    assert!(matches!(
        vsr_render::svg(&empty, &terrain, &o),
        Err(RenderError::EmptyTrace)
    ));
    assert!(matches!(
        vsr_render::strobe_png(&empty, &terrain, &StrobeOptions::default(), &mut sink),
        Err(RenderError::EmptyTrace)
    ));
    let one_d = GridArchive::new(&[10], &[(0.0, 1.0)], CellRule::Qdpy).unwrap();
    assert!(matches!(
        vsr_render::archive_png(&one_d, &terrain, &ArchiveOptions::default(), &mut sink),
        Err(RenderError::Archive(_))
    ));
}

#[test]
fn strobe_intervals_and_sizes_are_bounded() {
    let terrain = Terrain::parse("flat").unwrap();
    let tr = trace(&terrain, 2.0);
    let mut sink = Vec::new();
    let t = std::time::Instant::now();
    // below one simulation step, or too many outlines: an error at once, no loop over 1e12 frames
    for every_s in [1e-12, 0.0, -1.0, f64::NAN, 0.01] {
        let o = StrobeOptions {
            every_s,
            ..StrobeOptions::default()
        };
        assert!(
            matches!(
                vsr_render::strobe_png(&tr, &terrain, &o, &mut sink),
                Err(RenderError::Options(_))
            ),
            "{every_s}"
        );
        let a = ArchiveOptions {
            every_s,
            ..ArchiveOptions::default()
        };
        assert!(
            matches!(a.validate(), Err(RenderError::Options(_))),
            "{every_s}"
        );
    }
    assert!(t.elapsed() < std::time::Duration::from_secs(1));
    // one step is the shortest interval
    assert!(vsr_render::check_strobe_interval(1.0 / 60.0, 25.0).is_ok());
    assert!(vsr_render::check_strobe_interval(vsr_render::MIN_STROBE_INTERVAL_S, 25.0).is_ok());
    // at most MAX_STROBE_OUTLINES outlines
    assert!(vsr_render::check_strobe_interval(1.0, 1999.0).is_ok());
    assert!(vsr_render::check_strobe_interval(1.0, 2000.0).is_err());
    // sizes are checked before anything is drawn
    let o = StrobeOptions {
        width: 10,
        ..StrobeOptions::default()
    };
    assert!(matches!(o.validate(25.0), Err(RenderError::Options(_))));
    let a = ArchiveOptions {
        width: 100,
        ..ArchiveOptions::default()
    };
    assert!(matches!(a.validate(), Err(RenderError::Options(_))));
    let a = ArchiveOptions {
        top: 21,
        ..ArchiveOptions::default()
    };
    assert!(matches!(a.validate(), Err(RenderError::Options(_))));
}
