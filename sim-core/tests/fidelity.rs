//! Fidelity against the 2D-VSR-Sim v1.2.1 reference data (SIM-MODEL.md "Fidelity checks").
//! The reference files must be present: a missing file fails the test.

mod common;

use common::*;
use sim_core::{evaluate, evaluate_batch, EvalConfig, Genome, Shape, Terrain, PAPER_TERRAINS};

fn genome(g: &[f64]) -> Genome {
    Genome::new(g.to_vec(), &Shape::biped()).expect("valid genome")
}

/// Passive drop (A = 0, flat, 5 s): the top-middle voxel's centre settles at y = 4.482 ± 0.05 and its
/// area ratio at 0.9968 ± 0.005; both also compared with the last row of the reference trace.
#[test]
fn passive_drop_rest_height_and_area_ratio() {
    let trace = read_ref_gz("trace_flat_passive_drop.csv.gz");
    // reference voxel 3 = cell (1,1); columns t;voxel;cx;cy;area...
    let last = trace
        .lines()
        .rfind(|l| l.split(';').nth(1) == Some("3"))
        .expect("reference trace has voxel 3 rows");
    let f: Vec<f64> = last
        .split(';')
        .map(|x| x.parse().expect("number"))
        .collect();
    let (ref_y, ref_area) = (f[3], f[4]);
    assert!((ref_y - 4.482).abs() < 0.001 && (ref_area - 0.9968).abs() < 0.0005);

    let cfg = EvalConfig {
        duration_s: 5.0,
        trace_every: Some(1),
        ..EvalConfig::default()
    };
    let e = evaluate(&genome(&[0.0; 5]), &Terrain::parse("flat").unwrap(), &cfg).expect("stable");
    let frames = &e.trace.as_ref().unwrap().frames;
    let top_mid = Shape::biped().index_of(1, 1).unwrap();
    let v = &frames.last().unwrap().voxels[top_mid];
    // our voxel centre is the mean of body centres, the reference's csv the mean of polygon corners
    let poly_cy = v.corners.iter().map(|c| c[1]).sum::<f64>() / 4.0;
    println!(
        "rest: centre y {:.5} (polygon {:.5}) area {:.5}; reference {ref_y} {ref_area}",
        v.centre[1], poly_cy, v.area_ratio
    );
    assert!(
        (v.centre[1] - 4.482).abs() < 0.05,
        "rest height {}",
        v.centre[1]
    );
    assert!((poly_cy - ref_y).abs() < 0.05);
    assert!(
        (v.area_ratio - 0.9968).abs() < 0.005,
        "area ratio {}",
        v.area_ratio
    );
    // the first steps are deterministic free fall: compare with the reference exactly-ish
    let r1: Vec<f64> = trace
        .lines()
        .nth(1 + 5 * 9 + 3)
        .unwrap()
        .split(';')
        .map(|x| x.parse().unwrap())
        .collect();
    let ours = &frames[10].voxels[top_mid];
    let ours_poly = ours.corners.iter().map(|c| c[1]).sum::<f64>() / 4.0;
    println!(
        "t = {:.4}: ours {:.6} reference {:.6}",
        frames[10].t_s, ours_poly, r1[3]
    );
    assert!((ours_poly - r1[3]).abs() < 1e-3);
}

/// Full contraction (u = +1 held) keeps every voxel's area ratio near 0.73 (± 0.03).
#[test]
fn full_contraction_area_ratio() {
    // A = 10, f = 0, φ = π/2 for every column → u = clip(10·sin(π/2)) = 1 for all t
    let cfg = EvalConfig {
        duration_s: 5.0,
        trace_every: Some(30),
        ..EvalConfig::default()
    };
    let e = evaluate(
        &genome(&[1.0, 0.0, 0.25, 0.25, 0.25]),
        &Terrain::parse("flat").unwrap(),
        &cfg,
    )
    .unwrap();
    let frames = &e.trace.unwrap().frames;
    for f in frames.iter().filter(|f| f.t_s > 3.0) {
        for v in &f.voxels {
            assert_eq!(v.control, 1.0);
            assert!(
                (v.area_ratio - 0.73).abs() <= 0.03,
                "area ratio {} at t = {}",
                v.area_ratio,
                f.t_s
            );
        }
    }
    let last = frames.last().unwrap();
    println!(
        "contracted area ratios {:?}",
        last.voxels.iter().map(|v| v.area_ratio).collect::<Vec<_>>()
    );
}

/// The first 0.3 s of an actuated run are nearly deterministic: corner positions match the
/// reference trace of gait 7 on flat ground to a few millimetres.
#[test]
fn early_actuated_trace_matches_reference() {
    let trace = read_ref_gz("trace_flat_gait7.csv.gz");
    let rows: Vec<Vec<f64>> = trace
        .lines()
        .skip(1)
        .map(|l| l.split(';').map(|x| x.parse().unwrap()).collect())
        .collect();
    let cfg = EvalConfig {
        duration_s: 0.3,
        trace_every: Some(1),
        ..EvalConfig::default()
    };
    let e = evaluate(
        &genome(&[0.8708, 0.7708, 0.1789, 0.0995, 0.4145]),
        &Terrain::parse("flat").unwrap(),
        &cfg,
    )
    .unwrap();
    let frames = e.trace.unwrap().frames;
    // reference voxel order 0=(0,0) 1=(2,0) 2=(0,1) 3=(1,1) 4=(2,1); shift x: reference bbox min x = 11
    let shape = Shape::biped();
    let map = [(0, 0), (2, 0), (0, 1), (1, 1), (2, 1)].map(|c| shape.index_of(c.0, c.1).unwrap());
    let mut worst: f64 = 0.0;
    for step in 1..=12usize {
        for (rv, &ov) in map.iter().enumerate() {
            let r = &rows[(step - 1) * 5 + rv];
            assert_eq!(r[1] as usize, rv);
            let v = &frames[step].voxels[ov];
            for k in 0..4 {
                let dx = v.corners[k][0] + 15.5 - r[5 + 2 * k];
                let dy = v.corners[k][1] - r[6 + 2 * k];
                worst = worst.max(dx.abs()).max(dy.abs());
            }
        }
    }
    println!("worst corner deviation over the first 12 steps: {worst:.5} m");
    assert!(worst < 0.02, "worst corner deviation {worst}");
}

/// Over the 20 reference genomes × 6 paper terrains (`paper_terrains_dev.csv`): Spearman ρ of speeds
/// ≥ 0.7 on flat and ≥ 0.5 on spiky, and the median ratio ours/reference in [0.75, 1.33].
#[test]
fn reference_genomes_rank_like_the_reference() {
    let text = read_ref("paper_terrains_dev.csv");
    let cfg = EvalConfig::default();
    let mut all_ratios = Vec::new();
    let mut rho = std::collections::BTreeMap::new();
    for t in PAPER_TERRAINS {
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .filter(|f: &Vec<&str>| f[0] == t)
            .collect();
        assert_eq!(rows.len(), 20, "{t}: 20 reference rows");
        let genomes: Vec<Genome> = rows
            .iter()
            .map(|f| {
                genome(
                    &f[1..6]
                        .iter()
                        .map(|x| x.parse().unwrap())
                        .collect::<Vec<f64>>(),
                )
            })
            .collect();
        let refs: Vec<f64> = rows.iter().map(|f| f[7].parse().unwrap()).collect();
        let terrain = Terrain::parse(t).unwrap();
        let ours: Vec<f64> = evaluate_batch(&genomes, &terrain, &cfg)
            .into_iter()
            .map(|r| r.expect("stable").fitness)
            .collect();
        let ratios: Vec<f64> = ours.iter().zip(&refs).map(|(o, r)| o / r).collect();
        let r = spearman(&ours, &refs);
        println!(
            "{t:13} spearman {r:.3}  median ratio {:.3}  median speed ours {:.3} ref {:.3}",
            median(&ratios),
            median(&ours),
            median(&refs)
        );
        all_ratios.extend(ratios);
        rho.insert(t, r);
    }
    let med = median(&all_ratios);
    println!("median ratio over all 120: {med:.3}");
    assert!(rho["flat"] >= 0.7, "flat ρ = {}", rho["flat"]);
    assert!(rho["spiky"] >= 0.5, "spiky ρ = {}", rho["spiky"]);
    assert!((0.75..=1.33).contains(&med), "median ratio {med}");
}

/// The older reference table (`delta_x_table.csv`: 20 genomes × {flat, the 1-high test spikes}):
/// rank correlation of speeds and median ratio, on the same terrains placed as the reference did.
#[test]
fn delta_x_table_ranks_like_the_reference() {
    let text = read_ref("delta_x_table.csv");
    let spec = read_ref("terrain_spiky_test.txt");
    // the reference robot's bounding box spans x ∈ [11, 20]; ours is centred at 0: shift by −15.5
    let pts: Vec<(f64, f64)> = spec
        .trim()
        .split(':')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse::<f64>().unwrap() - 15.5, y.parse::<f64>().unwrap())
        })
        .collect();
    let spiky_test = Terrain::from_points("spiky-test", &pts).unwrap();
    // the reference's flat ground `0,100:10,0:1990,0:2000,100`: a steep bank 4.5 m left of the robot
    let flat_pts: Vec<(f64, f64)> = [(0.0, 100.0), (10.0, 0.0), (1990.0, 0.0), (2000.0, 100.0)]
        .iter()
        .map(|&(x, y)| (x - 15.5, y))
        .collect();
    let flat = Terrain::from_points("flat-reference", &flat_pts).unwrap();
    let cfg = EvalConfig::default();
    for (name, terrain, min_rho) in [("flat", &flat, 0.6), ("spiky", &spiky_test, 0.5)] {
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(';').collect())
            .filter(|f: &Vec<&str>| f[0] == name)
            .collect();
        assert_eq!(rows.len(), 20);
        let genomes: Vec<Genome> = rows
            .iter()
            .map(|f| {
                genome(
                    &f[1..6]
                        .iter()
                        .map(|x| x.parse().unwrap())
                        .collect::<Vec<f64>>(),
                )
            })
            .collect();
        let refs: Vec<f64> = rows.iter().map(|f| f[7].parse().unwrap()).collect();
        let ours: Vec<f64> = evaluate_batch(&genomes, terrain, &cfg)
            .into_iter()
            .map(|r| r.expect("stable").fitness)
            .collect();
        let ratios: Vec<f64> = ours.iter().zip(&refs).map(|(o, r)| o / r).collect();
        let r = spearman(&ours, &refs);
        println!(
            "delta_x_table {name}: spearman {r:.3} median ratio {:.3}",
            median(&ratios)
        );
        assert!(r >= min_rho, "{name} ρ = {r}");
        assert!((0.6..=1.6).contains(&median(&ratios)));
    }
}

/// Gait 7 (0.8708, 0.7708, 0.1789, 0.0995, 0.4145) travels ΔX = 21.42 on flat in the reference;
/// ours must be within 30 %.
#[test]
fn gait7_travels_like_the_reference_on_flat() {
    let e = evaluate(
        &genome(&[0.8708, 0.7708, 0.1789, 0.0995, 0.4145]),
        &Terrain::parse("flat").unwrap(),
        &EvalConfig::default(),
    )
    .unwrap();
    println!(
        "gait 7 flat: ΔX = {:.3} (reference 21.42), steps {}, t = {:.5}",
        e.delta_x, e.steps, e.sim_time_s
    );
    assert_eq!(e.steps, 1501);
    assert!((e.sim_time_s - 25.016_666).abs() < 1e-4);
    assert!((e.delta_x - 21.42).abs() <= 0.3 * 21.42, "ΔX {}", e.delta_x);
}

/// Descriptors rank like the reference's (same definitions): squish and wobble over the reference rows.
#[test]
fn descriptors_rank_like_the_reference() {
    let text = read_ref("paper_terrains_dev.csv");
    let cfg = EvalConfig::default();
    for t in ["flat", "spiky"] {
        let rows: Vec<Vec<&str>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect())
            .filter(|f: &Vec<&str>| f[0] == t)
            .collect();
        let genomes: Vec<Genome> = rows
            .iter()
            .map(|f| {
                genome(
                    &f[1..6]
                        .iter()
                        .map(|x| x.parse().unwrap())
                        .collect::<Vec<f64>>(),
                )
            })
            .collect();
        let res: Vec<_> = evaluate_batch(&genomes, &Terrain::parse(t).unwrap(), &cfg)
            .into_iter()
            .map(|r| r.unwrap())
            .collect();
        let sq_ref: Vec<f64> = rows.iter().map(|f| f[8].parse().unwrap()).collect();
        let wb_ref: Vec<f64> = rows.iter().map(|f| f[9].parse().unwrap()).collect();
        let sq: Vec<f64> = res.iter().map(|e| e.squish).collect();
        let wb: Vec<f64> = res.iter().map(|e| e.wobble).collect();
        let (rs, rw) = (spearman(&sq, &sq_ref), spearman(&wb, &wb_ref));
        let ratio_s = median(
            &sq.iter()
                .zip(&sq_ref)
                .map(|(a, b)| a / b)
                .collect::<Vec<_>>(),
        );
        println!("{t}: squish ρ {rs:.3} median ratio {ratio_s:.3}; wobble ρ {rw:.3}");
        assert!(rs >= 0.8 && rw >= 0.6);
    }
}
