//! Determinism: the same input gives bit-identical output, serially, in batches, on any thread count.

use sim_core::{evaluate, evaluate_batch, EvalConfig, Genome, Shape, Simulation, Terrain};

mod common;

use common::random_genomes as genomes;

#[test]
fn serial_repeat_is_bit_identical() {
    let t = Terrain::parse("spiky").unwrap();
    let cfg = EvalConfig {
        trace_every: Some(50),
        ..EvalConfig::default()
    };
    for g in genomes(3, 7) {
        let a = evaluate(&g, &t, &cfg).unwrap();
        let b = evaluate(&g, &t, &cfg).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.fitness.to_bits(), b.fitness.to_bits());
        assert_eq!(a.squish.to_bits(), b.squish.to_bits());
        assert_eq!(a.wobble.to_bits(), b.wobble.to_bits());
    }
}

#[test]
fn batch_matches_serial_on_any_thread_count() {
    let gs = genomes(12, 11);
    for spec in ["flat", "sparsespike"] {
        let t = Terrain::parse(spec).unwrap();
        let cfg = EvalConfig::default();
        let serial: Vec<_> = gs.iter().map(|g| evaluate(g, &t, &cfg)).collect();
        for threads in [1, 2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let par = pool.install(|| evaluate_batch(&gs, &t, &cfg));
            assert_eq!(par.len(), serial.len());
            for (a, b) in par.iter().zip(&serial) {
                let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
                assert_eq!(
                    a.fitness.to_bits(),
                    b.fitness.to_bits(),
                    "{spec}, {threads} threads"
                );
                assert_eq!(a, b);
            }
        }
        // order of the batch does not matter either
        let rev: Vec<Genome> = gs.iter().rev().cloned().collect();
        let r = evaluate_batch(&rev, &t, &cfg);
        for (a, b) in r.iter().rev().zip(&serial) {
            assert_eq!(a.as_ref().unwrap(), b.as_ref().unwrap());
        }
    }
}

#[test]
fn simulation_stepping_matches_evaluate() {
    let g = &genomes(1, 3)[0];
    let t = Terrain::parse("valley").unwrap();
    let cfg = EvalConfig::default();
    let e = evaluate(g, &t, &cfg).unwrap();
    let mut sim = Simulation::new(g, &t, &cfg).unwrap();
    let x0 = sim.centre()[0];
    while sim.time_s() < cfg.duration_s {
        sim.step().unwrap();
    }
    assert_eq!((sim.centre()[0] - x0).to_bits(), e.delta_x.to_bits());
    assert_eq!(sim.steps(), e.steps);
}

/// Switching the gait live (the ROS sim node) takes effect from the next step and is deterministic.
#[test]
fn set_genome_switches_the_gait_live() {
    let gs = genomes(2, 5);
    let t = Terrain::parse("flat").unwrap();
    let cfg = EvalConfig::default();
    let run = |switch: bool| {
        let mut sim = Simulation::new(&gs[0], &t, &cfg).unwrap();
        for k in 0..600 {
            if switch && k == 300 {
                sim.set_genome(&gs[1]).unwrap();
            }
            sim.step().unwrap();
        }
        (sim.centre(), sim.frame())
    };
    let (a, fa) = run(false);
    let (b, fb) = run(true);
    let (b2, fb2) = run(true);
    assert_ne!(a, b);
    assert_eq!(b, b2);
    assert_eq!(fb, fb2);
    assert_ne!(fa, fb);
    let wide = Shape::from_cells(&[(0, 0), (1, 0), (2, 0), (3, 0)]).unwrap();
    let mut sim = Simulation::new(&gs[0], &t, &cfg).unwrap();
    assert!(sim
        .set_genome(&Genome::new(vec![0.5; 6], &wide).unwrap())
        .is_err());
}
