//! Quick timing: best-of-N wall time per 25-s biped evaluation on each paper terrain and on a 10×
//! denser triangle terrain, one genome alone (`evaluate`) and a full lock-step pack of
//! [`LANES`] genomes (`evaluate_pack`, time per genome).
//! `cargo run --release -p sim-core --example speed -- 20 [pack [TERRAIN]]` (`pack`: packs
//! only; `TERRAIN`: that terrain only).
use sim_core::*;
use std::time::Instant;

fn best_of(n: usize, mut f: impl FnMut()) -> f64 {
    (0..n)
        .map(|_| {
            let st = Instant::now();
            f();
            st.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let cfg = EvalConfig::default();
    let shape = Shape::biped();
    let g7 = Genome::new(vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145], &shape).expect("genome");
    let pack: Vec<Genome> = (0..LANES)
        .map(|k| {
            let g = (0..5)
                .map(|i| ((k * 5 + i) as f64 * 0.618_033_988_7).fract())
                .collect();
            Genome::new(g, &shape).expect("genome")
        })
        .collect();
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let pack_only = std::env::args().nth(2).as_deref() == Some("pack");
    let only = std::env::args().nth(3);
    let specs = PAPER_TERRAINS
        .iter()
        .map(|s| s.to_string())
        .chain(["triangles:period=0.1,height=0.05".to_string()])
        .filter(|t| only.as_ref().is_none_or(|o| o == t));
    println!(
        "{:35} {:>14} {:>22}",
        "terrain",
        "alone",
        format!("pack of {LANES}, per genome")
    );
    for t in specs {
        let terr = Terrain::parse(&t).expect("terrain");
        let alone = best_of(if pack_only { 0 } else { n }, || {
            std::hint::black_box(evaluate(&g7, &terr, &cfg)).ok();
        });
        let packed = best_of(n.div_ceil(LANES), || {
            std::hint::black_box(evaluate_pack(&pack, &terr, &cfg));
        }) / LANES as f64;
        println!(
            "{t:35} {:8.2} ms     {:8.3} ms ({:.0} evals/s)",
            alone * 1e3,
            packed * 1e3,
            1.0 / packed
        );
    }
}
