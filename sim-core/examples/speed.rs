//! Quick timing: best-of-N wall time of one 25-s biped evaluation (gait 7) on each paper terrain and
//! on a 10× denser triangle terrain. `cargo run --release -p sim-core --example speed -- 20`.
use sim_core::*;
use std::time::Instant;

fn main() {
    let cfg = EvalConfig::default();
    let g7 = Genome::new(
        vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
        &Shape::biped(),
    )
    .expect("genome");
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let specs = PAPER_TERRAINS
        .iter()
        .map(|s| s.to_string())
        .chain(["triangles:period=0.1,height=0.05".to_string()]);
    for t in specs {
        let terr = Terrain::parse(&t).expect("terrain");
        let mut best = f64::INFINITY;
        let mut total = 0.0;
        for _ in 0..n {
            let st = Instant::now();
            let _ = std::hint::black_box(evaluate(&g7, &terr, &cfg));
            let el = st.elapsed().as_secs_f64();
            best = best.min(el);
            total += el;
        }
        println!(
            "{t:35} best {:6.2} ms  mean {:6.2} ms  ({:.0} evals/s)",
            best * 1e3,
            total / n as f64 * 1e3,
            1.0 / best
        );
    }
}
