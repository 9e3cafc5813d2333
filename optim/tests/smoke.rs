//! Other shapes and settings: 1-D and 3-D grids, several emitters, unbounded CMA-ME on
//! SPHERE-proj-20, Pyribs/Floor rules, resuming from a saved archive.

use optim::benchmarks::{sphere_proj, sphere_proj_bounds};
use optim::{
    CellRule, CmaMe, CmaMeConfig, Evaluated, GridArchive, MapElites, MapElitesConfig, Optimizer,
    Ranker, RestartRule, Selection, Variation,
};

type EvalFn<'a> = &'a dyn Fn(&[f64]) -> (f64, Vec<f64>);

fn drive(opt: &mut dyn Optimizer, f: EvalFn) {
    while !opt.is_done() {
        let xs = opt.ask().unwrap();
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| {
                let (fit, d) = f(x);
                Evaluated::new(fit, d)
            })
            .collect();
        opt.tell(&rs).unwrap();
    }
}

#[test]
fn three_d_grid_with_three_emitters() {
    let a = GridArchive::new(
        &[5, 6, 7],
        &[(0.0, 1.0), (-1.0, 1.0), (0.0, 2.0)],
        CellRule::Pyribs,
    )
    .unwrap();
    assert_eq!(a.cells(), 210);
    let cfg = CmaMeConfig {
        emitters: 3,
        ranker: Ranker::Improvement,
        selection: Selection::Mu,
        restart: RestartRule::Every(10),
        ..CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 4], 0.2, 3000)
    };
    let mut cm = CmaMe::new(cfg, a, 11).unwrap();
    let f = |x: &[f64]| (-(x[0] - 0.3).powi(2), vec![x[0], x[1] - x[2], 2.0 * x[3]]);
    drive(&mut cm, &f);
    assert_eq!(cm.evaluations(), 3000);
    let arch = cm.archive().unwrap();
    assert!(arch.len() > 50);
    for e in arch.elites() {
        assert_eq!(arch.cell_of(&e.descriptor).unwrap(), e.cell);
        assert_eq!(arch.cell_coords(e.cell).len(), 3);
    }
    assert!(cm.restarts().iter().all(|&r| r >= 5), "{:?}", cm.restarts());
}

#[test]
fn unbounded_cma_me_and_map_elites_on_sphere_proj() {
    let b = sphere_proj_bounds(20);
    let f = |x: &[f64]| {
        let (fit, d) = sphere_proj(x);
        (fit, d.to_vec())
    };
    let cfg = CmaMeConfig {
        x0: vec![0.0; 20],
        sigma0: 0.5,
        bounds: None,
        ..CmaMeConfig::pyribs_default(vec![(-5.12, 5.12); 20], 0.5, 4000)
    };
    let mut cm = CmaMe::new(
        cfg,
        GridArchive::new(&[10, 10], &b, CellRule::Pyribs).unwrap(),
        2,
    )
    .unwrap();
    drive(&mut cm, &f);
    assert!(cm.archive().unwrap().len() >= 10);
    let cfg = MapElitesConfig {
        bounds: vec![(-5.12, 5.12); 20],
        batch_size: 20,
        budget: 4000,
        variation: Variation::QDPY_DEFAULT,
    };
    let mut me = MapElites::new(
        cfg,
        GridArchive::new(&[10, 10], &b, CellRule::Qdpy).unwrap(),
        2,
    )
    .unwrap();
    drive(&mut me, &f);
    assert!(me.archive().unwrap().len() >= 20);
}

#[test]
fn resume_from_saved_archive_and_one_d_grid() {
    let f = |x: &[f64]| (1.0 - (x[0] - x[1]).abs(), vec![x[0]]);
    let a = GridArchive::new(&[50], &[(0.0, 1.0)], CellRule::Floor).unwrap();
    let cfg = MapElitesConfig {
        budget: 500,
        ..MapElitesConfig::paper(2)
    };
    let mut me = MapElites::new(cfg.clone(), a, 1).unwrap();
    drive(&mut me, &f);
    let saved = me.archive().unwrap().to_json();
    let before = me.archive().unwrap().qd_score(0.0);
    let mut again = MapElites::new(cfg, GridArchive::from_json(&saved).unwrap(), 2).unwrap();
    assert_eq!(
        again.best().unwrap().1,
        me.archive().unwrap().best().unwrap().fitness
    );
    drive(&mut again, &f);
    assert!(again.archive().unwrap().qd_score(0.0) >= before);
    let g = Variation::Gaussian { sigma: 0.05 };
    let cfg = MapElitesConfig {
        budget: 200,
        variation: g,
        ..MapElitesConfig::paper(2)
    };
    let mut gm = MapElites::new(cfg, GridArchive::from_json(&saved).unwrap(), 3).unwrap();
    drive(&mut gm, &f);
    assert_eq!(gm.evaluations(), 200);
}
