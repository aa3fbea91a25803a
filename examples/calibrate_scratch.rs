use it2fpid::sim::study::*;
use it2fpid::sim::Cancel;
fn main() {
    let budget: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(200);
    let seed: u64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    let t = std::time::Instant::now();
    let o = CalibrationOptions {
        budget,
        seed,
        robustness_samples: 20,
        ..Default::default()
    };
    let c = calibrate(
        &FlightSpec::default(),
        &CalibrationSpace::default(),
        &o,
        &Cancel::new(),
    )
    .unwrap();
    println!(
        "{:.1} s, evals {}",
        t.elapsed().as_secs_f64(),
        c.evaluations
    );
    println!("objective {:.4} setup {:?}", c.objective, c.setup);
    for (i, s) in c.table.iter().enumerate() {
        println!("PS-{} {:?}", i + 1, s);
    }
    for (n, e) in ENTRIES.iter().zip(c.relative_error) {
        println!("{n}: {e:?}");
    }
    println!("claims {:?}", c.claims);
    for r in &c.robustness {
        println!("{:?}", r);
    }
}
