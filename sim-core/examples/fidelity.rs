//! Fidelity report: our speeds vs 2D-VSR-Sim v1.2.1 on the 20 reference genomes × 6 terrains
//! (`cargo run --release -p sim-core --example fidelity [-- -v]`).
use sim_core::*;
use std::time::Instant;
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..v.len()).collect();
    idx.sort_by(|&a, &b| v[a].partial_cmp(&v[b]).unwrap());
    let mut r = vec![0.0; v.len()];
    for (k, &i) in idx.iter().enumerate() {
        r[i] = k as f64;
    }
    r
}
fn spearman(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = a.len() as f64;
    let ma = ra.iter().sum::<f64>() / n;
    let mb = rb.iter().sum::<f64>() / n;
    let mut c = 0.0;
    let mut va = 0.0;
    let mut vb = 0.0;
    for i in 0..a.len() {
        c += (ra[i] - ma) * (rb[i] - mb);
        va += (ra[i] - ma).powi(2);
        vb += (rb[i] - mb).powi(2);
    }
    c / (va * vb).sqrt()
}
fn main() {
    let shape = Shape::biped();
    let cfg = EvalConfig::default();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/2dvsrsim/paper_terrains_dev.csv"
    ))
    .expect("reference data");
    for t in PAPER_TERRAINS {
        let terr = Terrain::parse(t).unwrap();
        let (mut ours, mut refs, mut ratios) = (vec![], vec![], vec![]);
        let (mut sq, mut wb) = (vec![], vec![]);
        let mut tt = 0.0;
        for line in text.lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            if f[0] != t {
                continue;
            }
            let g: Vec<f64> = f[1..6].iter().map(|x| x.parse().unwrap()).collect();
            let rs: f64 = f[7].parse().unwrap();
            let g = Genome::new(g, &shape).unwrap();
            let st = Instant::now();
            let e = evaluate(&g, &terr, &cfg);
            tt += st.elapsed().as_secs_f64();
            match e {
                Ok(e) => {
                    ours.push(e.fitness);
                    refs.push(rs);
                    ratios.push(e.fitness / rs);
                    sq.push((e.squish, f[8].parse::<f64>().unwrap()));
                    wb.push((e.wobble, f[9].parse::<f64>().unwrap()));
                }
                Err(e) => println!("  {t} error {e}"),
            }
        }
        ratios.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let med = ratios[ratios.len() / 2];
        let mo = {
            let mut o = ours.clone();
            o.sort_by(|a, b| a.partial_cmp(b).unwrap());
            o[o.len() / 2]
        };
        let mr = {
            let mut o = refs.clone();
            o.sort_by(|a, b| a.partial_cmp(b).unwrap());
            o[o.len() / 2]
        };
        let sqa: Vec<f64> = sq.iter().map(|x| x.0).collect();
        let sqb: Vec<f64> = sq.iter().map(|x| x.1).collect();
        let wba: Vec<f64> = wb.iter().map(|x| x.0).collect();
        let wbb: Vec<f64> = wb.iter().map(|x| x.1).collect();
        println!("{t:13} rho {:.3} median ratio {:.3} median speeds ours {:.3} ref {:.3}  squish rho {:.2} wobble rho {:.2}  {:.2} ms/eval", spearman(&ours, &refs), med, mo, mr, spearman(&sqa,&sqb), spearman(&wba,&wbb), tt/20.0*1e3);
        if std::env::args().any(|a| a == "-v") {
            for i in 0..ours.len() {
                println!(
                    "   {:.3} {:.3}  sq {:.3} {:.3} wb {:.4} {:.4}",
                    ours[i], refs[i], sq[i].0, sq[i].1, wb[i].0, wb[i].1
                );
            }
        }
    }
}
