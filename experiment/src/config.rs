//! The experiment configuration (TOML), validated before any evaluation.
//!
//! Every field has the paper's value as its default (§III-E: six terrains, 30 trials, 2000
//! evaluations of 25 s, batch/population 20, a 10×10 archive), so `experiments/paper.toml` only
//! names them for the reader.

use serde::{Deserialize, Serialize};
use sim_core::{Preset, Terrain, PAPER_TERRAINS};

/// An optimisation algorithm of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// MAP-Elites with qdpy's default variation: the paper's QD algorithm ("QDA").
    MapElites,
    /// CMA-ES, the paper's single-objective baseline.
    CmaEs,
    /// CMA-ME (Fontaine et al. 2020): an extra, the stronger QD of pyribs.
    CmaMe,
}

impl Algorithm {
    /// The name used in files and configs (`map-elites`, `cma-es`, `cma-me`).
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::MapElites => "map-elites",
            Algorithm::CmaEs => "cma-es",
            Algorithm::CmaMe => "cma-me",
        }
    }

    /// The label used in figures.
    pub fn label(self) -> &'static str {
        match self {
            Algorithm::MapElites => "QD (MAP-Elites)",
            Algorithm::CmaEs => "CMA-ES",
            Algorithm::CmaMe => "CMA-ME",
        }
    }

    /// Whether the algorithm keeps an archive (and so transfers its whole archive).
    pub fn is_qd(self) -> bool {
        !matches!(self, Algorithm::CmaEs)
    }
}

/// MAP-Elites variation operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VariationKind {
    /// qdpy's default: 50 % uniform genomes, 50 % polynomial bounded mutation of an elite.
    Polynomial,
    /// Gaussian mutation of a random elite, clipped to the box (pyribs' GaussianEmitter).
    Gaussian,
}

/// Grid archive settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArchiveConfig {
    /// Cells per descriptor axis (squish, wobble).
    pub shape: Vec<usize>,
    /// Bounds per axis, `[[lo, hi], …]` (m², rad²); `None` uses the preset's calibrated bounds.
    pub bounds: Option<Vec<[f64; 2]>>,
    /// Cell-index rule: `qdpy` (default) or `pyribs`.
    pub cell_rule: String,
}

impl Default for ArchiveConfig {
    fn default() -> Self {
        ArchiveConfig {
            shape: vec![10, 10],
            bounds: None,
            cell_rule: "qdpy".into(),
        }
    }
}

/// MAP-Elites settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapElitesSettings {
    /// Variation operator.
    pub variation: VariationKind,
    /// σ of the Gaussian variant, in gene units.
    pub sigma: f64,
}

impl Default for MapElitesSettings {
    fn default() -> Self {
        MapElitesSettings {
            variation: VariationKind::Polynomial,
            sigma: 0.1,
        }
    }
}

/// CMA-ES (and CMA-ME emitter) settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CmaSettings {
    /// Initial mean, the same for every gene (the centre of the gene box).
    pub x0: f64,
    /// Initial step size in gene units.
    pub sigma0: f64,
}

impl Default for CmaSettings {
    fn default() -> Self {
        CmaSettings {
            x0: 0.5,
            sigma0: 0.25,
        }
    }
}

/// The whole experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentConfig {
    /// A name for the results.
    pub name: String,
    /// Seed from which every run's seed is derived.
    pub master_seed: u64,
    /// Trials per training terrain and algorithm.
    pub trials: u32,
    /// Training (and test) terrains: built-in names or parametric specs.
    pub terrains: Vec<String>,
    /// Algorithms to compare.
    pub algorithms: Vec<Algorithm>,
    /// Evaluations per optimisation run (the budget).
    pub evaluations: u64,
    /// Batch size of MAP-Elites and population size λ of CMA-ES.
    pub batch_size: usize,
    /// Simulated seconds per evaluation.
    pub episode_s: f64,
    /// Physics preset name (`vsr2d-v121`).
    pub preset: String,
    /// Archive settings.
    pub archive: ArchiveConfig,
    /// MAP-Elites settings.
    pub map_elites: MapElitesSettings,
    /// CMA-ES settings.
    pub cma_es: CmaSettings,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            name: "paper".into(),
            master_seed: 2024,
            trials: 30,
            terrains: PAPER_TERRAINS.iter().map(|s| s.to_string()).collect(),
            algorithms: vec![Algorithm::MapElites, Algorithm::CmaEs],
            evaluations: 2000,
            batch_size: 20,
            episode_s: 25.0,
            preset: PRESET_V121.into(),
            archive: ArchiveConfig::default(),
            map_elites: MapElitesSettings::default(),
            cma_es: CmaSettings::default(),
        }
    }
}

/// The name of the only physics preset so far (2D-VSR-Sim v1.2.1 constants).
pub const PRESET_V121: &str = "vsr2d-v121";

/// Why a configuration was refused; every message names the key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// The TOML did not parse or a key is unknown or of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// A value is out of range or inconsistent.
    #[error("{key}: {problem}")]
    Invalid {
        /// The offending key, dotted (`archive.bounds`).
        key: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn invalid(key: &str, problem: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.into(),
        problem: problem.into(),
    }
}

/// A validated configuration with its terrains parsed and the archive bounds resolved.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The configuration as given (with defaults filled in).
    pub config: ExperimentConfig,
    /// The parsed terrains, in config order.
    pub terrains: Vec<Terrain>,
    /// Archive bounds per axis.
    pub bounds: Vec<(f64, f64)>,
    /// The physics preset.
    pub preset: Preset,
}

impl ExperimentConfig {
    /// Parse TOML text; unknown keys and wrong types are errors naming the key and line.
    pub fn from_toml(text: &str) -> Result<ExperimentConfig, ConfigError> {
        toml::from_str(text).map_err(|e| ConfigError::Syntax(one_line_toml_error(text, &e)))
    }

    /// Check every value and resolve terrains, bounds and preset; nothing is evaluated.
    pub fn validate(&self) -> Result<Resolved, ConfigError> {
        if self.trials == 0 {
            return Err(invalid("trials", "must be at least 1"));
        }
        if self.terrains.is_empty() {
            return Err(invalid("terrains", "needs at least one terrain"));
        }
        let mut terrains = Vec::new();
        for (i, spec) in self.terrains.iter().enumerate() {
            let t = Terrain::parse(spec)
                .map_err(|e| invalid(&format!("terrains[{i}]"), format!("'{spec}': {e}")))?;
            if self.terrains[..i].contains(spec) {
                return Err(invalid(
                    &format!("terrains[{i}]"),
                    format!("'{spec}' is listed twice"),
                ));
            }
            terrains.push(t);
        }
        if self.algorithms.is_empty() {
            return Err(invalid("algorithms", "needs at least one algorithm"));
        }
        for (i, a) in self.algorithms.iter().enumerate() {
            if self.algorithms[..i].contains(a) {
                return Err(invalid(
                    "algorithms",
                    format!("'{}' is listed twice", a.name()),
                ));
            }
        }
        if self.batch_size < 2 {
            return Err(invalid(
                "batch_size",
                "must be at least 2 (CMA-ES needs λ ≥ 2)",
            ));
        }
        if self.evaluations < self.batch_size as u64 {
            return Err(invalid(
                "evaluations",
                format!(
                    "must be at least batch_size ({}), got {}",
                    self.batch_size, self.evaluations
                ),
            ));
        }
        if self.evaluations > 10_000_000 {
            return Err(invalid(
                "evaluations",
                "more than 10 000 000 per run is not supported",
            ));
        }
        if !(self.episode_s.is_finite() && self.episode_s > 0.0 && self.episode_s <= 3600.0) {
            return Err(invalid(
                "episode_s",
                format!("must be in (0, 3600] s, got {}", self.episode_s),
            ));
        }
        let preset = match self.preset.as_str() {
            PRESET_V121 => Preset::vsr2d_v121(),
            other => {
                return Err(invalid(
                    "preset",
                    format!("unknown preset '{other}' (known: {PRESET_V121})"),
                ))
            }
        };
        let bounds = self.resolve_bounds(&preset)?;
        match self.archive.cell_rule.as_str() {
            "qdpy" | "pyribs" => {}
            other => {
                return Err(invalid(
                    "archive.cell_rule",
                    format!("unknown rule '{other}' (qdpy or pyribs)"),
                ))
            }
        }
        let x0 = self.cma_es.x0;
        if !(x0.is_finite() && (0.0..=1.0).contains(&x0)) {
            return Err(invalid("cma_es.x0", "must be in [0, 1]"));
        }
        let s0 = self.cma_es.sigma0;
        if !(s0.is_finite() && s0 > 0.0 && s0 <= 1.0) {
            return Err(invalid("cma_es.sigma0", "must be in (0, 1]"));
        }
        let sg = self.map_elites.sigma;
        if !(sg.is_finite() && sg > 0.0 && sg <= 1.0) {
            return Err(invalid("map_elites.sigma", "must be in (0, 1]"));
        }
        Ok(Resolved {
            config: self.clone(),
            terrains,
            bounds,
            preset,
        })
    }

    fn resolve_bounds(&self, preset: &Preset) -> Result<Vec<(f64, f64)>, ConfigError> {
        let shape = &self.archive.shape;
        if shape.len() != 2 {
            return Err(invalid(
                "archive.shape",
                format!("needs 2 axes (squish, wobble), got {}", shape.len()),
            ));
        }
        if let Some(i) = shape.iter().position(|&b| b == 0 || b > 1000) {
            return Err(invalid(
                &format!("archive.shape[{i}]"),
                "cells per axis must be in 1..=1000",
            ));
        }
        let bounds: Vec<(f64, f64)> = match &self.archive.bounds {
            None => preset
                .descriptor_bounds
                .iter()
                .map(|b| (b[0], b[1]))
                .collect(),
            Some(b) => b.iter().map(|b| (b[0], b[1])).collect(),
        };
        if bounds.len() != shape.len() {
            return Err(invalid(
                "archive.bounds",
                format!(
                    "has {} axes but archive.shape has {}",
                    bounds.len(),
                    shape.len()
                ),
            ));
        }
        for (i, (lo, hi)) in bounds.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(invalid(
                    &format!("archive.bounds[{i}]"),
                    format!("needs finite lo < hi, got [{lo}, {hi}]"),
                ));
            }
        }
        Ok(bounds)
    }
}

/// toml's multi-line error as one line: "line L (`text`): message".
fn one_line_toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            let src = text.lines().nth(line - 1).unwrap_or("").trim();
            format!("line {line} (`{src}`): {msg}")
        }
        None => msg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(toml: &str) -> String {
        match ExperimentConfig::from_toml(toml).and_then(|c| c.validate().map(|_| ())) {
            Err(e) => {
                let m = e.to_string();
                assert!(!m.contains('\n'), "not one line: {m}");
                m
            }
            Ok(()) => panic!("accepted: {toml}"),
        }
    }

    #[test]
    fn defaults_are_the_paper() {
        let r = ExperimentConfig::from_toml("").unwrap().validate().unwrap();
        assert_eq!(r.config.trials, 30);
        assert_eq!(r.terrains.len(), 6);
        assert_eq!(r.config.evaluations, 2000);
        assert_eq!(r.config.batch_size, 20);
        assert_eq!(r.config.archive.shape, vec![10, 10]);
    }

    #[test]
    fn bad_configs_name_the_key() {
        assert!(err("trails = 3").contains("trails"));
        assert!(err("trials = 0").contains("trials"));
        assert!(err("evaluations = -5").contains("evaluations"));
        assert!(err("terrains = [\"flat\", \"lava\"]").contains("terrains[1]"));
        assert!(err("algorithms = [\"ga\"]").contains("algorithms"));
        assert!(err("[archive]\nshape = [10]").contains("archive.shape"));
        assert!(
            err("[archive]\nshape = [10, 10]\nbounds = [[0.0, 1.0]]").contains("archive.bounds")
        );
        assert!(err("[archive]\nbounds = [[1.0, 0.0], [0.0, 1.0]]").contains("archive.bounds[0]"));
        assert!(err("episode_s = 0.0").contains("episode_s"));
        assert!(err("preset = \"box2d\"").contains("preset"));
        assert!(err("batch_size = 20\nevaluations = 10").contains("evaluations"));
    }
}
