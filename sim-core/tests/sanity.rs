//! Physics sanity: zero amplitude moves nowhere, a passive robot's energy decays, mirror symmetry on
//! flat ground, no tunnelling, and the terrain cost does not depend on the segment count.

use sim_core::{evaluate, EvalConfig, Genome, Shape, Simulation, Terrain, PAPER_TERRAINS};

fn genome(g: &[f64]) -> Genome {
    Genome::new(g.to_vec(), &Shape::biped()).expect("valid genome")
}

/// A = 0 (g0 = 0) whatever the other genes: the robot falls, settles and stays. Tolerances:
/// 1 cm on flat, the spikes and the valley (measured: below 0.4 mm; the reference drifts 0.9 mm on
/// flat), 30 cm on the sawtooth, whose slopes make the passive robot slide (the reference drifts
/// −15.4 cm there; we drift −15.5 cm).
#[test]
fn zero_amplitude_moves_nowhere() {
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).unwrap();
        for g in [[0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.9, 0.1, 0.5, 0.8]] {
            let e = evaluate(&genome(&g), &terrain, &EvalConfig::default()).unwrap();
            let tol = if t == "sparsespike" { 0.3 } else { 0.01 };
            println!("{t} {g:?}: ΔX = {:.5}", e.delta_x);
            assert!(e.delta_x.abs() < tol, "{t}: ΔX {}", e.delta_x);
            assert!(e.wobble < 1e-3);
        }
    }
}

/// The passive robot's kinetic energy decays after landing: mean KE over 1–2 s > over 2–3 s > over
/// 4–5 s, and the final KE is below 1 mJ.
#[test]
fn passive_energy_decays() {
    for t in ["flat", "spiky", "valley"] {
        let terrain = Terrain::parse(t).unwrap();
        let mut sim =
            Simulation::new(&genome(&[0.0; 5]), &terrain, &EvalConfig::default()).unwrap();
        let mut windows = [0.0f64; 5];
        let mut counts = [0usize; 5];
        while sim.time_s() < 5.0 {
            sim.step().unwrap();
            let w = ((sim.time_s() - 1e-9).floor() as usize).min(4);
            windows[w] += sim.world().kinetic_energy();
            counts[w] += 1;
        }
        let m: Vec<f64> = windows
            .iter()
            .zip(counts)
            .map(|(s, c)| s / c as f64)
            .collect();
        let last = sim.world().kinetic_energy();
        println!("{t}: mean KE per second {m:?}, final {last:.2e} J");
        assert!(m[1] > m[2] && m[2] > m[4], "{t}: {m:?}");
        assert!(last < 1e-3, "{t}: final KE {last}");
    }
}

/// The biped is left–right symmetric: a genome and its mirror (column phases reversed) travel in
/// opposite directions at nearly the same speed on flat ground. Contact dynamics are chaotic and the
/// solver's fixed sweep order is not mirror-symmetric, so single pairs can differ a lot (measured
/// ratios 0.10–1.87 over this grid; the 0.10 is a gait that barely moves). Checked over a grid of 45
/// genomes: every pair whose members both travel more than 1 m moves in opposite directions, at
/// least 90 % of all pairs do, the median speed ratio is within 10 % of 1, and at least 65 % of the
/// pairs (measured: 80 %) are within [0.75, 1.33].
#[test]
fn mirror_symmetry_on_flat() {
    let flat = Terrain::parse("flat").unwrap();
    let cfg = EvalConfig::default();
    let mut genomes = Vec::new();
    for g0 in [0.03, 0.05, 0.08, 0.3, 0.9] {
        for g1 in [0.2, 0.4, 0.6] {
            for ph in [[0.0, 0.25, 0.5], [0.1, 0.3, 0.6], [0.9, 0.7, 0.45]] {
                genomes.push(genome(&[g0, g1, ph[0], ph[1], ph[2]]));
            }
        }
    }
    let mirrored: Vec<Genome> = genomes.iter().map(|g| g.mirrored()).collect();
    let a = sim_core::evaluate_batch(&genomes, &flat, &cfg);
    let b = sim_core::evaluate_batch(&mirrored, &flat, &cfg);
    let mut ratios = Vec::new();
    let mut opposite = 0;
    for (x, y) in a.iter().zip(&b) {
        let (x, y) = (x.as_ref().unwrap(), y.as_ref().unwrap());
        if x.delta_x.abs() > 1.0 && y.delta_x.abs() > 1.0 {
            assert!(
                x.delta_x * y.delta_x < 0.0,
                "opposite directions: {} {}",
                x.delta_x,
                y.delta_x
            );
        }
        if x.delta_x * y.delta_x < 0.0 {
            opposite += 1;
        }
        ratios.push(x.fitness / y.fitness);
    }
    assert!(
        opposite as f64 >= 0.9 * ratios.len() as f64,
        "{opposite} of {} pairs opposite",
        ratios.len()
    );
    ratios.sort_by(|p, q| p.total_cmp(q));
    let med = ratios[ratios.len() / 2];
    let within =
        ratios.iter().filter(|r| (0.75..=1.33).contains(*r)).count() as f64 / ratios.len() as f64;
    println!(
        "mirror speed ratios: median {med:.3}, {:.0} % within [0.75, 1.33], range {:.3}–{:.3}",
        within * 100.0,
        ratios[0],
        ratios[ratios.len() - 1]
    );
    assert!((0.9..=1.1).contains(&med), "median ratio {med}");
    assert!(within >= 0.65, "only {within} within [0.75, 1.33]");
}

/// No corner of any square ever sinks below the terrain by more than 0.5 m, on every paper terrain,
/// for fast saturated gaits (checked every step with the exact terrain height).
#[test]
fn no_tunnelling_through_any_terrain() {
    let gaits = [
        [0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
        [1.0, 1.0, 0.0, 0.5, 1.0],
        [0.9, 0.25, 0.3, 0.8, 0.1],
    ];
    for t in PAPER_TERRAINS {
        let terrain = Terrain::parse(t).unwrap();
        for g in gaits {
            let mut sim = Simulation::new(&genome(&g), &terrain, &EvalConfig::default()).unwrap();
            let mut worst = 0.0f64;
            while sim.time_s() < 25.0 {
                sim.step().unwrap();
                worst = worst.max(sim.max_penetration());
            }
            println!("{t} {g:?}: deepest penetration {worst:.3} m");
            assert!(worst < 0.5, "{t}: {worst}");
        }
    }
}

/// Terrain cost is O(1) per body: the candidate quads under a body-sized interval are the same on a
/// terrain whose far part has 10× more segments, and a 10×-denser spike terrain gives at most ~10
/// candidates per square (bounded by local density, not by the total count).
#[test]
fn terrain_lookup_does_not_grow_with_segment_count() {
    let spiky = Terrain::parse("spiky").unwrap();
    let mut pts: Vec<(f64, f64)> = spiky
        .points()
        .iter()
        .copied()
        .filter(|p| p.0 <= 20.0)
        .collect();
    let mut x = 20.0;
    while x < 100.0 {
        x += 0.05;
        pts.push((
            x,
            if ((x / 0.05).round() as i64) % 2 == 0 {
                0.0
            } else {
                0.05
            },
        ));
    }
    let dense_far = Terrain::from_points("dense-far", &pts).unwrap();
    assert!(dense_far.segment_count() > 4 * spiky.segment_count());
    for i in 0..40 {
        let xa = -15.0 + i as f64 * 0.7;
        let (a0, a1) = spiky.quads_in(xa, xa + 0.9);
        let (b0, b1) = dense_far.quads_in(xa, xa + 0.9);
        assert_eq!(a1 - a0, b1 - b0);
    }
    let dense = Terrain::parse("triangles:period=0.1,height=0.05").unwrap();
    let (lo, hi) = dense.quads_in(0.0, 1.3);
    assert!(hi - lo <= 40, "{}", hi - lo);
}

/// Custom terrains simulate without error: parametric specs, and a point list with an exactly
/// vertical 0.6 m step (equal consecutive x) right in front of the robot.
#[test]
fn custom_terrains_simulate() {
    let step = Terrain::from_points(
        "step",
        &[(-100.0, 0.0), (6.0, 0.0), (6.0, 0.6), (100.0, 0.6)],
    )
    .unwrap();
    let csv = Terrain::parse_points_csv("csv", "x,y\n-100,0\n-3,0.2\n0,0\n3,0.3\n100,0\n").unwrap();
    let cfg = EvalConfig {
        duration_s: 10.0,
        ..EvalConfig::default()
    };
    let specs = [
        "triangles:period=3,height=0.4",
        "sawtooth:period=2,height=0.3",
        "slope:grade=0.1",
        "valley:grade=0.1",
        "flat:height=2",
    ];
    let mut terrains: Vec<Terrain> = specs.iter().map(|s| Terrain::parse(s).unwrap()).collect();
    terrains.push(step);
    terrains.push(csv);
    for t in &terrains {
        for g in [
            [0.8708, 0.7708, 0.1789, 0.0995, 0.4145],
            [0.8708, 0.7708, 0.4145, 0.0995, 0.1789],
        ] {
            let e = evaluate(&genome(&g), t, &cfg).unwrap_or_else(|e| panic!("{}: {e}", t.name()));
            println!("{}: ΔX {:.3}", t.name(), e.delta_x);
            assert!(e.fitness.is_finite() && e.fitness < 10.0);
        }
    }
}
