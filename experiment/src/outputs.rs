//! The results folder: `runs.csv`, `convergence.csv`, `archives/`, `figures/`, `report.md`.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use crate::claims::{evaluate_claims, Tables};
use crate::config::{Algorithm, Resolved};
use crate::figures::{self, ArchiveHeatmap, Convergence, GainMatrix, TransferBoxes};
use crate::protocol::RunRecord;
use crate::report;
use crate::runner::{slug, write_atomic, Executed, RunnerError};

/// `runs.csv`: one row per algorithm × training terrain × trial × test terrain (the training
/// terrain itself included, with gain 0), fitness in m/s.
pub fn runs_csv(r: &Resolved, records: &[RunRecord]) -> String {
    let mut s = String::from(
        "algorithm,train_terrain,trial,seed,test_terrain,is_transfer,train_fitness,test_fitness,gain,relative_gain,candidates\n",
    );
    for rec in records {
        for (j, name) in r.config.terrains.iter().enumerate() {
            let (fit, n) = if j == rec.spec.terrain {
                (rec.train_fitness, 1)
            } else {
                match rec.transfers.iter().find(|t| &t.terrain == name) {
                    Some(t) => (t.fitness, t.evaluated),
                    None => continue,
                }
            };
            let gain = fit - rec.train_fitness;
            let rel = if rec.train_fitness > 0.0 {
                gain / rec.train_fitness
            } else {
                f64::NAN
            };
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{}",
                rec.spec.algorithm.name(),
                csv_field(&rec.train_terrain),
                rec.spec.trial,
                rec.seed,
                csv_field(name),
                j != rec.spec.terrain,
                rec.train_fitness,
                fit,
                gain,
                rel,
                n
            );
        }
    }
    s
}

/// `convergence.csv`: every run's state after every batch.
pub fn convergence_csv(records: &[RunRecord]) -> String {
    let mut s =
        String::from("algorithm,train_terrain,trial,evaluations,best_fitness,qd_score,coverage\n");
    for rec in records {
        for p in &rec.convergence {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                rec.spec.algorithm.name(),
                csv_field(&rec.train_terrain),
                rec.spec.trial,
                p.evaluations,
                p.best_fitness,
                p.qd_score,
                p.coverage
            );
        }
    }
    s
}

/// Quote a field when it holds a comma or quote (RFC 4180).
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The algorithms in figure order: CMA-ES first, then the QD algorithms (the paper's Fig. 5).
fn figure_order(r: &Resolved) -> Vec<Algorithm> {
    let mut a = r.config.algorithms.clone();
    a.sort_by_key(|x| match x {
        Algorithm::CmaEs => 0,
        Algorithm::MapElites => 1,
        Algorithm::CmaMe => 2,
    });
    a
}

/// Every figure; returns the written paths (PNG, SVG).
pub fn figures(
    r: &Resolved,
    records: &[RunRecord],
    dir: &Path,
) -> Result<Vec<PathBuf>, RunnerError> {
    fs::create_dir_all(dir).map_err(|source| RunnerError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let enc = |e: figures::FigureError| RunnerError::Encode(e.to_string());
    let t = Tables::new(records, &r.config.terrains);
    let algs = figure_order(r);
    let names = &r.config.terrains;
    let mut written = Vec::new();

    // Fig. 5: one box plot per training terrain.
    for (i, train) in names.iter().enumerate() {
        let order: Vec<usize> = std::iter::once(i)
            .chain((0..names.len()).filter(|&j| j != i))
            .collect();
        let fig = TransferBoxes {
            title: format!("trained on {train}"),
            categories: order.iter().map(|&j| names[j].clone()).collect(),
            series: algs
                .iter()
                .map(|&a| {
                    (
                        a.label().to_string(),
                        order.iter().map(|&j| t.test(a, i, j)).collect(),
                    )
                })
                .collect(),
        };
        written.extend(
            figures::save(&fig, &dir.join(format!("transfer_{}", slug(train)))).map_err(enc)?,
        );
    }

    // Fig. 6: mean gain/loss matrices on one shared colour scale.
    let matrix = |a: Algorithm| -> Vec<Vec<Option<f64>>> {
        (0..names.len())
            .map(|i| {
                (0..names.len())
                    .map(|j| {
                        let g = t.gain(a, i, j);
                        (i != j && !g.is_empty()).then(|| g.iter().sum::<f64>() / g.len() as f64)
                    })
                    .collect()
            })
            .collect()
    };
    let mats: Vec<(Algorithm, Vec<Vec<Option<f64>>>)> =
        algs.iter().map(|&a| (a, matrix(a))).collect();
    let scale = mats
        .iter()
        .flat_map(|(_, m)| m.iter().flatten().flatten())
        .fold(1e-9f64, |a, b| a.max(b.abs()));
    for (a, values) in mats {
        let fig = GainMatrix {
            title: format!("{}: mean fitness gain (blue) / loss (red), m/s", a.label()),
            terrains: names.clone(),
            values,
            scale,
        };
        written.extend(figures::save(&fig, &dir.join(format!("gain_{}", a.name()))).map_err(enc)?);
    }

    // Archive heat maps: per QD algorithm and training terrain, the archive of the trial whose
    // training fitness is the median (a typical archive, not the luckiest).
    let fmax = records
        .iter()
        .filter(|r| r.spec.algorithm.is_qd())
        .map(|r| r.train_fitness)
        .fold(1e-9f64, f64::max);
    for &a in algs.iter().filter(|a| a.is_qd()) {
        for (i, train) in names.iter().enumerate() {
            let mut runs: Vec<&RunRecord> = records
                .iter()
                .filter(|r| r.spec.algorithm == a && r.spec.terrain == i)
                .collect();
            if runs.is_empty() {
                continue;
            }
            runs.sort_by(|x, y| x.train_fitness.total_cmp(&y.train_fitness));
            let rec = runs[runs.len() / 2];
            let fig = ArchiveHeatmap {
                title: format!(
                    "{} on {train}, trial {} (median)",
                    a.label(),
                    rec.spec.trial
                ),
                archive: rec.archive.clone(),
                fitness_max: fmax,
            };
            written.extend(
                figures::save(
                    &fig,
                    &dir.join(format!("archive_{}_{}", a.name(), slug(train))),
                )
                .map_err(enc)?,
            );
        }
    }

    // Convergence: median over trials of best fitness and of QD-score.
    for (what, stem, pick) in [
        ("best fitness (m/s)", "convergence_fitness", 0usize),
        ("QD-score (Σ fitness, m/s)", "convergence_qd_score", 1),
    ] {
        let panels = names
            .iter()
            .enumerate()
            .map(|(i, train)| {
                let series = algs
                    .iter()
                    .map(|&a| {
                        let runs: Vec<&RunRecord> = records
                            .iter()
                            .filter(|r| r.spec.algorithm == a && r.spec.terrain == i)
                            .collect();
                        let len = runs.iter().map(|r| r.convergence.len()).min().unwrap_or(0);
                        let pts = (0..len)
                            .map(|k| {
                                let x = runs[0].convergence[k].evaluations as f64;
                                let vals = runs
                                    .iter()
                                    .map(|r| {
                                        let p = &r.convergence[k];
                                        if pick == 0 {
                                            p.best_fitness
                                        } else {
                                            p.qd_score
                                        }
                                    })
                                    .collect();
                                (x, median(vals))
                            })
                            .collect();
                        (a.label().to_string(), pts)
                    })
                    .collect();
                (format!("trained on {train}"), series)
            })
            .collect();
        let fig = Convergence {
            title: format!("median {what} over trials"),
            y_desc: what.to_string(),
            panels,
        };
        written.extend(figures::save(&fig, &dir.join(stem)).map_err(enc)?);
    }
    Ok(written)
}

/// Write every output of a finished experiment into `out`.
pub fn write_all(r: &Resolved, ex: &Executed, out: &Path) -> Result<(), RunnerError> {
    let records = &ex.records;
    write_atomic(&out.join("runs.csv"), runs_csv(r, records).as_bytes())?;
    write_atomic(
        &out.join("convergence.csv"),
        convergence_csv(records).as_bytes(),
    )?;
    let adir = out.join("archives");
    fs::create_dir_all(&adir).map_err(|source| RunnerError::Io {
        path: adir.clone(),
        source,
    })?;
    for rec in records {
        let name = format!(
            "{}__{}__{:03}.json",
            rec.spec.algorithm.name(),
            slug(&rec.train_terrain),
            rec.spec.trial
        );
        write_atomic(&adir.join(name), rec.archive.to_json().as_bytes())?;
    }
    let version = serde_json::json!({
        "software": "vsr",
        "version": env!("CARGO_PKG_VERSION"),
        "experiment_crate": env!("CARGO_PKG_NAME"),
    });
    write_atomic(
        &out.join("version.json"),
        format!("{version:#}\n").as_bytes(),
    )?;
    figures(r, records, &out.join("figures"))?;
    let claims = evaluate_claims(&Tables::new(records, &r.config.terrains));
    write_atomic(
        &out.join("claims.json"),
        serde_json::to_string_pretty(&claims)
            .map_err(|e| RunnerError::Encode(e.to_string()))?
            .as_bytes(),
    )?;
    write_atomic(
        &out.join("report.md"),
        report::markdown(r, ex, &claims).as_bytes(),
    )?;
    Ok(())
}
