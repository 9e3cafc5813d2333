//! Criterion benchmark: one 25-s biped evaluation (1501 steps) on each paper terrain, plus a 10×
//! denser triangle terrain to show that terrain cost does not grow with the segment count.

use criterion::{criterion_group, criterion_main, Criterion};
use sim_core::{evaluate, EvalConfig, Genome, Shape, Terrain, PAPER_TERRAINS};

fn bench(c: &mut Criterion) {
    let cfg = EvalConfig::default();
    let g = Genome::new(
        vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
        &Shape::biped(),
    )
    .expect("valid genome");
    let mut group = c.benchmark_group("eval_biped_25s");
    group.sample_size(20);
    let mut specs: Vec<String> = PAPER_TERRAINS.iter().map(|s| s.to_string()).collect();
    specs.push("triangles:period=0.1,height=0.05".to_string());
    for spec in specs {
        let t = Terrain::parse(&spec).expect("terrain");
        group.bench_function(&spec, |b| b.iter(|| evaluate(&g, &t, &cfg)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
