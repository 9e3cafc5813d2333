//! # vsr-render
//!
//! Pictures and animations of a voxel soft robot's gait, drawn from a [`sim_core::Trace`]:
//!
//! * [`gif()`]: an animated GIF that follows the robot (voxels filled by area ratio or control, a
//!   legend, the terrain, time stamp and travelled distance);
//! * [`svg()`]: the same as an animated SVG (SMIL) that plays in a browser;
//! * [`strobe_png`]: one picture of the robot's outline every k seconds over the whole run;
//! * [`archive_png`]: a grid archive's heat map (squish × wobble, colour = fitness) with a small
//!   strobe of the best elites' gaits;
//! * [`render_report_gifs`]: the GIF of the best gait per training terrain and algorithm of an
//!   experiment's results folder.
//!
//! Every picture uses the embedded DejaVu Sans font: no system font library is needed.
//!
//! ```
//! use sim_core::{EvalConfig, Genome, Shape, Terrain};
//! let g = Genome::new(vec![0.87, 0.77, 0.18, 0.10, 0.41], &Shape::biped()).unwrap();
//! let terrain = Terrain::parse("spiky").unwrap();
//! let cfg = EvalConfig { duration_s: 1.0, ..EvalConfig::default() };
//! let trace = vsr_render::simulate(&g, &terrain, &cfg).unwrap();
//! let opts = vsr_render::RenderOptions { fps: 10.0, ..Default::default() };
//! let mut bytes = Vec::new();
//! let frames = vsr_render::gif(&trace, &terrain, &opts, &mut bytes).unwrap();
//! assert_eq!(frames, 10);
//! ```

#![deny(missing_docs)]

use std::path::PathBuf;

use sim_core::{evaluate, EvalConfig, Genome, SimError, Terrain, Trace, TraceFrame};
use thiserror::Error;

mod archive;
mod draw;
mod gif_out;
mod report;
mod strobe;
mod svg_out;

pub use archive::{archive_png, ArchiveOptions};
pub use draw::frame_rgb;
pub use gif_out::gif;
pub use report::{render_report_gifs, ReportGif};
pub use strobe::{
    check_strobe_interval, strobe_png, StrobeOptions, MAX_STROBE_OUTLINES, MIN_STROBE_INTERVAL_S,
};
pub use svg_out::svg;

/// Why a picture could not be made.
#[derive(Debug, Error)]
pub enum RenderError {
    /// The options are unusable (size, fps, duration, …).
    #[error("invalid render options: {0}")]
    Options(String),
    /// The trace has no frame.
    #[error("the trace has no frame")]
    EmptyTrace,
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    /// A genome does not fit the robot.
    #[error("bad genome: {0}")]
    Genome(String),
    /// The archive cannot be drawn (not 2-D, …).
    #[error("archive: {0}")]
    Archive(String),
    /// Drawing failed (plotters).
    #[error("drawing: {0}")]
    Draw(String),
    /// GIF encoding failed.
    #[error("GIF encoding: {0}")]
    Gif(#[from] ::gif::EncodingError),
    /// PNG encoding failed.
    #[error("PNG encoding: {0}")]
    Png(#[from] png::EncodingError),
    /// Writing the output failed.
    #[error("write: {0}")]
    Write(#[from] std::io::Error),
    /// A file of a results folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A file of a results folder is malformed.
    #[error("{path}: {reason}")]
    Results {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}

/// What the voxels' fill colour shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColourBy {
    /// Area ratio (current area / rest area) over [`AREA_RATIO_RANGE`]: blue compressed, red
    /// expanded.
    #[default]
    AreaRatio,
    /// Control signal u ∈ [−1, 1]: blue contracting, red expanding.
    Control,
}

impl ColourBy {
    /// The value range mapped onto the colour scale.
    pub fn range(self) -> (f64, f64) {
        match self {
            ColourBy::AreaRatio => AREA_RATIO_RANGE,
            ColourBy::Control => (-1.0, 1.0),
        }
    }

    /// The legend's title.
    pub fn label(self) -> &'static str {
        match self {
            ColourBy::AreaRatio => "area ratio",
            ColourBy::Control => "control u",
        }
    }

    /// The value of voxel `v` shown by this colouring.
    pub fn value(self, v: &sim_core::VoxelState) -> f64 {
        match self {
            ColourBy::AreaRatio => v.area_ratio,
            ColourBy::Control => v.control,
        }
    }
}

/// Area ratios mapped onto the colour scale (clamped outside).
pub const AREA_RATIO_RANGE: (f64, f64) = (0.7, 1.3);

/// Options of the animations ([`gif()`], [`svg()`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Picture width, px.
    pub width: u32,
    /// Picture height, px.
    pub height: u32,
    /// Frames per second (at most 50: GIF delays are in 1/100 s).
    pub fps: f64,
    /// Seconds to show; `None`: the whole trace. Frames are at t = k / fps, k < round(fps · T).
    pub duration_s: Option<f64>,
    /// What the voxels' colour shows.
    pub colour_by: ColourBy,
    /// Width of the visible world, m (the biped is 9 m wide).
    pub view_width_m: f64,
    /// How the camera follows the robot.
    pub camera: CameraMode,
}

/// How an animation's camera follows the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraMode {
    /// The camera stays put until the robot's centre leaves the middle of the picture (30–70 %
    /// of the width, 35–75 % of the height), then jumps to bring it back: few pixels change from
    /// one frame to the next, so GIFs stay small.
    #[default]
    Page,
    /// The robot's centre stays at (50 %, 55 %) of the picture in every frame.
    Follow,
}

impl Default for RenderOptions {
    /// 320 × 200 px, 15 fps, whole trace, area ratio, 30 m wide view, paging camera.
    fn default() -> Self {
        RenderOptions {
            width: 320,
            height: 200,
            fps: 15.0,
            duration_s: None,
            colour_by: ColourBy::AreaRatio,
            view_width_m: 30.0,
            camera: CameraMode::Page,
        }
    }
}

impl RenderOptions {
    /// Checks the options: size 16..=4096 px, fps in (0, 50], duration in (0, 3600] s, view > 0.1 m.
    pub fn validate(&self) -> Result<(), RenderError> {
        if !(16..=4096).contains(&self.width) || !(16..=4096).contains(&self.height) {
            return Err(RenderError::Options(format!(
                "size must be within 16..=4096 px, got {}x{}",
                self.width, self.height
            )));
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 50.0) {
            return Err(RenderError::Options(format!(
                "fps must be in (0, 50], got {}",
                self.fps
            )));
        }
        if let Some(d) = self.duration_s {
            if !(d.is_finite() && d > 0.0 && d <= 3600.0) {
                return Err(RenderError::Options(format!(
                    "duration must be in (0, 3600] s, got {d}"
                )));
            }
        }
        if !(self.view_width_m.is_finite() && self.view_width_m > 0.1) {
            return Err(RenderError::Options(format!(
                "view width must be > 0.1 m, got {}",
                self.view_width_m
            )));
        }
        Ok(())
    }

    /// The number of frames of an animation of `trace`: round(fps · T), at least 1, with T the
    /// requested duration (frames past the trace's end show its last frame) or the trace's length.
    pub fn frame_count(&self, trace: &Trace) -> usize {
        let last = trace.frames.last().map_or(0.0, |f| f.t_s);
        let t = self.duration_s.unwrap_or(last);
        ((t * self.fps).round() as usize).max(1)
    }
}

/// Simulates `genome` on `terrain` with `cfg`, recording every step, and returns the trace.
pub fn simulate(
    genome: &Genome,
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Result<Trace, RenderError> {
    let cfg = EvalConfig {
        trace_every: Some(1),
        ..cfg.clone()
    };
    let ev = evaluate(genome, terrain, &cfg)?;
    ev.trace.ok_or(RenderError::EmptyTrace)
}

/// The frame of `trace` nearest to time `t_s` (the first frame for an empty tie).
pub fn frame_at(trace: &Trace, t_s: f64) -> Option<&TraceFrame> {
    let f = &trace.frames;
    if f.is_empty() {
        return None;
    }
    let i = f.partition_point(|x| x.t_s < t_s);
    if i == 0 {
        return f.first();
    }
    if i >= f.len() {
        return f.last();
    }
    if (f[i].t_s - t_s) < (t_s - f[i - 1].t_s) {
        Some(&f[i])
    } else {
        Some(&f[i - 1])
    }
}

/// A world → pixel projection: `px_per_m` pixels per metre, y up in the world, down on screen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// World x at the left edge, m.
    pub x0: f64,
    /// World y at the top edge, m.
    pub y0: f64,
    /// Scale, px per m.
    pub px_per_m: f64,
}

impl Camera {
    /// The pixel position (x right, y down; fractional) of world point `p`.
    pub fn project(&self, p: [f64; 2]) -> (f64, f64) {
        (
            (p[0] - self.x0) * self.px_per_m,
            (self.y0 - p[1]) * self.px_per_m,
        )
    }

    /// The world x shown at pixel column `px`.
    pub fn world_x(&self, px: f64) -> f64 {
        self.x0 + px / self.px_per_m
    }

    /// The camera that shows `frame`'s robot centre at (fx · width, fy · height).
    pub fn centred(frame: &TraceFrame, opts: &RenderOptions, fx: f64, fy: f64) -> Camera {
        let s = opts.width as f64 / opts.view_width_m;
        Camera {
            x0: frame.centre[0] - fx * opts.width as f64 / s,
            y0: frame.centre[1] + fy * opts.height as f64 / s,
            px_per_m: s,
        }
    }
}

/// The camera of every animation frame of `trace`: frame k (t = k / fps) for k = 0 ..=
/// [`RenderOptions::frame_count`] (one more than the GIF's frames: the SVG's closing state).
pub fn cameras(trace: &Trace, opts: &RenderOptions) -> Vec<Camera> {
    let n = opts.frame_count(trace);
    let frames: Vec<&TraceFrame> = (0..=n)
        .filter_map(|k| frame_at(trace, k as f64 / opts.fps))
        .collect();
    let (Some(first), Some(last)) = (frames.first(), frames.last()) else {
        return Vec::new();
    };
    match opts.camera {
        CameraMode::Follow => frames
            .iter()
            .map(|f| Camera::centred(f, opts, 0.5, 0.55))
            .collect(),
        CameraMode::Page => {
            let forward = last.centre[0] >= first.centre[0];
            let fx0 = if forward { 0.35 } else { 0.65 };
            let mut cam = Camera::centred(first, opts, fx0, 0.55);
            let (w, h) = (opts.width as f64, opts.height as f64);
            frames
                .iter()
                .map(|f| {
                    let (x, y) = cam.project(f.centre);
                    if x > 0.7 * w || x < 0.3 * w || y > 0.75 * h || y < 0.35 * h {
                        let fx = if x > 0.7 * w {
                            0.3
                        } else if x < 0.3 * w {
                            0.7
                        } else {
                            x / w
                        };
                        let fy = if (0.35 * h..=0.75 * h).contains(&y) {
                            y / h
                        } else {
                            0.55
                        };
                        cam = Camera::centred(f, opts, fx, fy);
                    }
                    cam
                })
                .collect()
        }
    }
}

/// The diverging colour scale of the voxels (blue → light → red) at `t` ∈ [0, 1] (clamped).
pub fn voxel_colour(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [59.0, 76.0, 192.0],
        [141.0, 176.0, 254.0],
        [221.0, 210.0, 200.0],
        [244.0, 154.0, 123.0],
        [180.0, 4.0, 38.0],
    ];
    ramp(&STOPS, if t.is_finite() { t } else { 0.5 })
}

/// Linear interpolation through five evenly spaced colour stops at `t` ∈ [0, 1] (clamped).
fn ramp(stops: &[[f64; 3]; 5], t: f64) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let l = |k: usize| (a[k] + (b[k] - a[k]) * f).round() as u8;
    [l(0), l(1), l(2)]
}

/// Number of distinct colours of the voxel scale (values are quantised to these steps).
pub const VOXEL_COLOUR_STEPS: usize = 32;

/// The quantised colour of a voxel value `v` over `range`: one of [`VOXEL_COLOUR_STEPS`] colours.
pub fn value_colour(v: f64, range: (f64, f64)) -> [u8; 3] {
    voxel_colour(quantise(v, range))
}

/// `v` over `range` as a fraction in [0, 1], quantised to [`VOXEL_COLOUR_STEPS`] steps.
pub(crate) fn quantise(v: f64, range: (f64, f64)) -> f64 {
    let t = (v - range.0) / (range.1 - range.0);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let n = (VOXEL_COLOUR_STEPS - 1) as f64;
    (t * n).round() / n
}

/// Every colour a voxel can be filled with (the GIF palette holds each exactly).
pub fn voxel_palette() -> Vec<[u8; 3]> {
    let n = (VOXEL_COLOUR_STEPS - 1) as f64;
    (0..VOXEL_COLOUR_STEPS)
        .map(|i| voxel_colour(i as f64 / n))
        .collect()
}

/// A perceptual sequential colour map (viridis, 5 stops) at `t` ∈ [0, 1] (clamped): fitness in
/// the archive map, time in the strobe.
pub fn viridis(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    ramp(&STOPS, if t.is_finite() { t } else { 0.0 })
}

/// Fixed colours of the pictures.
pub mod colours {
    /// Background (sky).
    pub const SKY: [u8; 3] = [246, 248, 252];
    /// Terrain fill.
    pub const GROUND: [u8; 3] = [201, 189, 160];
    /// Terrain surface line.
    pub const GROUND_LINE: [u8; 3] = [110, 96, 70];
    /// Distance markers in the ground.
    pub const MARKER: [u8; 3] = [168, 154, 124];
    /// Voxel outlines and text.
    pub const INK: [u8; 3] = [30, 30, 36];
}
