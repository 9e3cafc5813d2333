//! CMA-ES against pycma (OPTIM-REFERENCE §2, run_cma.py protocol, seeds 1–10).

use optim::benchmarks::{arm, sphere};
use optim::protocols::cma_protocol;
use optim::stats::median;
use optim::{
    CellRule, CmaEs, CmaEsConfig, Direction, Evaluated, GridArchive, Optimizer, StopReason,
};

fn medians(func: &str, n: usize) -> (usize, f64) {
    let runs: Vec<_> = (1..=10)
        .map(|s| cma_protocol(func, n, Some(20), s).unwrap())
        .collect();
    let ev: Vec<f64> = runs
        .iter()
        .filter(|r| r.success)
        .map(|r| r.evals as f64)
        .collect();
    (ev.len(), median(&ev))
}

#[test]
fn sphere_and_rosenbrock_within_115_percent_of_pycma() {
    for (func, n, pycma) in [
        ("sphere", 5, 1170.0),
        ("sphere", 10, 2270.0),
        ("rosenbrock", 5, 2670.0),
        ("rosenbrock", 10, 6870.0),
    ] {
        let (succ, med) = medians(func, n);
        assert_eq!(succ, 10, "{func}-{n}: all 10 seeds must reach 1e-8");
        assert!(
            med <= 1.15 * pycma,
            "{func}-{n}: median {med} evals > 1.15 x pycma {pycma}"
        );
    }
}

#[test]
fn rastrigin_solved_with_ipop() {
    for n in [5, 10] {
        let runs: Vec<_> = (1..=10)
            .map(|s| cma_protocol("rastrigin", n, Some(20), s).unwrap())
            .collect();
        let succ = runs.iter().filter(|r| r.success).count();
        assert_eq!(succ, 10, "rastrigin-{n}: {succ}/10 solved");
        assert!(
            runs.iter().any(|r| r.restarts > 0),
            "IPOP restarts were used"
        );
    }
}

#[test]
fn maximise_with_bounds_and_archive_paper_baseline() {
    // The paper's CMA-ES baseline on ARM-5: maximise, [0,1]^5, x0 = 0.5, sigma0 = 0.25, 2000 evals.
    let archive = GridArchive::new(&[10, 10], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap();
    let mut es = CmaEs::new(CmaEsConfig::paper(5), 7)
        .unwrap()
        .with_archive(archive)
        .unwrap();
    while !es.is_done() {
        let xs = es.ask().unwrap();
        for x in &xs {
            assert!(
                x.iter().all(|v| (0.0..=1.0).contains(v)),
                "sample outside the box"
            );
        }
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| {
                let (f, d) = arm(x);
                Evaluated::new(f, d.to_vec())
            })
            .collect();
        es.tell(&rs).unwrap();
    }
    assert_eq!(es.evaluations(), 2000);
    let (_, best) = es.best().unwrap();
    assert!(best > 0.9999, "best {best}");
    let a = es.archive().unwrap();
    assert!(a.len() > 30, "archive filled with {} cells", a.len());
    assert_eq!(es.config().direction, Direction::Maximize);
}

#[test]
fn terminates_and_reports_reason_without_restarts() {
    let cfg = CmaEsConfig::new(vec![1.0; 3], 0.5, 1_000_000);
    let mut es = CmaEs::new(cfg, 1).unwrap();
    while !es.is_done() {
        let xs = es.ask().unwrap();
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| Evaluated::new(sphere(x), vec![]))
            .collect();
        es.tell(&rs).unwrap();
    }
    assert!(es.evaluations() < 1_000_000);
    assert!(matches!(
        es.stop_reason(),
        Some(StopReason::TolFun | StopReason::TolX | StopReason::TolFunHist | StopReason::NoEffect)
    ));
    assert!(es.best().unwrap().1 < 1e-10);
    assert!(es.ask().is_err());
}

#[test]
fn parameters_and_runs_are_sane_for_small_and_odd_settings() {
    for n in 1..=12 {
        for lam in [2usize, 3, 4, 5, 7, 10, 33, 64] {
            let p = optim::StrategyParams::default_for(n, lam);
            let pos: f64 = p.weights[..p.mu].iter().sum();
            assert!((pos - 1.0).abs() < 1e-12, "n={n} lam={lam}");
            assert!(p.weights.windows(2).all(|w| w[0] >= w[1]));
            assert!(p.c1 > 0.0 && p.cmu >= 0.0 && p.c1 + p.cmu <= 1.0 + 1e-12);
            assert!(p.cs > 0.0 && p.cs <= 0.5 && p.damps >= 1.0 && p.cc > 0.0 && p.cc <= 1.0);
            assert!(p.weights.iter().all(|w| w.is_finite()));
        }
    }
    for n in 1..=4 {
        for lam in [2usize, 3, 7] {
            let cfg = CmaEsConfig {
                lambda: Some(lam),
                bounds: Some(vec![(-1.0, 2.0); n]),
                ..CmaEsConfig::new(vec![1.5; n], 0.5, 3000)
            };
            let mut es = CmaEs::new(cfg, 3).unwrap();
            while !es.is_done() {
                let xs = es.ask().unwrap();
                assert!(xs.iter().flatten().all(|v| (-1.0..=2.0).contains(v)));
                let rs: Vec<Evaluated> = xs
                    .iter()
                    .map(|x| Evaluated::new(sphere(x), vec![]))
                    .collect();
                es.tell(&rs).unwrap();
            }
            assert!(
                es.best().unwrap().1 < 1e-3,
                "n={n} lam={lam}: {:?} {:?} {} {}",
                es.best(),
                es.stop_reason(),
                es.evaluations(),
                es.sigma()
            );
        }
    }
}
