//! `report.md`: the paper's claims with their statistics and verdicts, and the figures.

use std::fmt::Write as _;

use crate::claims::{ClaimResult, Tables, ALPHA};
use crate::config::Resolved;
use crate::runner::{slug, Executed};

fn verdict(c: &ClaimResult) -> &'static str {
    match c.reproduced {
        Some(true) => "**reproduced**",
        Some(false) => "**not reproduced**",
        None => "not testable",
    }
}

/// The report as Markdown (figures linked relative to the results folder).
pub fn markdown(r: &Resolved, ex: &Executed, claims: &[ClaimResult]) -> String {
    let c = &r.config;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Robustness for Free — reproduction report (`{}`)\n",
        c.name
    );
    let _ = writeln!(
        s,
        "{} training terrains × {} trials × {} algorithms ({}); {} evaluations per run in batches of {}; \
         {} s episodes; {}×{} archive over squish × wobble with bounds {:?}; master seed {}; preset `{}`.\n",
        r.terrains.len(),
        c.trials,
        c.algorithms.len(),
        c.algorithms.iter().map(|a| a.name()).collect::<Vec<_>>().join(", "),
        c.evaluations,
        c.batch_size,
        c.episode_s,
        c.archive.shape.first().copied().unwrap_or(0),
        c.archive.shape.get(1).copied().unwrap_or(0),
        r.bounds,
        c.master_seed,
        c.preset
    );
    let failed: u64 = ex.records.iter().map(|r| r.failed_evaluations).sum();
    let _ = writeln!(
        s,
        "This invocation: {} evaluations in {:.1} s wall ({:.0} evaluations/s){}; unstable evaluations: {failed}.\n",
        ex.evaluations,
        ex.wall_s,
        ex.evaluations as f64 / ex.wall_s.max(1e-9),
        if ex.resumed > 0 {
            format!(", {} runs resumed from checkpoints", ex.resumed)
        } else {
            String::new()
        }
    );

    let _ = writeln!(s, "## Claims\n");
    if c.trials < 10 {
        let _ = writeln!(
            s,
            "> With {} trials per cell these tests have little power (a one-sided Wilcoxon test on \
             5 pairs cannot go below p = 1/32 before correction): read the verdicts of such a small \
             run as a smoke test, not as evidence.\n",
            c.trials
        );
    }
    let _ = writeln!(s, "| # | claim | verdict | evidence |\n|---|---|---|---|");
    for cl in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            cl.number,
            cl.statement,
            verdict(cl),
            cl.summary
        );
    }
    let _ = writeln!(
        s,
        "\nEvery test is at α = {ALPHA} after Holm's correction within its claim. Effect sizes are \
         rank-biserial correlations (positive: the first sample is larger). p-values follow SciPy's \
         conventions, so any row can be checked with `scipy.stats`.\n"
    );
    for cl in claims {
        let _ = writeln!(s, "### Claim {}: {}\n", cl.number, cl.statement);
        let _ = writeln!(
            s,
            "Test: {}\n\nVerdict: {} — {}.\n",
            cl.method,
            verdict(cl),
            cl.summary
        );
        if cl.comparisons.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "| comparison | mean A (m/s) | mean B (m/s) | statistic | p | p (Holm) | effect size | supports |\n|---|---|---|---|---|---|---|---|"
        );
        for cmp in &cl.comparisons {
            let (stat, p, eff) = match cmp.test {
                Some(t) => (
                    format!("{:.1}", t.statistic),
                    format!("{:.3e}", t.p_value),
                    format!("{:+.3}", t.effect_size),
                ),
                None => ("—".into(), "—".into(), "—".into()),
            };
            let _ = writeln!(
                s,
                "| {} | {:.4} | {:.4} | {stat} | {p} | {:.3e} | {eff} | {} |",
                cmp.label,
                cmp.mean_a,
                cmp.mean_b,
                cmp.p_holm,
                if cmp.supports { "yes" } else { "no" }
            );
        }
        let _ = writeln!(s);
    }

    let _ = writeln!(
        s,
        "## Mean fitness (m/s): training terrain (rows) → test terrain (columns)\n"
    );
    let t = Tables::new(&ex.records, &c.terrains);
    for &a in &c.algorithms {
        let _ = writeln!(s, "**{}**\n", a.label());
        let _ = write!(s, "| trained on |");
        for name in &c.terrains {
            let _ = write!(s, " {name} |");
        }
        let _ = writeln!(s, "\n|---|{}", "---|".repeat(c.terrains.len()));
        for (i, train) in c.terrains.iter().enumerate() {
            let _ = write!(s, "| {train} |");
            for j in 0..c.terrains.len() {
                let v = t.test(a, i, j);
                let m = if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                };
                if i == j {
                    let _ = write!(s, " **{m:.3}** |");
                } else {
                    let _ = write!(s, " {m:.3} |");
                }
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }

    let _ = writeln!(s, "## Figures\n");
    let _ = writeln!(
        s,
        "### Max fitness on the training terrain and after transfer (paper Fig. 5)\n"
    );
    for train in &c.terrains {
        let _ = writeln!(
            s,
            "![trained on {train}](figures/transfer_{}.png)\n",
            slug(train)
        );
    }
    let _ = writeln!(s, "### Gain / loss matrices (paper Fig. 6)\n");
    for a in &c.algorithms {
        let _ = writeln!(s, "![{}](figures/gain_{}.png)\n", a.label(), a.name());
    }
    let _ = writeln!(s, "### Archives (squish × wobble, colour = fitness)\n");
    for a in c.algorithms.iter().filter(|a| a.is_qd()) {
        for train in &c.terrains {
            let _ = writeln!(
                s,
                "![{} on {train}](figures/archive_{}_{}.png)",
                a.label(),
                a.name(),
                slug(train)
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "### Convergence\n");
    let _ = writeln!(s, "![best fitness](figures/convergence_fitness.png)\n");
    let _ = writeln!(s, "![QD-score](figures/convergence_qd_score.png)\n");
    let _ = writeln!(
        s,
        "Data: `runs.csv` (one row per algorithm × training terrain × trial × test terrain), \
         `convergence.csv`, `claims.json`, `archives/*.json`, `config.toml`, `version.json`."
    );
    s
}
