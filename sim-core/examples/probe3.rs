use sim_core::*;
fn main() {
    let shape = Shape::biped();
    let mut cfg = EvalConfig::default();
    cfg.preset.max_body_speed_mps = 1000.0;
    let genes = std::fs::read_to_string("/work/shared/reference/2dvsrsim/genes.txt").unwrap();
    for t in ["flat", "spiky"] {
        let terr = Terrain::parse(t).unwrap();
        for line in genes.lines().take(20) {
            let g: Vec<f64> = line.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let g = Genome::new(g, &shape).unwrap();
            let mut sim = Simulation::new(&g, &terr, &cfg).unwrap();
            let mut vmax: f64 = 0.0; let mut vc: f64 = 0.0; let mut pen: f64 = -1.0;
            let mut last = sim.centre();
            let mut err = None;
            while sim.time_s() < 25.0 {
                if let Err(e) = sim.step() { err = Some(e); break; }
                let w = sim.world();
                for b in &w.bodies[..w.dynamic_body_count()] { vmax = vmax.max((b.vel[0].powi(2)+b.vel[1].powi(2)).sqrt()); }
                let c = sim.centre();
                vc = vc.max(((c[0]-last[0]).powi(2)+(c[1]-last[1]).powi(2)).sqrt()/ (1.0/60.0));
                last = c;
                pen = pen.max(sim.max_vertical_penetration());
            }
            println!("{t} {line}: body vmax {vmax:.2} centre vmax {vc:.2} pen {pen:.3} err {err:?}");
        }
    }
}
