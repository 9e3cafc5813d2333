//! `vsr terrains`: the built-in and parametric terrains with their parameters.

use std::io::Write;

use sim_core::Terrain;

use super::error::CliResult;

/// Print the terrain catalogue, one entry a line (or one JSON object a line).
pub fn run(json: bool) -> CliResult {
    let mut out = std::io::stdout().lock();
    for info in Terrain::catalogue() {
        if json {
            writeln!(
                out,
                "{}",
                serde_json::to_string(&info).map_err(anyhow::Error::from)?
            )?;
        } else {
            writeln!(
                out,
                "{:<34} {}  [{}]",
                info.name, info.description, info.parameters
            )?;
        }
    }
    Ok(())
}
