//! The recorder node `/vsr/recorder` (same as `vsr record`); `recorder bag …` runs `vsr bag …`.
//!

use vsr_nodes::record;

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
