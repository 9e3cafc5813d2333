//! Animated SVG (SMIL): the voxels' `points` and `fill` and the camera's translation are
//! `<animate>`/`<animateTransform>` elements sampled at the frame times; the clock is a set of
//! labels shown one after the other.

use std::fmt::Write as _;

use sim_core::{Terrain, Trace};

use crate::draw::marker_step;
use crate::{cameras, colours, frame_at, value_colour, Camera, RenderError, RenderOptions};

fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// A number with at most 4 decimals and no trailing zeros.
fn num(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Seconds between two clock labels.
const CLOCK_STEP_S: f64 = 0.5;

/// The animation of `trace` on `terrain` as an SVG document that plays (and loops) in a
/// browser: `opts.width × opts.height` px, frames at t = k / fps for k ≤ frame count, linear
/// interpolation in between; the camera follows the robot as in [`crate::gif()`].
pub fn svg(trace: &Trace, terrain: &Terrain, opts: &RenderOptions) -> Result<String, RenderError> {
    opts.validate()?;
    let first = trace.frames.first().ok_or(RenderError::EmptyTrace)?;
    let n = opts.frame_count(trace);
    let dur = n as f64 / opts.fps;
    let frames: Vec<_> = (0..=n)
        .map(|k| frame_at(trace, k as f64 / opts.fps).ok_or(RenderError::EmptyTrace))
        .collect::<Result<_, _>>()?;
    let (w, h) = (opts.width as f64, opts.height as f64);
    let s = w / opts.view_width_m;
    let font_px = (h / 16.0).clamp(9.0, 28.0);
    let dur_s = format!("{}s", num(dur));
    let mut o = String::with_capacity(64 * 1024);
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Verdana, sans-serif" font-size="{fs}">"#,
        fs = num(font_px)
    );
    let _ = writeln!(
        o,
        r#"<title>gait on {} ({} s)</title>"#,
        xml_escape(terrain.name()),
        num(dur)
    );
    let _ = writeln!(
        o,
        r#"<rect id="sky" width="{w}" height="{h}" fill="{}"/>"#,
        hex(colours::SKY)
    );

    // world group: y up; the inner group pans as the camera does
    let cams = cameras(trace, opts);
    let (Some(cam0), true) = (cams.first().copied(), cams.len() == n + 1) else {
        return Err(RenderError::EmptyTrace);
    };
    let _ = writeln!(o, r#"<g transform="scale({} {})">"#, num(s), num(-s));
    let pan = |c: &Camera| format!("{} {}", num(-c.x0), num(-c.y0));
    let _ = writeln!(
        o,
        r#"<g id="camera" transform="translate({})">"#,
        pan(&cam0)
    );
    let pans: Vec<String> = cams.iter().map(pan).collect();
    let _ = writeln!(
        o,
        r#"<animateTransform attributeName="transform" type="translate" dur="{dur_s}" repeatCount="indefinite" values="{}"/>"#,
        pans.join(";")
    );

    // terrain over everything the camera sees during the run
    let xl = cams.iter().map(|c| c.x0).fold(f64::INFINITY, f64::min) - 1.0;
    let xr = cams.iter().map(|c| c.x0).fold(f64::NEG_INFINITY, f64::max) + w / s + 1.0;
    let bottom = cams.iter().map(|c| c.y0).fold(f64::INFINITY, f64::min) - h / s - 1.0;
    let pts = terrain.points();
    let i0 = pts.partition_point(|p| p.0 <= xl);
    let i1 = pts.partition_point(|p| p.0 < xr);
    let mut surface = vec![(xl, terrain.height_at(xl))];
    surface.extend(pts.iter().take(i1).skip(i0).copied());
    surface.push((xr, terrain.height_at(xr)));
    let line: Vec<String> = surface
        .iter()
        .map(|p| format!("{},{}", num(p.0), num(p.1)))
        .collect();
    let _ = writeln!(
        o,
        r#"<polygon id="ground" fill="{}" points="{} {},{} {},{}"/>"#,
        hex(colours::GROUND),
        line.join(" "),
        num(xr),
        num(bottom),
        num(xl),
        num(bottom)
    );
    let _ = writeln!(
        o,
        r#"<polyline id="surface" fill="none" stroke="{}" stroke-width="1" vector-effect="non-scaling-stroke" points="{}"/>"#,
        hex(colours::GROUND_LINE),
        line.join(" ")
    );
    // distance markers with labels (text is drawn upright: scale back to px)
    let step = marker_step(opts.view_width_m);
    let label_y = cam0.y0 - (h - 1.5 * font_px) / s; // near the bottom of the first view
    let mut k = (xl / step).ceil() as i64;
    let _ = writeln!(
        o,
        r#"<g id="markers" fill="{}">"#,
        hex(colours::GROUND_LINE)
    );
    while k as f64 * step <= xr {
        let x = k as f64 * step;
        let y = terrain.height_at(x);
        let _ = writeln!(
            o,
            r#"<line x1="{x}" y1="{y1}" x2="{x}" y2="{y2}" stroke="{}" stroke-width="1" vector-effect="non-scaling-stroke"/>"#,
            hex(colours::MARKER),
            x = num(x),
            y1 = num(y - 2.0 / s),
            y2 = num(bottom),
        );
        let _ = writeln!(
            o,
            r#"<text transform="translate({} {}) scale({} {})">{} m</text>"#,
            num(x + 3.0 / s),
            num(label_y),
            num(1.0 / s),
            num(-1.0 / s),
            num(x)
        );
        k += 1;
    }
    let _ = writeln!(o, "</g>");

    // voxels
    let cb = opts.colour_by;
    for (v, vs) in first.voxels.iter().enumerate() {
        let pts_of = |k: usize| -> String {
            let c = frames[k].voxels.get(v).map_or(vs.corners, |x| x.corners);
            c.iter()
                .map(|p| format!("{},{}", num(p[0]), num(p[1])))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let fill_of = |k: usize| {
            let val = frames[k]
                .voxels
                .get(v)
                .map_or(cb.value(vs), |x| cb.value(x));
            hex(value_colour(val, cb.range()))
        };
        let _ = writeln!(
            o,
            r#"<polygon class="voxel" id="voxel{v}" points="{}" fill="{}" stroke="{}" stroke-width="1" vector-effect="non-scaling-stroke">"#,
            pts_of(0),
            fill_of(0),
            hex(colours::INK)
        );
        let all: Vec<String> = (0..=n).map(pts_of).collect();
        let _ = writeln!(
            o,
            r#"<animate attributeName="points" dur="{dur_s}" repeatCount="indefinite" values="{}"/>"#,
            all.join(";")
        );
        let fills: Vec<String> = (0..=n).map(fill_of).collect();
        let _ = writeln!(
            o,
            r#"<animate attributeName="fill" dur="{dur_s}" repeatCount="indefinite" calcMode="discrete" values="{}"/>"#,
            fills.join(";")
        );
        let _ = writeln!(o, "</polygon>");
    }
    let _ = writeln!(o, "</g>\n</g>");

    // clock: one label per CLOCK_STEP_S, each visible during its interval
    let labels = ((dur / CLOCK_STEP_S).ceil() as usize).max(1);
    let _ = writeln!(o, r#"<g id="clock" fill="{}">"#, hex(colours::INK));
    for j in 0..labels {
        let t = j as f64 * CLOCK_STEP_S;
        let f = frame_at(trace, t).ok_or(RenderError::EmptyTrace)?;
        let a = num(t / dur);
        let b = num(((j + 1) as f64 * CLOCK_STEP_S / dur).min(1.0));
        let (vis0, anim) = match (j == 0, j + 1 == labels) {
            (true, true) => ("visible", String::new()),
            (true, false) => (
                "visible",
                format!(r#"values="visible;hidden" keyTimes="0;{b}""#),
            ),
            (false, true) => (
                "hidden",
                format!(r#"values="hidden;visible" keyTimes="0;{a}""#),
            ),
            (false, false) => (
                "hidden",
                format!(r#"values="hidden;visible;hidden" keyTimes="0;{a};{b}""#),
            ),
        };
        let _ = write!(
            o,
            r#"<text class="clock" x="4" y="{}" visibility="{vis0}">t = {:.1} s  Δx = {:+.2} m"#,
            num(font_px + 2.0),
            t,
            f.centre[0] - first.centre[0]
        );
        if !anim.is_empty() {
            let _ = write!(
                o,
                r#"<animate attributeName="visibility" dur="{dur_s}" repeatCount="indefinite" calcMode="discrete" {anim}/>"#
            );
        }
        let _ = writeln!(o, "</text>");
    }
    let _ = writeln!(o, "</g>");

    // legend
    let (lo, hi) = cb.range();
    let lw = (w / 4.0).max(40.0);
    let (lx, ly) = (w - lw - 6.0, 3.0);
    let _ = writeln!(o, r#"<defs><linearGradient id="scale">"#);
    for i in 0..=8 {
        let t = i as f64 / 8.0;
        let _ = writeln!(
            o,
            r#"<stop offset="{}" stop-color="{}"/>"#,
            num(t),
            hex(crate::voxel_colour(t))
        );
    }
    let _ = writeln!(o, "</linearGradient></defs>");
    let _ = writeln!(
        o,
        r#"<g id="legend" fill="{ink}"><text x="{lx}" y="{ty}">{label}</text><rect x="{lx}" y="{by}" width="{lw}" height="{bh}" fill="url(#scale)"/><text x="{lx}" y="{ly2}">{lo}</text><text x="{rx}" y="{ly2}" text-anchor="end">{hi}</text></g>"#,
        ink = hex(colours::INK),
        lx = num(lx),
        ty = num(ly + font_px),
        label = cb.label(),
        by = num(ly + font_px + 3.0),
        bh = num((font_px / 2.0).max(4.0)),
        lw = num(lw),
        ly2 = num(ly + 2.0 * font_px + 4.0 + (font_px / 2.0).max(4.0)),
        lo = num(lo),
        rx = num(lx + lw),
        hi = num(hi),
    );
    let _ = writeln!(o, "</svg>");
    Ok(o)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(-0.00001), "0");
        assert_eq!(num(2.50004), "2.5");
        assert_eq!(num(-1.23456), "-1.2346");
    }
}
