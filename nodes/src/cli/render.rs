//! `vsr render`: a gait as an animated GIF, an animated SVG or a strobe PNG; an archive as a heat
//! map with strobes of its best elites.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use sim_core::{EvalConfig, Genome};
use vsr_render::{ArchiveOptions, CameraMode, ColourBy, RenderOptions, StrobeOptions};

use super::error::{CliError, CliResult};
use super::input;

/// What the voxels' colour shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Colour {
    /// Area ratio (current / rest area).
    Area,
    /// Control signal u ∈ [−1, 1].
    Control,
}

impl From<Colour> for ColourBy {
    fn from(c: Colour) -> ColourBy {
        match c {
            Colour::Area => ColourBy::AreaRatio,
            Colour::Control => ColourBy::Control,
        }
    }
}

/// How the animation's camera follows the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CameraArg {
    /// Stays put until the robot nears an edge, then jumps (small GIFs).
    Page,
    /// Keeps the robot in the middle of every frame.
    Follow,
}

impl From<CameraArg> for CameraMode {
    fn from(c: CameraArg) -> CameraMode {
        match c {
            CameraArg::Page => CameraMode::Page,
            CameraArg::Follow => CameraMode::Follow,
        }
    }
}

/// Arguments of `vsr render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Terrain: a built-in name (`vsr terrains`) or a spec like `triangles:period=3,height=0.4`
    /// (default flat). With --archive, the terrain the best elites are re-simulated on.
    #[arg(long)]
    pub terrain: Option<String>,
    /// Terrain from a file of `x,y` points, one a line (metres).
    #[arg(long, value_name = "FILE")]
    pub terrain_file: Option<PathBuf>,
    /// Genes in [0,1], comma-separated: amplitude, frequency, one phase per column.
    /// Default: the reference gait 0.8708,0.7708,0.1789,0.0995,0.4145.
    #[arg(long, allow_hyphen_values = true)]
    pub genes: Option<String>,
    /// An archive (optim GridArchive JSON) to draw as a heat map with strobes of its best elites;
    /// --out must then be a .png.
    #[arg(long, value_name = "FILE", conflicts_with = "genes")]
    pub archive: Option<PathBuf>,
    /// An experiment's results folder: write figures/gait_<algorithm>_<terrain>.gif there, the
    /// best gait of each algorithm on each training terrain (320x200 px, --fps, default 30).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["genes", "archive", "out", "terrain", "terrain_file"])]
    pub report: Option<PathBuf>,
    /// Output file: .gif (animation), .svg (animated SVG) or .png (strobe, or archive map).
    #[arg(long, value_name = "FILE", required_unless_present = "report")]
    pub out: Option<PathBuf>,
    /// Frames per second of the animation (at most 50).
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true)]
    pub fps: f64,
    /// Episode length in simulated seconds.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// What the voxels' colour shows.
    #[arg(long, value_enum, default_value_t = Colour::Area)]
    pub colour: Colour,
    /// Picture width in px (default: 320 for GIF, 640 for SVG, 1200 for PNG).
    #[arg(long)]
    pub width: Option<u32>,
    /// Picture height in px (default: 200 for GIF, 400 for SVG, 640 for the archive map; a
    /// strobe's height follows from the run).
    #[arg(long)]
    pub height: Option<u32>,
    /// How the animation's camera follows the robot.
    #[arg(long, value_enum, default_value_t = CameraArg::Page)]
    pub camera: CameraArg,
    /// Width of the world shown by the animation, in metres (the robot is 9 m wide).
    #[arg(
        long,
        default_value_t = 30.0,
        value_name = "M",
        allow_hyphen_values = true
    )]
    pub view: f64,
    /// Seconds between two outlines of a strobe (default 2.5 s; at least 1/60 s, one simulation
    /// step, and at most 2000 outlines over the run).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub every: Option<f64>,
    /// How many of the archive's best elites get a strobe.
    #[arg(long, default_value_t = 5)]
    pub top: usize,
}

/// Output format, from the `--out` file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Gif,
    Svg,
    Png,
}

fn format_of(path: &Path) -> CliResult<Format> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("gif") => Ok(Format::Gif),
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        _ => Err(CliError::input(format!(
            "--out {}: unknown picture type (use .gif, .svg or .png)",
            path.display()
        ))),
    }
}

/// Writes the finished picture: nothing is created before every option was checked and the
/// picture was made, so a bad option or a failed render leaves no file behind.
fn write_out(path: &Path, bytes: &[u8]) -> CliResult {
    std::fs::write(path, bytes)
        .map_err(|e| CliError::input(format!("cannot write {}: {e}", path.display())))
}

fn render_err(e: vsr_render::RenderError) -> CliError {
    match e {
        vsr_render::RenderError::Options(m) => CliError::Input(m),
        other => CliError::Runtime(anyhow::anyhow!(other)),
    }
}

/// The default strobe interval of a PNG, s.
const STROBE_EVERY_S: f64 = 2.5;

/// `--every`: at least one simulation step (1/60 s) and at most
/// [`vsr_render::MAX_STROBE_OUTLINES`] outlines over the run.
fn check_every(every: f64, duration_s: f64) -> CliResult {
    vsr_render::check_strobe_interval(every, duration_s).map_err(|e| match e {
        vsr_render::RenderError::Options(m) => CliError::input(format!("--every {every}: {m}")),
        other => render_err(other),
    })
}

/// Run `vsr render`. Every option is checked before anything is simulated or written.
pub fn run(args: &RenderArgs) -> CliResult {
    if let Some(dir) = &args.report {
        return report(args, dir);
    }
    let out = args
        .out
        .as_deref()
        .ok_or_else(|| CliError::input("--out FILE is required"))?;
    let format = format_of(out)?;
    let terrain = input::terrain(args.terrain.as_deref(), args.terrain_file.as_deref())?;
    let cfg = EvalConfig {
        duration_s: input::duration(args.duration)?,
        ..EvalConfig::default()
    };
    if let Some(e) = args.every {
        check_every(e, cfg.duration_s)?;
    }
    super::eval::check_terrain_fits(
        &terrain,
        &cfg,
        &super::eval::terrain_label(args.terrain.as_deref(), args.terrain_file.as_deref()),
    )?;

    if let Some(path) = &args.archive {
        if format != Format::Png {
            return Err(CliError::input(format!(
                "--archive draws a PNG: --out {} must end in .png",
                out.display()
            )));
        }
        let defaults = ArchiveOptions::default();
        let opts = ArchiveOptions {
            width: args.width.unwrap_or(defaults.width),
            height: args.height.unwrap_or(defaults.height),
            top: args.top,
            every_s: args.every.unwrap_or(defaults.every_s),
            eval: cfg,
            ..defaults
        };
        opts.validate().map_err(render_err)?;
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::input(format!("cannot read archive {}: {e}", path.display())))?;
        let archive = optim::GridArchive::from_json(&text)
            .map_err(|e| CliError::input(format!("bad archive {}: {e}", path.display())))?;
        if archive.shape().len() != 2 {
            return Err(CliError::input(format!(
                "archive {} has {} axes; the heat map needs 2",
                path.display(),
                archive.shape().len()
            )));
        }
        let mut bytes = Vec::new();
        let (pw, ph) =
            vsr_render::archive_png(&archive, &terrain, &opts, &mut bytes).map_err(render_err)?;
        write_out(out, &bytes)?;
        println!(
            "wrote {} ({pw}x{ph} px, {} elites, top {} re-simulated on {})",
            out.display(),
            archive.len(),
            args.top.min(archive.len()),
            terrain.name()
        );
        return Ok(());
    }

    let genome = match &args.genes {
        Some(text) => input::genome(text, &cfg.shape)?,
        None => Genome::new(input::BUILTIN_GAIT.to_vec(), &cfg.shape)
            .map_err(|e| CliError::Runtime(anyhow::anyhow!("built-in gait: {e}")))?,
    };
    let anim = |w: u32, h: u32| RenderOptions {
        width: args.width.unwrap_or(w),
        height: args.height.unwrap_or(h),
        fps: args.fps,
        duration_s: Some(cfg.duration_s),
        colour_by: args.colour.into(),
        view_width_m: args.view,
        camera: args.camera.into(),
    };
    let strobe = StrobeOptions {
        width: args.width.unwrap_or(1200),
        every_s: args.every.unwrap_or(STROBE_EVERY_S),
        title: None,
    };
    // check the options before simulating
    let opts = match format {
        Format::Gif => Some(anim(320, 200)),
        Format::Svg => Some(anim(640, 400)),
        Format::Png => None,
    };
    match &opts {
        Some(o) => o.validate().map_err(render_err)?,
        None => strobe.validate(cfg.duration_s).map_err(render_err)?,
    }
    let trace = vsr_render::simulate(&genome, &terrain, &cfg)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("{e}")))?;
    let dx = match (trace.frames.first(), trace.frames.last()) {
        (Some(a), Some(b)) => b.centre[0] - a.centre[0],
        _ => 0.0,
    };
    let mut bytes = Vec::new();
    let what = match (format, opts) {
        (Format::Gif, Some(o)) => {
            let n = vsr_render::gif(&trace, &terrain, &o, &mut bytes).map_err(render_err)?;
            format!("{}x{} px, {n} frames at {} fps", o.width, o.height, o.fps)
        }
        (Format::Svg, Some(o)) => {
            bytes = vsr_render::svg(&trace, &terrain, &o)
                .map_err(render_err)?
                .into_bytes();
            format!(
                "{}x{} px, {} frames at {} fps",
                o.width,
                o.height,
                o.frame_count(&trace),
                o.fps
            )
        }
        _ => {
            let (pw, ph) = vsr_render::strobe_png(&trace, &terrain, &strobe, &mut bytes)
                .map_err(render_err)?;
            format!("{pw}x{ph} px, an outline every {} s", strobe.every_s)
        }
    };
    write_out(out, &bytes)?;
    println!(
        "wrote {} ({what}); terrain {}, Δx {:+.3} m in {} s",
        out.display(),
        terrain.name(),
        dx,
        cfg.duration_s
    );
    Ok(())
}

/// `vsr render --report DIR`: the report's gait GIFs.
fn report(args: &RenderArgs, dir: &Path) -> CliResult {
    if !dir.is_dir() {
        return Err(CliError::input(format!(
            "--report {}: not a folder",
            dir.display()
        )));
    }
    let opts = RenderOptions {
        width: args.width.unwrap_or(320),
        height: args.height.unwrap_or(200),
        fps: args.fps,
        duration_s: None,
        colour_by: args.colour.into(),
        view_width_m: args.view,
        camera: args.camera.into(),
    };
    opts.validate().map_err(render_err)?;
    let written = vsr_render::render_report_gifs(dir, &opts).map_err(|e| match e {
        vsr_render::RenderError::Results { .. } => CliError::input(e),
        other => render_err(other),
    })?;
    for g in &written {
        println!(
            "wrote {} ({} on {}, trial {}, {:.3} m/s)",
            g.path.display(),
            g.algorithm,
            g.terrain,
            g.trial,
            g.fitness
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_picks_the_format() {
        assert_eq!(format_of(Path::new("a.GIF")).ok(), Some(Format::Gif));
        assert_eq!(format_of(Path::new("a.svg")).ok(), Some(Format::Svg));
        assert_eq!(format_of(Path::new("x/a.png")).ok(), Some(Format::Png));
        for bad in ["a.jpg", "a", "gif"] {
            assert!(
                matches!(format_of(Path::new(bad)), Err(CliError::Input(_))),
                "{bad}"
            );
        }
    }
}
