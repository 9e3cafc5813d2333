//! Optimiser overhead (evaluations excluded as far as possible): CMA-ES ask + tell per
//! generation (λ = 20, n = 5, Sphere + 1 as in run_cma.py's timing, pycma ≈ 550 µs), grid
//! archive insertion, MAP-Elites and CMA-ME ask + tell per batch of 20.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use optim::benchmarks::{arm, sphere, ARM_BOUNDS};
use optim::weyl::weyl_points;
use optim::{
    CellRule, CmaEs, CmaEsConfig, CmaMe, CmaMeConfig, Evaluated, GridArchive, MapElites,
    MapElitesConfig, Optimizer, Termination,
};
use std::hint::black_box;
use std::time::Duration;

/// CPU time of this thread (robust against other jobs on a shared machine, comparable with
/// the reference's `time.process_time`).
fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the valid timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

fn cma_generation(c: &mut Criterion) {
    for n in [5usize, 10, 30] {
        let cfg = CmaEsConfig {
            lambda: Some(20),
            termination: Termination::budget_only(),
            ..CmaEsConfig::new(vec![3.0; n], 2.0, u64::MAX)
        };
        let mut es = CmaEs::new(cfg, 1).unwrap();
        let mut results: Vec<Evaluated> = (0..20).map(|_| Evaluated::new(0.0, vec![])).collect();
        let mut step = |es: &mut CmaEs| {
            let xs = es.ask().unwrap();
            for (r, x) in results.iter_mut().zip(&xs) {
                r.fitness = sphere(x) + 1.0;
            }
            es.tell(&results).unwrap();
        };
        for _ in 0..10 {
            step(&mut es);
        }
        c.bench_function(&format!("cmaes_ask_tell_generation_lambda20_n{n}"), |b| {
            b.iter(|| step(black_box(&mut es)))
        });
        c.bench_function(
            &format!("cmaes_ask_tell_generation_lambda20_n{n}_cpu_time"),
            |b| {
                b.iter_custom(|iters| {
                    let t0 = thread_cpu();
                    for _ in 0..iters {
                        step(black_box(&mut es));
                    }
                    thread_cpu() - t0
                })
            },
        );
    }
}

fn archive_insert(c: &mut Criterion) {
    let pts: Vec<(Vec<f64>, f64, [f64; 2])> = weyl_points(20_000, 5, 1)
        .into_iter()
        .map(|g| {
            let (f, d) = arm(&g);
            (g, f, d)
        })
        .collect();
    let mut group = c.benchmark_group("archive_insert_20000_arm5");
    group.throughput(Throughput::Elements(pts.len() as u64));
    for bins in [10usize, 100] {
        let empty = GridArchive::new(&[bins, bins], &ARM_BOUNDS, CellRule::Qdpy).unwrap();
        group.bench_function(format!("{bins}x{bins}"), |b| {
            b.iter_batched(
                || empty.clone(),
                |mut a| {
                    for (k, (g, f, d)) in pts.iter().enumerate() {
                        black_box(a.add(g, *f, d, k as u64).unwrap());
                    }
                    a
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

fn qd_batches(c: &mut Criterion) {
    let eval = |xs: &[Vec<f64>], rs: &mut Vec<Evaluated>| {
        rs.clear();
        rs.extend(xs.iter().map(|x| {
            let (f, d) = arm(x);
            Evaluated::new(f, d.to_vec())
        }));
    };
    let grid = GridArchive::new(&[100, 100], &ARM_BOUNDS, CellRule::Qdpy).unwrap();
    let cfg = MapElitesConfig {
        budget: u64::MAX,
        ..MapElitesConfig::paper(5)
    };
    let mut me = MapElites::new(cfg, grid.clone(), 1).unwrap();
    let mut rs = Vec::new();
    for _ in 0..500 {
        let xs = me.ask().unwrap();
        eval(&xs, &mut rs);
        me.tell(&rs).unwrap();
    }
    c.bench_function("map_elites_qdpy_ask_eval_tell_batch20_100x100", |b| {
        b.iter(|| {
            let xs = me.ask().unwrap();
            eval(&xs, &mut rs);
            me.tell(&rs).unwrap();
        })
    });
    let cfg = CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 5], 0.1, u64::MAX);
    let mut cm = CmaMe::new(cfg, grid, 1).unwrap();
    for _ in 0..500 {
        let xs = cm.ask().unwrap();
        eval(&xs, &mut rs);
        cm.tell(&rs).unwrap();
    }
    c.bench_function("cma_me_ask_eval_tell_batch20_100x100", |b| {
        b.iter(|| {
            let xs = cm.ask().unwrap();
            eval(&xs, &mut rs);
            cm.tell(&rs).unwrap();
        })
    });
    c.bench_function("arm5_eval_batch20_only", |b| {
        let xs = weyl_points(20, 5, 1);
        b.iter(|| eval(black_box(&xs), &mut rs))
    });
}

criterion_group!(benches, cma_generation, archive_insert, qd_batches);
criterion_main!(benches);
