//! N-dimensional grid archive of elites (MAP-Elites container).
//!
//! One elite per cell; a candidate enters an empty cell, or replaces the incumbent only when its
//! fitness is **strictly** greater (ties keep the incumbent), as in qdpy's `Grid` and pyribs'
//! `GridArchive`. Descriptors outside the bounds are clipped into the edge cells (pyribs'
//! behaviour; qdpy rejects them instead). Insertion is O(1): a dense `Vec<Elite>` plus a
//! cell → slot table.
//!
//! Exact-duplicate genomes: qdpy never lets a genome that is already stored enter again. With a
//! deterministic evaluation a duplicate has the same fitness and descriptor as the stored copy,
//! so the strict-improvement rule already rejects it and the two behaviours coincide; they
//! differ only for noisy evaluations. The default is therefore **off** (pyribs' behaviour); it
//! can be switched on with [`GridArchive::with_duplicate_rejection`], which keeps an O(1) hash
//! set of the stored genomes' bit patterns.

use std::collections::HashSet;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Version of the JSON format written by [`GridArchive::to_json`].
pub const ARCHIVE_FORMAT_VERSION: u32 = 1;

/// Largest number of cells a grid may have (guards against absurd shapes).
pub const MAX_CELLS: usize = 1 << 28;

/// How a descriptor value is mapped to a cell index along one axis.
///
/// The rules agree except within ≈1e-7 of a cell boundary (OPTIM-REFERENCE §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum CellRule {
    /// qdpy's `Grid`: `k = int((d − lo) / ((hi − lo) / bins))`, `d = hi → bins − 1`
    /// (so 0.3 on a 10-bin `[0, 1]` axis goes to cell 2, because 0.3/0.1 = 2.9999999999999996).
    /// Out-of-range values are clipped into the edge cells (qdpy would reject them).
    #[default]
    Qdpy,
    /// pyribs' `GridArchive`: `k = int((bins·(d − lo) + 1e-6) / (hi − lo))`, clamped to
    /// `[0, bins − 1]` (the ε = 1e-6 moves values just below a boundary up).
    Pyribs,
    /// Plain floor: `k = ⌊(d − lo)/(hi − lo)·bins⌋`, clamped (the reference grid of qdbench.py).
    Floor,
}

impl CellRule {
    /// Cell index along one axis for value `d` in `[lo, hi]` with `bins` bins (clipped).
    #[inline]
    pub fn index(self, d: f64, lo: f64, hi: f64, bins: usize) -> usize {
        let last = bins - 1;
        let k: f64 = match self {
            CellRule::Qdpy => {
                let nf = d - lo;
                let width = hi - lo;
                if nf >= width {
                    return last;
                }
                if d < lo {
                    return 0;
                }
                (nf / (width / bins as f64)).trunc()
            }
            CellRule::Pyribs => ((bins as f64 * (d - lo) + 1e-6) / (hi - lo)).trunc(),
            CellRule::Floor => ((d - lo) / (hi - lo) * bins as f64).floor(),
        };
        if k <= 0.0 {
            0
        } else if k >= last as f64 {
            last
        } else {
            k as usize
        }
    }
}

/// One elite: the best genome found for its cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Elite {
    /// The genome (solution vector).
    pub genome: Vec<f64>,
    /// Its fitness (greater is better).
    pub fitness: f64,
    /// Its descriptor (behaviour / measures), as given, not clipped.
    pub descriptor: Vec<f64>,
    /// Flat cell index, row-major: the first descriptor is the row (`k₀·bins₁ + k₁` in 2-D).
    pub cell: usize,
    /// The caller's evaluation count when this elite entered the archive.
    pub evaluation: u64,
}

/// What [`GridArchive::add`] did with a candidate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AddOutcome {
    /// The cell was empty; the candidate is now its elite.
    New {
        /// Flat cell index.
        cell: usize,
    },
    /// The candidate beat the incumbent (strictly greater fitness) and replaced it.
    Improved {
        /// Flat cell index.
        cell: usize,
        /// Fitness of the replaced elite.
        previous: f64,
    },
    /// The incumbent is at least as good; nothing changed.
    NotAdded {
        /// Flat cell index.
        cell: usize,
        /// Fitness of the incumbent.
        incumbent: f64,
    },
    /// Duplicate rejection is on and this exact genome is already stored (qdpy's rule).
    Duplicate {
        /// Flat cell index the candidate mapped to.
        cell: usize,
    },
}

impl AddOutcome {
    /// True when the archive changed (`New` or `Improved`).
    pub fn is_added(&self) -> bool {
        matches!(self, AddOutcome::New { .. } | AddOutcome::Improved { .. })
    }
    /// The flat cell index the candidate mapped to.
    pub fn cell(&self) -> usize {
        match *self {
            AddOutcome::New { cell }
            | AddOutcome::Improved { cell, .. }
            | AddOutcome::NotAdded { cell, .. }
            | AddOutcome::Duplicate { cell } => cell,
        }
    }
}

/// Summary metrics of an archive (pyribs' `archive.stats`, qdpy's `qd_score`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ArchiveStats {
    /// Number of occupied cells.
    pub elites: usize,
    /// Total number of cells.
    pub cells: usize,
    /// Occupied / total cells.
    pub coverage: f64,
    /// QD-score `Σ (f − offset)` over elites.
    pub qd_score: f64,
    /// The offset used for `qd_score`.
    pub qd_offset: f64,
    /// `qd_score / cells` (pyribs' `norm_qd_score`).
    pub norm_qd_score: f64,
    /// Maximum elite fitness (NaN when empty).
    pub best: f64,
    /// Mean elite fitness (NaN when empty).
    pub mean: f64,
}

/// Errors of the archive. On any error the archive is unchanged.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ArchiveError {
    /// The shape has no axes.
    #[error("grid shape must have at least one axis")]
    EmptyShape,
    /// An axis has zero bins.
    #[error("axis {axis} has zero bins")]
    ZeroBins {
        /// Axis index.
        axis: usize,
    },
    /// Too many cells in total.
    #[error("grid has too many cells (limit {MAX_CELLS})")]
    TooManyCells,
    /// Number of bounds differs from the number of axes.
    #[error("expected {expected} (lo, hi) bounds, got {got}")]
    BoundsLength {
        /// Number of axes.
        expected: usize,
        /// Number of bounds given.
        got: usize,
    },
    /// A bound is not finite or `lo >= hi`.
    #[error("invalid bounds on axis {axis}: lo = {lo}, hi = {hi} (need finite lo < hi)")]
    InvalidBounds {
        /// Axis index.
        axis: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Descriptor of the wrong length.
    #[error("descriptor has length {got}, expected {expected}")]
    DescriptorLength {
        /// Number of axes.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// Genome of a different length than the archive's genomes.
    #[error("genome has length {got}, expected {expected}")]
    GenomeLength {
        /// Length of stored genomes.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// Empty genome.
    #[error("genome is empty")]
    EmptyGenome,
    /// Fitness is NaN or infinite.
    #[error("fitness is not finite: {0}")]
    NonFiniteFitness(f64),
    /// A descriptor component is NaN or infinite.
    #[error("descriptor component {axis} is not finite: {value}")]
    NonFiniteDescriptor {
        /// Axis index.
        axis: usize,
        /// The value.
        value: f64,
    },
    /// A genome component is NaN or infinite.
    #[error("genome component {index} is not finite")]
    NonFiniteGenome {
        /// Gene index.
        index: usize,
    },
    /// JSON could not be parsed or written.
    #[error("JSON error: {0}")]
    Json(String),
    /// JSON written by an unknown format version.
    #[error("unsupported archive format version {found} (this build reads {expected})")]
    FormatVersion {
        /// Version found.
        found: u32,
        /// Version supported.
        expected: u32,
    },
    /// Loaded data is inconsistent (two elites in one cell, wrong cell index, …).
    #[error("inconsistent archive data: {0}")]
    Inconsistent(String),
    /// Writing CSV failed.
    #[error("I/O error: {0}")]
    Io(String),
}

/// Serialised form of a [`GridArchive`] (the JSON format, version [`ARCHIVE_FORMAT_VERSION`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ArchiveFile {
    format_version: u32,
    shape: Vec<usize>,
    bounds: Vec<(f64, f64)>,
    rule: CellRule,
    #[serde(default)]
    reject_duplicates: bool,
    genome_len: Option<usize>,
    elites: Vec<Elite>,
}

/// N-dimensional grid archive (MAP-Elites), O(1) insertion, one elite per cell.
///
/// Metrics follow OPTIM-REFERENCE §4.3: QD-score = Σ (f − offset); coverage = occupied / total
/// cells; best = max f. Serialises to JSON with a format version (see [`GridArchive::to_json`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "ArchiveFile", into = "ArchiveFile")]
pub struct GridArchive {
    shape: Vec<usize>,
    bounds: Vec<(f64, f64)>,
    rule: CellRule,
    reject_duplicates: bool,
    genome_len: Option<usize>,
    /// Dense elites in order of first occupation of their cell.
    elites: Vec<Elite>,
    /// cell → slot + 1 in `elites` (0 = empty).
    slot: Vec<u32>,
    /// Bit patterns of stored genomes (only with duplicate rejection).
    genomes: HashSet<Vec<u64>>,
    cells: usize,
}

impl PartialEq for GridArchive {
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape
            && self.bounds == other.bounds
            && self.rule == other.rule
            && self.reject_duplicates == other.reject_duplicates
            && self.genome_len == other.genome_len
            && self.elites == other.elites
    }
}

fn genome_key(g: &[f64]) -> Vec<u64> {
    // +0.0 and -0.0 compare equal in qdpy (Python float equality): normalise.
    g.iter()
        .map(|&x| if x == 0.0 { 0 } else { x.to_bits() })
        .collect()
}

impl GridArchive {
    /// A new empty archive with `shape[i]` bins over `bounds[i] = (lo, hi)` on axis `i`.
    pub fn new(
        shape: &[usize],
        bounds: &[(f64, f64)],
        rule: CellRule,
    ) -> Result<GridArchive, ArchiveError> {
        if shape.is_empty() {
            return Err(ArchiveError::EmptyShape);
        }
        if bounds.len() != shape.len() {
            return Err(ArchiveError::BoundsLength {
                expected: shape.len(),
                got: bounds.len(),
            });
        }
        let mut cells: usize = 1;
        for (axis, &b) in shape.iter().enumerate() {
            if b == 0 {
                return Err(ArchiveError::ZeroBins { axis });
            }
            cells = cells
                .checked_mul(b)
                .filter(|&c| c <= MAX_CELLS)
                .ok_or(ArchiveError::TooManyCells)?;
        }
        for (axis, &(lo, hi)) in bounds.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ArchiveError::InvalidBounds { axis, lo, hi });
            }
        }
        Ok(GridArchive {
            shape: shape.to_vec(),
            bounds: bounds.to_vec(),
            rule,
            reject_duplicates: false,
            genome_len: None,
            elites: Vec::new(),
            slot: vec![0; cells],
            genomes: HashSet::new(),
            cells,
        })
    }

    /// Switch qdpy's exact-duplicate rule on or off (see the module doc). Rebuilds the set.
    pub fn with_duplicate_rejection(mut self, on: bool) -> Self {
        self.reject_duplicates = on;
        self.genomes = if on {
            self.elites.iter().map(|e| genome_key(&e.genome)).collect()
        } else {
            HashSet::new()
        };
        self
    }

    /// Fix the genome length in advance (otherwise the first insertion fixes it).
    pub fn with_genome_len(mut self, n: usize) -> Result<Self, ArchiveError> {
        if n == 0 {
            return Err(ArchiveError::EmptyGenome);
        }
        if let Some(e) = self.elites.first() {
            if e.genome.len() != n {
                return Err(ArchiveError::GenomeLength {
                    expected: e.genome.len(),
                    got: n,
                });
            }
        }
        self.genome_len = Some(n);
        Ok(self)
    }

    /// Bins per axis.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }
    /// `(lo, hi)` per axis.
    pub fn bounds(&self) -> &[(f64, f64)] {
        &self.bounds
    }
    /// The cell-index rule.
    pub fn rule(&self) -> CellRule {
        self.rule
    }
    /// Number of descriptor axes.
    pub fn descriptor_len(&self) -> usize {
        self.shape.len()
    }
    /// Genome length, once fixed (by [`Self::with_genome_len`] or the first insertion).
    pub fn genome_len(&self) -> Option<usize> {
        self.genome_len
    }
    /// Whether qdpy's duplicate rule is on.
    pub fn rejects_duplicates(&self) -> bool {
        self.reject_duplicates
    }

    /// Flat cell index of a descriptor (row-major, first descriptor is the row), clipped into
    /// the edge cells. Errors on a wrong length or a non-finite component.
    pub fn cell_of(&self, descriptor: &[f64]) -> Result<usize, ArchiveError> {
        if descriptor.len() != self.shape.len() {
            return Err(ArchiveError::DescriptorLength {
                expected: self.shape.len(),
                got: descriptor.len(),
            });
        }
        let mut flat = 0usize;
        for (axis, ((&d, &(lo, hi)), &bins)) in descriptor
            .iter()
            .zip(&self.bounds)
            .zip(&self.shape)
            .enumerate()
        {
            if !d.is_finite() {
                return Err(ArchiveError::NonFiniteDescriptor { axis, value: d });
            }
            flat = flat * bins + self.rule.index(d, lo, hi, bins);
        }
        Ok(flat)
    }

    /// Per-axis indices of a flat cell index.
    pub fn cell_coords(&self, cell: usize) -> Vec<usize> {
        let mut out = vec![0; self.shape.len()];
        let mut c = cell;
        for (i, &b) in self.shape.iter().enumerate().rev() {
            out[i] = c % b;
            c /= b;
        }
        out
    }

    /// The checks of [`GridArchive::add`] without inserting: `Ok(cell)` if `add` would accept
    /// this candidate (the cell it maps to), else the error `add` would return. Lets a caller
    /// validate a whole batch before changing anything.
    pub fn check(
        &self,
        genome: &[f64],
        fitness: f64,
        descriptor: &[f64],
    ) -> Result<usize, ArchiveError> {
        if genome.is_empty() {
            return Err(ArchiveError::EmptyGenome);
        }
        if let Some(n) = self.genome_len {
            if genome.len() != n {
                return Err(ArchiveError::GenomeLength {
                    expected: n,
                    got: genome.len(),
                });
            }
        }
        if !fitness.is_finite() {
            return Err(ArchiveError::NonFiniteFitness(fitness));
        }
        if let Some(index) = genome.iter().position(|x| !x.is_finite()) {
            return Err(ArchiveError::NonFiniteGenome { index });
        }
        self.cell_of(descriptor)
    }

    /// Offer a candidate. It enters an empty cell or replaces an elite of strictly lower
    /// fitness. Errors (archive unchanged) on NaN/infinite fitness, wrong descriptor or genome
    /// length, or non-finite descriptor/genome components ([`GridArchive::check`]).
    pub fn add(
        &mut self,
        genome: &[f64],
        fitness: f64,
        descriptor: &[f64],
        evaluation: u64,
    ) -> Result<AddOutcome, ArchiveError> {
        let cell = self.check(genome, fitness, descriptor)?;
        self.genome_len = Some(genome.len());
        if self.reject_duplicates && self.genomes.contains(&genome_key(genome)) {
            return Ok(AddOutcome::Duplicate { cell });
        }
        let s = self.slot[cell];
        if s == 0 {
            self.elites.push(Elite {
                genome: genome.to_vec(),
                fitness,
                descriptor: descriptor.to_vec(),
                cell,
                evaluation,
            });
            self.slot[cell] = self.elites.len() as u32;
            if self.reject_duplicates {
                self.genomes.insert(genome_key(genome));
            }
            return Ok(AddOutcome::New { cell });
        }
        let e = &mut self.elites[s as usize - 1];
        if fitness > e.fitness {
            let previous = e.fitness;
            if self.reject_duplicates {
                self.genomes.remove(&genome_key(&e.genome));
                self.genomes.insert(genome_key(genome));
            }
            e.genome.clear();
            e.genome.extend_from_slice(genome);
            e.descriptor.clear();
            e.descriptor.extend_from_slice(descriptor);
            e.fitness = fitness;
            e.evaluation = evaluation;
            Ok(AddOutcome::Improved { cell, previous })
        } else {
            Ok(AddOutcome::NotAdded {
                cell,
                incumbent: e.fitness,
            })
        }
    }

    /// The elite of a flat cell, if any.
    pub fn get(&self, cell: usize) -> Option<&Elite> {
        match self.slot.get(cell) {
            Some(&s) if s > 0 => Some(&self.elites[s as usize - 1]),
            _ => None,
        }
    }

    /// The elite of the cell a descriptor maps to, if any.
    pub fn get_by_descriptor(&self, descriptor: &[f64]) -> Result<Option<&Elite>, ArchiveError> {
        Ok(self.get(self.cell_of(descriptor)?))
    }

    /// The `i`-th elite in order of first occupation (`i < len()`); used for uniform sampling.
    pub fn elite_at(&self, i: usize) -> Option<&Elite> {
        self.elites.get(i)
    }

    /// Iterate over the elites (order of first occupation of their cells).
    pub fn elites(&self) -> impl Iterator<Item = &Elite> {
        self.elites.iter()
    }

    /// Number of elites (occupied cells).
    pub fn len(&self) -> usize {
        self.elites.len()
    }
    /// True when no cell is occupied.
    pub fn is_empty(&self) -> bool {
        self.elites.is_empty()
    }
    /// Total number of cells.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Remove every elite (shape, bounds and rule stay).
    pub fn clear(&mut self) {
        self.elites.clear();
        self.slot.iter_mut().for_each(|s| *s = 0);
        self.genomes.clear();
    }

    /// The elite of greatest fitness (first of equals in occupation order).
    pub fn best(&self) -> Option<&Elite> {
        let mut best: Option<&Elite> = None;
        for e in &self.elites {
            if best.is_none_or(|b| e.fitness > b.fitness) {
                best = Some(e);
            }
        }
        best
    }

    /// QD-score `Σ (f − offset)` over elites (pyribs `qd_score_offset`; 0 for ARM and SPHERE).
    /// Summed in cell order so it does not depend on the insertion history.
    pub fn qd_score(&self, offset: f64) -> f64 {
        self.slot
            .iter()
            .filter(|&&s| s > 0)
            .map(|&s| self.elites[s as usize - 1].fitness - offset)
            .sum()
    }

    /// Occupied cells / total cells.
    pub fn coverage(&self) -> f64 {
        self.elites.len() as f64 / self.cells as f64
    }

    /// Mean elite fitness, `None` when empty.
    pub fn mean_fitness(&self) -> Option<f64> {
        if self.elites.is_empty() {
            None
        } else {
            Some(self.elites.iter().map(|e| e.fitness).sum::<f64>() / self.elites.len() as f64)
        }
    }

    /// All metrics at once.
    pub fn stats(&self, offset: f64) -> ArchiveStats {
        let qd = self.qd_score(offset);
        ArchiveStats {
            elites: self.len(),
            cells: self.cells,
            coverage: self.coverage(),
            qd_score: qd,
            qd_offset: offset,
            norm_qd_score: qd / self.cells as f64,
            best: self.best().map_or(f64::NAN, |e| e.fitness),
            mean: self.mean_fitness().unwrap_or(f64::NAN),
        }
    }

    /// JSON with `format_version`, shape, bounds, rule and the elites (round-trips exactly:
    /// serde_json writes the shortest representation that parses back to the same f64).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("archive serialisation cannot fail")
    }

    /// Write the JSON of [`Self::to_json`] to a writer.
    pub fn write_json<W: std::io::Write>(&self, w: W) -> Result<(), ArchiveError> {
        serde_json::to_writer(w, self).map_err(|e| ArchiveError::Json(e.to_string()))
    }

    /// Parse the JSON of [`Self::to_json`], validating version, geometry and every elite.
    pub fn from_json(s: &str) -> Result<GridArchive, ArchiveError> {
        let file: ArchiveFile =
            serde_json::from_str(s).map_err(|e| ArchiveError::Json(e.to_string()))?;
        GridArchive::try_from(file)
    }

    /// Read the JSON of [`Self::to_json`] from a reader.
    pub fn read_json<R: std::io::Read>(r: R) -> Result<GridArchive, ArchiveError> {
        let file: ArchiveFile =
            serde_json::from_reader(r).map_err(|e| ArchiveError::Json(e.to_string()))?;
        GridArchive::try_from(file)
    }

    /// CSV of the elites in cell order: `cell,k_0..,evaluation,fitness,d_0..,g_0..`
    /// (header line first; floats in shortest round-trip form).
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        let n = self.genome_len.unwrap_or(0);
        s.push_str("cell");
        for i in 0..self.shape.len() {
            let _ = write!(s, ",k_{i}");
        }
        s.push_str(",evaluation,fitness");
        for i in 0..self.shape.len() {
            let _ = write!(s, ",d_{i}");
        }
        for i in 0..n {
            let _ = write!(s, ",g_{i}");
        }
        s.push('\n');
        for (cell, &slot) in self.slot.iter().enumerate() {
            if slot == 0 {
                continue;
            }
            let e = &self.elites[slot as usize - 1];
            let _ = write!(s, "{cell}");
            for k in self.cell_coords(cell) {
                let _ = write!(s, ",{k}");
            }
            let _ = write!(s, ",{},{:?}", e.evaluation, e.fitness);
            for d in &e.descriptor {
                let _ = write!(s, ",{d:?}");
            }
            for g in &e.genome {
                let _ = write!(s, ",{g:?}");
            }
            s.push('\n');
        }
        s
    }

    /// Write the CSV of [`Self::to_csv`] to a writer.
    pub fn write_csv<W: std::io::Write>(&self, mut w: W) -> Result<(), ArchiveError> {
        w.write_all(self.to_csv().as_bytes())
            .map_err(|e| ArchiveError::Io(e.to_string()))
    }
}

impl From<GridArchive> for ArchiveFile {
    fn from(a: GridArchive) -> Self {
        ArchiveFile {
            format_version: ARCHIVE_FORMAT_VERSION,
            shape: a.shape,
            bounds: a.bounds,
            rule: a.rule,
            reject_duplicates: a.reject_duplicates,
            genome_len: a.genome_len,
            elites: a.elites,
        }
    }
}

impl TryFrom<ArchiveFile> for GridArchive {
    type Error = ArchiveError;
    fn try_from(f: ArchiveFile) -> Result<Self, ArchiveError> {
        if f.format_version != ARCHIVE_FORMAT_VERSION {
            return Err(ArchiveError::FormatVersion {
                found: f.format_version,
                expected: ARCHIVE_FORMAT_VERSION,
            });
        }
        let mut a = GridArchive::new(&f.shape, &f.bounds, f.rule)?
            .with_duplicate_rejection(f.reject_duplicates);
        if let Some(n) = f.genome_len {
            a = a.with_genome_len(n)?;
        }
        for e in f.elites {
            let cell = a.cell_of(&e.descriptor)?;
            if cell != e.cell {
                return Err(ArchiveError::Inconsistent(format!(
                    "elite stored in cell {} but its descriptor maps to cell {cell}",
                    e.cell
                )));
            }
            if a.slot[cell] != 0 {
                return Err(ArchiveError::Inconsistent(format!(
                    "two elites in cell {cell}"
                )));
            }
            match a.add(&e.genome, e.fitness, &e.descriptor, e.evaluation)? {
                AddOutcome::New { .. } => {}
                _ => {
                    return Err(ArchiveError::Inconsistent(format!(
                        "duplicate genome in cell {cell}"
                    )))
                }
            }
        }
        Ok(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qdpy_rule_quirks() {
        let r = CellRule::Qdpy;
        assert_eq!(r.index(0.3, 0.0, 1.0, 10), 2);
        assert_eq!(r.index(0.6, 0.0, 1.0, 10), 5);
        assert_eq!(r.index(0.7, 0.0, 1.0, 10), 6);
        assert_eq!(r.index(1.0, 0.0, 1.0, 10), 9);
        assert_eq!(r.index(1.5, 0.0, 1.0, 10), 9);
        assert_eq!(r.index(-0.5, 0.0, 1.0, 10), 0);
        let p = CellRule::Pyribs;
        assert_eq!(
            p.index(f64::from_bits(0.5f64.to_bits() - 1), 0.0, 1.0, 10),
            5
        );
        assert_eq!(p.index(0.49999995, 0.0, 1.0, 10), 5);
        assert_eq!(p.index(-3.0, 0.0, 1.0, 10), 0);
        assert_eq!(CellRule::Floor.index(0.3, 0.0, 1.0, 10), 3);
    }

    #[test]
    fn insert_replace_and_errors() {
        let mut a = GridArchive::new(&[10, 10], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap();
        assert_eq!(
            a.add(&[0.1, 0.2], 0.5, &[0.15, 0.95], 1).unwrap(),
            AddOutcome::New { cell: 19 }
        );
        assert!(!a
            .add(&[0.3, 0.2], 0.5, &[0.15, 0.95], 2)
            .unwrap()
            .is_added());
        assert!(a
            .add(&[0.3, 0.2], 0.6, &[0.15, 0.95], 3)
            .unwrap()
            .is_added());
        let before = a.clone();
        assert!(a.add(&[0.3], 0.6, &[0.1, 0.1], 4).is_err());
        assert!(a.add(&[0.3, 0.1], f64::NAN, &[0.1, 0.1], 4).is_err());
        assert!(a.add(&[0.3, 0.1], 1.0, &[0.1], 4).is_err());
        assert!(a.add(&[0.3, 0.1], 1.0, &[0.1, f64::NAN], 4).is_err());
        assert_eq!(a, before);
        assert_eq!(a.get(19).unwrap().evaluation, 3);
        let j = a.to_json();
        assert_eq!(GridArchive::from_json(&j).unwrap(), a);
        assert!(a.to_csv().lines().count() == 2);
    }

    #[test]
    fn bad_geometry() {
        assert!(matches!(
            GridArchive::new(&[10], &[(1.0, 0.0)], CellRule::Qdpy),
            Err(ArchiveError::InvalidBounds { .. })
        ));
        assert!(GridArchive::new(&[], &[], CellRule::Qdpy).is_err());
        assert!(GridArchive::new(&[0], &[(0.0, 1.0)], CellRule::Qdpy).is_err());
        assert!(GridArchive::new(&[2, 2], &[(0.0, 1.0)], CellRule::Qdpy).is_err());
    }

    #[test]
    fn duplicates() {
        let mut a = GridArchive::new(&[4], &[(0.0, 1.0)], CellRule::Qdpy)
            .unwrap()
            .with_duplicate_rejection(true);
        a.add(&[0.5], 0.1, &[0.1], 1).unwrap();
        assert_eq!(
            a.add(&[0.5], 0.9, &[0.1], 2).unwrap(),
            AddOutcome::Duplicate { cell: 0 }
        );
        assert!(a.add(&[0.6], 0.9, &[0.1], 3).unwrap().is_added());
        assert!(a.add(&[0.5], 0.95, &[0.1], 4).unwrap().is_added());
    }
}
