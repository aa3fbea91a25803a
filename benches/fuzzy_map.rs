//! Throughput of the fuzzy map: the Table I closed form over slices and the general exact
//! Karnik-Mendel system, on 1e6 points of [-1.2, 1.2]^2 (a fixed LCG, so every run sees the same
//! data), at every CPU dispatch level this machine has (`baseline` = the portable x86-64 build,
//! SSE2; `v2` SSE4.2; `v3` AVX2; `v4` AVX-512; see rust/simd.rs). `cargo bench --bench
//! fuzzy_map`; criterion reports elements per second. `karnik_mendel_scalar` is the one-point
//! `FuzzySystem::evaluate` in a loop.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use it2fpid::fuzzy::{closed_form, Fou, FuzzySystem};
use it2fpid::simd::Level;
use std::hint::black_box;

fn points(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.4 - 1.2
    };
    let s1 = (0..n).map(|_| next()).collect();
    let s2 = (0..n).map(|_| next()).collect();
    (s1, s2)
}

fn bench(c: &mut Criterion) {
    let n = 1_000_000;
    let (s1, s2) = points(n);
    let mut out = vec![0.0; n];
    let mut group = c.benchmark_group("fuzzy_map_1e6");
    group.throughput(Throughput::Elements(n as u64));
    group.sample_size(30);
    let fou = Fou::new(0.5, 0.5).unwrap();
    let system = FuzzySystem::table1(fou);
    for level in Level::available() {
        group.bench_function(BenchmarkId::new("closed_form", level.name()), |b| {
            b.iter(|| {
                closed_form::fuzzy_map_slice_at(
                    level,
                    black_box(&s1),
                    black_box(&s2),
                    fou,
                    &mut out,
                )
            })
        });
        group.bench_function(BenchmarkId::new("karnik_mendel", level.name()), |b| {
            b.iter(|| system.evaluate_slice_at(level, black_box(&s1), black_box(&s2), &mut out))
        });
    }
    // one point at a time: the scalar `evaluate` (sorting four rules, then `km_sorted`), the path
    // of the Python scalar calls and of partitions too large for the batch tables
    group.bench_function("karnik_mendel_scalar", |b| {
        b.iter(|| {
            for ((o, &x), &y) in out.iter_mut().zip(&s1).zip(&s2) {
                *o = system.evaluate(black_box(x), black_box(y));
            }
        })
    });
    // the FOU changes the branch mix, not the work: two more at the selected level
    for alpha in [0.3, 0.9] {
        let fou = Fou::new(alpha, alpha).unwrap();
        group.bench_with_input(BenchmarkId::new("closed_form", alpha), &fou, |b, &fou| {
            b.iter(|| closed_form::fuzzy_map_slice(black_box(&s1), black_box(&s2), fou, &mut out))
        });
        let system = FuzzySystem::table1(fou);
        group.bench_with_input(
            BenchmarkId::new("karnik_mendel", alpha),
            &system,
            |b, system| b.iter(|| system.evaluate_slice(black_box(&s1), black_box(&s2), &mut out)),
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
