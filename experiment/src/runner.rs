//! Executing the protocol: every run in parallel (rayon, nested over each run's evaluations),
//! a checkpoint after every finished run, and `--resume` that skips what is already done.
//!
//! A run's result depends only on its seed, so a resumed experiment is identical to an
//! uninterrupted one; checkpoints are written atomically (temp file, fsync, rename) so a kill
//! leaves either a whole checkpoint or none.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use crate::config::Resolved;
use crate::protocol::{self, ProtocolError, RunRecord, RunSpec};

/// Where progress goes (the CLI draws a bar; tests ignore it).
pub trait Progress: Sync {
    /// The total amount of work (evaluations) is now `total`.
    fn set_total(&self, total: u64);
    /// `n` more evaluations are done.
    fn advance(&self, n: u64);
    /// A line of news (a run finished, a run was resumed).
    fn message(&self, msg: &str);
}

/// Progress that goes nowhere.
pub struct Silent;

impl Progress for Silent {
    fn set_total(&self, _: u64) {}
    fn advance(&self, _: u64) {}
    fn message(&self, _: &str) {}
}

/// Why the experiment stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// `--resume` on a folder made with a different configuration.
    #[error("{0}")]
    ConfigMismatch(String),
    /// A run failed.
    #[error(transparent)]
    Protocol(#[from] ProtocolError),
    /// A checkpoint could not be encoded.
    #[error("checkpoint encoding: {0}")]
    Encode(String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunnerError + '_ {
    move |source| RunnerError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `bytes` to `path` atomically: a temp file beside it, fsync, rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunnerError> {
    let tmp = path.with_extension("tmp");
    {
        let mut f = fs::File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(bytes).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io_err(path))
}

/// Every run of the configuration, in a fixed order (terrain, trial, algorithm).
pub fn all_runs(r: &Resolved) -> Vec<RunSpec> {
    let mut v = Vec::new();
    for terrain in 0..r.terrains.len() {
        for trial in 0..r.config.trials {
            for &algorithm in &r.config.algorithms {
                v.push(RunSpec {
                    algorithm,
                    terrain,
                    trial,
                });
            }
        }
    }
    v
}

/// A file-name-safe form of a terrain spec.
pub fn slug(spec: &str) -> String {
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

/// The checkpoint file of a run.
pub fn checkpoint_path(out: &Path, r: &Resolved, s: RunSpec) -> PathBuf {
    out.join("checkpoints").join(format!(
        "{}__{:02}-{}__{:03}.json",
        s.algorithm.name(),
        s.terrain,
        slug(&r.config.terrains[s.terrain]),
        s.trial
    ))
}

/// The outcome of [`execute`].
pub struct Executed {
    /// Every run's record, in [`all_runs`] order.
    pub records: Vec<RunRecord>,
    /// Runs taken from checkpoints instead of being run.
    pub resumed: usize,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Evaluations carried out by this invocation.
    pub evaluations: u64,
}

/// Run (or resume) every run of the experiment into `out`.
pub fn execute(
    r: &Resolved,
    out: &Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<Executed, RunnerError> {
    let start = Instant::now();
    let ckpt_dir = out.join("checkpoints");
    fs::create_dir_all(&ckpt_dir).map_err(io_err(&ckpt_dir))?;
    let config_path = out.join("config.toml");
    let config_text =
        toml::to_string_pretty(&r.config).map_err(|e| RunnerError::Encode(e.to_string()))?;
    if resume && config_path.exists() {
        let old = fs::read_to_string(&config_path).map_err(io_err(&config_path))?;
        if old != config_text {
            return Err(RunnerError::ConfigMismatch(format!(
                "--resume: {} was made with a different configuration; use a new --out folder",
                out.display()
            )));
        }
    }
    write_atomic(&config_path, config_text.as_bytes())?;

    let specs = all_runs(r);
    let mut done: Vec<Option<RunRecord>> = vec![None; specs.len()];
    let mut resumed = 0;
    if resume {
        for (i, s) in specs.iter().enumerate() {
            let p = checkpoint_path(out, r, *s);
            if let Ok(text) = fs::read_to_string(&p) {
                match serde_json::from_str::<RunRecord>(&text) {
                    Ok(rec) if rec.spec == *s => {
                        done[i] = Some(rec);
                        resumed += 1;
                    }
                    _ => {
                        progress.message(&format!("ignoring unreadable checkpoint {}", p.display()))
                    }
                }
            }
        }
        if resumed > 0 {
            progress.message(&format!(
                "resuming: {resumed} of {} runs already done",
                specs.len()
            ));
        }
    }
    let todo: Vec<(usize, RunSpec)> = specs
        .iter()
        .copied()
        .enumerate()
        .filter(|(i, _)| done[*i].is_none())
        .collect();
    // Transfer cost is known only once an archive exists: estimate one full grid per test terrain.
    let cells: u64 = r.config.archive.shape.iter().product::<usize>() as u64;
    let others = r.terrains.len().saturating_sub(1) as u64;
    let per_run = |s: &RunSpec| {
        r.config.evaluations + (if s.algorithm.is_qd() { cells / 2 } else { 1 }) * others
    };
    progress.set_total(todo.iter().map(|(_, s)| per_run(s)).sum());
    let evaluations = AtomicU64::new(0);
    let slots = Mutex::new(done);
    todo.par_iter()
        .try_for_each(|(i, s)| -> Result<(), RunnerError> {
            let rec = protocol::run(r, *s, &|n| {
                evaluations.fetch_add(n, Ordering::Relaxed);
                progress.advance(n);
            })?;
            let json = serde_json::to_vec(&rec).map_err(|e| RunnerError::Encode(e.to_string()))?;
            write_atomic(&checkpoint_path(out, r, *s), &json)?;
            progress.message(&format!(
                "done {} on {} trial {}: train {:.3} m/s",
                s.algorithm.name(),
                rec.train_terrain,
                s.trial,
                rec.train_fitness
            ));
            if let Ok(mut slots) = slots.lock() {
                slots[*i] = Some(rec);
            }
            Ok(())
        })?;
    let records: Vec<RunRecord> = slots
        .into_inner()
        .map_err(|_| RunnerError::Encode("a worker panicked".into()))?
        .into_iter()
        .flatten()
        .collect();
    Ok(Executed {
        records,
        resumed,
        wall_s: start.elapsed().as_secs_f64(),
        evaluations: evaluations.into_inner(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_file_safe() {
        assert_eq!(
            slug("triangles:period=3,height=0.4"),
            "triangles_period_3_height_0_4"
        );
        assert_eq!(slug("flat"), "flat");
    }
}
