//! The repertoire node as its own executable (same as `vsr node repertoire`).

fn main() -> std::process::ExitCode {
    match vsr_nodes::node::run_repertoire(std::env::args().skip(1).collect()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("repertoire_node: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
