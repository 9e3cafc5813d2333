//! Raster drawing shared by the GIF, the strobe and the archive map (plotters' bitmap backend).

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use sim_core::{Terrain, Trace, TraceFrame};

use crate::{
    cameras, colours, frame_at, value_colour, Camera, ColourBy, RenderError, RenderOptions,
};

/// The embedded font (DejaVu Sans, `experiment/assets/DejaVuSans.LICENSE`).
static FONT: &[u8] = include_bytes!("../../../experiment/assets/DejaVuSans.ttf");

/// The font family every text uses.
pub(crate) const FAMILY: &str = "sans-serif";

pub(crate) fn ensure_font() -> Result<(), RenderError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(RenderError::Draw("embedded font is invalid".into()))
    }
}

pub(crate) fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

pub(crate) fn derr<E: std::fmt::Display>(e: E) -> RenderError {
    RenderError::Draw(e.to_string())
}

pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Pixel coordinates, clamped far outside the picture so the rasteriser's loops stay bounded.
fn px(cam: &Camera, p: [f64; 2]) -> (i32, i32) {
    let (x, y) = cam.project(p);
    let c = |v: f64| v.clamp(-20_000.0, 20_000.0).round() as i32;
    (c(x), c(y))
}

/// The terrain profile over the pixel columns [0, w), filled down to pixel row `bottom`.
pub(crate) fn draw_terrain(
    area: &Area,
    terrain: &Terrain,
    cam: &Camera,
    w: u32,
    bottom: i32,
) -> Result<(), RenderError> {
    let xl = cam.world_x(-2.0);
    let xr = cam.world_x(w as f64 + 2.0);
    let pts = terrain.points();
    let i0 = pts.partition_point(|p| p.0 <= xl);
    let i1 = pts.partition_point(|p| p.0 < xr);
    let mut line = vec![px(cam, [xl, terrain.height_at(xl)])];
    for p in pts.iter().take(i1).skip(i0) {
        line.push(px(cam, [p.0, p.1]));
    }
    line.push(px(cam, [xr, terrain.height_at(xr)]));
    let mut poly = line.clone();
    poly.push((px(cam, [xr, 0.0]).0, bottom));
    poly.push((px(cam, [xl, 0.0]).0, bottom));
    area.draw(&Polygon::new(poly, rgb(colours::GROUND).filled()))
        .map_err(derr)?;
    area.draw(&PathElement::new(
        line,
        rgb(colours::GROUND_LINE).stroke_width(1),
    ))
    .map_err(derr)?;
    Ok(())
}

/// Distance markers every `every_m` metres: a line in the ground and a label near `label_y`.
pub(crate) fn draw_markers(
    area: &Area,
    terrain: &Terrain,
    cam: &Camera,
    w: u32,
    every_m: f64,
    label_y: i32,
    font_px: u32,
) -> Result<(), RenderError> {
    let xl = cam.world_x(-40.0);
    let xr = cam.world_x(w as f64);
    let mut k = (xl / every_m).ceil() as i64;
    let style = (FAMILY, font_px)
        .into_font()
        .color(&rgb(colours::GROUND_LINE));
    while (k as f64) * every_m <= xr {
        let x = k as f64 * every_m;
        let top = px(cam, [x, terrain.height_at(x)]);
        area.draw(&PathElement::new(
            vec![(top.0, top.1 + 2), (top.0, label_y - 2)],
            rgb(colours::MARKER),
        ))
        .map_err(derr)?;
        area.draw(&Text::new(
            format!("{} m", k as f64 * every_m),
            (top.0 + 3, label_y),
            style.clone(),
        ))
        .map_err(derr)?;
        k += 1;
    }
    Ok(())
}

/// The robot's voxels, filled by `colour_by` (or `fill`) and outlined in `outline`.
pub(crate) fn draw_robot(
    area: &Area,
    frame: &TraceFrame,
    cam: &Camera,
    colour_by: Option<ColourBy>,
    outline: RGBColor,
) -> Result<(), RenderError> {
    for v in &frame.voxels {
        let pts: Vec<(i32, i32)> = v.corners.iter().map(|&c| px(cam, c)).collect();
        if let Some(cb) = colour_by {
            let fill = rgb(value_colour(cb.value(v), cb.range()));
            area.draw(&Polygon::new(pts.clone(), fill.filled()))
                .map_err(derr)?;
        }
        let mut ring = pts;
        ring.push(ring[0]);
        area.draw(&PathElement::new(ring, outline.stroke_width(1)))
            .map_err(derr)?;
    }
    Ok(())
}

/// A horizontal colour bar with its title and range at (x, y), `w` px wide.
pub(crate) fn draw_legend(
    area: &Area,
    colour_by: ColourBy,
    x: i32,
    y: i32,
    w: i32,
    font_px: u32,
) -> Result<(), RenderError> {
    let (lo, hi) = colour_by.range();
    let style = (FAMILY, font_px).into_font().color(&rgb(colours::INK));
    area.draw(&Text::new(colour_by.label(), (x, y), style.clone()))
        .map_err(derr)?;
    let bar_y = y + font_px as i32 + 1;
    let bar_h = (font_px as i32 / 2).max(4);
    for i in 0..w {
        let v = lo + (hi - lo) * (i as f64 + 0.5) / w as f64;
        let c = rgb(value_colour(v, (lo, hi)));
        area.draw(&Rectangle::new(
            [(x + i, bar_y), (x + i + 1, bar_y + bar_h)],
            c.filled(),
        ))
        .map_err(derr)?;
    }
    let ty = bar_y + bar_h + 1;
    let fmt = |v: f64| {
        if v == v.round() {
            format!("{v:+.0}")
        } else {
            format!("{v:.1}")
        }
    };
    area.draw(&Text::new(fmt(lo), (x, ty), style.clone()))
        .map_err(derr)?;
    let hi_s = fmt(hi);
    let hi_w = (hi_s.len() as i32) * font_px as i32 * 6 / 10;
    area.draw(&Text::new(hi_s, (x + w - hi_w, ty), style))
        .map_err(derr)?;
    Ok(())
}

/// Draws animation frame `frame` (travelled distance measured from `x_start`) into `buf`, an RGB
/// buffer of `opts.width × opts.height`.
pub(crate) fn render_frame(
    buf: &mut [u8],
    frame: &TraceFrame,
    cam: &Camera,
    x_start: f64,
    terrain: &Terrain,
    opts: &RenderOptions,
) -> Result<(), RenderError> {
    let (w, h) = (opts.width, opts.height);
    let area = BitMapBackend::with_buffer(buf, (w, h)).into_drawing_area();
    area.fill(&rgb(colours::SKY)).map_err(derr)?;
    let cam = *cam;
    let font_px = (h / 16).clamp(9, 28);
    draw_terrain(&area, terrain, &cam, w, h as i32 + 2)?;
    draw_markers(
        &area,
        terrain,
        &cam,
        w,
        marker_step(opts.view_width_m),
        h as i32 - font_px as i32 - 2,
        font_px,
    )?;
    draw_robot(&area, frame, &cam, Some(opts.colour_by), rgb(colours::INK))?;
    let style = (FAMILY, font_px).into_font().color(&rgb(colours::INK));
    area.draw(&Text::new(
        format!("t = {:5.2} s", frame.t_s),
        (4, 3),
        style.clone(),
    ))
    .map_err(derr)?;
    area.draw(&Text::new(
        format!("Δx = {:+.2} m", frame.centre[0] - x_start),
        (4, 4 + font_px as i32),
        style,
    ))
    .map_err(derr)?;
    let lw = (w as i32 / 4).max(40);
    draw_legend(&area, opts.colour_by, w as i32 - lw - 6, 3, lw, font_px)?;
    area.present().map_err(derr)?;
    Ok(())
}

/// A round distance between markers for a view `view_m` wide (about 4 markers in view).
pub(crate) fn marker_step(view_m: f64) -> f64 {
    let raw = view_m / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let m = raw / mag;
    let step = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    step * mag
}

/// Frame `k` of the animation of `trace` ([`crate::gif()`]'s frame k, camera [`cameras`]`[k]`)
/// as RGB bytes, row-major, `opts.width × opts.height × 3`.
pub fn frame_rgb(
    trace: &Trace,
    terrain: &Terrain,
    opts: &RenderOptions,
    k: usize,
) -> Result<Vec<u8>, RenderError> {
    opts.validate()?;
    ensure_font()?;
    let first = trace.frames.first().ok_or(RenderError::EmptyTrace)?;
    let frame = frame_at(trace, k as f64 / opts.fps).ok_or(RenderError::EmptyTrace)?;
    let cam = cameras(trace, opts)
        .get(k)
        .copied()
        .unwrap_or_else(|| Camera::centred(frame, opts, 0.5, 0.55));
    let mut buf = vec![0u8; (opts.width * opts.height * 3) as usize];
    render_frame(&mut buf, frame, &cam, first.centre[0], terrain, opts)?;
    Ok(buf)
}
