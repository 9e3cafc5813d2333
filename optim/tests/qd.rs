//! MAP-Elites and CMA-ME on ARM-5 against qdpy and pyribs (OPTIM-REFERENCE §3.1, run_qd.py
//! protocol, seeds 1–10). The Rust median over 10 seeds must lie within the reference runs'
//! [min, max] range; the `reference` example also reports the IQR and a Mann–Whitney test.

use optim::protocols::{qd_arm_protocol, QdAlgo};
use optim::stats::median;
use serde_json::Value;

fn reference(name: &str, evals: u64) -> Vec<f64> {
    let v: Value = serde_json::from_str(include_str!("data/reference.json")).unwrap();
    v["qd_runs"][name][evals.to_string()]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["qd_score"].as_f64().unwrap())
        .collect()
}

fn check(algo: QdAlgo, name: &str, bins: usize) -> (f64, f64) {
    let runs: Vec<_> = (1..=10)
        .map(|s| qd_arm_protocol(algo, bins, s, &[2000, 20000]).unwrap())
        .collect();
    let mut out = (0.0, 0.0);
    for (k, evals) in [2000u64, 20000].into_iter().enumerate() {
        let ours: Vec<f64> = runs.iter().map(|r| r[k].qd_score).collect();
        let theirs = reference(name, evals);
        let m = median(&ours);
        let lo = theirs.iter().cloned().fold(f64::MAX, f64::min);
        let hi = theirs.iter().cloned().fold(f64::MIN, f64::max);
        assert!(
            m >= lo && m <= hi,
            "{name} at {evals}: Rust median {m} outside reference range [{lo}, {hi}]"
        );
        if k == 0 {
            out.0 = m;
        } else {
            out.1 = m;
        }
    }
    out
}

#[test]
fn qdpy_variation_matches_qdpy() {
    check(QdAlgo::QdpyMe, "arm_qdpy_me_10", 10);
    check(QdAlgo::QdpyMe, "arm_qdpy_me_100", 100);
}

#[test]
fn gaussian_variation_matches_pyribs() {
    check(QdAlgo::GaussianMe, "arm_ribs_me_10", 10);
    check(QdAlgo::GaussianMe, "arm_ribs_me_100", 100);
}

#[test]
fn cma_me_at_least_as_good_as_pyribs() {
    check(QdAlgo::CmaMe, "arm_ribs_cmame_10", 10);
    let (_, m20k) = check(QdAlgo::CmaMe, "arm_ribs_cmame_100", 100);
    let pyribs = median(&reference("arm_ribs_cmame_100", 20000));
    assert!(m20k >= pyribs, "CMA-ME median {m20k} < pyribs {pyribs}");
}
