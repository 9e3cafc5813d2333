//! The recorder node `/vsr/recorder` (same as `vsr record`); `recorder bag …` runs `vsr bag …`.
//!
//! Until the lib exports `vsr_nodes::record`, this executable compiles the module itself.

/// The CLI error type the module reports with (the lib's).
mod cli {
    pub use vsr_nodes::cli::CliError;
}
#[allow(dead_code, unused_imports)]
#[path = "../record/mod.rs"]
mod record;

fn main() -> std::process::ExitCode {
    let mut argv: Vec<String> = std::env::args().skip(1).collect();
    if argv.first().map(String::as_str) == Some("bag") {
        argv.remove(0);
        return match record::run_bag(argv) {
            Ok(()) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(1))
            }
        };
    }
    match record::run_record(argv) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("recorder: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
