//! The sinusoidal column controller and its gene mapping.
//!
//! Genome (the paper's, and the Rieffel lab's `phases_robot.py` in mode `by_column`): genes in [0, 1],
//! g0 = amplitude, g1 = frequency, then one phase per column ordered by x. The control of every voxel
//! of column c at time t is u = clip(A · sin(−2π·f·t + φ_c), −1, 1) (2D-VSR-Sim v1.2.1
//! `FineLocomotionStarter`, with u clipped in `ControllableVoxel.applyForce`).

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::robot::Shape;

/// Why a gene vector is not a valid genome for a shape.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GenomeError {
    /// Wrong number of genes (must be 2 + number of columns).
    #[error("expected {expected} genes (amplitude, frequency, one phase per column), got {got}")]
    WrongCount {
        /// 2 + columns.
        expected: usize,
        /// Genes given.
        got: usize,
    },
    /// A gene that is NaN or infinite.
    #[error("gene {index} ({name}) is not a finite number: {value}")]
    NotFinite {
        /// 0-based gene index.
        index: usize,
        /// What the gene encodes.
        name: String,
        /// Its value.
        value: f64,
    },
    /// A gene outside [0, 1].
    #[error("gene {index} ({name}) = {value} is outside [0, 1]")]
    OutOfRange {
        /// 0-based gene index.
        index: usize,
        /// What the gene encodes.
        name: String,
        /// Its value.
        value: f64,
    },
}

fn gene_name(i: usize) -> String {
    match i {
        0 => "amplitude".into(),
        1 => "frequency".into(),
        k => format!("phase of column {}", k - 2),
    }
}

/// A validated gene vector: 2 + columns genes, each finite and in [0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Genome {
    genes: Vec<f64>,
}

impl Genome {
    /// Checks count (2 + `shape.columns()`), finiteness and range; the error names the bad gene.
    pub fn new(genes: Vec<f64>, shape: &Shape) -> Result<Genome, GenomeError> {
        let expected = 2 + shape.columns();
        if genes.len() != expected {
            return Err(GenomeError::WrongCount {
                expected,
                got: genes.len(),
            });
        }
        for (i, &g) in genes.iter().enumerate() {
            if !g.is_finite() {
                return Err(GenomeError::NotFinite {
                    index: i,
                    name: gene_name(i),
                    value: g,
                });
            }
            if !(0.0..=1.0).contains(&g) {
                return Err(GenomeError::OutOfRange {
                    index: i,
                    name: gene_name(i),
                    value: g,
                });
            }
        }
        Ok(Genome { genes })
    }

    /// The genes.
    pub fn genes(&self) -> &[f64] {
        &self.genes
    }

    /// The mirror image for a left–right symmetric shape: column phases in reverse order.
    pub fn mirrored(&self) -> Genome {
        let mut g = self.genes.clone();
        g[2..].reverse();
        Genome { genes: g }
    }
}

/// How genes become gait parameters. A named, swappable part of the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum GeneMapping {
    /// The Rieffel lab's mapping (`phases_robot.py`): A = 10·g0, f = 4·g1 Hz, φ = 2π·g rad.
    /// Amplitudes above 0.1 saturate u into a square-ish wave.
    #[default]
    Lab,
    /// A linear amplitude A = g0 ∈ [0, 1] (no saturation), f = 4·g1 Hz, φ = 2π·g rad.
    LinearAmplitude,
}

/// Gait parameters: u_c(t) = clip(A · sin(−2π·f·t + φ_c), −1, 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gait {
    /// Amplitude A (dimensionless; u is clipped to [−1, 1]).
    pub amplitude: f64,
    /// Frequency f in Hz.
    pub frequency_hz: f64,
    /// Phase φ_c of each column in rad, ordered by column x.
    pub phases_rad: Vec<f64>,
}

impl Gait {
    /// Applies the mapping to a genome.
    pub fn from_genome(genome: &Genome, mapping: GeneMapping) -> Gait {
        let g = genome.genes();
        let amplitude = match mapping {
            GeneMapping::Lab => 10.0 * g[0],
            GeneMapping::LinearAmplitude => g[0],
        };
        Gait {
            amplitude,
            frequency_hz: 4.0 * g[1],
            phases_rad: g[2..].iter().map(|p| TAU * p).collect(),
        }
    }

    /// Control of column `col` at time `t_s`: clip(A·sin(−2π·f·t + φ), −1, 1).
    #[inline]
    pub fn control(&self, col: usize, t_s: f64) -> f64 {
        let u = self.amplitude * (-TAU * self.frequency_hz * t_s + self.phases_rad[col]).sin();
        u.clamp(-1.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn genome_checks() {
        let s = Shape::biped();
        assert!(Genome::new(vec![0.5; 5], &s).is_ok());
        assert!(matches!(
            Genome::new(vec![0.5; 4], &s),
            Err(GenomeError::WrongCount { .. })
        ));
        assert!(matches!(
            Genome::new(vec![0.5, 0.5, 1.5, 0.5, 0.5], &s),
            Err(GenomeError::OutOfRange { index: 2, .. })
        ));
        assert!(matches!(
            Genome::new(vec![f64::NAN, 0.5, 0.5, 0.5, 0.5], &s),
            Err(GenomeError::NotFinite { index: 0, .. })
        ));
    }

    #[test]
    fn lab_mapping() {
        let s = Shape::biped();
        let g = Genome::new(vec![0.05, 0.25, 0.0, 0.25, 0.5], &s).unwrap();
        let gait = Gait::from_genome(&g, GeneMapping::Lab);
        assert!((gait.amplitude - 0.5).abs() < 1e-12);
        assert!((gait.frequency_hz - 1.0).abs() < 1e-12);
        assert!((gait.phases_rad[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((gait.control(1, 0.0) - 0.5).abs() < 1e-12);
        let g2 = Genome::new(vec![1.0, 0.25, 0.0, 0.25, 0.5], &s).unwrap();
        let gait2 = Gait::from_genome(&g2, GeneMapping::Lab);
        assert_eq!(gait2.control(1, 0.0), 1.0);
        assert_eq!(g.mirrored().genes(), &[0.05, 0.25, 0.5, 0.25, 0.0]);
    }
}
