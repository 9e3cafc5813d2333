//! The public API contract other crates build on: serialisation keys, preset round trip,
//! catalogue, auto traits, trace layout.

use sim_core::{evaluate, EvalConfig, Genome, Preset, Shape, Terrain, PAPER_TERRAINS};

fn assert_send_sync_clone<T: Send + Sync + Clone + std::fmt::Debug>() {}

#[test]
fn auto_traits() {
    assert_send_sync_clone::<Terrain>();
    assert_send_sync_clone::<EvalConfig>();
    assert_send_sync_clone::<Genome>();
    assert_send_sync_clone::<sim_core::Evaluation>();
    assert_send_sync_clone::<sim_core::Simulation>();
}

#[test]
fn evaluation_serialises_with_the_documented_keys() {
    let cfg = EvalConfig {
        duration_s: 1.0,
        trace_every: Some(30),
        ..EvalConfig::default()
    };
    let g = Genome::new(vec![0.87, 0.77, 0.18, 0.10, 0.41], &Shape::biped()).unwrap();
    let e = evaluate(&g, &Terrain::parse("flat").unwrap(), &cfg).unwrap();
    let v: serde_json::Value = serde_json::to_value(&e).unwrap();
    for k in [
        "fitness",
        "delta_x",
        "squish",
        "wobble",
        "steps",
        "sim_time_s",
        "trace",
    ] {
        assert!(v.get(k).is_some(), "missing key {k}");
    }
    let tr = e.trace.as_ref().unwrap();
    assert_eq!(tr.frames.len(), 1 + 60 / 30);
    assert_eq!(tr.frames[0].t_s, 0.0);
    assert_eq!(tr.frames[0].voxels.len(), 5);
    // corners NW TL, NE TR, SE BR, SW BL of the voxel at (0,0) at rest: a 3 m square
    let c = tr.frames[0].voxels[0].corners;
    assert!((c[1][0] - c[0][0] - 3.0).abs() < 1e-12 && (c[0][1] - c[3][1] - 3.0).abs() < 1e-12);
    // the robot starts centred at x = 0 with its lowest point 1 m above the ground
    assert!(tr.frames[0].centre[0].abs() < 1e-12);
    assert!((c[3][1] - 1.0).abs() < 1e-12);
}

#[test]
fn preset_round_trips_and_catalogue_lists_paper_terrains() {
    let p = Preset::vsr2d_v121();
    let s = serde_json::to_string(&p).unwrap();
    let q: Preset = serde_json::from_str(&s).unwrap();
    assert_eq!(p, q);
    assert_eq!(Preset::default(), p);
    assert_eq!(p.descriptor_bounds, [[0.0, 1.4], [0.0, 0.14]]);
    let cat = Terrain::catalogue();
    for t in PAPER_TERRAINS {
        assert!(
            cat.iter().any(|i| i.name == t),
            "{t} missing from the catalogue"
        );
    }
    assert!(Terrain::parse("sawtooth").is_ok());
}

#[test]
fn placement_uses_the_highest_point_under_the_footprint() {
    let cfg = EvalConfig {
        duration_s: 0.01,
        trace_every: Some(1),
        ..EvalConfig::default()
    };
    let g = Genome::new(vec![0.0; 5], &Shape::biped()).unwrap();
    for (t, top) in [("spiky", 0.5), ("valley", 0.9), ("flat", 0.0)] {
        let e = evaluate(&g, &Terrain::parse(t).unwrap(), &cfg).unwrap();
        let f0 = &e.trace.unwrap().frames[0];
        let lowest = f0
            .voxels
            .iter()
            .flat_map(|v| v.corners.iter().map(|c| c[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(
            (lowest - (top + 1.0)).abs() < 1e-9,
            "{t}: lowest point {lowest}"
        );
    }
}

/// Welded squares are merged: the biped has 12 rigid bodies (6 compound, 6 single squares) with
/// the right masses and parallel-axis inertias, 90 springs and 20 ropes.
#[test]
fn biped_is_twelve_bodies() {
    use sim_core::physics::World;
    let p = Preset::vsr2d_v121();
    let w = World::new(&p, &Shape::biped(), &Terrain::parse("flat").unwrap()).unwrap();
    assert_eq!(w.dynamic_body_count(), 12);
    assert_eq!(w.springs.len(), 90);
    assert_eq!(w.ropes.len(), 20);
    let mut counts = [0usize; 4];
    for b in &w.bodies[..12] {
        let n = (b.mass / p.square_mass_kg).round() as usize;
        counts[n] += 1;
        // squares 0.9 m apart in a row (2) or an L (3): I = n·I_sq + Σ m·d²
        let expect = match n {
            1 => p.square_inertia(),
            2 => 2.0 * p.square_inertia() + 2.0 * p.square_mass_kg * 0.45f64.powi(2),
            3 => {
                // L of three squares at (0,0), (0.9,0), (0,0.9): centroid (0.3, 0.3)
                let d2 = [
                    0.3f64.powi(2) * 2.0,
                    0.6f64.powi(2) + 0.3f64.powi(2),
                    0.3f64.powi(2) + 0.6f64.powi(2),
                ];
                3.0 * p.square_inertia() + p.square_mass_kg * d2.iter().sum::<f64>()
            }
            _ => unreachable!(),
        };
        assert!(
            (b.inertia - expect).abs() < 1e-12,
            "{n} squares: inertia {} vs {expect}",
            b.inertia
        );
    }
    assert_eq!(counts, [0, 6, 4, 2]);
}
