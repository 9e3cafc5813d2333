use sim_core::*;
fn main() {
    let shape = Shape::biped();
    let flat = Terrain::parse("flat").unwrap();
    let mut cfg = EvalConfig { duration_s: 0.3, trace_every: Some(1), ..Default::default() };
    cfg.preset.max_body_speed_mps = 100.0;
    let g7 = Genome::new(vec![0.8708, 0.7708, 0.1789, 0.0995, 0.4145], &shape).unwrap();
    let e = evaluate(&g7, &flat, &cfg).unwrap();
    for f in e.trace.unwrap().frames.iter().take(8) {
        let v = &f.voxels[0];
        println!("t={:.6} v0 c=({:.6},{:.6}) ar={:.6} corners {:?} u={}", f.t_s, v.centre[0]+12.0+4.5-4.5+1.0-1.0, v.centre[1], v.area_ratio, v.corners.iter().map(|c| [(c[0]*1e6).round()/1e6 + 15.5, (c[1]*1e6).round()/1e6]).collect::<Vec<_>>(), v.control);
    }
}
