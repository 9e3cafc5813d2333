//! Re-run every comparison of OPTIM-REFERENCE against the stored reference figures and print
//! them side by side.
//!
//! `cargo run --release -p optim --example reference -- --json` prints ONE JSON object
//! (without `--json`, a short human-readable summary). Seeds 1–10 everywhere, as the
//! reference scripts. Runs in well under a minute on one core.

use std::time::Instant;

use optim::benchmarks::{arm, sphere, sphere_proj, sphere_proj_bounds, ARM_BOUNDS};
use optim::map_elites::polynomial_bounded;
use optim::protocols::{cma_arm_protocol, cma_protocol, qd_arm_protocol, QdAlgo};
use optim::stats::{iqr, mann_whitney_u, median};
use optim::weyl::weyl_points;
use optim::{
    CellRule, CmaEs, CmaEsConfig, Evaluated, GridArchive, Optimizer, StrategyParams, Termination,
};
use serde_json::{json, Value};

const ANCHORS: &str = include_str!("../tests/data/anchors.json");
const REFERENCE: &str = include_str!("../tests/data/reference.json");
const CMA_ARM: &str = include_str!("../tests/data/cma_arm.json");

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

fn summary(v: &[f64]) -> Value {
    let (q1, q3) = iqr(v);
    json!({"median": median(v), "iqr": [q1, q3],
           "min": v.iter().cloned().fold(f64::MAX, f64::min),
           "max": v.iter().cloned().fold(f64::MIN, f64::max)})
}

fn strategy_params(r: &Value) -> Value {
    let mut rows = Vec::new();
    let mut max_diff: f64 = 0.0;
    for p in r["cma_params"].as_array().unwrap() {
        let n = p["n"].as_u64().unwrap() as usize;
        let lam = p["lam"].as_u64().unwrap() as usize;
        let sp = StrategyParams::default_for(n, lam);
        let neg: f64 = sp.weights[sp.mu..].iter().sum();
        let mut row = serde_json::Map::new();
        row.insert("n".into(), json!(n));
        row.insert("lambda".into(), json!(lam));
        for (k, ours, key) in [
            ("mueff", sp.mueff, "mueff"),
            ("cs", sp.cs, "cs"),
            ("damps", sp.damps, "damps"),
            ("cc", sp.cc, "cc"),
            ("c1", sp.c1, "c1"),
            ("cmu", sp.cmu, "cmu"),
            ("chi_n", sp.chi_n, "chiN"),
            ("weights_neg_sum", neg, "weights_neg_sum"),
        ] {
            let theirs = f(&p[key]);
            max_diff = max_diff.max((ours - theirs).abs());
            row.insert(k.into(), json!({"measured": ours, "pycma": theirs}));
        }
        for (a, b) in sp.weights.iter().zip(p["weights_pos"].as_array().unwrap()) {
            max_diff = max_diff.max((a - f(b)).abs());
        }
        rows.push(Value::Object(row));
    }
    json!({"rows": rows, "max_abs_diff": max_diff, "tolerance": 1e-12, "pass": max_diff <= 1e-12})
}

fn cmaes_runs(r: &Value) -> Value {
    let mut rows = Vec::new();
    for func in ["sphere", "rosenbrock", "rastrigin"] {
        for n in [5usize, 10] {
            for lam in [Some(20usize), None] {
                let t = Instant::now();
                let runs: Vec<_> = (1..=10)
                    .map(|s| {
                        cma_protocol(func, n, lam, s).expect("the reference settings are valid")
                    })
                    .collect();
                let secs = t.elapsed().as_secs_f64();
                let ev: Vec<f64> = runs
                    .iter()
                    .filter(|x| x.success)
                    .map(|x| x.evals as f64)
                    .collect();
                let rs: Vec<f64> = runs.iter().map(|x| x.restarts as f64).collect();
                let key_lam = lam.map_or("default".to_string(), |l| l.to_string());
                let refs = |lib: &str| -> (Vec<f64>, usize) {
                    let v = r["cma_runs"][format!("{lib}/{func}/{n}/{key_lam}")]
                        .as_array()
                        .unwrap();
                    let e: Vec<f64> = v
                        .iter()
                        .filter(|x| x["success"].as_bool().unwrap())
                        .map(|x| f(&x["evals"]))
                        .collect();
                    let l = e.len();
                    (e, l)
                };
                let (pe, ps) = refs("pycma");
                let (ce, cs) = refs("cmaes");
                let med = median(&ev);
                let (_, p_mw) = mann_whitney_u(&ev, &pe);
                rows.push(json!({
                    "func": func, "n": n,
                    "lambda0": lam.map_or(json!(StrategyParams::default_lambda(n)), |l| json!(l)),
                    "successes": ev.len(), "evals": summary(&ev), "median_restarts": median(&rs),
                    "pycma": {"successes": ps, "evals": summary(&pe)},
                    "cmaes_lib": {"successes": cs, "evals": summary(&ce)},
                    "ratio_to_pycma_median": med / median(&pe),
                    "mann_whitney_p_vs_pycma": p_mw,
                    "criterion": if func == "rastrigin" { "10/10 solved with IPOP" } else { "median <= 1.15 x pycma (lambda0 = 20)" },
                    "pass": if func == "rastrigin" { ev.len() == 10 } else { ev.len() == 10 && (lam.is_none() || med <= 1.15 * median(&pe)) },
                    "wall_s": secs,
                }));
            }
        }
    }
    json!(rows)
}

fn cma_arm() -> Value {
    let refs: Value = serde_json::from_str(CMA_ARM).unwrap();
    let runs: Vec<_> = (1..=10).map(cma_arm_protocol).collect();
    let col = |f: &dyn Fn(&optim::protocols::CmaArmRun) -> f64| -> Vec<f64> {
        runs.iter().map(f).collect()
    };
    let mut out = serde_json::Map::new();
    out.insert("setting".into(), json!("maximise ARM-5 in [0,1]^5, x0 = 0.5, sigma0 = 0.25, lambda = 20, 2000 evals, no restarts, no early stop; all points into floor-rule grids"));
    let hits = col(&|r| r.evals_to_0_9999.map_or(f64::NAN, |v| v as f64));
    let ours = json!({
        "best": summary(&col(&|r| r.best)),
        "evals_to_0_9999": summary(&hits.iter().cloned().filter(|v| v.is_finite()).collect::<Vec<_>>()),
        "coverage_10": summary(&col(&|r| r.grid10.coverage)), "qd_10": summary(&col(&|r| r.grid10.qd_score)),
        "coverage_100": summary(&col(&|r| r.grid100.coverage)), "qd_100": summary(&col(&|r| r.grid100.qd_score)),
    });
    out.insert("optim".into(), ours);
    for lib in ["pycma", "cmaes"] {
        let rs: Vec<&Value> = refs
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["lib"] == lib)
            .collect();
        let c = |k: &str| -> Vec<f64> { rs.iter().filter_map(|r| r[k].as_f64()).collect() };
        out.insert(
            lib.into(),
            json!({
                "best": summary(&c("best")), "evals_to_0_9999": summary(&c("evals_to_0_9999")),
                "coverage_10": summary(&c("coverage_10")), "qd_10": summary(&c("qd_10")),
                "coverage_100": summary(&c("coverage_100")), "qd_100": summary(&c("qd_100")),
            }),
        );
    }
    Value::Object(out)
}

fn weyl_anchor(bench: &str, n_points: usize, bins: usize, rule: CellRule) -> GridArchive {
    let (dim, bounds) = if bench == "arm" {
        (5, ARM_BOUNDS)
    } else {
        (20, sphere_proj_bounds(20))
    };
    let mut g = GridArchive::new(&[bins, bins], &bounds, rule).unwrap();
    for (k, w) in weyl_points(n_points, dim, 1).into_iter().enumerate() {
        if bench == "arm" {
            let (fit, d) = arm(&w);
            g.add(&w, fit, &d, k as u64 + 1).unwrap();
        } else {
            let x: Vec<f64> = w.iter().map(|gi| -5.12 + 10.24 * gi).collect();
            let (fit, d) = sphere_proj(&x);
            g.add(&x, fit, &d, k as u64 + 1).unwrap();
        }
    }
    g
}

fn anchors(a: &Value) -> Value {
    let mut weyl = Vec::new();
    let mut max_diff: f64 = 0.0;
    for w in a["weyl"].as_array().unwrap() {
        let bench = w["bench"].as_str().unwrap();
        let n = w["N"].as_u64().unwrap() as usize;
        let bins = w["bins"].as_u64().unwrap() as usize;
        let q = weyl_anchor(bench, n, bins, CellRule::Qdpy).stats(0.0);
        let p = weyl_anchor(bench, n, bins, CellRule::Pyribs).stats(0.0);
        let dq = (q.qd_score - f(&w["qdpy"]["qd_score"])).abs();
        let dp = (p.qd_score - f(&w["pyribs"]["qd_score"])).abs();
        max_diff = max_diff.max(dq).max(dp);
        weyl.push(json!({"bench": bench, "N": n, "grid": format!("{bins}x{bins}"),
            "qd_score": q.qd_score, "qdpy_qd_score": f(&w["qdpy"]["qd_score"]), "abs_diff": dq,
            "coverage": q.coverage, "qdpy_coverage": f(&w["qdpy"]["coverage"]),
            "best": q.best, "qdpy_best": f(&w["qdpy"]["best"]),
            "pyribs_rule_qd_score": p.qd_score, "pyribs_qd_score": f(&w["pyribs"]["qd_score"]), "pyribs_abs_diff": dp}));
    }
    let mut clipped = Vec::new();
    for c in a["clipped"].as_array().unwrap() {
        let n = c["N"].as_u64().unwrap() as usize;
        let bins = c["bins"].as_u64().unwrap() as usize;
        let mut row = serde_json::Map::new();
        row.insert("N".into(), json!(n));
        row.insert("grid".into(), json!(format!("{bins}x{bins}")));
        for (key, rule, name) in [
            ("ref_floor", CellRule::Floor, "floor"),
            ("qdpy", CellRule::Qdpy, "qdpy"),
            ("pyribs", CellRule::Pyribs, "pyribs"),
        ] {
            let mut g = GridArchive::new(&[bins, bins], &ARM_BOUNDS, rule).unwrap();
            for (k, w) in weyl_points(n, 5, 1).into_iter().enumerate() {
                let x: Vec<f64> = w.iter().map(|v| (1.4 * v - 0.2).clamp(0.0, 1.0)).collect();
                let (fit, d) = arm(&x);
                g.add(&x, fit, &d, k as u64 + 1).unwrap();
            }
            let d = (g.qd_score(0.0) - f(&c[key]["qd_score"])).abs();
            max_diff = max_diff.max(d);
            row.insert(name.into(), json!({"qd_score": g.qd_score(0.0), "reference": f(&c[key]["qd_score"]), "abs_diff": d, "elites": g.len()}));
        }
        clipped.push(Value::Object(row));
    }
    let mut pm: f64 = 0.0;
    for v in a["polymut"].as_array().unwrap() {
        let got = polynomial_bounded(f(&v["x"]), f(&v["u"]), f(&v["eta"]), 0.0, 1.0);
        pm = pm.max((got - f(&v["out"])).abs());
    }
    let mut arm_max: f64 = 0.0;
    for v in a["arm_vectors"].as_array().unwrap() {
        let g: Vec<f64> = v["g"].as_array().unwrap().iter().map(f).collect();
        let (fit, d) = arm(&g);
        arm_max = arm_max
            .max((fit - f(&v["f"])).abs())
            .max((d[0] - f(&v["d"][0])).abs())
            .max((d[1] - f(&v["d"][1])).abs());
    }
    let mut sph_max: f64 = 0.0;
    for v in a["sphere20_vectors"].as_array().unwrap() {
        let x: Vec<f64> = v["x"].as_array().unwrap().iter().map(f).collect();
        let (fit, d) = sphere_proj(&x);
        sph_max = sph_max
            .max((fit - f(&v["f"])).abs())
            .max((d[0] - f(&v["d"][0])).abs())
            .max((d[1] - f(&v["d"][1])).abs());
    }
    let mut boundary_mismatch = 0;
    for v in a["boundary"].as_array().unwrap() {
        let bins = v["bins"].as_u64().unwrap() as usize;
        for (name, rule) in [
            ("floor", CellRule::Floor),
            ("qdpy", CellRule::Qdpy),
            ("pyribs", CellRule::Pyribs),
        ] {
            if rule.index(f(&v["d"]), 0.0, 1.0, bins) as u64 != v[name].as_u64().unwrap() {
                boundary_mismatch += 1;
            }
        }
    }
    json!({"weyl": weyl, "clipped_weyl": clipped, "max_qd_abs_diff": max_diff, "tolerance": 1e-6,
           "pass": max_diff <= 1e-6 && boundary_mismatch == 0 && pm <= 1e-15,
           "polymut_max_abs_diff": pm, "arm_vectors_max_abs_diff": arm_max,
           "sphere20_vectors_max_abs_diff": sph_max, "boundary_rule_mismatches": boundary_mismatch})
}

fn qd(r: &Value) -> Value {
    let mut rows = Vec::new();
    for (algo, name, label) in [
        (
            QdAlgo::QdpyMe,
            "qdpy_me",
            "MAP-Elites, qdpy variation vs qdpy",
        ),
        (
            QdAlgo::GaussianMe,
            "ribs_me",
            "MAP-Elites, Gaussian sigma=0.1 vs pyribs",
        ),
        (QdAlgo::CmaMe, "ribs_cmame", "CMA-ME vs pyribs CMA-ME"),
    ] {
        for bins in [10usize, 100] {
            let t = Instant::now();
            let runs: Vec<_> = (1..=10)
                .map(|s| {
                    qd_arm_protocol(algo, bins, s, &[2000, 20000])
                        .expect("the reference settings are valid")
                })
                .collect();
            let secs = t.elapsed().as_secs_f64();
            for (k, evals) in [2000u64, 20000].into_iter().enumerate() {
                let ours: Vec<f64> = runs.iter().map(|x| x[k].qd_score).collect();
                let cov: Vec<f64> = runs.iter().map(|x| x[k].coverage).collect();
                let refrows = r["qd_runs"][format!("arm_{name}_{bins}")][evals.to_string()]
                    .as_array()
                    .unwrap();
                let theirs: Vec<f64> = refrows.iter().map(|x| f(&x["qd_score"])).collect();
                let theirs_cov: Vec<f64> = refrows.iter().map(|x| f(&x["coverage"])).collect();
                let m = median(&ours);
                let (q1, q3) = iqr(&theirs);
                let (_, p) = mann_whitney_u(&ours, &theirs);
                let mut row = json!({"algo": label, "grid": format!("{bins}x{bins}"), "evals": evals,
                    "qd_score": summary(&ours), "reference_qd_score": summary(&theirs),
                    "median_in_reference_iqr": m >= q1 && m <= q3,
                    "median_in_reference_range": m >= theirs.iter().cloned().fold(f64::MAX, f64::min) && m <= theirs.iter().cloned().fold(f64::MIN, f64::max),
                    "mann_whitney_p": p, "mann_whitney_rejects_at_5pct": p < 0.05,
                    "coverage_median": median(&cov), "reference_coverage_median": median(&theirs_cov),
                    "wall_s_10_seeds_20000_evals": secs});
                if algo == QdAlgo::CmaMe && bins == 100 && evals == 20000 {
                    row["criterion"] = json!("median >= pyribs median");
                    row["pass"] = json!(m >= median(&theirs));
                }
                rows.push(row);
            }
        }
    }
    json!(rows)
}

fn timing(r: &Value) -> Value {
    // CMA-ES ask + tell per generation, lambda = 20, n = 5 (Sphere + 1, 300 generations after 10
    // warm-up generations, as run_cma.py's timing_only).
    let mut per_gen = Vec::new();
    for n in [5usize, 10] {
        let cfg = CmaEsConfig {
            lambda: Some(20),
            termination: Termination::budget_only(),
            ..CmaEsConfig::new(vec![3.0; n], 2.0, u64::MAX)
        };
        let mut es = CmaEs::new(cfg, 1).unwrap();
        let mut rs: Vec<Evaluated> = (0..20).map(|_| Evaluated::new(0.0, vec![])).collect();
        let mut times = Vec::new();
        for g in 0..2010 {
            let t0 = Instant::now();
            let xs = es.ask().unwrap();
            let t1 = t0.elapsed();
            for (r, x) in rs.iter_mut().zip(&xs) {
                r.fitness = sphere(x) + 1.0;
            }
            let t2 = Instant::now();
            es.tell(&rs).unwrap();
            let t3 = t2.elapsed();
            if g >= 10 {
                times.push((t1 + t3).as_secs_f64() * 1e6);
            }
        }
        let pycma = r["cma_timing"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["lib"] == "pycma" && t["n"].as_u64() == Some(n as u64))
            .map(|t| f(&t["median_us"]))
            .unwrap_or(f64::NAN);
        let m = median(&times);
        per_gen.push(json!({"n": n, "lambda": 20, "median_us": m, "pycma_median_us": pycma,
            "speedup_vs_pycma": pycma / m, "goal": ">= 50x less than pycma", "pass": pycma / m >= 50.0}));
    }
    // archive insertion: 20 000 ARM-5 Weyl points into 10x10 and 100x100
    let pts: Vec<(Vec<f64>, f64, [f64; 2])> = weyl_points(20_000, 5, 1)
        .into_iter()
        .map(|g| {
            let (f, d) = arm(&g);
            (g, f, d)
        })
        .collect();
    let mut ins = Vec::new();
    for bins in [10usize, 100] {
        let mut best = f64::MAX;
        for _ in 0..20 {
            let mut a = GridArchive::new(&[bins, bins], &ARM_BOUNDS, CellRule::Qdpy).unwrap();
            let t = Instant::now();
            for (k, (g, fit, d)) in pts.iter().enumerate() {
                std::hint::black_box(a.add(g, *fit, d, k as u64).unwrap());
            }
            best = best.min(t.elapsed().as_secs_f64() * 1e9 / pts.len() as f64);
        }
        ins.push(json!({"grid": format!("{bins}x{bins}"), "ns_per_insertion_min_of_20": best,
            "qdpy_reference": "0.6-0.8 ms CPU per evaluation (ask+tell) at 100x100", "pyribs_reference": "~10 us per evaluation (ask+tell)"}));
    }
    json!({"cmaes_ask_tell_per_generation": per_gen, "archive_insertion": ins,
           "note": "wall-clock on a shared 2-core machine; see `cargo bench -p optim` (criterion) for the careful figures"})
}

fn main() {
    let as_json = std::env::args().any(|a| a == "--json");
    let a: Value = serde_json::from_str(ANCHORS).unwrap();
    let r: Value = serde_json::from_str(REFERENCE).unwrap();
    let t0 = Instant::now();
    let out = json!({
        "what": "optim (Rust) vs pycma / cmaes / pyribs / qdpy reference figures of OPTIM-REFERENCE.md; seeds 1-10",
        "strategy_params": strategy_params(&r),
        "rng_free_anchors": anchors(&a),
        "cmaes": cmaes_runs(&r),
        "cmaes_arm5_paper_baseline": cma_arm(),
        "qd_arm5": qd(&r),
        "timing": timing(&r),
        "total_wall_s": t0.elapsed().as_secs_f64(),
    });
    if as_json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap());
        return;
    }
    println!(
        "strategy params max |diff| = {:e}",
        f(&out["strategy_params"]["max_abs_diff"])
    );
    println!(
        "anchors max |QD diff| = {:e}",
        f(&out["rng_free_anchors"]["max_qd_abs_diff"])
    );
    for row in out["cmaes"].as_array().unwrap() {
        println!(
            "CMA-ES {:<10} n={:<2} lam0={:<3} {}/10 median {:>8} (pycma {:>8}) ratio {:.3}",
            row["func"].as_str().unwrap(),
            row["n"],
            row["lambda0"],
            row["successes"],
            row["evals"]["median"],
            row["pycma"]["evals"]["median"],
            f(&row["ratio_to_pycma_median"])
        );
    }
    for row in out["qd_arm5"].as_array().unwrap() {
        println!(
            "{:<42} {:>7} {:>5}: median {:>9.2} ref {:>9.2} IQR [{:.2}, {:.2}] MW p={:.3}",
            row["algo"].as_str().unwrap(),
            row["grid"].as_str().unwrap(),
            row["evals"],
            f(&row["qd_score"]["median"]),
            f(&row["reference_qd_score"]["median"]),
            f(&row["reference_qd_score"]["iqr"][0]),
            f(&row["reference_qd_score"]["iqr"][1]),
            f(&row["mann_whitney_p"])
        );
    }
    println!(
        "paper CMA-ES baseline on ARM-5: {}",
        out["cmaes_arm5_paper_baseline"]
    );
    println!("timing: {}", out["timing"]);
    println!("total {:.1} s", f(&out["total_wall_s"]));
}
