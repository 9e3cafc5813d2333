//! The report's gait GIFs: for each algorithm and training terrain of an experiment's results
//! folder, the GIF of the best gait (over trials) on its training terrain.

use std::collections::BTreeMap;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use optim::GridArchive;
use serde::Deserialize;
use sim_core::{EvalConfig, Genome, Terrain};

use crate::{gif, simulate, RenderError, RenderOptions};

/// One GIF written by [`render_report_gifs`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReportGif {
    /// Algorithm name as in the results (`map-elites`, `cma-es`, `cma-me`).
    pub algorithm: String,
    /// Training terrain spec.
    pub terrain: String,
    /// The trial whose gait it shows.
    pub trial: u32,
    /// Its training fitness, m/s.
    pub fitness: f64,
    /// The genome.
    pub genome: Vec<f64>,
    /// The GIF: `figures/gait_<algorithm>_<terrain slug>.gif`.
    pub path: PathBuf,
}

/// The fields of a checkpoint (`experiment::protocol::RunRecord`) that are needed here.
#[derive(Deserialize)]
struct Checkpoint {
    spec: Spec,
    train_terrain: String,
    train_fitness: f64,
    best_genome: Vec<f64>,
}

#[derive(Deserialize)]
struct Spec {
    algorithm: String,
    trial: u32,
}

/// The fields of `config.toml` that are needed here.
#[derive(Deserialize, Default)]
struct Config {
    episode_s: Option<f64>,
    terrains: Option<Vec<String>>,
}

/// The file-name-safe form of a terrain spec (as the experiment's `slug`).
pub(crate) fn slug(spec: &str) -> String {
    spec.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RenderError + '_ {
    move |source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn bad(path: &Path, reason: impl Into<String>) -> RenderError {
    RenderError::Results {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// `*.json` files of a folder, sorted (none when the folder is missing).
fn json_files(dir: &Path) -> Result<Vec<PathBuf>, RenderError> {
    if !dir.is_dir() {
        return Ok(Vec::new());
    }
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    Ok(v)
}

/// (algorithm, terrain spec, trial, fitness, genome) of every run.
type Run = (String, String, u32, f64, Vec<f64>);

fn runs_from_checkpoints(dir: &Path) -> Result<Vec<Run>, RenderError> {
    let mut out = Vec::new();
    for p in json_files(dir)? {
        let text = fs::read_to_string(&p).map_err(io(&p))?;
        let c: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| bad(&p, format!("not a run checkpoint: {e}")))?;
        out.push((
            c.spec.algorithm,
            c.train_terrain,
            c.spec.trial,
            c.train_fitness,
            c.best_genome,
        ));
    }
    Ok(out)
}

/// Runs from `archives/<algorithm>__<slug>__<trial>.json` (the best elite of each), terrain specs
/// recovered from the configuration's terrain list.
fn runs_from_archives(dir: &Path, terrains: &[String]) -> Result<Vec<Run>, RenderError> {
    let mut out = Vec::new();
    for p in json_files(dir)? {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        let parts: Vec<&str> = stem.split("__").collect();
        let [alg, tslug, trial] = parts[..] else {
            return Err(bad(&p, "expected <algorithm>__<terrain>__<trial>.json"));
        };
        let trial: u32 = trial
            .parse()
            .map_err(|_| bad(&p, format!("trial '{trial}' is not a number")))?;
        let terrain = terrains
            .iter()
            .find(|t| slug(t) == tslug)
            .cloned()
            .unwrap_or_else(|| tslug.to_string());
        let text = fs::read_to_string(&p).map_err(io(&p))?;
        let a = GridArchive::from_json(&text).map_err(|e| bad(&p, e.to_string()))?;
        if let Some(e) = a.best() {
            out.push((alg.to_string(), terrain, trial, e.fitness, e.genome.clone()));
        }
    }
    Ok(out)
}

/// Renders, for every algorithm × training terrain of the experiment results in `results_dir`,
/// the best gait over trials (highest training fitness; ties: the lowest trial) on its training
/// terrain as `figures/gait_<algorithm>_<terrain slug>.gif`, and returns what it wrote.
///
/// Reads `checkpoints/*.json` (each run's best genome), or, without checkpoints,
/// `archives/*.json` (each archive's best elite); `config.toml` for the episode length (default
/// 25 s) and the terrain specs.
pub fn render_report_gifs(
    results_dir: &Path,
    opts: &RenderOptions,
) -> Result<Vec<ReportGif>, RenderError> {
    opts.validate()?;
    let cfg_path = results_dir.join("config.toml");
    let config: Config = if cfg_path.exists() {
        let text = fs::read_to_string(&cfg_path).map_err(io(&cfg_path))?;
        toml::from_str(&text).map_err(|e| bad(&cfg_path, e.to_string()))?
    } else {
        Config::default()
    };
    let episode = config.episode_s.unwrap_or(25.0);
    let mut runs = runs_from_checkpoints(&results_dir.join("checkpoints"))?;
    if runs.is_empty() {
        runs = runs_from_archives(
            &results_dir.join("archives"),
            config.terrains.as_deref().unwrap_or(&[]),
        )?;
    }
    if runs.is_empty() {
        return Err(bad(
            results_dir,
            "no run found (neither checkpoints/*.json nor archives/*.json)",
        ));
    }
    let mut best: BTreeMap<(String, String), Run> = BTreeMap::new();
    for r in runs {
        let key = (r.0.clone(), r.1.clone());
        match best.get(&key) {
            Some(b) if b.3 > r.3 || (b.3 == r.3 && b.2 <= r.2) => {}
            _ => {
                best.insert(key, r);
            }
        }
    }
    let figures = results_dir.join("figures");
    fs::create_dir_all(&figures).map_err(io(&figures))?;
    let eval = EvalConfig {
        duration_s: episode,
        ..EvalConfig::default()
    };
    let mut written = Vec::new();
    for ((alg, terrain_spec), (_, _, trial, fitness, genes)) in best {
        let terrain = Terrain::parse(&terrain_spec)
            .map_err(|e| bad(results_dir, format!("terrain '{terrain_spec}': {e}")))?;
        let genome = Genome::new(genes.clone(), &eval.shape)
            .map_err(|e| RenderError::Genome(format!("{alg} on {terrain_spec}: {e}")))?;
        let trace = simulate(&genome, &terrain, &eval)?;
        let path = figures.join(format!("gait_{}_{}.gif", slug(&alg), slug(&terrain_spec)));
        let tmp = path.with_extension("gif.tmp");
        {
            let f = fs::File::create(&tmp).map_err(io(&tmp))?;
            gif(&trace, &terrain, opts, BufWriter::new(f))?;
        }
        fs::rename(&tmp, &path).map_err(io(&path))?;
        written.push(ReportGif {
            algorithm: alg,
            terrain: terrain_spec,
            trial,
            fitness,
            genome: genes,
            path,
        });
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_match_the_experiment() {
        assert_eq!(
            slug("triangles:period=3,height=0.4"),
            "triangles_period_3_height_0_4"
        );
        assert_eq!(slug("flat"), "flat");
    }
}
