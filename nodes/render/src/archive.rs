//! The archive map: heat map of a 2-D grid archive (squish × wobble, colour = fitness) and, for
//! the best elites, a small strobe of their gait re-simulated on a terrain.

use std::io::Write;

use optim::GridArchive;
use plotters::prelude::*;
use sim_core::{EvalConfig, Genome, Terrain};

use crate::draw::{derr, ensure_font, rgb, FAMILY};
use crate::strobe::{draw_strobe, write_png};
use crate::{colours, simulate, viridis, RenderError};

/// Options of [`archive_png`].
#[derive(Debug, Clone, PartialEq)]
pub struct ArchiveOptions {
    /// Picture width, px.
    pub width: u32,
    /// Picture height, px.
    pub height: u32,
    /// How many of the best elites get a strobe (0: the heat map alone).
    pub top: usize,
    /// Seconds between two outlines of a strobe.
    pub every_s: f64,
    /// Fitness at the top of the colour scale, m/s (`None`: the archive's best).
    pub fitness_max: Option<f64>,
    /// How the elites are re-simulated (robot, episode length).
    pub eval: EvalConfig,
    /// Axis names of the archive's descriptors.
    pub axes: [String; 2],
}

impl Default for ArchiveOptions {
    /// 1200 × 640 px, top 5, an outline every 2.5 s, biped for 25 s, squish × wobble.
    fn default() -> Self {
        ArchiveOptions {
            width: 1200,
            height: 640,
            top: 5,
            every_s: 2.5,
            fitness_max: None,
            eval: EvalConfig::default(),
            axes: ["squish (m²)".into(), "wobble (rad²)".into()],
        }
    }
}

impl ArchiveOptions {
    /// Checks the options: size within 200..=4096 × 150..=4096 px, at most 20 strobes, the
    /// strobe interval by [`crate::check_strobe_interval`] over `eval.duration_s`.
    pub fn validate(&self) -> Result<(), RenderError> {
        if !(200..=4096).contains(&self.width) || !(150..=4096).contains(&self.height) {
            return Err(RenderError::Options(format!(
                "archive picture size must be within 200..=4096 × 150..=4096 px, got {}x{}",
                self.width, self.height
            )));
        }
        if self.top > 20 {
            return Err(RenderError::Options(format!(
                "at most 20 strobes, got {}",
                self.top
            )));
        }
        crate::check_strobe_interval(self.every_s, self.eval.duration_s)
    }
}

/// Writes a PNG of `archive`'s heat map with, for its `opts.top` best elites (ranked by fitness,
/// numbered on the map), a strobe of their gait on `terrain`; returns its size in px.
pub fn archive_png<W: Write>(
    archive: &GridArchive,
    terrain: &Terrain,
    opts: &ArchiveOptions,
    w: W,
) -> Result<(u32, u32), RenderError> {
    if archive.shape().len() != 2 {
        return Err(RenderError::Archive(format!(
            "a heat map needs a 2-D archive, this one has {} axes",
            archive.shape().len()
        )));
    }
    opts.validate()?;
    ensure_font()?;
    let mut elites: Vec<_> = archive.elites().collect();
    elites.sort_by(|a, b| b.fitness.total_cmp(&a.fitness).then(a.cell.cmp(&b.cell)));
    let best: Vec<_> = elites.iter().take(opts.top).copied().collect();
    // re-simulate first: a genome that does not fit the robot is an error before any drawing
    let mut traces = Vec::with_capacity(best.len());
    for e in &best {
        let g = Genome::new(e.genome.clone(), &opts.eval.shape)
            .map_err(|err| RenderError::Genome(err.to_string()))?;
        traces.push(simulate(&g, terrain, &opts.eval));
    }
    let fmax = opts
        .fitness_max
        .unwrap_or_else(|| best.first().map_or(1.0, |e| e.fitness))
        .max(1e-9);

    let (width, height) = (opts.width, opts.height);
    let mut buf = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(derr)?;
        let map_w = if best.is_empty() {
            width
        } else {
            (height + 80).min(width / 2)
        };
        let (left, right) = root.split_horizontally(map_w);
        let font = (height / 40).clamp(10, 18);
        let ink = rgb(colours::INK);
        let shape = archive.shape();
        let bounds = archive.bounds();
        let (bx, by) = (bounds[0], bounds[1]);
        let (map, bar) = left.split_horizontally(map_w.saturating_sub(70));
        let mut chart = ChartBuilder::on(&map)
            .caption(
                format!(
                    "archive: {} of {} cells, best {:.3} m/s",
                    archive.len(),
                    archive.cells(),
                    elites.first().map_or(0.0, |e| e.fitness)
                ),
                (FAMILY, font + 2),
            )
            .margin(8)
            .x_label_area_size(font * 3)
            .y_label_area_size(font * 4 + 10)
            .build_cartesian_2d(bx.0..bx.1, by.0..by.1)
            .map_err(derr)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(opts.axes[0].as_str())
            .y_desc(opts.axes[1].as_str())
            .label_style((FAMILY, font))
            .axis_desc_style((FAMILY, font))
            .draw()
            .map_err(derr)?;
        let cell_box = |cell: usize| {
            let c = archive.cell_coords(cell);
            let dx = (bx.1 - bx.0) / shape[0] as f64;
            let dy = (by.1 - by.0) / shape[1] as f64;
            let x0 = bx.0 + c[0] as f64 * dx;
            let y0 = by.0 + c[1] as f64 * dy;
            [(x0, y0), (x0 + dx, y0 + dy)]
        };
        // empty cells light grey, elites by fitness
        chart
            .draw_series((0..archive.cells()).map(|cell| {
                let col = match archive.get(cell) {
                    Some(e) => rgb(viridis(e.fitness / fmax)),
                    None => RGBColor(235, 235, 238),
                };
                Rectangle::new(cell_box(cell), col.filled())
            }))
            .map_err(derr)?;
        chart
            .draw_series((0..archive.cells()).map(|cell| {
                Rectangle::new(cell_box(cell), RGBColor(255, 255, 255).stroke_width(1))
            }))
            .map_err(derr)?;
        for (rank, e) in best.iter().enumerate() {
            let b = cell_box(e.cell);
            let c = ((b[0].0 + b[1].0) / 2.0, (b[0].1 + b[1].1) / 2.0);
            let (px, py) = chart.backend_coord(&c);
            map.draw(&Circle::new((px, py), font as i32 * 7 / 10, WHITE.filled()))
                .map_err(derr)?;
            map.draw(&Circle::new(
                (px, py),
                font as i32 * 7 / 10,
                ink.stroke_width(1),
            ))
            .map_err(derr)?;
            map.draw(&Text::new(
                format!("{}", rank + 1),
                (px - font as i32 * 3 / 10, py - font as i32 / 2),
                (FAMILY, font).into_font().color(&ink),
            ))
            .map_err(derr)?;
        }
        // colour bar
        let (_, bh) = bar.dim_in_pixel();
        let (top, bottom) = (font as i32 * 3, bh as i32 - font as i32 * 3 - 8);
        let span = (bottom - top).max(1);
        for i in 0..span {
            let t = 1.0 - i as f64 / span as f64;
            bar.draw(&Rectangle::new(
                [(8, top + i), (24, top + i + 1)],
                rgb(viridis(t)).filled(),
            ))
            .map_err(derr)?;
        }
        let st = (FAMILY, font).into_font().color(&ink);
        bar.draw(&Text::new(
            format!("{fmax:.2}"),
            (28, top - font as i32 / 2),
            st.clone(),
        ))
        .map_err(derr)?;
        bar.draw(&Text::new("0", (28, bottom - font as i32 / 2), st.clone()))
            .map_err(derr)?;
        bar.draw(&Text::new("m/s", (6, top - font as i32 * 2), st.clone()))
            .map_err(derr)?;

        // strobes of the best elites
        if !best.is_empty() {
            let panels = right.margin(6, 6, 4, 6).split_evenly((best.len(), 1));
            for (rank, ((e, trace), panel)) in best.iter().zip(&traces).zip(&panels).enumerate() {
                let desc: Vec<String> = e.descriptor.iter().map(|d| format!("{d:.3}")).collect();
                let genes: Vec<String> = e.genome.iter().map(|g| format!("{g:.2}")).collect();
                let title = format!(
                    "#{}  fitness {:.3} m/s  ({})  genes {}",
                    rank + 1,
                    e.fitness,
                    desc.join(", "),
                    genes.join(",")
                );
                let sub = panel.margin(2, 2, 0, 0);
                match trace {
                    Ok(tr) => draw_strobe(&sub, tr, terrain, opts.every_s, &title, font)?,
                    Err(err) => {
                        sub.fill(&rgb(colours::SKY)).map_err(derr)?;
                        sub.draw(&Text::new(title, (4, 3), st.clone()))
                            .map_err(derr)?;
                        sub.draw(&Text::new(
                            format!("re-simulation on {} failed: {err}", terrain.name()),
                            (4, 6 + font as i32),
                            st.clone(),
                        ))
                        .map_err(derr)?;
                    }
                }
            }
        }
        root.present().map_err(derr)?;
    }
    write_png(w, width, height, &buf)?;
    Ok((width, height))
}
