//! Development probe: passive drop, gait 7, timings.
use sim_core::*;
use std::time::Instant;

fn main() {
    let shape = Shape::biped();
    let flat = Terrain::parse("flat").unwrap();
    let cfg5 = EvalConfig { duration_s: 5.0, trace_every: Some(1), ..Default::default() };
    let g0 = Genome::new(vec![0.0; 5], &shape).unwrap();
    match evaluate(&g0, &flat, &cfg5) {
        Ok(e) => {
            let tr = e.trace.as_ref().unwrap();
            for k in [0usize, 1, 2, 10, 30, 60, 120, 300] {
                let f = &tr.frames[k.min(tr.frames.len() - 1)];
                println!("t={:.4} top-mid y={:.5} area={:.5} centre y {:.5}", f.t_s, f.voxels[2].centre[1], f.voxels[2].area_ratio, f.centre[1]);
            }
            println!("passive dx {:.6} steps {}", e.delta_x, e.steps);
        }
        Err(e) => println!("passive err {e}"),
    }
    let g7 = Genome::new(vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145], &shape).unwrap();
    let cfg = EvalConfig::default();
    for t in PAPER_TERRAINS {
        let terr = Terrain::parse(t).unwrap();
        let st = Instant::now();
        let r = evaluate(&g7, &terr, &cfg);
        let el = st.elapsed();
        match r {
            Ok(e) => println!("{t}: dx {:.3} squish {:.4} wobble {:.4} steps {} {:.2} ms", e.delta_x, e.squish, e.wobble, e.steps, el.as_secs_f64() * 1e3),
            Err(e) => println!("{t}: err {e}"),
        }
    }
    // full contraction
    let gc = Genome::new(vec![1.0, 0.0, 0.25, 0.25, 0.25], &shape).unwrap();
    let cfgc = EvalConfig { duration_s: 5.0, trace_every: Some(60), ..Default::default() };
    let e = evaluate(&gc, &flat, &cfgc).unwrap();
    let f = e.trace.unwrap().frames.last().unwrap().clone();
    println!("contracted area ratios {:?} control {}", f.voxels.iter().map(|v| v.area_ratio).collect::<Vec<_>>(), f.voxels[0].control);
}
