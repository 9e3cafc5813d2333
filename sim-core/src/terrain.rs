//! Terrains: polylines y(x) over x ∈ [−100, 100] m with a wall 10 m high at each end.
//!
//! As in 2D-VSR-Sim (`core/objects/Ground.java`), the ground's collision shape is one convex
//! quadrilateral per segment, (x₀, y₀) → (x₀, base) → (x₁, base) → (x₁, y₁), with base = min y − 10.
//! Zero-width segments (vertical drops in a point list) add no quadrilateral: the neighbouring
//! quadrilateral's vertical side is the cliff face. The two end walls are 1 m wide blocks outside the
//! profile whose tops are 10 m above the adjacent end point (SIM-REFERENCE §10).
//!
//! Collision cost is O(1) per body, not O(segments): quadrilaterals are sorted by x and indexed in
//! uniform x-buckets, so a body looks up only the contiguous run of quadrilaterals under its AABB
//! ([`Terrain::quads_in`]).

use std::sync::Arc;

use serde::Serialize;
use thiserror::Error;

/// The six terrains of the paper (SIM-MODEL.md table), in the paper's order.
pub const PAPER_TERRAINS: [&str; 6] = [
    "flat",
    "spiky",
    "longspikes",
    "longerspikes",
    "sparsespike",
    "valley",
];

/// Half-length of every built-in terrain, m: profiles span x ∈ [−HALF_LENGTH, HALF_LENGTH].
pub const HALF_LENGTH_M: f64 = 100.0;
/// Height of the end walls above the adjacent terrain point, m.
pub const WALL_HEIGHT_M: f64 = 10.0;
/// Width of the end walls, m.
pub const WALL_WIDTH_M: f64 = 1.0;
/// Depth of the ground's collision quadrilaterals below the lowest terrain point, m (v1.2.1: 10).
pub const GROUND_THICKNESS_M: f64 = 10.0;
/// Horizontal width given to the sawtooth's drop, m: the reference runs made it 0.02 wide
/// (SIM-REFERENCE §10), so the apex of each tooth sits 0.02 before the end of its period.
pub const SAWTOOTH_DROP_WIDTH_M: f64 = 0.02;
/// Width of one x-bucket of the collision index, m.
const BUCKET_WIDTH_M: f64 = 0.5;

/// Why a terrain could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TerrainError {
    /// The spec names no built-in or parametric terrain.
    #[error("unknown terrain '{0}' (known: flat, spiky, longspikes, longerspikes, sparsespike, sawtooth, valley, triangles:period=P,height=H, sawtooth:period=P,height=H, slope:grade=G, valley:grade=G)")]
    UnknownName(String),
    /// A parametric spec is malformed (missing or bad parameter).
    #[error("bad terrain spec '{spec}': {reason}")]
    BadSpec {
        /// The spec as given.
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A point list is unusable (too few points, non-finite, x decreasing).
    #[error("bad terrain points: {0}")]
    BadPoints(String),
    /// A line of a points text could not be parsed as `x,y`.
    #[error("bad terrain points line {line}: '{text}' (expected 'x,y')")]
    BadLine {
        /// 1-based line number.
        line: usize,
        /// The offending line.
        text: String,
    },
}

/// One entry of [`Terrain::catalogue`]: a terrain's name, what it is and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TerrainInfo {
    /// Name or spec accepted by [`Terrain::parse`].
    pub name: String,
    /// One-line description of the profile.
    pub description: String,
    /// Its parameters as text (e.g. `period=1 m, height=0.5 m`).
    pub parameters: String,
}

/// One ground collision quadrilateral, (x0, y0) → (x0, base) → (x1, base) → (x1, y1), CCW.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quad {
    /// Left x, m.
    pub x0: f64,
    /// Height at the left, m.
    pub y0: f64,
    /// Right x, m.
    pub x1: f64,
    /// Height at the right, m.
    pub y1: f64,
    /// Bottom of the quadrilateral, m.
    pub base: f64,
    /// Outward unit normal of the top edge (x1, y1) → (x0, y0).
    pub top_normal: [f64; 2],
}

impl Quad {
    fn new(x0: f64, y0: f64, x1: f64, y1: f64, base: f64) -> Quad {
        let (nx, ny) = (y0 - y1, x1 - x0);
        let l = (nx * nx + ny * ny).sqrt();
        Quad {
            x0,
            y0,
            x1,
            y1,
            base,
            top_normal: [nx / l, ny / l],
        }
    }

    /// The four vertices, counter-clockwise.
    #[inline]
    pub fn vertices(&self) -> [[f64; 2]; 4] {
        [
            [self.x0, self.y0],
            [self.x0, self.base],
            [self.x1, self.base],
            [self.x1, self.y1],
        ]
    }
}

#[derive(Debug)]
struct TerrainData {
    name: String,
    /// The profile polyline (without the walls), x non-decreasing.
    points: Vec<(f64, f64)>,
    /// Collision quadrilaterals, sorted by x, walls included.
    quads: Vec<Quad>,
    /// x of the first bucket's left edge.
    bucket_x0: f64,
    /// For each bucket, the half-open range of quads overlapping it.
    buckets: Vec<(u32, u32)>,
    /// Sparse table of quad tops: `tops[k][i]` = max of max(y0, y1) over quads i..i + 2^k, for an
    /// O(1) "is anything of this range as high as y" (a square clear of the ground skips the
    /// range).
    tops: Vec<Vec<f64>>,
}

/// A ground profile with its collision index. Cheap to clone (shared, immutable).
#[derive(Debug, Clone)]
pub struct Terrain {
    data: Arc<TerrainData>,
}

fn spec_err(spec: &str, reason: impl Into<String>) -> TerrainError {
    TerrainError::BadSpec {
        spec: spec.to_string(),
        reason: reason.into(),
    }
}

/// Points of isosceles triangles of the given period and height over [−L, L], y(0) = 0, apex at
/// k·P + P/2.
fn triangle_points(period: f64, height: f64) -> Vec<(f64, f64)> {
    let l = HALF_LENGTH_M;
    let prof = |x: f64| {
        let u = (x / period).rem_euclid(1.0);
        if u <= 0.5 {
            2.0 * height * u
        } else {
            2.0 * height * (1.0 - u)
        }
    };
    let mut pts = vec![(-l, prof(-l))];
    let k0 = (-l / period).floor() as i64;
    let k1 = (l / period).ceil() as i64;
    for k in k0..=k1 {
        for (off, y) in [(0.0, 0.0), (0.5, height)] {
            let x = (k as f64 + off) * period;
            if x > -l && x < l {
                pts.push((x, y));
            }
        }
    }
    pts.push((l, prof(l)));
    pts
}

/// Points of a sawtooth: linear rise from 0 at k·P to `height` at (k+1)·P − w, then a drop of width
/// w = [`SAWTOOTH_DROP_WIDTH_M`] back to 0 at (k+1)·P. Rises towards +x.
fn sawtooth_points(period: f64, height: f64) -> Vec<(f64, f64)> {
    let l = HALF_LENGTH_M;
    let w = SAWTOOTH_DROP_WIDTH_M.min(period * 0.25);
    let prof = |x: f64| {
        let u = (x / period).rem_euclid(1.0) * period;
        if u <= period - w {
            height * u / (period - w)
        } else {
            height * (period - u) / w
        }
    };
    let mut pts = vec![(-l, prof(-l))];
    let k0 = (-l / period).floor() as i64;
    let k1 = (l / period).ceil() as i64;
    for k in k0..=k1 {
        let xs = k as f64 * period;
        for (x, y) in [(xs, 0.0), (xs + period - w, height)] {
            if x > -l && x < l {
                pts.push((x, y));
            }
        }
    }
    pts.push((l, prof(l)));
    pts
}

fn parse_params<'a>(
    spec: &str,
    body: &'a str,
    allowed: &[&str],
) -> Result<Vec<(&'a str, f64)>, TerrainError> {
    let mut out = Vec::new();
    if body.trim().is_empty() {
        return Ok(out);
    }
    for kv in body.split(',') {
        let (k, v) = kv
            .split_once('=')
            .ok_or_else(|| spec_err(spec, format!("expected key=value, got '{kv}'")))?;
        let k = k.trim();
        if !allowed.contains(&k) {
            return Err(spec_err(
                spec,
                format!("unknown parameter '{k}' (allowed: {})", allowed.join(", ")),
            ));
        }
        let v: f64 = v.trim().parse().map_err(|_| {
            spec_err(
                spec,
                format!("parameter '{k}' is not a number: '{}'", v.trim()),
            )
        })?;
        if !v.is_finite() {
            return Err(spec_err(spec, format!("parameter '{k}' must be finite")));
        }
        out.push((k, v));
    }
    Ok(out)
}

fn get(
    params: &[(&str, f64)],
    key: &str,
    default: Option<f64>,
    spec: &str,
) -> Result<f64, TerrainError> {
    params
        .iter()
        .rev()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| *v)
        .or(default)
        .ok_or_else(|| spec_err(spec, format!("missing parameter '{key}'")))
}

impl Terrain {
    /// Builds a terrain from a name or a parametric spec.
    ///
    /// Built-in names: `flat`, `spiky` (triangles period 1 m, height 0.5 m), `longspikes` (period 2),
    /// `longerspikes` (period 4), `sparsespike` = `sawtooth` (period 1.5, height 0.5), `valley`
    /// (y = 0.2·|x|). Parametric: `triangles:period=P,height=H`, `sawtooth:period=P,height=H`,
    /// `slope:grade=G` (y = G·x), `valley:grade=G` (y = G·|x|), `flat:height=H`.
    pub fn parse(spec: &str) -> Result<Terrain, TerrainError> {
        let spec_t = spec.trim();
        let (kind, body) = match spec_t.split_once(':') {
            Some((k, b)) => (k.trim(), b),
            None => (spec_t, ""),
        };
        let name = spec_t.to_string();
        let pts = match kind {
            "flat" => {
                let p = parse_params(spec, body, &["height"])?;
                let h = get(&p, "height", Some(0.0), spec)?;
                if !(-50.0..=50.0).contains(&h) {
                    return Err(spec_err(spec, "height must be in [-50, 50] m"));
                }
                vec![(-HALF_LENGTH_M, h), (HALF_LENGTH_M, h)]
            }
            "spiky" | "longspikes" | "longerspikes" | "triangles" => {
                let default_p = match kind {
                    "spiky" => Some(1.0),
                    "longspikes" => Some(2.0),
                    "longerspikes" => Some(4.0),
                    _ => None,
                };
                let default_h = if kind == "triangles" { None } else { Some(0.5) };
                let p = parse_params(spec, body, &["period", "height"])?;
                let period = get(&p, "period", default_p, spec)?;
                let height = get(&p, "height", default_h, spec)?;
                if !(0.05..=200.0).contains(&period) {
                    return Err(spec_err(spec, "period must be in [0.05, 200] m"));
                }
                if !(0.0..=50.0).contains(&height) {
                    return Err(spec_err(spec, "height must be in [0, 50] m"));
                }
                triangle_points(period, height)
            }
            "sparsespike" | "sawtooth" => {
                let p = parse_params(spec, body, &["period", "height"])?;
                let period = get(&p, "period", Some(1.5), spec)?;
                let height = get(&p, "height", Some(0.5), spec)?;
                if !(0.1..=200.0).contains(&period) {
                    return Err(spec_err(spec, "period must be in [0.1, 200] m"));
                }
                if !(0.0..=50.0).contains(&height) {
                    return Err(spec_err(spec, "height must be in [0, 50] m"));
                }
                sawtooth_points(period, height)
            }
            "valley" => {
                let p = parse_params(spec, body, &["grade"])?;
                let g = get(&p, "grade", Some(0.2), spec)?;
                if !(-2.0..=2.0).contains(&g) {
                    return Err(spec_err(spec, "grade must be in [-2, 2]"));
                }
                vec![
                    (-HALF_LENGTH_M, g * HALF_LENGTH_M),
                    (0.0, 0.0),
                    (HALF_LENGTH_M, g * HALF_LENGTH_M),
                ]
            }
            "slope" => {
                let p = parse_params(spec, body, &["grade"])?;
                let g = get(&p, "grade", None, spec)?;
                if !(-2.0..=2.0).contains(&g) {
                    return Err(spec_err(spec, "grade must be in [-2, 2]"));
                }
                vec![
                    (-HALF_LENGTH_M, -g * HALF_LENGTH_M),
                    (HALF_LENGTH_M, g * HALF_LENGTH_M),
                ]
            }
            _ => return Err(TerrainError::UnknownName(spec_t.to_string())),
        };
        Terrain::build(name, pts)
    }

    /// Builds a terrain from a profile polyline: at least 2 points, finite, x non-decreasing (equal
    /// consecutive x make a vertical step). Walls 10 m high are added outside both ends. The robot
    /// starts with its bounding box centred at x = 0, so the profile must span its footprint
    /// (checked when a simulation is built).
    pub fn from_points(name: &str, points: &[(f64, f64)]) -> Result<Terrain, TerrainError> {
        if points.len() < 2 {
            return Err(TerrainError::BadPoints(format!(
                "need at least 2 points, got {}",
                points.len()
            )));
        }
        for (i, &(x, y)) in points.iter().enumerate() {
            if !x.is_finite() || !y.is_finite() {
                return Err(TerrainError::BadPoints(format!(
                    "point {} ({x}, {y}) is not finite",
                    i + 1
                )));
            }
            if x.abs() > 1e6 || y.abs() > 1e6 {
                return Err(TerrainError::BadPoints(format!(
                    "point {} ({x}, {y}) is too far out (|x|, |y| ≤ 1e6)",
                    i + 1
                )));
            }
        }
        for (i, w) in points.windows(2).enumerate() {
            if w[1].0 < w[0].0 {
                return Err(TerrainError::BadPoints(format!(
                    "x must be non-decreasing: point {} has x = {} after x = {}",
                    i + 2,
                    w[1].0,
                    w[0].0
                )));
            }
        }
        if points[points.len() - 1].0 - points[0].0 < 1.0 {
            return Err(TerrainError::BadPoints(
                "the points must span at least 1 m in x".into(),
            ));
        }
        Terrain::build(name.to_string(), points.to_vec())
    }

    /// Parses a points text, one `x,y` pair a line (blank lines and lines starting with `#` are
    /// skipped; a first line that does not parse as numbers is taken as a header), then calls
    /// [`Terrain::from_points`]. The caller reads the file: sim-core does no I/O.
    pub fn parse_points_csv(name: &str, text: &str) -> Result<Terrain, TerrainError> {
        let mut pts = Vec::new();
        let mut seen_line = false;
        for (i, line) in text.lines().enumerate() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let first = !seen_line;
            seen_line = true;
            let parsed = l.split_once(',').and_then(|(a, b)| {
                let x = a.trim().parse::<f64>().ok()?;
                let y = b.trim().parse::<f64>().ok()?;
                Some((x, y))
            });
            match parsed {
                Some(p) => pts.push(p),
                None if first => continue, // header
                None => {
                    return Err(TerrainError::BadLine {
                        line: i + 1,
                        text: l.to_string(),
                    })
                }
            }
        }
        Terrain::from_points(name, &pts)
    }

    fn build(name: String, points: Vec<(f64, f64)>) -> Result<Terrain, TerrainError> {
        let min_y = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let base = min_y - GROUND_THICKNESS_M;
        let (xa, ya) = points[0];
        let (xb, yb) = points[points.len() - 1];
        let mut quads = Vec::with_capacity(points.len() + 2);
        quads.push(Quad::new(
            xa - WALL_WIDTH_M,
            ya + WALL_HEIGHT_M,
            xa,
            ya + WALL_HEIGHT_M,
            base,
        ));
        for w in points.windows(2) {
            if w[1].0 - w[0].0 > 1e-9 {
                quads.push(Quad::new(w[0].0, w[0].1, w[1].0, w[1].1, base));
            }
        }
        quads.push(Quad::new(
            xb,
            yb + WALL_HEIGHT_M,
            xb + WALL_WIDTH_M,
            yb + WALL_HEIGHT_M,
            base,
        ));
        let bucket_x0 = quads[0].x0;
        let x_end = quads[quads.len() - 1].x1;
        let nb = (((x_end - bucket_x0) / BUCKET_WIDTH_M).ceil() as usize).max(1);
        let mut buckets = vec![(u32::MAX, 0u32); nb];
        for (qi, q) in quads.iter().enumerate() {
            let b0 = (((q.x0 - bucket_x0) / BUCKET_WIDTH_M).floor() as usize).min(nb - 1);
            let b1 = (((q.x1 - bucket_x0) / BUCKET_WIDTH_M).floor() as usize).min(nb - 1);
            for b in &mut buckets[b0..=b1] {
                b.0 = b.0.min(qi as u32);
                b.1 = b.1.max(qi as u32 + 1);
            }
        }
        // Every bucket lies inside [x0 of the first quad, x1 of the last] and quads tile x, so no
        // bucket stays empty; guard anyway.
        let mut last = (0u32, 0u32);
        for b in &mut buckets {
            if b.0 == u32::MAX {
                *b = (last.1, last.1);
            }
            last = *b;
        }
        let mut tops = vec![quads.iter().map(|q| q.y0.max(q.y1)).collect::<Vec<f64>>()];
        while 1usize << tops.len() <= quads.len() {
            let k = tops.len();
            let prev = &tops[k - 1];
            let half = 1usize << (k - 1);
            let next = (0..=quads.len() - (1 << k))
                .map(|i| prev[i].max(prev[i + half]))
                .collect();
            tops.push(next);
        }
        Ok(Terrain {
            data: Arc::new(TerrainData {
                name,
                points,
                quads,
                bucket_x0,
                buckets,
                tops,
            }),
        })
    }

    /// The terrain's name (the spec or the name given to [`Terrain::from_points`]).
    pub fn name(&self) -> &str {
        &self.data.name
    }

    /// The profile polyline (without the end walls).
    pub fn points(&self) -> &[(f64, f64)] {
        &self.data.points
    }

    /// Number of profile segments (the polyline's point count − 1).
    pub fn segment_count(&self) -> usize {
        self.data.points.len() - 1
    }

    /// Terrain height y(x) in m: linear interpolation on the first segment containing x (as
    /// 2D-VSR-Sim `Ground.yAt`); beyond the ends, the end point's height (the walls are not part of
    /// the profile).
    pub fn height_at(&self, x: f64) -> f64 {
        let p = &self.data.points;
        if x <= p[0].0 {
            return p[0].1;
        }
        if x >= p[p.len() - 1].0 {
            return p[p.len() - 1].1;
        }
        // first index with p[i].0 >= x
        let i = p.partition_point(|q| q.0 < x).max(1);
        let (x0, y0) = p[i - 1];
        let (x1, y1) = p[i];
        if x1 - x0 <= 0.0 {
            return y0;
        }
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    }

    /// How deep a point lies inside the ground, m: 0 when on or above the profile, otherwise its
    /// distance to the nearest point of the profile polyline. Unlike the vertical depth
    /// y(x) − y, this stays small for a point touching a near-vertical face (the sawtooth's drop).
    pub fn penetration_depth(&self, p: [f64; 2]) -> f64 {
        let vertical = self.height_at(p[0]) - p[1];
        if vertical <= 0.0 {
            return 0.0;
        }
        let pts = &self.data.points;
        let lo = pts
            .partition_point(|q| q.0 < p[0] - vertical)
            .saturating_sub(1);
        let hi = (pts.partition_point(|q| q.0 <= p[0] + vertical) + 1).min(pts.len());
        let mut best = vertical;
        for w in pts[lo..hi].windows(2) {
            let (a, b) = ([w[0].0, w[0].1], [w[1].0, w[1].1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l2 = d[0] * d[0] + d[1] * d[1];
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let c = [a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1]];
            best = best.min((c[0] * c[0] + c[1] * c[1]).sqrt());
        }
        best
    }

    /// The highest terrain point over x ∈ [xa, xb] (endpoints interpolated, vertices inside included).
    pub fn max_height_in(&self, xa: f64, xb: f64) -> f64 {
        let mut m = self.height_at(xa).max(self.height_at(xb));
        for &(x, y) in self.data.points.iter() {
            if x >= xa && x <= xb {
                m = m.max(y);
            }
        }
        m
    }

    /// All collision quadrilaterals (walls included), sorted by x.
    #[inline]
    pub fn quads(&self) -> &[Quad] {
        &self.data.quads
    }

    /// The half-open index range of quadrilaterals that may overlap x ∈ [xa, xb]: O(1), two bucket
    /// look-ups (the quads are sorted by x and tile it).
    #[inline]
    pub fn quads_in(&self, xa: f64, xb: f64) -> (usize, usize) {
        let d = &self.data;
        let nb = d.buckets.len();
        let inv = 1.0 / BUCKET_WIDTH_M;
        let fa = ((xa - d.bucket_x0) * inv).floor();
        let fb = ((xb - d.bucket_x0) * inv).floor();
        let ba = if fa < 0.0 {
            0
        } else {
            (fa as usize).min(nb - 1)
        };
        let bb = if fb < 0.0 {
            0
        } else {
            (fb as usize).min(nb - 1)
        };
        (d.buckets[ba].0 as usize, d.buckets[bb].1 as usize)
    }

    /// The highest point, max(y0, y1), of the quadrilaterals [`Terrain::quads_in`] gives for
    /// x ∈ [xa, xb] (−∞ for none): a box whose bottom is above it touches none of them. O(1).
    #[inline]
    pub fn top_in(&self, xa: f64, xb: f64) -> f64 {
        let (lo, hi) = self.quads_in(xa, xb);
        if lo >= hi {
            return f64::NEG_INFINITY;
        }
        let t = &self.data.tops;
        let k = (usize::BITS - 1 - (hi - lo).leading_zeros()) as usize;
        t[k][lo].max(t[k][hi - (1 << k)])
    }

    /// The built-in terrains and parametric specs with their parameters (for `vsr terrains`).
    pub fn catalogue() -> Vec<TerrainInfo> {
        let e = |n: &str, d: &str, p: &str| TerrainInfo {
            name: n.into(),
            description: d.into(),
            parameters: p.into(),
        };
        vec![
            e("flat", "level ground y = 0", "height=0 m"),
            e("spiky", "isosceles triangles, y(0) = 0, apex at x = k + 0.5", "period=1 m, height=0.5 m"),
            e("longspikes", "isosceles triangles, y(0) = 0", "period=2 m, height=0.5 m"),
            e("longerspikes", "isosceles triangles, y(0) = 0", "period=4 m, height=0.5 m"),
            e(
                "sparsespike",
                "sawtooth (alias `sawtooth`): linear rise 0 → height towards +x, then a 0.02 m wide drop",
                "period=1.5 m, height=0.5 m",
            ),
            e("valley", "V-shaped valley y = grade·|x|, lowest at the start", "grade=0.2"),
            e("triangles:period=P,height=H", "isosceles triangles of any period and height", "period (m), height (m)"),
            e("sawtooth:period=P,height=H", "sawtooth of any period and height", "period (m), height (m)"),
            e("slope:grade=G", "a straight slope y = G·x (uphill towards +x for G > 0)", "grade"),
            e("valley:grade=G", "a valley y = G·|x|", "grade"),
            e("flat:height=H", "level ground at height H", "height (m)"),
        ]
        .into_iter()
        .map(|mut i| {
            i.description.push_str("; x ∈ [−100, 100] m, walls 10 m high at both ends");
            i
        })
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_parse_and_have_expected_heights() {
        for n in PAPER_TERRAINS {
            let t = Terrain::parse(n).unwrap();
            assert_eq!(t.name(), n);
        }
        let s = Terrain::parse("spiky").unwrap();
        assert!((s.height_at(0.0)).abs() < 1e-12);
        assert!((s.height_at(0.5) - 0.5).abs() < 1e-12);
        assert!((s.height_at(-0.25) - 0.25).abs() < 1e-12);
        let v = Terrain::parse("valley").unwrap();
        assert!((v.height_at(-10.0) - 2.0).abs() < 1e-12);
        let saw = Terrain::parse("sawtooth").unwrap();
        assert!((saw.height_at(0.74) - 0.5 * 0.74 / 1.48).abs() < 1e-9);
        assert!((saw.max_height_in(0.0, 1.5) - 0.5).abs() < 1e-12);
        let t = Terrain::parse("triangles:period=3,height=0.4").unwrap();
        assert!((t.height_at(1.5) - 0.4).abs() < 1e-12);
        assert!(Terrain::parse("nope").is_err());
        assert!(Terrain::parse("triangles:period=abc,height=1").is_err());
        assert!(Terrain::parse("triangles:height=1").is_err());
        assert!(Terrain::parse("slope:grade=0.1").is_ok());
    }

    #[test]
    fn flat_height_is_range_checked() {
        for h in ["-50", "-1.5", "0", "2", "50"] {
            let t = Terrain::parse(&format!("flat:height={h}")).unwrap();
            let want: f64 = h.parse().unwrap();
            assert!((t.height_at(3.0) - want).abs() < 1e-12, "{h}");
        }
        for h in ["50.001", "-50.5", "1e300", "-1e300"] {
            let spec = format!("flat:height={h}");
            match Terrain::parse(&spec) {
                Err(TerrainError::BadSpec { reason, .. }) => {
                    assert!(
                        reason.contains("height must be in [-50, 50]"),
                        "{spec}: {reason}"
                    )
                }
                other => panic!("{spec} gave {other:?}"),
            }
        }
    }

    #[test]
    fn bucket_lookup_covers_all_overlapping_quads() {
        let t = Terrain::parse("spiky").unwrap();
        for i in 0..400 {
            let xa = -101.5 + i as f64 * 0.513;
            let xb = xa + 0.9;
            let (lo, hi) = t.quads_in(xa, xb);
            for (qi, q) in t.quads().iter().enumerate() {
                let overlaps = q.x1 >= xa && q.x0 <= xb;
                if overlaps {
                    assert!(qi >= lo && qi < hi, "quad {qi} missing for [{xa}, {xb}]");
                }
            }
            assert!(hi - lo <= 6);
        }
    }

    #[test]
    fn penetration_depth_is_distance_to_profile() {
        let f = Terrain::parse("flat").unwrap();
        assert_eq!(f.penetration_depth([3.0, 0.2]), 0.0);
        assert!((f.penetration_depth([3.0, -0.3]) - 0.3).abs() < 1e-12);
        let saw = Terrain::parse("sawtooth").unwrap();
        // just right of the drop at x = 1.5 (apex at 1.48), 0.25 m up: 0.25 vertical, ~0.01 to the face
        let d = saw.penetration_depth([1.495, 0.1]);
        assert!(d > 0.0 && d < 0.01, "{d}");
    }

    #[test]
    fn points_csv() {
        let t = Terrain::parse_points_csv("f", "x,y\n-50,0\n0,1\n\n50,0\n").unwrap();
        assert!((t.height_at(0.0) - 1.0).abs() < 1e-12);
        assert!(matches!(
            Terrain::parse_points_csv("f", "0,0\n1,a\n"),
            Err(TerrainError::BadLine { line: 2, .. })
        ));
        assert!(Terrain::from_points("f", &[(0.0, 0.0), (-1.0, 0.0)]).is_err());
        assert!(Terrain::from_points("f", &[(0.0, f64::NAN), (10.0, 0.0)]).is_err());
    }
}
