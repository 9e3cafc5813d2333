//! The protocol end to end on a tiny configuration: the CSV agrees with the archives, and a
//! resumed experiment equals an uninterrupted one.

use std::fs;
use std::path::Path;

use experiment::{runner, ExperimentConfig, Silent};
use optim::GridArchive;
use sim_core::{evaluate, EvalConfig, Genome, Shape, Terrain};

const TINY: &str = r#"
name = "tiny"
master_seed = 11
trials = 2
terrains = ["flat", "spiky"]
algorithms = ["map-elites", "cma-es"]
evaluations = 60
batch_size = 20
episode_s = 2.0
"#;

fn resolved() -> experiment::Resolved {
    ExperimentConfig::from_toml(TINY)
        .unwrap()
        .validate()
        .unwrap()
}

fn csv_rows(dir: &Path) -> Vec<Vec<String>> {
    fs::read_to_string(dir.join("runs.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn transfer_maximum_is_the_maximum_over_re_evaluated_elites() {
    let r = resolved();
    let dir = tempfile::tempdir().unwrap();
    experiment::run(&r, dir.path(), false, &Silent).unwrap();
    let rows = csv_rows(dir.path());
    // 2 algorithms × 2 terrains × 2 trials × 2 test terrains.
    assert_eq!(rows.len(), 16);
    let cfg = EvalConfig {
        duration_s: 2.0,
        ..EvalConfig::default()
    };
    let mut checked = 0;
    for row in rows
        .iter()
        .filter(|r| r[0] == "map-elites" && r[5] == "true")
    {
        let (train, trial, test) = (&row[1], &row[2], &row[4]);
        let path = dir.path().join("archives").join(format!(
            "map-elites__{train}__{:03}.json",
            trial.parse::<u32>().unwrap()
        ));
        let archive = GridArchive::from_json(&fs::read_to_string(path).unwrap()).unwrap();
        assert!(archive.len() > 1, "a QD archive holds several elites");
        let terrain = Terrain::parse(test).unwrap();
        let best = archive
            .elites()
            .map(|e| {
                let g = Genome::new(e.genome.clone(), &Shape::biped()).unwrap();
                evaluate(&g, &terrain, &cfg).unwrap().fitness
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let csv_fitness: f64 = row[7].parse().unwrap();
        assert_eq!(csv_fitness, best, "{train} → {test} trial {trial}");
        // The training fitness is the archive's best elite.
        let train_fitness: f64 = row[6].parse().unwrap();
        assert_eq!(train_fitness, archive.best().unwrap().fitness);
        assert_eq!(row[10].parse::<usize>().unwrap(), archive.len());
        checked += 1;
    }
    assert_eq!(checked, 4);
    for row in rows.iter().filter(|r| r[0] == "cma-es") {
        let gain: f64 = row[8].parse().unwrap();
        let (tr, te): (f64, f64) = (row[6].parse().unwrap(), row[7].parse().unwrap());
        assert_eq!(gain, te - tr);
    }
    for name in [
        "report.md",
        "convergence.csv",
        "claims.json",
        "config.toml",
        "version.json",
    ] {
        assert!(dir.path().join(name).exists(), "{name}");
    }
    for stem in [
        "transfer_flat",
        "transfer_spiky",
        "gain_cma-es",
        "gain_map-elites",
        "archive_map-elites_flat",
        "convergence_fitness",
    ] {
        for ext in ["png", "svg"] {
            let p = dir.path().join("figures").join(format!("{stem}.{ext}"));
            assert!(
                fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
}

#[test]
fn resumed_experiment_equals_uninterrupted() {
    let r = resolved();
    let whole = tempfile::tempdir().unwrap();
    experiment::run(&r, whole.path(), false, &Silent).unwrap();

    // An interrupted run: some checkpoints exist, nothing else (as after a kill).
    let part = tempfile::tempdir().unwrap();
    experiment::run(&r, part.path(), false, &Silent).unwrap();
    let specs = runner::all_runs(&r);
    for s in specs.iter().skip(3) {
        fs::remove_file(runner::checkpoint_path(part.path(), &r, *s)).unwrap();
    }
    fs::remove_file(part.path().join("runs.csv")).unwrap();
    let ex = experiment::run(&r, part.path(), true, &Silent).unwrap();
    assert_eq!(ex.resumed, 3);
    assert_eq!(
        fs::read(whole.path().join("runs.csv")).unwrap(),
        fs::read(part.path().join("runs.csv")).unwrap()
    );
    assert_eq!(
        fs::read(whole.path().join("convergence.csv")).unwrap(),
        fs::read(part.path().join("convergence.csv")).unwrap()
    );
}

#[test]
fn resume_refuses_a_different_config() {
    let r = resolved();
    let dir = tempfile::tempdir().unwrap();
    experiment::run(&r, dir.path(), false, &Silent).unwrap();
    let other = ExperimentConfig::from_toml(&TINY.replace("master_seed = 11", "master_seed = 12"))
        .unwrap()
        .validate()
        .unwrap();
    assert!(matches!(
        experiment::run(&other, dir.path(), true, &Silent),
        Err(experiment::RunnerError::ConfigMismatch(_))
    ));
}
