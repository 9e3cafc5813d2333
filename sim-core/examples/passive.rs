//! Passive drift on each terrain and mirror-pair speed ratios on flat (development check).
use sim_core::*;
fn main() {
    let s = Shape::biped();
    let cfg = EvalConfig::default();
    for t in PAPER_TERRAINS {
        let e = evaluate(
            &Genome::new(vec![0.0; 5], &s).expect("genome"),
            &Terrain::parse(t).expect("terrain"),
            &cfg,
        )
        .expect("stable");
        print!("{t} {:.5}  ", e.delta_x);
    }
    println!();
    let flat = Terrain::parse("flat").expect("terrain");
    let mut ratios = vec![];
    for g0 in [0.03, 0.05, 0.08, 0.3, 0.9] {
        for g1 in [0.2, 0.4, 0.6] {
            for ph in [[0.0, 0.25, 0.5], [0.1, 0.3, 0.6], [0.9, 0.7, 0.45]] {
                let g = Genome::new(vec![g0, g1, ph[0], ph[1], ph[2]], &s).expect("genome");
                let a = evaluate(&g, &flat, &cfg).expect("stable");
                let b = evaluate(&g.mirrored(), &flat, &cfg).expect("stable");
                ratios.push(a.fitness / b.fitness);
            }
        }
    }
    ratios.sort_by(|a, b| a.total_cmp(b));
    let within = ratios.iter().filter(|r| (0.75..=1.33).contains(*r)).count();
    println!(
        "mirror: median {:.3} within {}/{} range {:.3}-{:.3}",
        ratios[ratios.len() / 2],
        within,
        ratios.len(),
        ratios[0],
        ratios[ratios.len() - 1]
    );
}
