//! The sim node as its own executable (same as `vsr node sim`).

fn main() -> std::process::ExitCode {
    match vsr_nodes::node::run_sim(std::env::args().skip(1).collect()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sim_node: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
