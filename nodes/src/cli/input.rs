//! Parsing of untrusted command-line input: terrains, genomes, thread counts.
//!
//! Every function here returns [`CliError::Input`] with a message that names the problem; none
//! panics on any input.

use std::path::Path;

use sim_core::{Genome, Shape, Terrain};

use super::error::{CliError, CliResult};

/// The gait the README's first command evaluates: the reference gait of 2D-VSR-Sim v1.2.1
/// (`sim-core/tests/data/2dvsrsim`, ΔX = 21.42 m on flat ground there).
pub const BUILTIN_GAIT: [f64; 5] = [0.8708, 0.7708, 0.1789, 0.0995, 0.4145];

/// The terrain named by `--terrain SPEC` or read from `--terrain-file FILE` (lines `x,y`).
pub fn terrain(spec: Option<&str>, file: Option<&Path>) -> CliResult<Terrain> {
    match (spec, file) {
        (Some(_), Some(_)) => Err(CliError::input(
            "give either --terrain or --terrain-file, not both",
        )),
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path).map_err(|e| {
                CliError::input(format!("cannot read terrain file {}: {e}", path.display()))
            })?;
            let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("file");
            Terrain::parse_points_csv(name, &text)
                .map_err(|e| CliError::input(format!("bad terrain file {}: {e}", path.display())))
        }
        (spec, None) => {
            let spec = spec.unwrap_or("flat");
            Terrain::parse(spec).map_err(|e| CliError::input(format!("bad terrain '{spec}': {e}")))
        }
    }
}

/// One genome from text: genes separated by commas and/or whitespace.
pub fn genome(text: &str, shape: &Shape) -> CliResult<Genome> {
    let mut genes = Vec::new();
    for (i, field) in text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|f| !f.is_empty())
        .enumerate()
    {
        let g: f64 = field
            .parse()
            .map_err(|_| CliError::input(format!("gene {i} is not a number: '{field}'")))?;
        genes.push(g);
    }
    Genome::new(genes, shape).map_err(|e| CliError::input(format!("bad genome: {e}")))
}

/// Every genome in a file, one a line; blank lines and lines starting with `#` are skipped.
pub fn genomes_file(path: &Path, shape: &Shape) -> CliResult<Vec<Genome>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::input(format!("cannot read genes file {}: {e}", path.display())))?;
    let mut out = Vec::new();
    for (lineno, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let g = genome(line, shape)
            .map_err(|e| CliError::input(format!("{}:{}: {e}", path.display(), lineno + 1)))?;
        out.push(g);
    }
    if out.is_empty() {
        return Err(CliError::input(format!(
            "genes file {} holds no genome",
            path.display()
        )));
    }
    Ok(out)
}

/// A rayon pool of `threads` workers (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> CliResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(CliError::input("--threads must be at least 1"));
    }
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("cannot start worker threads: {e}")))
}

/// An episode length in seconds: finite, positive and at most one hour of simulated time.
pub fn duration(seconds: f64) -> CliResult<f64> {
    if seconds.is_finite() && seconds > 0.0 && seconds <= 3600.0 {
        Ok(seconds)
    } else {
        Err(CliError::input(format!(
            "--duration must be in (0, 3600] seconds, got {seconds}"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn genome_accepts_commas_and_spaces() {
        let s = Shape::biped();
        assert!(genome("0.1,0.2, 0.3 0.4\t0.5", &s).is_ok());
    }

    #[test]
    fn genome_rejects_bad_input_with_a_message() {
        let s = Shape::biped();
        for bad in [
            "0.1,0.2",
            "0.1,0.2,0.3,0.4,x",
            "0.1,0.2,0.3,0.4,1.5",
            "NaN,0,0,0,0",
            "",
        ] {
            match genome(bad, &s) {
                Err(CliError::Input(m)) => assert!(!m.is_empty()),
                other => panic!("{bad:?} gave {other:?}"),
            }
        }
    }

    #[test]
    fn duration_bounds() {
        assert!(duration(25.0).is_ok());
        assert!(duration(0.0).is_err());
        assert!(duration(f64::NAN).is_err());
        assert!(duration(-1.0).is_err());
    }
}
