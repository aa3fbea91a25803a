use it2fpid::sim::study::*;
fn main() {
    let spec = FlightSpec::default();
    let t = std::time::Instant::now();
    let mut fl = vec![];
    for _ in 0..10 {
        fl.push(fly(&spec).unwrap());
    }
    println!("flight {:.2} ms", t.elapsed().as_secs_f64() * 100.0);
    let ms = metric_choices();
    let t = std::time::Instant::now();
    for _ in 0..10 {
        for m in &ms {
            std::hint::black_box(fl[0].metrics_under(&m.spec));
        }
    }
    println!("36 metrics {:.2} ms", t.elapsed().as_secs_f64() * 100.0);
}
