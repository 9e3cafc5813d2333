//! Criterion benchmark: one 25-s biped evaluation (1501 steps, gait 7) on each paper terrain, plus a
//! 10× denser triangle terrain to show that terrain cost does not grow with the segment count.
//!
//! * `eval_biped_25s/<terrain>`: the time per evaluation when a full lock-step pack of
//!   [`LANES`] evaluates (every lane the same genome, so the work per lane is exactly that of one
//!   evaluation alone). The id is the one the scalar engine's benchmark used, so
//!   `cargo bench --save-baseline scalar` on commit 2f2d32f and `cargo bench --baseline scalar`
//!   here print the speed-up as criterion's change ratio.
//! * `eval_biped_25s_alone/<terrain>`: one genome alone (a pack of one).

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use sim_core::{
    evaluate, evaluate_pack, EvalConfig, Genome, Shape, Terrain, LANES, PAPER_TERRAINS,
};

fn specs() -> Vec<String> {
    let mut specs: Vec<String> = PAPER_TERRAINS.iter().map(|s| s.to_string()).collect();
    specs.push("triangles:period=0.1,height=0.05".to_string());
    specs
}

fn bench(c: &mut Criterion) {
    let cfg = EvalConfig::default();
    let g = Genome::new(
        vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
        &Shape::biped(),
    )
    .expect("valid genome");
    let pack = vec![g.clone(); LANES];
    let mut group = c.benchmark_group("eval_biped_25s");
    group.sample_size(20);
    for spec in specs() {
        let t = Terrain::parse(&spec).expect("terrain");
        group.bench_function(&spec, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let st = Instant::now();
                    std::hint::black_box(evaluate_pack(&pack, &t, &cfg));
                    total += st.elapsed() / LANES as u32;
                }
                total
            })
        });
    }
    group.finish();
    let mut group = c.benchmark_group("eval_biped_25s_alone");
    group.sample_size(10);
    for spec in specs() {
        let t = Terrain::parse(&spec).expect("terrain");
        group.bench_function(&spec, |b| b.iter(|| evaluate(&g, &t, &cfg)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
