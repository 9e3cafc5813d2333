//! Every run is reproducible from its seed: bit-identical on rerun, different across seeds.

use optim::benchmarks::{arm, rastrigin};
use optim::{
    CellRule, CmaEs, CmaEsConfig, CmaMe, CmaMeConfig, Evaluated, GridArchive, MapElites,
    MapElitesConfig, Optimizer, Variation,
};

fn run(opt: &mut dyn Optimizer) -> Vec<Vec<f64>> {
    let mut all = Vec::new();
    while !opt.is_done() {
        let xs = opt.ask().unwrap();
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| {
                let (f, d) = arm(x);
                Evaluated::new(f, d.to_vec())
            })
            .collect();
        opt.tell(&rs).unwrap();
        all.extend(xs);
    }
    all
}

fn grid() -> GridArchive {
    GridArchive::new(&[20, 20], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap()
}

#[test]
fn reruns_are_bit_identical() {
    for variation in [Variation::QDPY_DEFAULT, Variation::Gaussian { sigma: 0.1 }] {
        let cfg = MapElitesConfig {
            variation,
            ..MapElitesConfig::paper(5)
        };
        let mut a = MapElites::new(cfg.clone(), grid(), 42).unwrap();
        let mut b = MapElites::new(cfg.clone(), grid(), 42).unwrap();
        let mut c = MapElites::new(cfg, grid(), 43).unwrap();
        let (ra, rb, rc) = (run(&mut a), run(&mut b), run(&mut c));
        assert_eq!(ra, rb);
        assert_ne!(ra, rc);
        assert_eq!(
            a.archive().unwrap().to_json(),
            b.archive().unwrap().to_json()
        );
    }
    let cfg = CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 5], 0.1, 2000);
    let mut a = CmaMe::new(cfg.clone(), grid(), 5).unwrap();
    let mut b = CmaMe::new(cfg, grid(), 5).unwrap();
    assert_eq!(run(&mut a), run(&mut b));
    assert_eq!(a.archive(), b.archive());

    let cfg = CmaEsConfig {
        ipop_restarts: 3,
        ..CmaEsConfig::new(vec![3.0; 5], 2.0, 20_000)
    };
    let mut xs = Vec::new();
    for _ in 0..2 {
        let mut es = CmaEs::new(cfg.clone(), 9).unwrap();
        let mut trace = Vec::new();
        while !es.is_done() {
            let x = es.ask().unwrap();
            let r: Vec<Evaluated> = x
                .iter()
                .map(|v| Evaluated::new(rastrigin(v), vec![]))
                .collect();
            es.tell(&r).unwrap();
            trace.extend(x);
        }
        xs.push((trace, es.best()));
    }
    assert_eq!(xs[0], xs[1]);
}

#[test]
fn archive_json_round_trip_after_a_run() {
    let mut me = MapElites::new(MapElitesConfig::paper(5), grid(), 1).unwrap();
    run(&mut me);
    let a = me.archive().unwrap();
    let back = GridArchive::from_json(&a.to_json()).unwrap();
    assert_eq!(&back, a);
    assert_eq!(back.qd_score(0.0).to_bits(), a.qd_score(0.0).to_bits());
    let csv = a.to_csv();
    assert_eq!(csv.lines().count(), a.len() + 1);
    assert!(csv.starts_with("cell,k_0,k_1,evaluation,fitness,d_0,d_1,g_0,g_1,g_2,g_3,g_4\n"));
}
