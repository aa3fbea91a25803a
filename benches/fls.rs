//! The `exact` type reducer against Karnik-Mendel (`km`) and its enhanced form (`ekm`), for 8
//! to 256 firing rules: `cargo bench --bench fls`. Random firing intervals (a fixed LCG, so
//! every run sees the same data; the largest upper degree in [1/2, 1), so that no reducer
//! rescales), crisp consequents on [-1, 1]. Two groups of reducers: `sorted`, on rules already
//! sorted by consequent (`reduce_sorted`, as a TSK system reduces each point once it has
//! sorted its rules), and `reduce`, the public call that validates, leaves out the rules that
//! do not fire and sorts. Every reducer's interval is checked against `exact` first.
//!
//! A third group, `fls_tsk`, evaluates a whole system over 4,096 points (`Tsk::evaluate_into`):
//! the `gauss3x3` system of `benches/bench_fls.py` (two inputs, three Gaussian sets of
//! uncertain sigma each, nine first-order rules, product t-norm) with each reducer.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use it2fpid::fls::reducers::{reduce, reduce_sorted, Reducer};
use it2fpid::fls::system::Outputs;
use it2fpid::fls::{Input, It2Set, TNorm, Tsk};
use it2fpid::fuzzy::type_reduction::Firing;
use std::hint::black_box;

const RULES: [usize; 6] = [8, 16, 32, 64, 128, 256];
const REDUCERS: [(&str, Reducer); 3] = [
    ("exact", Reducer::Exact),
    ("km", Reducer::Km),
    ("ekm", Reducer::Ekm),
];

struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` rules: lower, upper, consequent.
fn rules(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut g = Lcg(seed);
    let (mut lo, mut up, mut c) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        let (a, b) = (g.uniform(), g.uniform());
        lo.push(a.min(b));
        up.push(a.max(b).max(1e-3));
        c.push(2.0 * g.uniform() - 1.0);
    }
    up[0] = 0.99;
    (lo, up, c)
}

fn sorted(lo: &[f64], up: &[f64], c: &[f64]) -> Vec<Firing> {
    let mut r: Vec<Firing> = (0..c.len())
        .map(|i| Firing {
            lower: lo[i],
            upper: up[i],
            consequent: c[i],
        })
        .collect();
    r.sort_by(|a, b| a.consequent.total_cmp(&b.consequent));
    r
}

fn bench(cr: &mut Criterion) {
    let mut g_sorted = cr.benchmark_group("fls_reduce_sorted");
    for n in RULES {
        let (lo, up, c) = rules(n, 0x2545_f491_4f6c_dd1d ^ n as u64);
        let exact = reduce(Reducer::Exact, &lo, &up, &c, &c).unwrap();
        for (name, red) in REDUCERS {
            let out = reduce(red, &lo, &up, &c, &c).unwrap();
            assert!((out.y_l - exact.y_l).abs() <= 1e-12 && (out.y_r - exact.y_r).abs() <= 1e-12);
            let mut r = sorted(&lo, &up, &c);
            g_sorted.throughput(Throughput::Elements(n as u64));
            g_sorted.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| reduce_sorted(red, black_box(&mut r), None).unwrap())
            });
        }
    }
    g_sorted.finish();
    let mut g_reduce = cr.benchmark_group("fls_reduce");
    for n in RULES {
        let (lo, up, c) = rules(n, 0x2545_f491_4f6c_dd1d ^ n as u64);
        for (name, red) in REDUCERS {
            g_reduce.throughput(Throughput::Elements(n as u64));
            g_reduce.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| reduce(red, black_box(&lo), &up, &c, &c).unwrap())
            });
        }
    }
    g_reduce.finish();
}

/// `gauss3x3` of `benches/bench_fls.py`.
fn gauss3x3(reducer: Reducer) -> Tsk {
    let names = ["N", "Z", "P"];
    let sets: Vec<(String, It2Set)> = names
        .iter()
        .zip([-1.0, 0.0, 1.0])
        .map(|(n, c)| {
            let set = It2Set::gauss_uncertain_sigma(c, 0.3, 0.5).unwrap();
            (n.to_string(), set)
        })
        .collect();
    let input = |name: &str| Input {
        name: name.into(),
        sets: sets.clone(),
    };
    let mut rules = Vec::new();
    for (j, b) in names.iter().enumerate() {
        for (i, a) in names.iter().enumerate() {
            let k = 3 * j + i;
            let k0 = 0.1 * (k as f64 - 4.0);
            let k1 = 0.5 + 0.1 * (k % 3) as f64;
            let k2 = 0.2 - 0.05 * (k / 3) as f64;
            rules.push(format!(
                "if e is {a} and de is {b} then u = {k0} + {k1} e - {k2} de"
            ));
        }
    }
    let rules: Vec<&str> = rules.iter().map(|s| s.as_str()).collect();
    Tsk::from_text(
        vec![input("e"), input("de")],
        &rules,
        TNorm::Product,
        reducer,
    )
    .unwrap()
}

fn bench_tsk(cr: &mut Criterion) {
    const N: usize = 4096;
    let mut g = Lcg(7);
    let xs: Vec<f64> = (0..2 * N).map(|_| 2.0 * g.uniform() - 1.0).collect();
    let (mut l, mut r, mut y) = (vec![0.0; N], vec![0.0; N], vec![0.0; N]);
    let mut group = cr.benchmark_group("fls_tsk");
    group.throughput(Throughput::Elements(N as u64));
    for (name, red) in REDUCERS {
        let sys = gauss3x3(red);
        group.bench_function(BenchmarkId::new("gauss3x3", name), |b| {
            b.iter(|| {
                let out = Outputs {
                    y_l: &mut l,
                    y_r: &mut r,
                    y: &mut y,
                };
                sys.evaluate_into(black_box(&xs), red, out, &|| false)
                    .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_tsk);
criterion_main!(benches);
