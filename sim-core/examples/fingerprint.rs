//! Prints a bit-exact fingerprint of a fixed set of evaluations (to check that a refactor leaves
//! every outcome bit-identical): `cargo run --release -p sim-core --example fingerprint`.
use sim_core::*;
fn main() {
    let cfg = EvalConfig::default();
    let s = Shape::biped();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).expect("terrain");
        for k in 0..4 {
            let g: Vec<f64> = (0..5)
                .map(|i| ((k * 5 + i) as f64 * 0.6180339887).fract())
                .collect();
            let e = evaluate(&Genome::new(g, &s).expect("genome"), &terrain, &cfg).expect("stable");
            for x in [e.fitness, e.delta_x, e.squish, e.wobble] {
                h = (h ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    println!("{h:016x}");
}
