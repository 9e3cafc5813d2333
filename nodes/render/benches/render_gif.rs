//! Rendering a 25-s gait to GIF must take less wall time than the gait lasts (25 s): the bench
//! renders the reference gait on spiky ground at the report's settings (320 × 200, 15 fps, 375
//! frames) and at the CLI's default 30 fps (750 frames), and prints the ratio to real time.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use sim_core::{EvalConfig, Genome, Shape, Terrain};
use vsr_render::RenderOptions;

const GAIT: [f64; 5] = [0.8708, 0.7708, 0.1789, 0.0995, 0.4145];
const EPISODE_S: f64 = 25.0;

fn bench(c: &mut Criterion) {
    let terrain = Terrain::parse("spiky").expect("spiky");
    let genome = Genome::new(GAIT.to_vec(), &Shape::biped()).expect("reference gait");
    let cfg = EvalConfig::default();
    assert_eq!(cfg.duration_s, EPISODE_S);
    let trace = vsr_render::simulate(&genome, &terrain, &cfg).expect("simulates");

    let mut g = c.benchmark_group("render_25s_gait");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(8));
    g.bench_function("simulate_with_trace", |b| {
        b.iter(|| vsr_render::simulate(&genome, &terrain, &cfg).expect("simulates"))
    });
    for fps in [15.0, 30.0] {
        let opts = RenderOptions {
            fps,
            ..RenderOptions::default()
        };
        let start = Instant::now();
        let mut bytes = Vec::new();
        let frames = vsr_render::gif(&trace, &terrain, &opts, &mut bytes).expect("renders");
        let wall = start.elapsed().as_secs_f64();
        eprintln!(
            "gif {fps} fps: {frames} frames, {} KB, {wall:.3} s wall = {:.4} × real time ({EPISODE_S} s)",
            bytes.len() / 1024,
            wall / EPISODE_S
        );
        assert!(
            wall < EPISODE_S,
            "rendering took {wall:.1} s, longer than the gait"
        );
        g.bench_function(format!("gif_320x200_{fps}fps"), |b| {
            b.iter(|| {
                let mut out = Vec::with_capacity(bytes.len());
                vsr_render::gif(&trace, &terrain, &opts, &mut out).expect("renders");
                out
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
