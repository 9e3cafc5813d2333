//! The optimiser node as its own executable (same as `vsr node optimiser`).

fn main() -> std::process::ExitCode {
    match vsr_nodes::node::run_optimiser(std::env::args().skip(1).collect()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("optimiser_node: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
