//! Evaluate one genome on one terrain, reporting the deepest corner penetration each second
//! (development check): `cargo run --release -p sim-core --example one -- sparsespike 0.47,0.78,0.97,0.07,0.12`.
use sim_core::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let t = Terrain::parse(&args[1]).expect("terrain");
    let g: Vec<f64> = args[2]
        .split(',')
        .map(|x| x.parse().expect("number"))
        .collect();
    let g = Genome::new(g, &Shape::biped()).expect("genome");
    let mut sim = Simulation::new(&g, &t, &EvalConfig::default()).expect("sim");
    let mut worst: f64 = 0.0;
    let mut sat: f64 = 0.0;
    while sim.time_s() < 25.0 {
        if let Err(e) = sim.step() {
            println!("error {e}");
            break;
        }
        worst = worst.max(sim.max_penetration());
        sat = sat.max(sim.world().last_max_depth);
    }
    println!(
        "deepest corner penetration {worst:.3}, deepest contact (SAT) depth {sat:.3}, x {:.2}",
        sim.centre()[0]
    );
}
