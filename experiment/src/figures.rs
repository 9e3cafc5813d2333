//! The figures of the experiment, each written as PNG and SVG (plotters).
//!
//! - [`TransferBoxes`]: per training terrain, max fitness on the training terrain and after
//!   transfer to each other terrain, one box per algorithm (the paper's Fig. 5).
//! - [`GainMatrix`]: mean gain (blue) or loss (red) of fitness, training × test terrain (Fig. 6).
//! - [`ArchiveHeatmap`]: an archive over squish × wobble, colour = fitness.
//! - [`Convergence`]: median best fitness or QD-score against evaluations, per terrain.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use optim::GridArchive;
use plotters::coord::Shift;
use plotters::data::Quartiles;
use plotters::prelude::*;

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {reason}")]
pub struct FigureError {
    /// The file being written.
    pub path: PathBuf,
    /// What went wrong.
    pub reason: String,
}

/// Something that draws itself on any plotters backend.
pub trait Figure {
    /// Pixel size of the figure.
    fn size(&self) -> (u32, u32);
    /// Draw on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// The embedded font (DejaVu Sans, see `assets/DejaVuSans.LICENSE`): figures look the same on
/// every machine and need no system font library.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn ensure_font() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "embedded font is invalid".to_string())
    })
    .clone()
}

/// Write `fig` as `<stem>.png` and `<stem>.svg`; returns both paths.
pub fn save(fig: &impl Figure, stem: &Path) -> Result<[PathBuf; 2], FigureError> {
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let fail = |path: &Path, reason: String| FigureError {
        path: path.to_path_buf(),
        reason,
    };
    ensure_font().map_err(|r| fail(&png, r))?;
    {
        let root = BitMapBackend::new(&png, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&png, e.to_string()))?;
        fig.draw(&root).map_err(|r| fail(&png, r))?;
        root.present().map_err(|e| fail(&png, e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg, fig.size()).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&svg, e.to_string()))?;
        fig.draw(&root).map_err(|r| fail(&svg, r))?;
        root.present().map_err(|e| fail(&svg, e.to_string()))?;
    }
    Ok([png, svg])
}

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Colours of the algorithms, in series order (CMA-ES orange, QD blue, CMA-ME green).
pub const SERIES_COLOURS: [RGBColor; 3] = [
    RGBColor(230, 126, 34),
    RGBColor(41, 128, 185),
    RGBColor(39, 174, 96),
];

/// Fig. 5: box plots of max fitness on the training terrain (first category) and after transfer.
pub struct TransferBoxes {
    /// Title (the training terrain).
    pub title: String,
    /// Category labels: the training terrain first, then the test terrains.
    pub categories: Vec<String>,
    /// Per algorithm: its label and, per category, the fitness of every trial (m/s).
    pub series: Vec<(String, Vec<Vec<f64>>)>,
}

impl Figure for TransferBoxes {
    fn size(&self) -> (u32, u32) {
        (200 + 150 * self.categories.len() as u32, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let n = self.categories.len();
        let ymax = self
            .series
            .iter()
            .flat_map(|(_, c)| c.iter().flatten())
            .fold(0.0f64, |a, &b| a.max(b))
            .max(1e-3)
            * 1.08;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(70)
            // `into_segmented` makes one segment per integer of the closed range, so 0..n−1.
            .build_cartesian_2d(
                (0..n.saturating_sub(1)).into_segmented(),
                0.0f32..ymax as f32,
            )
            .map_err(e2s)?;
        let cats = self.categories.clone();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) if *i < cats.len() => {
                    if *i == 0 {
                        format!("{} (train)", cats[*i])
                    } else {
                        cats[*i].clone()
                    }
                }
                _ => String::new(),
            })
            .y_desc("max fitness (m/s)")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e2s)?;
        let m = self.series.len().max(1) as i32;
        let width = (90 / m).max(12) as u32;
        for (j, (label, cats)) in self.series.iter().enumerate() {
            let colour = SERIES_COLOURS[j % SERIES_COLOURS.len()];
            let offset = (j as i32 - (m - 1) / 2) * width as i32
                - if m % 2 == 0 { width as i32 / 2 } else { 0 };
            let boxes: Vec<_> = cats
                .iter()
                .enumerate()
                .filter(|(_, v)| !v.is_empty())
                .map(|(i, v)| {
                    Boxplot::new_vertical(SegmentValue::CenterOf(i), &Quartiles::new(v))
                        .width(width.saturating_sub(4))
                        .whisker_width(0.6)
                        .style(colour.stroke_width(2))
                        .offset(offset as f64 + width as f64 / 2.0)
                })
                .collect();
            chart
                .draw_series(boxes)
                .map_err(e2s)?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(e2s)?;
        Ok(())
    }
}

/// Fig. 6: mean gain/loss of fitness (m/s), training terrain (rows) × test terrain (columns).
pub struct GainMatrix {
    /// Title (the algorithm).
    pub title: String,
    /// Terrain labels (rows and columns).
    pub terrains: Vec<String>,
    /// `values[train][test]`; `None` on the diagonal or where no data exists.
    pub values: Vec<Vec<Option<f64>>>,
    /// |value| that maps to full colour (shared between the matrices so they compare).
    pub scale: f64,
}

/// Blue for gain, red for loss, white at zero (the paper's Fig. 6 colours).
pub fn diverging(v: f64, scale: f64) -> RGBColor {
    let t = (v.abs() / scale.max(1e-12)).min(1.0);
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    if v >= 0.0 {
        RGBColor(mix(255, 33), mix(255, 102), mix(255, 172))
    } else {
        RGBColor(mix(255, 178), mix(255, 24), mix(255, 43))
    }
}

impl Figure for GainMatrix {
    fn size(&self) -> (u32, u32) {
        let n = self.terrains.len() as u32;
        (320 + 110 * n, 160 + 70 * n)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let n = self.terrains.len();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(120)
            .build_cartesian_2d(0.0..n as f64, 0.0..n as f64)
            .map_err(e2s)?;
        let labels = self.terrains.clone();
        let labels_y = self.terrains.clone();
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(n * 2 + 1)
            .y_labels(n * 2 + 1)
            .x_label_formatter(&|x| cell_label(&labels, *x))
            // Row 0 at the top, as a matrix reads.
            .y_label_formatter(&|y| cell_label(&labels_y, n as f64 - *y))
            .x_desc("test terrain")
            .y_desc("training terrain")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(e2s)?;
        for (r, row) in self.values.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                let y0 = (n - 1 - r) as f64;
                let (fill, text) = match v {
                    Some(v) => (diverging(*v, self.scale), format!("{v:+.3}")),
                    None => (RGBColor(225, 225, 225), "—".to_string()),
                };
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(c as f64, y0), (c as f64 + 1.0, y0 + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(e2s)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (c as f64 + 0.28, y0 + 0.58),
                        ("sans-serif", 15).into_font().color(&BLACK),
                    )))
                    .map_err(e2s)?;
            }
        }
        Ok(())
    }
}

/// The label of the cell whose centre is at `x` (labels only at half-integers).
fn cell_label(labels: &[String], x: f64) -> String {
    let i = x - 0.5;
    if (i - i.round()).abs() < 1e-6 && i >= -1e-6 && (i.round() as usize) < labels.len() {
        labels[i.round() as usize].clone()
    } else {
        String::new()
    }
}

/// An archive over squish × wobble, each occupied cell coloured by its elite's fitness.
pub struct ArchiveHeatmap {
    /// Title.
    pub title: String,
    /// The archive (2-D).
    pub archive: GridArchive,
    /// Fitness that maps to the top of the colour scale (m/s).
    pub fitness_max: f64,
}

/// A perceptual sequential colour map (viridis, 5 stops, linear interpolation).
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let l = |x: f64, y: f64| (x + (y - x) * f).round() as u8;
    RGBColor(l(a.0, b.0), l(a.1, b.1), l(a.2, b.2))
}

impl Figure for ArchiveHeatmap {
    fn size(&self) -> (u32, u32) {
        (640, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (main, bar) = root.split_horizontally(540);
        let shape = self.archive.shape();
        let bounds = self.archive.bounds();
        if shape.len() != 2 || bounds.len() != 2 {
            return Err("heat map needs a 2-D archive".into());
        }
        let (sx, sy) = (bounds[0], bounds[1]);
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(65)
            .build_cartesian_2d(sx.0..sx.1, sy.0..sy.1)
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .x_desc("squish (m²)")
            .y_desc("wobble (rad²)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e2s)?;
        let (wx, wy) = (
            (sx.1 - sx.0) / shape[0] as f64,
            (sy.1 - sy.0) / shape[1] as f64,
        );
        let scale = self.fitness_max.max(1e-9);
        chart
            .draw_series(self.archive.elites().map(|e| {
                let (i, j) = (e.cell / shape[1], e.cell % shape[1]);
                let x0 = sx.0 + i as f64 * wx;
                let y0 = sy.0 + j as f64 * wy;
                Rectangle::new(
                    [(x0, y0), (x0 + wx, y0 + wy)],
                    viridis(e.fitness / scale).filled(),
                )
            }))
            .map_err(e2s)?;
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(55)
            .y_label_area_size(55)
            .build_cartesian_2d(0.0..1.0, 0.0..scale)
            .map_err(e2s)?;
        cb.configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .y_desc("fitness (m/s)")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e2s)?;
        let steps = 50;
        cb.draw_series((0..steps).map(|k| {
            let y0 = scale * k as f64 / steps as f64;
            let y1 = scale * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, y0), (1.0, y1)],
                viridis(k as f64 / steps as f64).filled(),
            )
        }))
        .map_err(e2s)?;
        Ok(())
    }
}

/// A labelled curve: (label, points (x, y)).
pub type Curve = (String, Vec<(f64, f64)>);

/// Median curves against evaluations, one panel per training terrain.
pub struct Convergence {
    /// Title.
    pub title: String,
    /// Quantity on the y axis, with its unit.
    pub y_desc: String,
    /// Per panel: its title and per algorithm (label, points (evaluations, median value)).
    pub panels: Vec<(String, Vec<Curve>)>,
}

impl Figure for Convergence {
    fn size(&self) -> (u32, u32) {
        let cols = self.panels.len().clamp(1, 3) as u32;
        let rows = self.panels.len().div_ceil(3).max(1) as u32;
        (380 * cols, 60 + 300 * rows)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let root = root.titled(&self.title, ("sans-serif", 22)).map_err(e2s)?;
        let cols = self.panels.len().clamp(1, 3);
        let rows = self.panels.len().div_ceil(3).max(1);
        let areas = root.split_evenly((rows, cols));
        for ((title, series), area) in self.panels.iter().zip(areas) {
            let xmax = series
                .iter()
                .flat_map(|(_, p)| p.iter().map(|q| q.0))
                .fold(1.0f64, f64::max);
            let ymax = series
                .iter()
                .flat_map(|(_, p)| p.iter().map(|q| q.1))
                .fold(1e-6f64, f64::max)
                * 1.08;
            let mut chart = ChartBuilder::on(&area)
                .caption(title, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(0.0..xmax, 0.0..ymax)
                .map_err(e2s)?;
            chart
                .configure_mesh()
                .x_desc("evaluations")
                .y_desc(&self.y_desc)
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(e2s)?;
            for (j, (label, pts)) in series.iter().enumerate() {
                let colour = SERIES_COLOURS[j % SERIES_COLOURS.len()];
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                    .map_err(e2s)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(e2s)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_have_the_paper_meaning() {
        let gain = diverging(0.5, 1.0);
        let loss = diverging(-0.5, 1.0);
        assert!(gain.2 > gain.0, "gain is blue");
        assert!(loss.0 > loss.2, "loss is red");
        assert_eq!(diverging(0.0, 1.0), RGBColor(255, 255, 255));
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn labels_sit_at_cell_centres() {
        let l = vec!["a".to_string(), "b".to_string()];
        assert_eq!(cell_label(&l, 0.5), "a");
        assert_eq!(cell_label(&l, 1.5), "b");
        assert_eq!(cell_label(&l, 1.0), "");
        assert_eq!(cell_label(&l, 2.5), "");
    }
}
