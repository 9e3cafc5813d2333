//! The RNG-free Weyl genome sequence of OPTIM-REFERENCE §4.4 (anchors.py `weyl_points`).
//!
//! `g[k][i] = fmod(k·αᵢ, 1)` with `αᵢ = fmod(√pᵢ, 1)`, `pᵢ` the i-th prime (2, 3, 5, …),
//! `k = start, start+1, …` (f64 multiply then fmod, exactly as numpy does it). Inserting these
//! genomes into a grid archive reproduces qdpy's and pyribs' QD-scores to the last digits.

/// The first 20 primes (the sequence supports genomes of up to 20 genes).
pub const PRIMES: [u32; 20] = [
    2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71,
];

/// `αᵢ = fmod(√pᵢ, 1)` for the first `n ≤ 20` primes.
pub fn alphas(n: usize) -> Vec<f64> {
    assert!(n <= PRIMES.len(), "Weyl sequence supports at most 20 genes");
    PRIMES[..n]
        .iter()
        .map(|&p| (p as f64).sqrt() % 1.0)
        .collect()
}

/// Genome number `k` (1-based as in anchors.py) of dimension `n ≤ 20`.
pub fn weyl_point(k: u64, n: usize) -> Vec<f64> {
    let kf = k as f64;
    alphas(n).into_iter().map(|a| (kf * a) % 1.0).collect()
}

/// `count` genomes of dimension `n ≤ 20`, for k = `start` … `start + count − 1`.
pub fn weyl_points(count: usize, n: usize, start: u64) -> Vec<Vec<f64>> {
    let a = alphas(n);
    (0..count as u64)
        .map(|j| {
            let kf = (start + j) as f64;
            a.iter().map(|&ai| (kf * ai) % 1.0).collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn first_point() {
        let g = super::weyl_point(1, 5);
        let want = [
            0.41421356237309515,
            0.7320508075688772,
            0.2360679774997898,
            0.6457513110645907,
            0.3166247903553998,
        ];
        assert_eq!(g, want);
    }
}
