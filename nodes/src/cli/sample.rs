//! Reproducible random genomes for calibration and benchmarks.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_core::{Genome, Shape};

/// `n` genomes drawn uniformly from the gene box [0,1]^len, from `seed` (ChaCha8).
pub fn uniform_genomes(n: usize, shape: &Shape, seed: u64) -> anyhow::Result<Vec<Genome>> {
    let len = 2 + shape.columns();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let genes: Vec<f64> = (0..len).map(|_| rng.random::<f64>()).collect();
            Genome::new(genes, shape).map_err(anyhow::Error::from)
        })
        .collect()
}

/// The `p`-th percentile (0–100) of sorted data by linear interpolation between closest ranks
/// (numpy's default), or NaN for empty data.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let rank = p / 100.0 * (n - 1) as f64;
            let lo = rank.floor() as usize;
            let hi = rank.ceil() as usize;
            let frac = rank - lo as f64;
            sorted[lo] + (sorted[hi] - sorted[lo]) * frac
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_matches_numpy_linear() {
        let d = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&d, 0.0), 1.0);
        assert_eq!(percentile(&d, 100.0), 4.0);
        assert!((percentile(&d, 50.0) - 2.5).abs() < 1e-12);
        assert!((percentile(&d, 90.0) - 3.7).abs() < 1e-12);
    }

    #[test]
    fn genomes_are_reproducible() {
        let s = Shape::biped();
        let a = uniform_genomes(3, &s, 7).unwrap();
        let b = uniform_genomes(3, &s, 7).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, uniform_genomes(3, &s, 8).unwrap());
    }
}
