//! Lock-step packs: a genome's outcome is bit-identical whatever pack it is evaluated in, in
//! whatever lane, next to whichever genomes, and equal to evaluating it alone.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_core::{
    evaluate, evaluate_batch, evaluate_pack, EvalConfig, Evaluation, Genome, Shape, SimError,
    Terrain, LANES, PAPER_TERRAINS,
};

mod common;

use common::random_genomes as genomes;

fn bits(r: &Result<Evaluation, SimError>) -> Result<[u64; 4], SimError> {
    r.as_ref()
        .map(|e| [e.fitness, e.delta_x, e.squish, e.wobble].map(f64::to_bits))
        .map_err(Clone::clone)
}

/// Batches of 1, 3, 4, 8 and 20 (packs of up to `LANES`), forwards, backwards and shuffled, on
/// every paper terrain: each genome's outcome equals its lone evaluation, bit for bit.
#[test]
fn outcome_does_not_depend_on_pack_lane_or_order() {
    let cfg = EvalConfig {
        duration_s: 5.0,
        ..EvalConfig::default()
    };
    let pool = genomes(20, 42);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for spec in PAPER_TERRAINS {
        let t = Terrain::parse(spec).unwrap();
        let alone: Vec<_> = pool.iter().map(|g| bits(&evaluate(g, &t, &cfg))).collect();
        for size in [1, 3, 4, 8, 20] {
            let mut order: Vec<usize> = (0..size).collect();
            for pass in 0..3 {
                match pass {
                    1 => order.reverse(),
                    2 => {
                        for i in (1..order.len()).rev() {
                            order.swap(i, rng.random_range(0..=i));
                        }
                    }
                    _ => {}
                }
                let batch: Vec<Genome> = order.iter().map(|&i| pool[i].clone()).collect();
                let packed = evaluate_pack(&batch, &t, &cfg);
                let parallel = evaluate_batch(&batch, &t, &cfg);
                for (k, &i) in order.iter().enumerate() {
                    assert_eq!(
                        bits(&packed[k]),
                        alone[i],
                        "{spec}: batch {size}, genome {i}"
                    );
                    assert_eq!(
                        bits(&parallel[k]),
                        alone[i],
                        "{spec}: batch {size}, genome {i}"
                    );
                }
            }
        }
    }
}

/// A lane that fails (a genome of the wrong length, here) leaves its neighbours untouched, and a
/// full pack's traces equal the lone traces.
#[test]
fn a_failing_lane_does_not_disturb_the_pack() {
    let cfg = EvalConfig {
        duration_s: 2.0,
        trace_every: Some(10),
        ..EvalConfig::default()
    };
    let t = Terrain::parse("spiky").unwrap();
    let mut batch = genomes(LANES, 5);
    let wide = Shape::from_cells(&[(0, 0), (1, 0), (2, 0), (3, 0)]).unwrap();
    batch[3] = Genome::new(vec![0.5; 2 + wide.columns()], &wide).unwrap();
    let packed = evaluate_pack(&batch, &t, &cfg);
    for (g, r) in batch.iter().zip(&packed) {
        assert_eq!(r, &evaluate(g, &t, &cfg));
    }
    assert!(matches!(packed[3], Err(SimError::GenomeMismatch { .. })));
}
