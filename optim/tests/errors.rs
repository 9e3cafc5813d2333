//! Bad input gives a typed error, never a panic, and leaves the state unchanged.

use optim::{
    ArchiveError, CellRule, CmaEs, CmaEsConfig, CmaMe, CmaMeConfig, Evaluated, GridArchive,
    MapElites, MapElitesConfig, OptimError, Optimizer, Variation,
};

fn grid() -> GridArchive {
    GridArchive::new(&[10, 10], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy).unwrap()
}

fn ok_results(k: usize) -> Vec<Evaluated> {
    (0..k)
        .map(|i| Evaluated::new(0.1 * i as f64, vec![0.05 * i as f64, 0.5]))
        .collect()
}

#[test]
fn archive_rejects_bad_geometry_and_input() {
    assert!(matches!(
        GridArchive::new(&[10, 10], &[(0.0, 1.0), (1.0, 1.0)], CellRule::Qdpy),
        Err(ArchiveError::InvalidBounds { axis: 1, .. })
    ));
    assert!(matches!(
        GridArchive::new(&[10, 10], &[(0.0, 1.0), (2.0, -1.0)], CellRule::Pyribs),
        Err(ArchiveError::InvalidBounds { .. })
    ));
    assert!(matches!(
        GridArchive::new(&[10, 10], &[(0.0, f64::NAN), (0.0, 1.0)], CellRule::Qdpy),
        Err(ArchiveError::InvalidBounds { .. })
    ));
    assert!(matches!(
        GridArchive::new(&[10, 0], &[(0.0, 1.0), (0.0, 1.0)], CellRule::Qdpy),
        Err(ArchiveError::ZeroBins { axis: 1 })
    ));
    let mut a = grid();
    a.add(&[0.1, 0.2, 0.3], 0.5, &[0.5, 0.5], 1).unwrap();
    let before = a.clone();
    assert!(matches!(
        a.add(&[0.1, 0.2], 0.9, &[0.5, 0.5], 2),
        Err(ArchiveError::GenomeLength { .. })
    ));
    assert!(matches!(
        a.add(&[0.1, 0.2, 0.3], f64::NAN, &[0.5, 0.5], 2),
        Err(ArchiveError::NonFiniteFitness(_))
    ));
    assert!(matches!(
        a.add(&[0.1, 0.2, 0.3], f64::INFINITY, &[0.5, 0.5], 2),
        Err(ArchiveError::NonFiniteFitness(_))
    ));
    assert!(matches!(
        a.add(&[0.1, 0.2, 0.3], 0.9, &[0.5], 2),
        Err(ArchiveError::DescriptorLength { .. })
    ));
    assert!(matches!(
        a.add(&[0.1, 0.2, 0.3], 0.9, &[0.5, f64::NAN], 2),
        Err(ArchiveError::NonFiniteDescriptor { .. })
    ));
    assert!(matches!(
        a.add(&[f64::NAN, 0.2, 0.3], 0.9, &[0.5, 0.5], 2),
        Err(ArchiveError::NonFiniteGenome { .. })
    ));
    assert!(matches!(
        a.add(&[], 0.9, &[0.5, 0.5], 2),
        Err(ArchiveError::EmptyGenome)
    ));
    assert_eq!(a, before);
    // out-of-range descriptors are clipped into edge cells, not rejected
    assert_eq!(
        a.add(&[0.1, 0.2, 0.3], 0.9, &[-3.0, 7.0], 3)
            .unwrap()
            .cell(),
        9
    );
}

#[test]
fn archive_json_errors() {
    assert!(matches!(
        GridArchive::from_json("{"),
        Err(ArchiveError::Json(_))
    ));
    let mut a = grid();
    a.add(&[0.1], 0.5, &[0.25, 0.75], 1).unwrap();
    let j = a
        .to_json()
        .replace("\"format_version\":1", "\"format_version\":99");
    assert!(matches!(
        GridArchive::from_json(&j),
        Err(ArchiveError::FormatVersion { found: 99, .. })
    ));
    let j = a.to_json().replace("\"cell\":27", "\"cell\":28");
    assert!(matches!(
        GridArchive::from_json(&j),
        Err(ArchiveError::Inconsistent(_))
    ));
    let mut buf = Vec::new();
    a.write_json(&mut buf).unwrap();
    assert_eq!(GridArchive::read_json(&buf[..]).unwrap(), a);
}

#[test]
fn configs_are_validated() {
    let bad = |cfg: MapElitesConfig| {
        matches!(
            MapElites::new(cfg, grid(), 1),
            Err(OptimError::InvalidConfig { .. })
        )
    };
    let ok = MapElitesConfig::paper(3);
    assert!(MapElites::new(ok.clone(), grid(), 1).is_ok());
    assert!(bad(MapElitesConfig {
        batch_size: 0,
        ..ok.clone()
    }));
    assert!(bad(MapElitesConfig {
        budget: 0,
        ..ok.clone()
    }));
    assert!(bad(MapElitesConfig {
        bounds: vec![(1.0, 0.0); 3],
        ..ok.clone()
    }));
    assert!(bad(MapElitesConfig {
        bounds: vec![],
        ..ok.clone()
    }));
    assert!(bad(MapElitesConfig {
        variation: Variation::Gaussian { sigma: -1.0 },
        ..ok.clone()
    }));
    assert!(bad(MapElitesConfig {
        variation: Variation::Qdpy {
            init_pb: 1.5,
            mut_pb: 0.2,
            eta: 20.0
        },
        ..ok.clone()
    }));
    // archive genome length mismatch
    let mut a = grid();
    a.add(&[0.1, 0.2], 0.5, &[0.5, 0.5], 1).unwrap();
    assert!(matches!(
        MapElites::new(ok, a, 1),
        Err(OptimError::InvalidConfig {
            field: "archive",
            ..
        })
    ));

    let c = CmaEsConfig::new(vec![0.0; 3], 1.0, 100);
    assert!(CmaEs::new(c.clone(), 1).is_ok());
    let cbad =
        |cfg: CmaEsConfig| matches!(CmaEs::new(cfg, 1), Err(OptimError::InvalidConfig { .. }));
    assert!(cbad(CmaEsConfig { n: 4, ..c.clone() }));
    assert!(cbad(CmaEsConfig {
        sigma0: 0.0,
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        lambda: Some(1),
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        lambda: Some(usize::MAX),
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        ipop_factor: 1e9,
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        max_evaluations: 0,
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        bounds: Some(vec![(0.0, 1.0); 2]),
        ..c.clone()
    }));
    assert!(cbad(CmaEsConfig {
        bounds: Some(vec![(1.0, 0.0); 3]),
        ..c.clone()
    }));

    let m = CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 3], 0.1, 100);
    assert!(CmaMe::new(m.clone(), grid(), 1).is_ok());
    let mbad = |cfg: CmaMeConfig| {
        matches!(
            CmaMe::new(cfg, grid(), 1),
            Err(OptimError::InvalidConfig { .. })
        )
    };
    assert!(mbad(CmaMeConfig {
        batch_size: 0,
        ..m.clone()
    }));
    assert!(mbad(CmaMeConfig {
        budget: 0,
        ..m.clone()
    }));
    assert!(mbad(CmaMeConfig {
        x0: vec![2.0; 3],
        ..m.clone()
    }));
    assert!(mbad(CmaMeConfig {
        bounds: Some(vec![(0.5, 0.1); 3]),
        ..m
    }));
}

fn tell_errors_leave_state_unchanged<O: Optimizer + Clone + PartialEqState>(mut opt: O, k: usize) {
    assert_eq!(opt.tell(&ok_results(k)), Err(OptimError::TellWithoutAsk));
    let batch = opt.ask().unwrap();
    assert_eq!(batch.len(), k);
    assert_eq!(
        opt.ask().unwrap(),
        batch,
        "ask() again returns the pending batch"
    );
    let before = opt.clone();
    assert!(matches!(
        opt.tell(&ok_results(k - 1)),
        Err(OptimError::ResultCount { .. })
    ));
    let mut r = ok_results(k);
    r[3].fitness = f64::NAN;
    assert!(matches!(
        opt.tell(&r),
        Err(OptimError::NonFiniteFitness { index: 3, .. })
    ));
    if opt.archive().is_some() {
        let mut r = ok_results(k);
        r[2].descriptor = vec![0.5];
        assert!(matches!(
            opt.tell(&r),
            Err(OptimError::DescriptorLength { index: 2, .. })
        ));
        let mut r = ok_results(k);
        r[2].descriptor = vec![0.5, f64::INFINITY];
        assert!(matches!(
            opt.tell(&r),
            Err(OptimError::NonFiniteDescriptor { index: 2, .. })
        ));
    }
    assert!(opt.same_state(&before));
    assert_eq!(opt.ask().unwrap(), batch);
    opt.tell(&ok_results(k)).unwrap();
    assert_eq!(opt.evaluations(), k as u64);
    // The failed tells changed nothing that is not visible through accessors either (RNG,
    // evolution paths, emitters): a twin that never saw them tells the same results, ends in
    // the same state and asks the same next batch.
    let mut twin = before;
    twin.tell(&ok_results(k)).unwrap();
    assert!(opt.same_state(&twin));
    assert_eq!(opt.ask().unwrap(), twin.ask().unwrap());
}

#[test]
fn same_state_sees_the_cma_es_distribution() {
    // The check above must be able to fail: one successful tell moves mean, σ and C.
    let c = CmaEsConfig {
        lambda: Some(20),
        ..CmaEsConfig::new(vec![0.0; 3], 1.0, 100)
    };
    let mut es = CmaEs::new(c, 1).unwrap();
    let fresh = es.clone();
    assert!(es.same_state(&fresh));
    let xs = es.ask().unwrap();
    let rs: Vec<Evaluated> = xs
        .iter()
        .map(|x| Evaluated::new(x.iter().map(|v| v * v).sum(), vec![]))
        .collect();
    es.tell(&rs).unwrap();
    assert_eq!(es.covariance().len(), 9);
    assert_ne!(es.mean(), fresh.mean());
    assert_ne!(es.sigma(), fresh.sigma());
    assert_ne!(es.covariance(), fresh.covariance());
    assert!(!es.same_state(&fresh));
}

trait PartialEqState {
    fn same_state(&self, other: &Self) -> bool;
}

/// What every optimiser exposes: evaluations, best-so-far and the archive.
fn same_common<T: Optimizer>(a: &T, b: &T) -> bool {
    a.evaluations() == b.evaluations() && a.best() == b.best() && a.archive() == b.archive()
}

impl PartialEqState for MapElites {
    fn same_state(&self, other: &Self) -> bool {
        same_common(self, other) && self.last_added() == other.last_added()
    }
}

impl PartialEqState for CmaMe {
    fn same_state(&self, other: &Self) -> bool {
        same_common(self, other) && self.restarts() == other.restarts()
    }
}

/// CMA-ES also compares its search distribution, bit for bit: mean, σ, C, and the generation.
impl PartialEqState for CmaEs {
    fn same_state(&self, other: &Self) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        same_common(self, other)
            && bits(self.mean()) == bits(other.mean())
            && self.sigma().to_bits() == other.sigma().to_bits()
            && bits(self.covariance()) == bits(other.covariance())
            && self.generation() == other.generation()
            && self.restarts() == other.restarts()
    }
}

#[test]
fn tell_errors_are_typed_and_harmless() {
    tell_errors_leave_state_unchanged(
        MapElites::new(MapElitesConfig::paper(3), grid(), 1).unwrap(),
        20,
    );
    let c = CmaEsConfig {
        lambda: Some(20),
        ..CmaEsConfig::new(vec![0.0; 3], 1.0, 100)
    };
    tell_errors_leave_state_unchanged(CmaEs::new(c, 1).unwrap(), 20);
    let m = CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 3], 0.1, 100);
    tell_errors_leave_state_unchanged(CmaMe::new(m, grid(), 1).unwrap(), 20);
}

#[test]
fn ask_after_budget_is_an_error_and_last_batch_is_shortened() {
    let cfg = MapElitesConfig {
        budget: 30,
        ..MapElitesConfig::paper(2)
    };
    let mut me = MapElites::new(cfg, grid(), 3).unwrap();
    let b = me.ask().unwrap();
    me.tell(&ok_results(b.len())).unwrap();
    let b = me.ask().unwrap();
    assert_eq!(b.len(), 10);
    me.tell(&ok_results(10)).unwrap();
    assert!(me.is_done());
    assert_eq!(me.ask(), Err(OptimError::Done));
}

#[test]
fn bounds_whose_width_overflows_are_rejected() {
    // (-1e308, 1e308) is finite with lo < hi, but hi - lo = +inf: uniform draws would be ±inf.
    let wide = vec![(-1e308, 1e308); 3];
    let is_bounds_error = |r: Result<(), OptimError>| matches!(r, Err(OptimError::InvalidConfig { field: "bounds", reason }) if reason.contains("overflows"));
    let me = MapElitesConfig {
        bounds: wide.clone(),
        ..MapElitesConfig::paper(3)
    };
    assert!(is_bounds_error(me.validate()));
    assert!(is_bounds_error(MapElites::new(me, grid(), 1).map(|_| ())));
    let es = CmaEsConfig {
        bounds: Some(wide.clone()),
        ..CmaEsConfig::new(vec![0.0; 3], 1.0, 100)
    };
    assert!(is_bounds_error(CmaEs::new(es, 1).map(|_| ())));
    let cm = CmaMeConfig {
        x0: vec![0.0; 3],
        ..CmaMeConfig::pyribs_default(wide, 0.1, 100)
    };
    assert!(is_bounds_error(CmaMe::new(cm, grid(), 1).map(|_| ())));
    // the widest box that still has a finite width is fine
    let ok = MapElitesConfig {
        bounds: vec![(-8e307, 8e307); 3],
        ..MapElitesConfig::paper(3)
    };
    let mut m = MapElites::new(ok, grid(), 1).unwrap();
    let b = m.ask().unwrap();
    assert!(b.iter().flatten().all(|g| g.is_finite()));
    m.tell(&ok_results(b.len())).unwrap();
}

fn non_finite(batch: &[Vec<f64>]) -> bool {
    batch.iter().flatten().any(|g| !g.is_finite())
}

/// A batch bit for bit (NaN == NaN).
fn bits(batch: &[Vec<f64>]) -> Vec<Vec<u64>> {
    batch
        .iter()
        .map(|g| g.iter().map(|x| x.to_bits()).collect())
        .collect()
}

/// A batch holding a non-finite genome is a typed error at `tell()`, the state unchanged, and
/// telling it again gives the same error (no panic anywhere).
fn non_finite_genomes_are_a_typed_error<O: Optimizer + Clone + PartialEqState>(mut opt: O) {
    let batch = opt.ask().unwrap();
    assert!(
        non_finite(&batch),
        "the setting must produce a non-finite gene"
    );
    let before = opt.clone();
    for _ in 0..2 {
        assert!(matches!(
            opt.tell(&ok_results(batch.len())),
            Err(OptimError::Archive(ArchiveError::NonFiniteGenome { .. }))
        ));
        assert!(opt.same_state(&before));
        assert_eq!(bits(&opt.ask().unwrap()), bits(&batch));
    }
}

#[test]
fn non_finite_samples_never_panic_in_tell() {
    // MAP-Elites resumed on an archive whose elite lies outside the box: with a non-integer η
    // the bounded polynomial mutation takes a fractional power of a negative number (NaN).
    let mut a = grid();
    a.add(&[2.0, 2.0, 2.0], 0.5, &[0.5, 0.5], 1).unwrap();
    let cfg = MapElitesConfig {
        variation: Variation::Qdpy {
            init_pb: 0.0,
            mut_pb: 1.0,
            eta: 0.5,
        },
        ..MapElitesConfig::paper(3)
    };
    non_finite_genomes_are_a_typed_error(MapElites::new(cfg, a, 1).unwrap());

    // CMA-ES without bounds, with an attached archive, whose samples overflow.
    let c = CmaEsConfig {
        lambda: Some(20),
        ..CmaEsConfig::new(vec![f64::MAX; 3], f64::MAX, 100)
    };
    let es = CmaEs::new(c, 1).unwrap().with_archive(grid()).unwrap();
    non_finite_genomes_are_a_typed_error(es);

    // CMA-ME without bounds, likewise.
    let m = CmaMeConfig {
        bounds: None,
        x0: vec![f64::MAX; 3],
        sigma0: f64::MAX,
        ..CmaMeConfig::pyribs_default(vec![(0.0, 1.0); 3], 0.1, 100)
    };
    non_finite_genomes_are_a_typed_error(CmaMe::new(m, grid(), 1).unwrap());
}

#[test]
fn protocols_return_typed_errors() {
    use optim::protocols::{cma_protocol, qd_arm_protocol, ProtocolError, QdAlgo};
    assert_eq!(
        cma_protocol("ackley", 5, Some(20), 1),
        Err(ProtocolError::UnknownFunction("ackley".into()))
    );
    assert!(matches!(
        cma_protocol("sphere", 0, Some(20), 1),
        Err(ProtocolError::Optim(OptimError::InvalidConfig { .. }))
    ));
    assert!(matches!(
        cma_protocol("sphere", 2, Some(1), 1),
        Err(ProtocolError::Optim(OptimError::InvalidConfig {
            field: "lambda",
            ..
        }))
    ));
    assert!(cma_protocol("sphere", 2, Some(20), 1).unwrap().success);
    assert_eq!(
        qd_arm_protocol(QdAlgo::QdpyMe, 10, 1, &[]),
        Err(ProtocolError::NoCheckpoints)
    );
    assert!(matches!(
        qd_arm_protocol(QdAlgo::CmaMe, 0, 1, &[100]),
        Err(ProtocolError::Optim(OptimError::Archive(
            ArchiveError::ZeroBins { .. }
        )))
    ));
    assert!(matches!(
        qd_arm_protocol(QdAlgo::GaussianMe, 10, 1, &[0]),
        Err(ProtocolError::Optim(OptimError::InvalidConfig {
            field: "budget",
            ..
        }))
    ));
    assert_eq!(
        qd_arm_protocol(QdAlgo::QdpyMe, 10, 1, &[40]).unwrap().len(),
        1
    );
}
