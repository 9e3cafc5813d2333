//! Prints bit-exact fingerprints of a fixed set of evaluations (to check that a refactor leaves
//! every outcome bit-identical): one genome alone (`evaluate`) and in lock-step packs
//! (`evaluate_pack`, a full pack and a partial one) on every paper terrain.
//! `cargo run --release -p sim-core --example fingerprint`.
use sim_core::*;

fn mix(h: &mut u64, e: &Evaluation) {
    for x in [e.fitness, e.delta_x, e.squish, e.wobble] {
        *h = (*h ^ x.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }
}

fn main() {
    let cfg = EvalConfig::default();
    let s = Shape::biped();
    let genome = |k: usize| {
        let g: Vec<f64> = (0..5)
            .map(|i| ((k * 5 + i) as f64 * 0.6180339887).fract())
            .collect();
        Genome::new(g, &s).expect("genome")
    };
    let (mut alone, mut packed) = (0xcbf2_9ce4_8422_2325u64, 0xcbf2_9ce4_8422_2325u64);
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).expect("terrain");
        for k in 0..4 {
            mix(
                &mut alone,
                &evaluate(&genome(k), &terrain, &cfg).expect("stable"),
            );
        }
        for range in [0..LANES, LANES..LANES + 3] {
            let gs: Vec<Genome> = range.map(genome).collect();
            for e in evaluate_pack(&gs, &terrain, &cfg) {
                mix(&mut packed, &e.expect("stable"));
            }
        }
    }
    println!("alone {alone:016x}");
    println!("packs {packed:016x}");
}
