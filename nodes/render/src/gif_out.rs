//! Animated GIF: a fixed palette (every voxel colour exact) and frames that store only what
//! changed since the previous one.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Write;

use sim_core::{Terrain, Trace};

use crate::draw::{ensure_font, render_frame};
use crate::{cameras, colours, frame_at, voxel_palette, RenderError, RenderOptions};

/// Palette index never drawn: the transparent pixels of delta frames.
const TRANSPARENT: u8 = 0;
/// Palette entries: 128, so LZW codes start at 8 bits (the encoder sizes them by the largest
/// index used).
const PALETTE_LEN: usize = 128;

/// The GIF's global palette and an exact-then-nearest RGB → index map.
struct Palette {
    colours: Vec<[u8; 3]>,
    cache: HashMap<[u8; 3], u8>,
}

fn blend(a: [u8; 3], b: [u8; 3], t: f64) -> [u8; 3] {
    let l = |i: usize| (a[i] as f64 + (b[i] as f64 - a[i] as f64) * t).round() as u8;
    [l(0), l(1), l(2)]
}

impl Palette {
    fn new() -> Palette {
        let mut c = vec![
            [255, 0, 255], // TRANSPARENT
            colours::SKY,
            colours::GROUND,
            colours::GROUND_LINE,
            colours::MARKER,
            colours::INK,
        ];
        c.extend(voxel_palette());
        // anti-aliased text and edges: blends of the fixed colours
        let pairs = [
            (colours::INK, colours::SKY, 24),
            (colours::INK, colours::GROUND, 12),
            (colours::GROUND_LINE, colours::SKY, 12),
            (colours::GROUND_LINE, colours::GROUND, 12),
            (colours::MARKER, colours::GROUND, 6),
            (colours::GROUND, colours::SKY, 8),
        ];
        for (a, b, n) in pairs {
            for i in 1..n {
                c.push(blend(a, b, i as f64 / n as f64));
            }
        }
        c.truncate(PALETTE_LEN);
        while c.len() < PALETTE_LEN {
            c.push(colours::SKY);
        }
        Palette {
            colours: c,
            cache: HashMap::new(),
        }
    }

    fn bytes(&self) -> Vec<u8> {
        self.colours.iter().flatten().copied().collect()
    }

    fn index(&mut self, rgb: [u8; 3]) -> u8 {
        if let Some(&i) = self.cache.get(&rgb) {
            return i;
        }
        let mut best = (u32::MAX, 0u8);
        for (i, c) in self.colours.iter().enumerate().skip(1) {
            let d = (0..3)
                .map(|k| {
                    let e = c[k] as i32 - rgb[k] as i32;
                    (e * e) as u32
                })
                .sum::<u32>();
            if d < best.0 {
                best = (d, i as u8);
            }
        }
        self.cache.insert(rgb, best.1);
        best.1
    }

    fn map(&mut self, rgb: &[u8], out: &mut [u8]) {
        let mut last = ([0u8; 3], 0u8, false);
        for (px, o) in rgb.chunks_exact(3).zip(out.iter_mut()) {
            let c = [px[0], px[1], px[2]];
            if !(last.2 && last.0 == c) {
                last = (c, self.index(c), true);
            }
            *o = last.1;
        }
    }
}

/// The bounding box (left, top, width, height) of the pixels that differ, if any.
fn changed_box(a: &[u8], b: &[u8], w: usize) -> Option<(usize, usize, usize, usize)> {
    let h = a.len() / w;
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..h {
        let (ra, rb) = (&a[y * w..(y + 1) * w], &b[y * w..(y + 1) * w]);
        if ra == rb {
            continue;
        }
        let l = ra.iter().zip(rb).position(|(p, q)| p != q).unwrap_or(0);
        let r = w - ra
            .iter()
            .rev()
            .zip(rb.iter().rev())
            .position(|(p, q)| p != q)
            .unwrap_or(0);
        x0 = x0.min(l);
        x1 = x1.max(r);
        y0 = y0.min(y);
        y1 = y + 1;
    }
    (x0 != usize::MAX).then(|| (x0, y0, x1 - x0, y1 - y0))
}

/// Writes the animation of `trace` on `terrain` as a looping GIF to `w` and returns the number of
/// frames: [`RenderOptions::frame_count`], frame k showing the trace at t = k / fps. The camera
/// follows the robot as [`cameras`] says.
pub fn gif<W: Write>(
    trace: &Trace,
    terrain: &Terrain,
    opts: &RenderOptions,
    w: W,
) -> Result<usize, RenderError> {
    opts.validate()?;
    ensure_font()?;
    let first = trace.frames.first().ok_or(RenderError::EmptyTrace)?;
    let x_start = first.centre[0];
    let n = opts.frame_count(trace);
    let (wd, ht) = (opts.width as usize, opts.height as usize);
    let mut palette = Palette::new();
    let mut enc = ::gif::Encoder::new(w, opts.width as u16, opts.height as u16, &palette.bytes())?;
    enc.set_repeat(::gif::Repeat::Infinite)?;
    let mut rgb = vec![0u8; wd * ht * 3];
    let mut idx = vec![0u8; wd * ht];
    let mut prev: Option<Vec<u8>> = None;
    let cs = |k: usize| (k as f64 * 100.0 / opts.fps).round() as i64;
    let cams = cameras(trace, opts);
    for (k, cam) in cams.iter().enumerate().take(n) {
        let f = frame_at(trace, k as f64 / opts.fps).ok_or(RenderError::EmptyTrace)?;
        render_frame(&mut rgb, f, cam, x_start, terrain, opts)?;
        palette.map(&rgb, &mut idx);
        let delay = (cs(k + 1) - cs(k)).clamp(1, u16::MAX as i64) as u16;
        let mut frame = ::gif::Frame {
            delay,
            dispose: ::gif::DisposalMethod::Keep,
            ..::gif::Frame::default()
        };
        match &prev {
            None => {
                frame.width = opts.width as u16;
                frame.height = opts.height as u16;
                frame.buffer = Cow::Borrowed(&idx);
            }
            Some(p) => {
                frame.transparent = Some(TRANSPARENT);
                let (l, t, bw, bh) = changed_box(p, &idx, wd).unwrap_or((0, 0, 1, 1));
                let mut sub = Vec::with_capacity(bw * bh);
                for y in t..t + bh {
                    for x in l..l + bw {
                        let i = y * wd + x;
                        sub.push(if p[i] == idx[i] { TRANSPARENT } else { idx[i] });
                    }
                }
                frame.left = l as u16;
                frame.top = t as u16;
                frame.width = bw as u16;
                frame.height = bh as u16;
                frame.buffer = Cow::Owned(sub);
            }
        }
        enc.write_frame(&frame)?;
        match &mut prev {
            Some(p) => p.copy_from_slice(&idx),
            None => prev = Some(idx.clone()),
        }
    }
    let mut w = enc.into_inner()?;
    w.flush()?;
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_holds_every_voxel_colour_exactly() {
        let mut p = Palette::new();
        for c in voxel_palette() {
            let i = p.index(c);
            assert_eq!(p.colours[i as usize], c);
            assert_ne!(i, TRANSPARENT);
        }
        let sky = p.index(colours::SKY);
        assert_eq!(p.colours[sky as usize], colours::SKY);
    }

    #[test]
    fn changed_box_finds_the_differing_pixels() {
        let a = vec![0u8; 20];
        let mut b = a.clone();
        assert_eq!(changed_box(&a, &b, 5), None);
        b[5 + 1] = 1; // (1, 1)
        b[3 * 5 + 3] = 1; // (3, 3)
        assert_eq!(changed_box(&a, &b, 5), Some((1, 1, 3, 3)));
    }
}
