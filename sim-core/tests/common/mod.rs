//! Helpers shared by the integration tests: reference data access and rank statistics.
#![allow(dead_code)]

use std::io::Read;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_core::{Genome, Shape};

/// `n` biped genomes with genes uniform in [0, 1), reproducible from `seed` (ChaCha8).
pub fn random_genomes(n: usize, seed: u64) -> Vec<Genome> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            Genome::new(
                (0..5).map(|_| rng.random::<f64>()).collect(),
                &Shape::biped(),
            )
            .expect("5 genes in [0, 1) fit the biped")
        })
        .collect()
}

/// Directory of the 2D-VSR-Sim v1.2.1 reference data: a copy of the team's
/// `shared/reference/2dvsrsim/` kept in the repository, so the tests do not depend on what lies
/// beside the clone (CI checks out the repository alone).
pub const REF_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/2dvsrsim/");

/// Reads a reference file; panics (fails the test) if it is missing.
pub fn read_ref(name: &str) -> String {
    let p = format!("{REF_DIR}{name}");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("reference data {p} missing: {e}"))
}

/// Reads and decompresses a gzipped reference file.
pub fn read_ref_gz(name: &str) -> String {
    let p = format!("{REF_DIR}{name}");
    let f = std::fs::File::open(&p).unwrap_or_else(|e| panic!("reference data {p} missing: {e}"));
    let mut s = String::new();
    flate2::read::GzDecoder::new(f)
        .read_to_string(&mut s)
        .unwrap_or_else(|e| panic!("cannot decompress {p}: {e}"));
    s
}

fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < idx.len() {
        let mut j = i;
        while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0;
        for k in i..=j {
            r[idx[k]] = avg;
        }
        i = j + 1;
    }
    r
}

/// Spearman rank correlation (average ranks for ties).
pub fn spearman(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let (ra, rb) = (ranks(a), ranks(b));
    let n = a.len() as f64;
    let ma = ra.iter().sum::<f64>() / n;
    let mb = rb.iter().sum::<f64>() / n;
    let (mut c, mut va, mut vb) = (0.0, 0.0, 0.0);
    for i in 0..a.len() {
        c += (ra[i] - ma) * (rb[i] - mb);
        va += (ra[i] - ma).powi(2);
        vb += (rb[i] - mb).powi(2);
    }
    c / (va * vb).sqrt()
}

/// Median (mean of the two middle values for even counts).
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}
