//! Strobe picture: the robot's outline every k seconds over the whole run, on a fixed camera.

use std::io::Write;

use plotters::prelude::*;
use sim_core::{Terrain, Trace, TraceFrame};

use crate::draw::{
    derr, draw_markers, draw_robot, draw_terrain, ensure_font, marker_step, rgb, Area, FAMILY,
};
use crate::{colours, frame_at, viridis, Camera, RenderError};

/// Options of [`strobe_png`].
#[derive(Debug, Clone, PartialEq)]
pub struct StrobeOptions {
    /// Picture width, px; the height follows from the run's extent (at most 4096).
    pub width: u32,
    /// Seconds between two outlines.
    pub every_s: f64,
    /// A title line above the picture (`None`: terrain, distance and interval).
    pub title: Option<String>,
}

/// The shortest interval between two outlines: one simulation step (dt = 1/60 s); a shorter one
/// would only repeat frames.
pub const MIN_STROBE_INTERVAL_S: f64 = 1.0 / 60.0;

/// The most outlines a strobe may have (more is a smear, and costs time and memory).
pub const MAX_STROBE_OUTLINES: u64 = 2000;

/// Checks a strobe interval for a run of `duration_s` seconds: at least
/// [`MIN_STROBE_INTERVAL_S`], at most [`MAX_STROBE_OUTLINES`] outlines.
pub fn check_strobe_interval(every_s: f64, duration_s: f64) -> Result<(), RenderError> {
    // a little slack so that 1/60 typed as 0.016667 or computed as 1.0 / 60.0 passes
    if !(every_s.is_finite() && every_s >= MIN_STROBE_INTERVAL_S * (1.0 - 1e-4)) {
        return Err(RenderError::Options(format!(
            "strobe interval must be at least 1/60 s (one simulation step), got {every_s}"
        )));
    }
    let outlines = (duration_s.max(0.0) / every_s).floor() + 1.0;
    let few_enough = outlines <= MAX_STROBE_OUTLINES as f64;
    if !few_enough {
        return Err(RenderError::Options(format!(
            "a strobe every {every_s} s over {duration_s} s has {outlines} outlines, at most \
             {MAX_STROBE_OUTLINES} (a longer interval or a shorter run)"
        )));
    }
    Ok(())
}

impl StrobeOptions {
    /// Checks the options for a run of `duration_s` seconds: width 64..=8192 px, the interval
    /// by [`check_strobe_interval`].
    pub fn validate(&self, duration_s: f64) -> Result<(), RenderError> {
        if !(64..=8192).contains(&self.width) {
            return Err(RenderError::Options(format!(
                "strobe width must be within 64..=8192 px, got {}",
                self.width
            )));
        }
        check_strobe_interval(self.every_s, duration_s)
    }
}

impl Default for StrobeOptions {
    /// 1200 px wide, an outline every second, the default title.
    fn default() -> Self {
        StrobeOptions {
            width: 1200,
            every_s: 1.0,
            title: None,
        }
    }
}

/// The outline times: 0, k, 2k, … up to the trace's end (the last frame included). The callers
/// check `every_s` first ([`check_strobe_interval`]); the loop is bounded whatever it is.
fn strobe_frames(trace: &Trace, every_s: f64) -> Vec<&TraceFrame> {
    let end = trace.frames.last().map_or(0.0, |f| f.t_s);
    let mut out = Vec::new();
    let mut j = 0usize;
    loop {
        let t = j as f64 * every_s;
        let before_end = t <= end + 1e-9;
        if !before_end || j as u64 > MAX_STROBE_OUTLINES {
            break;
        }
        if let Some(f) = frame_at(trace, t) {
            out.push(f);
        }
        j += 1;
    }
    if let Some(last) = trace.frames.last() {
        if out.last().is_none_or(|f| f.t_s < last.t_s - 0.5 * every_s) {
            out.push(last);
        }
    }
    out
}

/// World extent (x min, x max, y min, y max) of the robot over `frames` and of the terrain below it.
fn extent(frames: &[&TraceFrame], terrain: &Terrain) -> [f64; 4] {
    let mut e = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for f in frames {
        for v in &f.voxels {
            for c in &v.corners {
                e[0] = e[0].min(c[0]);
                e[1] = e[1].max(c[0]);
                e[2] = e[2].min(c[1]);
                e[3] = e[3].max(c[1]);
            }
        }
    }
    let ground = {
        let n = 64;
        (0..=n)
            .map(|i| terrain.height_at(e[0] + (e[1] - e[0]) * i as f64 / n as f64))
            .fold(f64::INFINITY, f64::min)
    };
    [e[0] - 2.0, e[1] + 2.0, e[2].min(ground) - 2.0, e[3] + 1.5]
}

const TITLE_BAND: f64 = 2.6; // title rows, in font heights

/// Draws the strobe of `trace` fitted into `area` (used by the archive map's panels too).
pub(crate) fn draw_strobe(
    area: &Area,
    trace: &Trace,
    terrain: &Terrain,
    every_s: f64,
    title: &str,
    font_px: u32,
) -> Result<(), RenderError> {
    let (w, h) = area.dim_in_pixel();
    area.fill(&rgb(colours::SKY)).map_err(derr)?;
    let frames = strobe_frames(trace, every_s);
    let Some(last) = frames.last() else {
        return Err(RenderError::EmptyTrace);
    };
    let e = extent(&frames, terrain);
    let top = TITLE_BAND * font_px as f64;
    let s = ((w as f64 - 8.0) / (e[1] - e[0])).min((h as f64 - top - 2.0) / (e[3] - e[2]));
    let cam = Camera {
        x0: e[0] - 0.5 * (w as f64 / s - (e[1] - e[0])),
        y0: e[3] + top / s,
        px_per_m: s,
    };
    draw_terrain(area, terrain, &cam, w, h as i32 + 2)?;
    let view_m = w as f64 / s;
    draw_markers(
        area,
        terrain,
        &cam,
        w,
        marker_step(view_m),
        h as i32 - font_px as i32 - 2,
        font_px,
    )?;
    // the centre's track
    let track: Vec<(i32, i32)> = trace
        .frames
        .iter()
        .map(|f| {
            let (x, y) = cam.project(f.centre);
            (x.round() as i32, y.round() as i32)
        })
        .collect();
    area.draw(&PathElement::new(track, RGBColor(150, 150, 160)))
        .map_err(derr)?;
    let t_end = last.t_s.max(1e-9);
    for f in &frames {
        let c = rgb(viridis(0.85 * f.t_s / t_end));
        draw_robot(area, f, &cam, None, c)?;
    }
    // time labels over every few outlines
    let style = (FAMILY, font_px).into_font().color(&rgb(colours::INK));
    let label_every = ((frames.len() as f64 / 6.0).ceil() as usize).max(1);
    for (i, f) in frames.iter().enumerate() {
        let last = i + 1 == frames.len();
        // the last outline gets a label unless the previous label is too close
        if i % label_every != 0 && !(last && 2 * (i % label_every) >= label_every) {
            continue;
        }
        let ytop = f
            .voxels
            .iter()
            .flat_map(|v| v.corners.iter().map(|c| c[1]))
            .fold(f64::NEG_INFINITY, f64::max);
        let (x, y) = cam.project([f.centre[0], ytop]);
        let c = rgb(viridis(0.85 * f.t_s / t_end));
        area.draw(&Text::new(
            format!("{:.0} s", f.t_s),
            (
                x.round() as i32 - font_px as i32,
                y.round() as i32 - font_px as i32 - 2,
            ),
            (FAMILY, font_px).into_font().color(&c),
        ))
        .map_err(derr)?;
    }
    area.draw(&Text::new(
        title.to_string(),
        (4, 4 + font_px as i32 / 4),
        style,
    ))
    .map_err(derr)?;
    Ok(())
}

/// The default title of a strobe.
pub(crate) fn default_title(trace: &Trace, terrain: &Terrain, every_s: f64) -> String {
    let (a, b) = match (trace.frames.first(), trace.frames.last()) {
        (Some(a), Some(b)) => (a, b),
        _ => return terrain.name().to_string(),
    };
    format!(
        "{}: Δx = {:+.2} m in {:.1} s, an outline every {} s",
        terrain.name(),
        b.centre[0] - a.centre[0],
        b.t_s,
        every_s
    )
}

/// Writes a PNG of the robot's outline every `opts.every_s` seconds over the whole of `trace`
/// (colour = time, dark to light) on `terrain`, with the centre's track; returns its size in px.
pub fn strobe_png<W: Write>(
    trace: &Trace,
    terrain: &Terrain,
    opts: &StrobeOptions,
    w: W,
) -> Result<(u32, u32), RenderError> {
    opts.validate(trace.frames.last().map_or(0.0, |f| f.t_s))?;
    ensure_font()?;
    let frames = strobe_frames(trace, opts.every_s);
    if frames.is_empty() {
        return Err(RenderError::EmptyTrace);
    }
    let font_px = (opts.width / 60).clamp(10, 24);
    let e = extent(&frames, terrain);
    let top = TITLE_BAND * font_px as f64;
    let s = (opts.width as f64 - 8.0) / (e[1] - e[0]);
    let height = ((e[3] - e[2]) * s + top + 2.0).ceil().clamp(64.0, 4096.0) as u32;
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| default_title(trace, terrain, opts.every_s));
    let mut buf = vec![0u8; (opts.width * height * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut buf, (opts.width, height)).into_drawing_area();
        draw_strobe(&area, trace, terrain, opts.every_s, &title, font_px)?;
        area.present().map_err(derr)?;
    }
    write_png(w, opts.width, height, &buf)?;
    Ok((opts.width, height))
}

/// Encodes an RGB buffer as PNG.
pub(crate) fn write_png<W: Write>(
    w: W,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> Result<(), RenderError> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut wr = enc.write_header()?;
    wr.write_image_data(rgb)?;
    wr.finish()?;
    Ok(())
}
