//! Property test: 2000 random genomes (ChaCha8, fixed seed) × the six paper terrains never blow up:
//! every evaluation returns Ok with finite outcomes, speed ≤ 10 m/s; deep penetration (> 0.5 m) is
//! reported as an error by the simulator itself, so Ok also means no such penetration. And the error
//! path: an unstable preset returns an error, never a number.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_core::{
    evaluate, evaluate_batch, EvalConfig, Genome, Preset, Shape, SimError, Simulation, Terrain,
    PAPER_TERRAINS,
};

fn genomes(n: usize, seed: u64) -> Vec<Genome> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            Genome::new(
                (0..5).map(|_| rng.random::<f64>()).collect(),
                &Shape::biped(),
            )
            .unwrap()
        })
        .collect()
}

#[test]
fn random_genomes_never_blow_up_on_any_paper_terrain() {
    let n: usize = std::env::var("VSR_PROPTEST_GENOMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let gs = genomes(n, 0x5eed_2024);
    let cfg = EvalConfig::default();
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).unwrap();
        let res = evaluate_batch(&gs, &terrain, &cfg);
        let mut max_speed: f64 = 0.0;
        for (g, r) in gs.iter().zip(&res) {
            let e = r
                .as_ref()
                .unwrap_or_else(|err| panic!("{t} {:?}: {err}", g.genes()));
            assert!(e.fitness.is_finite() && e.squish.is_finite() && e.wobble.is_finite());
            assert!(
                e.fitness <= 10.0,
                "{t} {:?}: speed {}",
                g.genes(),
                e.fitness
            );
            assert_eq!(e.steps, 1501);
            max_speed = max_speed.max(e.fitness);
        }
        println!("{t}: {n} genomes ok, fastest {max_speed:.3} m/s");
    }
}

/// Every-step checks on a sample: robot-centre speed over any 1-s window ≤ 10 m/s and the deepest
/// corner penetration (distance to the profile) < 0.5 m.
#[test]
fn sampled_genomes_stay_within_limits_every_step() {
    let gs = genomes(24, 99);
    let cfg = EvalConfig::default();
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).unwrap();
        for g in &gs {
            let mut sim = Simulation::new(g, &terrain, &cfg).unwrap();
            let mut hist = std::collections::VecDeque::new();
            let mut worst_pen = 0.0f64;
            while sim.time_s() < 25.0 {
                sim.step().unwrap();
                hist.push_back(sim.centre());
                if hist.len() > 60 {
                    let a = hist.pop_front().unwrap();
                    let b = *hist.back().unwrap();
                    let v = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt() / 1.0;
                    assert!(v <= 10.0, "{t} {:?}: {v} m/s", g.genes());
                }
                worst_pen = worst_pen.max(sim.max_penetration());
            }
            assert!(
                worst_pen < 0.5,
                "{t} {:?}: penetration {worst_pen}",
                g.genes()
            );
        }
    }
}

/// A broken preset is an error, never a number: a huge time step blows the springs up (detected),
/// non-finite or non-positive constants are rejected up front.
#[test]
fn unstable_or_invalid_presets_return_errors() {
    let g = genomes(1, 1).remove(0);
    let flat = Terrain::parse("flat").unwrap();
    let mut cfg = EvalConfig::default();
    cfg.preset.dt_s = 0.5;
    let r = evaluate(&g, &flat, &cfg);
    assert!(
        matches!(
            r,
            Err(SimError::TooFast { .. }
                | SimError::NonFinite { .. }
                | SimError::Penetration { .. })
        ),
        "{r:?}"
    );
    let mut cfg = EvalConfig::default();
    cfg.preset.gravity_mps2 = -1.0e4;
    let r = evaluate(&g, &flat, &cfg);
    assert!(
        matches!(
            r,
            Err(SimError::TooFast { .. } | SimError::Penetration { .. })
        ),
        "{r:?}"
    );
    for f in [
        |p: &mut Preset| p.dt_s = f64::NAN,
        |p: &mut Preset| p.dt_s = 0.0,
        |p: &mut Preset| p.square_mass_kg = -1.0,
        |p: &mut Preset| p.spring_damping_ratio = f64::INFINITY,
        |p: &mut Preset| p.square_side_ratio = 0.6,
    ] {
        let mut cfg = EvalConfig::default();
        f(&mut cfg.preset);
        assert!(matches!(
            evaluate(&g, &flat, &cfg),
            Err(SimError::InvalidPreset(_))
        ));
    }
    let cfg = EvalConfig {
        duration_s: f64::NAN,
        ..EvalConfig::default()
    };
    assert!(matches!(
        evaluate(&g, &flat, &cfg),
        Err(SimError::InvalidConfig(_))
    ));
    let cfg = EvalConfig {
        trace_every: Some(0),
        ..EvalConfig::default()
    };
    assert!(matches!(
        evaluate(&g, &flat, &cfg),
        Err(SimError::InvalidConfig(_))
    ));
    // a terrain that does not reach the start position
    let away = Terrain::from_points("away", &[(10.0, 0.0), (50.0, 0.0)]).unwrap();
    assert!(matches!(
        evaluate(&g, &away, &EvalConfig::default()),
        Err(SimError::InvalidConfig(_))
    ));
    // a genome for another shape
    let wide = Shape::from_cells(&[(0, 0), (1, 0), (2, 0), (3, 0)]).unwrap();
    let g4 = Genome::new(vec![0.5; 6], &wide).unwrap();
    assert!(matches!(
        evaluate(&g4, &flat, &EvalConfig::default()),
        Err(SimError::GenomeMismatch { .. })
    ));
}
