//! Helpers shared by the integration tests: a short reference-gait trace and image decoding.

#![allow(dead_code)]

use sim_core::{EvalConfig, Genome, Shape, Terrain, Trace};

/// The reference gait of 2D-VSR-Sim v1.2.1 (`vsr eval`'s default).
pub const GAIT: [f64; 5] = [0.8708, 0.7708, 0.1789, 0.0995, 0.4145];

/// `seconds` of the reference gait on `terrain`, every step recorded.
pub fn trace(terrain: &Terrain, seconds: f64) -> Trace {
    let g = Genome::new(GAIT.to_vec(), &Shape::biped()).expect("reference gait");
    let cfg = EvalConfig {
        duration_s: seconds,
        ..EvalConfig::default()
    };
    vsr_render::simulate(&g, terrain, &cfg).expect("the reference gait simulates")
}

/// A decoded GIF: every frame composited onto the canvas as a viewer shows it (RGB), and each
/// frame's delay in 1/100 s.
pub struct Gif {
    pub width: usize,
    pub height: usize,
    pub frames: Vec<Vec<u8>>,
    pub delays: Vec<u16>,
}

pub fn decode_gif(bytes: &[u8]) -> Gif {
    let mut o = gif::DecodeOptions::new();
    o.set_color_output(gif::ColorOutput::RGBA);
    let mut d = o.read_info(bytes).expect("a GIF header");
    let (w, h) = (d.width() as usize, d.height() as usize);
    let mut canvas = vec![0u8; w * h * 3];
    let mut frames = Vec::new();
    let mut delays = Vec::new();
    while let Some(f) = d.read_next_frame().expect("a decodable frame") {
        let (fl, ft, fw, fh) = (
            f.left as usize,
            f.top as usize,
            f.width as usize,
            f.height as usize,
        );
        assert!(fl + fw <= w && ft + fh <= h, "frame outside the canvas");
        for y in 0..fh {
            for x in 0..fw {
                let s = 4 * (y * fw + x);
                if f.buffer[s + 3] == 0 {
                    continue; // transparent: the previous frame shows through
                }
                let t = 3 * ((ft + y) * w + fl + x);
                canvas[t..t + 3].copy_from_slice(&f.buffer[s..s + 3]);
            }
        }
        frames.push(canvas.clone());
        delays.push(f.delay);
    }
    Gif {
        width: w,
        height: h,
        frames,
        delays,
    }
}

/// A decoded PNG as (width, height, RGB bytes).
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut d = png::Decoder::new(bytes);
    d.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut r = d.read_info().expect("a PNG header");
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).expect("PNG data");
    let n = info.width as usize * info.height as usize;
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf[..n * 3].to_vec(),
        png::ColorType::Rgba => buf[..n * 4]
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect(),
        other => panic!("unexpected PNG colour type {other:?}"),
    };
    (info.width, info.height, rgb)
}

/// The RGB pixel at (x, y) of a `width`-wide image.
pub fn pixel(rgb: &[u8], width: usize, x: f64, y: f64) -> [u8; 3] {
    let (x, y) = (x.floor() as usize, y.floor() as usize);
    let i = 3 * (y * width + x);
    [rgb[i], rgb[i + 1], rgb[i + 2]]
}

/// Whether point p lies inside the convex quadrilateral q by at least `margin` (same units).
pub fn inside(q: &[[f64; 2]; 4], p: [f64; 2], margin: f64) -> bool {
    let mut sign = 0.0;
    for i in 0..4 {
        let (a, b) = (q[i], q[(i + 1) % 4]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        let cross = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len;
        if cross.abs() < margin {
            return false;
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return false;
        }
    }
    true
}
