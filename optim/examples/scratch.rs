use optim::protocols::*;
use optim::stats::median;
fn main() {
    let seeds: u64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(10);
    for algo in [QdAlgo::QdpyMe, QdAlgo::CmaMe] {
        for bins in [10, 100] {
            let t = std::time::Instant::now();
            let r: Vec<_> = (1..=seeds).map(|s| qd_arm_protocol(algo, bins, s, &[2000, 20000])).collect();
            let a: Vec<f64> = r.iter().map(|v| v[0].qd_score).collect();
            let b: Vec<f64> = r.iter().map(|v| v[1].qd_score).collect();
            let c: Vec<f64> = r.iter().map(|v| v[1].coverage).collect();
            println!("{algo:?} {bins}: 2000 {:.2} 20000 {:.2} cov {:.3} {:?}", median(&a), median(&b), median(&c), t.elapsed());
        }
    }
}
