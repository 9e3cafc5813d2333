//! The repertoire store: one JSON file per archive in a directory, written atomically (temp file,
//! fsync, rename, fsync of the directory), reloaded on start; a corrupt file is reported and
//! skipped.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use optim::GridArchive;
use serde::{Deserialize, Serialize};

/// The file format tag.
pub const FORMAT: &str = "vsr-repertoire-archive/1";

/// One stored archive and what it was trained on.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StoredArchive {
    /// Format tag ([`FORMAT`]).
    pub format: String,
    /// Archive id (also the file stem).
    pub id: String,
    /// Canonical name of the training terrain.
    pub terrain: String,
    /// Algorithm.
    pub algorithm: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations spent.
    pub evaluations: u64,
    /// Episode length of the training evaluations, s.
    pub episode_s: f64,
    /// Creation time, ns since the Unix epoch.
    pub created_ns: i64,
    /// The archive.
    pub archive: GridArchive,
}

/// Why an archive is not fit for the store. Everything that reads the store trusts these: a
/// transfer sends every stored genome to the sim nodes, whose `evaluate` refuses the whole batch
/// for one bad genome, so one such archive would break every later transfer.
#[derive(Debug, thiserror::Error)]
pub enum InvalidArchive {
    /// Not the (squish, wobble) descriptor space of the paper.
    #[error("archive has {0} descriptors, expected 2 (squish, wobble)")]
    Descriptors(usize),
    /// No elite: nothing to serve or transfer, and a store holding only such archives would look
    /// non-empty to the bootstrap.
    #[error("archive has no elites: there is no gait in it to serve or transfer")]
    Empty,
    /// A genome the sim nodes would refuse (wrong gene count, a gene outside [0, 1], NaN).
    #[error("elite {elite} (cell {cell}): {source} (the biped's genome)")]
    Genome {
        /// Position of the elite in the archive.
        elite: usize,
        /// Its cell.
        cell: usize,
        /// What is wrong with its genes.
        source: sim_core::GenomeError,
    },
    /// A fitness no evaluation can produce.
    #[error(
        "elite {elite} (cell {cell}): fitness {value} is not a speed |ΔX|/T in [0, {max}] m/s"
    )]
    Fitness {
        /// Position of the elite in the archive.
        elite: usize,
        /// Its cell.
        cell: usize,
        /// The fitness.
        value: f64,
        /// The simulator's body speed limit, m/s.
        max: f64,
    },
    /// A negative descriptor (both are variances).
    #[error("elite {elite} (cell {cell}): {name} = {value} is negative (it is a variance)")]
    Descriptor {
        /// Position of the elite in the archive.
        elite: usize,
        /// Its cell.
        cell: usize,
        /// `squish` or `wobble`.
        name: &'static str,
        /// The value.
        value: f64,
    },
}

/// Checks that `a` can be stored and served: 2 descriptors, at least one elite, and every elite
/// with a genome the evaluation accepts (the biped of [`sim_core::EvalConfig`]'s default shape:
/// 5 genes in [0, 1]), a fitness in [0, the simulator's body speed limit] (no evaluation returns
/// a faster robot: it fails instead) and non-negative descriptors. `GridArchive::from_json`
/// already guarantees finite numbers and consistent cells.
pub fn check_archive(a: &GridArchive) -> Result<(), InvalidArchive> {
    if a.descriptor_len() != 2 {
        return Err(InvalidArchive::Descriptors(a.descriptor_len()));
    }
    if a.is_empty() {
        return Err(InvalidArchive::Empty);
    }
    let cfg = sim_core::EvalConfig::default();
    let max = cfg.preset.max_body_speed_mps;
    for (i, e) in a.elites().enumerate() {
        if let Err(source) = sim_core::Genome::new(e.genome.clone(), &cfg.shape) {
            return Err(InvalidArchive::Genome {
                elite: i,
                cell: e.cell,
                source,
            });
        }
        if !(0.0..=max).contains(&e.fitness) {
            return Err(InvalidArchive::Fitness {
                elite: i,
                cell: e.cell,
                value: e.fitness,
                max,
            });
        }
        for (name, &value) in ["squish", "wobble"].into_iter().zip(&e.descriptor) {
            if value < 0.0 {
                return Err(InvalidArchive::Descriptor {
                    elite: i,
                    cell: e.cell,
                    name,
                    value,
                });
            }
        }
    }
    Ok(())
}

/// Store errors.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// File or directory.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A file that is not a stored archive.
    #[error("{path}: not a stored archive: {reason}")]
    Corrupt {
        /// File.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A well-formed file whose archive cannot be served (skipped on load, so that the rest of
    /// the store keeps working).
    #[error("{path}: unusable archive: {source}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong with it.
        source: InvalidArchive,
    },
    /// An id that cannot be a file name.
    #[error("bad archive id {0:?} (letters, digits, '-', '_', '.' only)")]
    BadId(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// True if `id` is safe as a file stem.
pub fn valid_id(id: &str) -> bool {
    !id.is_empty()
        && id.len() <= 200
        && !id.starts_with('.')
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// A file-name-safe form of a terrain spec.
pub fn slug(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    out.truncate(60);
    out
}

/// Writes `bytes` to `path` atomically: temp file in the same directory, fsync, rename, fsync dir.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    {
        let mut f = fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io(path))?;
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// The archives of a store directory.
pub struct Store {
    dir: PathBuf,
    archives: BTreeMap<String, StoredArchive>,
}

impl Store {
    /// Opens (creating if needed) `dir` and loads every `*.json`; returns the store and the files
    /// that could not be loaded (each with the reason).
    pub fn open(dir: &Path) -> Result<(Store, Vec<StoreError>), StoreError> {
        fs::create_dir_all(dir).map_err(io(dir))?;
        let mut archives = BTreeMap::new();
        let mut bad = Vec::new();
        let mut paths: Vec<PathBuf> = fs::read_dir(dir)
            .map_err(io(dir))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|e| e == "json")
                    && !p
                        .file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with('.'))
            })
            .collect();
        paths.sort();
        for p in paths {
            match Self::load_file(&p) {
                Ok(a) => {
                    archives.insert(a.id.clone(), a);
                }
                Err(e) => bad.push(e),
            }
        }
        Ok((
            Store {
                dir: dir.to_path_buf(),
                archives,
            },
            bad,
        ))
    }

    fn load_file(p: &Path) -> Result<StoredArchive, StoreError> {
        let text = fs::read_to_string(p).map_err(io(p))?;
        let a: StoredArchive = serde_json::from_str(&text).map_err(|e| StoreError::Corrupt {
            path: p.to_path_buf(),
            reason: e.to_string(),
        })?;
        let stem = p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if a.format != FORMAT {
            return Err(StoreError::Corrupt {
                path: p.to_path_buf(),
                reason: format!("format {:?}, expected {FORMAT:?}", a.format),
            });
        }
        if a.id != stem {
            return Err(StoreError::Corrupt {
                path: p.to_path_buf(),
                reason: format!("id {:?} does not match the file name", a.id),
            });
        }
        check_archive(&a.archive).map_err(|source| StoreError::Invalid {
            path: p.to_path_buf(),
            source,
        })?;
        Ok(a)
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Stores (or replaces) an archive: checked ([`check_archive`]), then the file, then memory,
    /// so a refused archive or a failed write changes nothing.
    pub fn put(&mut self, a: StoredArchive) -> Result<(), StoreError> {
        if !valid_id(&a.id) {
            return Err(StoreError::BadId(a.id));
        }
        let path = self.dir.join(format!("{}.json", a.id));
        // The same rule as on load: what is stored must come back, and must be servable.
        check_archive(&a.archive).map_err(|source| StoreError::Invalid {
            path: path.clone(),
            source,
        })?;
        let json = serde_json::to_vec_pretty(&a).map_err(|e| StoreError::Corrupt {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        write_atomic(&path, &json)?;
        self.archives.insert(a.id.clone(), a);
        Ok(())
    }

    /// An archive by id.
    pub fn get(&self, id: &str) -> Option<&StoredArchive> {
        self.archives.get(id)
    }

    /// All archives, by id.
    pub fn all(&self) -> impl Iterator<Item = &StoredArchive> {
        self.archives.values()
    }

    /// Number of archives.
    pub fn len(&self) -> usize {
        self.archives.len()
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.archives.is_empty()
    }

    /// Elites over every archive. What `get_gait` can transfer from and what the bootstrap asks
    /// about: a store of archives without elites has nothing to offer, like an empty one.
    pub fn elite_count(&self) -> usize {
        self.archives.values().map(|a| a.archive.len()).sum()
    }

    /// The best elite over every archive trained on `terrain` (ties: the first archive by id).
    pub fn best_for(&self, terrain: &str) -> Option<(&StoredArchive, &optim::Elite)> {
        let mut best: Option<(&StoredArchive, &optim::Elite)> = None;
        for a in self.archives.values().filter(|a| a.terrain == terrain) {
            if let Some(e) = a.archive.best() {
                if best.is_none_or(|(_, b)| e.fitness > b.fitness) {
                    best = Some((a, e));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn archive(fit: f64) -> GridArchive {
        let mut a = GridArchive::new(&[2, 2], &[(0.0, 1.0), (0.0, 1.0)], optim::CellRule::Qdpy)
            .expect("archive");
        a.add(&[0.1, 0.2, 0.3, 0.4, 0.5], fit, &[0.2, 0.2], 1)
            .expect("add");
        a
    }

    fn stored(id: &str, terrain: &str, fit: f64) -> StoredArchive {
        StoredArchive {
            format: FORMAT.into(),
            id: id.into(),
            terrain: terrain.into(),
            algorithm: "map-elites".into(),
            seed: 1,
            evaluations: 10,
            episode_s: 2.0,
            created_ns: 5,
            archive: archive(fit),
        }
    }

    #[test]
    fn put_reload_corrupt_and_best() {
        let dir = std::env::temp_dir().join(format!("vsr-store-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let (mut s, bad) = Store::open(&dir).expect("open");
        assert!(bad.is_empty() && s.is_empty());
        s.put(stored("a", "flat", 1.0)).expect("put");
        s.put(stored("b", "flat", 2.0)).expect("put");
        s.put(stored("c", "spiky", 3.0)).expect("put");
        assert!(s.put(stored("../x", "flat", 1.0)).is_err());
        fs::write(dir.join("broken.json"), "{ not json").expect("write");
        fs::write(dir.join(".a.json.tmp.1"), "partial").expect("write");
        let (s2, bad) = Store::open(&dir).expect("reopen");
        assert_eq!(s2.len(), 3);
        assert_eq!(bad.len(), 1);
        assert!(bad[0].to_string().contains("broken.json"), "{}", bad[0]);
        let (a, e) = s2.best_for("flat").expect("best");
        assert_eq!((a.id.as_str(), e.fitness), ("b", 2.0));
        assert!(s2.best_for("valley").is_none());
        assert_eq!(s2.get("c"), s.get("c"));
        fs::remove_dir_all(&dir).ok();
    }

    /// An archive file with bad genes, a bad fitness or no elites (written by an older build, or
    /// by hand) is skipped on load with the reason, and the good ones are still served.
    #[test]
    fn unusable_archive_files_are_skipped_on_load() {
        let dir = std::env::temp_dir().join(format!("vsr-store-invalid-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let (mut s, _) = Store::open(&dir).expect("open");
        s.put(stored("good", "flat", 1.0)).expect("put");
        let write = |id: &str, genome: &[f64], fit: f64, empty: bool| {
            let mut g = GridArchive::new(&[2, 2], &[(0.0, 1.0), (0.0, 1.0)], optim::CellRule::Qdpy)
                .expect("archive");
            if !empty {
                g.add(genome, fit, &[0.2, 0.2], 1).expect("add");
            }
            let a = StoredArchive {
                id: id.into(),
                archive: g,
                ..stored(id, "flat", fit)
            };
            // Bypass put (which refuses these) to stand for a file from elsewhere.
            let json = serde_json::to_vec(&a).expect("json");
            fs::write(dir.join(format!("{id}.json")), json).expect("write");
        };
        write("genes7", &[7.0, 0.5, 0.5, 0.5, 0.5], 1.0, false);
        write("short", &[0.5], 1.0, false);
        write("fast", &[0.5; 5], 1e6, false);
        write("negative", &[0.5; 5], -1.0, false);
        write("empty", &[], 0.0, true);
        let (s2, bad) = Store::open(&dir).expect("reopen");
        assert_eq!(
            s2.all().map(|a| a.id.as_str()).collect::<Vec<_>>(),
            ["good"]
        );
        assert_eq!(s2.elite_count(), 1);
        let reasons: Vec<String> = bad.iter().map(|e| e.to_string()).collect();
        assert_eq!(reasons.len(), 5, "{reasons:?}");
        for (file, needle) in [
            ("genes7.json", "gene 0"),
            ("short.json", "expected 5 genes"),
            ("fast.json", "fitness 1000000"),
            ("negative.json", "fitness -1"),
            ("empty.json", "no elites"),
        ] {
            assert!(
                reasons
                    .iter()
                    .any(|r| r.contains(file) && r.contains(needle)),
                "{file}: {needle:?} not in {reasons:?}"
            );
        }
        // put refuses the same archives and leaves the store as it was.
        let mut s3 = s2;
        let mut bad_genes = stored("x", "flat", 1.0);
        bad_genes.archive =
            GridArchive::new(&[2, 2], &[(0.0, 1.0), (0.0, 1.0)], optim::CellRule::Qdpy)
                .expect("archive");
        assert!(matches!(
            s3.put(bad_genes),
            Err(StoreError::Invalid {
                source: InvalidArchive::Empty,
                ..
            })
        ));
        assert!(!dir.join("x.json").exists() && s3.get("x").is_none());
        fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn ids_and_slugs() {
        assert!(valid_id("flat-map-elites-s1-123"));
        assert!(!valid_id("a/b") && !valid_id("") && !valid_id(".hidden"));
        assert_eq!(
            slug("triangles:period=1,height=0.1"),
            "triangles_period_1_height_0_1"
        );
    }
}
