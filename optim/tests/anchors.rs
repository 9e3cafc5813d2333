//! RNG-free anchors (OPTIM-REFERENCE §2, §4): strategy parameters, benchmark test vectors,
//! cell-index rules, polynomial mutation and the Weyl-sequence QD-scores of qdpy and pyribs.

use optim::benchmarks::{arm, sphere_proj, sphere_proj_bounds, ARM_BOUNDS};
use optim::map_elites::polynomial_bounded;
use optim::weyl::weyl_points;
use optim::{CellRule, GridArchive, StrategyParams};
use serde_json::Value;

fn anchors() -> Value {
    serde_json::from_str(include_str!("data/anchors.json")).unwrap()
}
fn reference() -> Value {
    serde_json::from_str(include_str!("data/reference.json")).unwrap()
}
fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}
fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tol {tol})");
}

#[test]
fn default_strategy_parameters_equal_pycma_to_1e12() {
    let r = reference();
    for p in r["cma_params"].as_array().unwrap() {
        let n = p["n"].as_u64().unwrap() as usize;
        let lam = p["lam"].as_u64().unwrap() as usize;
        let sp = StrategyParams::default_for(n, lam);
        let tag = format!("n={n} lam={lam}");
        assert_eq!(sp.mu as u64, p["mu"].as_u64().unwrap(), "{tag} mu");
        close(sp.mueff, f(&p["mueff"]), 1e-12, &format!("{tag} mueff"));
        close(sp.cs, f(&p["cs"]), 1e-12, &format!("{tag} cs"));
        close(sp.damps, f(&p["damps"]), 1e-12, &format!("{tag} damps"));
        close(sp.cc, f(&p["cc"]), 1e-12, &format!("{tag} cc"));
        close(sp.c1, f(&p["c1"]), 1e-12, &format!("{tag} c1"));
        close(sp.cmu, f(&p["cmu"]), 1e-12, &format!("{tag} cmu"));
        close(sp.chi_n, f(&p["chiN"]), 1e-12, &format!("{tag} chiN"));
        let wp = p["weights_pos"].as_array().unwrap();
        assert_eq!(wp.len(), sp.mu);
        for (a, b) in sp.weights.iter().zip(wp) {
            close(*a, f(b), 1e-12, &format!("{tag} weight"));
        }
        let neg: f64 = sp.weights[sp.mu..].iter().sum();
        close(
            neg,
            f(&p["weights_neg_sum"]),
            1e-12,
            &format!("{tag} sum w-"),
        );
        assert_eq!(sp.weights.len(), lam);
    }
    assert_eq!(StrategyParams::default_lambda(5), 8);
    assert_eq!(StrategyParams::default_lambda(10), 10);
}

#[test]
fn arm_and_sphere_test_vectors() {
    let a = anchors();
    let g10 = GridArchive::new(&[10, 10], &ARM_BOUNDS, CellRule::Floor).unwrap();
    let g100 = GridArchive::new(&[100, 100], &ARM_BOUNDS, CellRule::Floor).unwrap();
    for v in a["arm_vectors"].as_array().unwrap() {
        let g: Vec<f64> = v["g"].as_array().unwrap().iter().map(f).collect();
        let (fit, d) = arm(&g);
        close(fit, f(&v["f"]), 1e-15, "arm f");
        let dref: Vec<f64> = v["d"].as_array().unwrap().iter().map(f).collect();
        close(d[0], dref[0], 1e-15, "arm d0");
        close(d[1], dref[1], 1e-15, "arm d1");
        assert_eq!(
            g10.cell_of(&dref).unwrap() as u64,
            v["cell10"].as_u64().unwrap()
        );
        assert_eq!(
            g100.cell_of(&dref).unwrap() as u64,
            v["cell100"].as_u64().unwrap()
        );
    }
    for v in a["sphere20_vectors"].as_array().unwrap() {
        let x: Vec<f64> = v["x"].as_array().unwrap().iter().map(f).collect();
        let (fit, d) = sphere_proj(&x);
        close(fit, f(&v["f"]), 1e-12, "sphere f");
        let dref: Vec<f64> = v["d"].as_array().unwrap().iter().map(f).collect();
        close(d[0], dref[0], 1e-12, "sphere d0");
        close(d[1], dref[1], 1e-12, "sphere d1");
    }
}

#[test]
fn cell_rules_match_boundary_vectors() {
    let a = anchors();
    for v in a["boundary"].as_array().unwrap() {
        let bins = v["bins"].as_u64().unwrap() as usize;
        let d = f(&v["d"]);
        for (name, rule) in [
            ("floor", CellRule::Floor),
            ("qdpy", CellRule::Qdpy),
            ("pyribs", CellRule::Pyribs),
        ] {
            assert_eq!(
                rule.index(d, 0.0, 1.0, bins) as u64,
                v[name].as_u64().unwrap(),
                "{name} d={d} bins={bins}"
            );
        }
    }
}

#[test]
fn polynomial_mutation_vectors() {
    let a = anchors();
    for v in a["polymut"].as_array().unwrap() {
        let got = polynomial_bounded(f(&v["x"]), f(&v["u"]), f(&v["eta"]), 0.0, 1.0);
        close(got, f(&v["out"]), 1e-15, &format!("polymut {v}"));
    }
}

#[test]
fn weyl_first_points() {
    let a = anchors();
    let want = a["weyl_first3_dim5"].as_array().unwrap();
    let got = weyl_points(3, 5, 1);
    for (g, w) in got.iter().zip(want) {
        // The stored JSON differs from this machine's numpy in the last ulp of one gene
        // (0.1961524227066316 vs 0.19615242270663158 = 3.0 * 0.7320508075688772 correctly
        // rounded), so compare to 1 ulp-ish.
        let w: Vec<f64> = w.as_array().unwrap().iter().map(f).collect();
        for (a, b) in g.iter().zip(&w) {
            close(*a, *b, 1e-15, "weyl point");
        }
    }
}

/// Insert the Weyl points; returns (coverage, elites, qd_score, best).
fn weyl_run(bench: &str, n_points: usize, bins: usize, rule: CellRule) -> (f64, usize, f64, f64) {
    let (dim, bounds) = if bench == "arm" {
        (5, ARM_BOUNDS)
    } else {
        (20, sphere_proj_bounds(20))
    };
    let mut g = GridArchive::new(&[bins, bins], &bounds, rule).unwrap();
    for (k, w) in weyl_points(n_points, dim, 1).into_iter().enumerate() {
        let (fit, d) = if bench == "arm" {
            arm(&w)
        } else {
            let x: Vec<f64> = w.iter().map(|gi| -5.12 + 10.24 * gi).collect();
            let (fit, d) = sphere_proj(&x);
            g.add(&x, fit, &d, k as u64 + 1).unwrap();
            continue;
        };
        g.add(&w, fit, &d, k as u64 + 1).unwrap();
    }
    let s = g.stats(0.0);
    (s.coverage, s.elites, s.qd_score, s.best)
}

#[test]
fn weyl_insertions_reproduce_qdpy_qd_scores() {
    let a = anchors();
    for w in a["weyl"].as_array().unwrap() {
        let bench = w["bench"].as_str().unwrap();
        let n = w["N"].as_u64().unwrap() as usize;
        let bins = w["bins"].as_u64().unwrap() as usize;
        let (cov, elites, qd, best) = weyl_run(bench, n, bins, CellRule::Qdpy);
        let q = &w["qdpy"];
        let tag = format!("{bench} N={n} bins={bins}");
        assert_eq!(
            elites as u64,
            q["n_elites"].as_u64().unwrap(),
            "{tag} elites"
        );
        close(cov, f(&q["coverage"]), 1e-12, &format!("{tag} coverage"));
        close(qd, f(&q["qd_score"]), 1e-6, &format!("{tag} qd"));
        close(best, f(&q["best"]), 1e-12, &format!("{tag} best"));
        // pyribs with its own rule
        let (_, _, qd_p, _) = weyl_run(bench, n, bins, CellRule::Pyribs);
        close(
            qd_p,
            f(&w["pyribs"]["qd_score"]),
            1e-6,
            &format!("{tag} pyribs qd"),
        );
    }
}

#[test]
fn boundary_sensitive_anchor_reproduces_each_rule() {
    let a = anchors();
    for c in a["clipped"].as_array().unwrap() {
        let n = c["N"].as_u64().unwrap() as usize;
        let bins = c["bins"].as_u64().unwrap() as usize;
        for (key, rule) in [
            ("ref_floor", CellRule::Floor),
            ("qdpy", CellRule::Qdpy),
            ("pyribs", CellRule::Pyribs),
        ] {
            let mut g = GridArchive::new(&[bins, bins], &ARM_BOUNDS, rule).unwrap();
            for (k, w) in weyl_points(n, 5, 1).into_iter().enumerate() {
                let x: Vec<f64> = w.iter().map(|v| (1.4 * v - 0.2).clamp(0.0, 1.0)).collect();
                let (fit, d) = arm(&x);
                g.add(&x, fit, &d, k as u64 + 1).unwrap();
            }
            let want = &c[key];
            assert_eq!(
                g.len() as u64,
                want["n_elites"].as_u64().unwrap(),
                "{key} {n} {bins}"
            );
            close(
                g.qd_score(0.0),
                f(&want["qd_score"]),
                1e-6,
                &format!("{key} N={n} bins={bins}"),
            );
        }
    }
}
