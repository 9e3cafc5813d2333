use sim_core::*;
use std::time::Instant;
fn main() {
    let shape = Shape::biped();
    let cfg = EvalConfig::default();
    let g7 = Genome::new(vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145], &shape).unwrap();
    let n: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(20);
    for t in PAPER_TERRAINS.iter().map(|s| s.to_string()).chain(["triangles:period=0.1,height=0.05".to_string()]) {
        let terr = Terrain::parse(&t).unwrap();
        let mut best = f64::INFINITY;
        for _ in 0..n { let st = Instant::now(); let _ = std::hint::black_box(evaluate(&g7, &terr, &cfg)); best = best.min(st.elapsed().as_secs_f64()); }
        println!("{t:35} best {:.2} ms", best * 1e3);
    }
}
