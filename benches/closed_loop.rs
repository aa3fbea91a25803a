//! 60 s closed-loop Y6 flight: 1 kHz RK4 physics, 1 kHz geometric controller, 100 Hz
//! velocity source (step schedule), 100 Hz logging. Target: < 12 ms per flight
//! (>= 5000x real time) on one core.
//!
//! Run: `CARGO_TARGET_DIR=target cargo bench --bench closed_loop`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use it2fpid::control::{Setpoint, VelocityCommand};
use it2fpid::sim::SimConfig;
use nalgebra::Vector3;

mod common;
use common::{setup, FLIGHT};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop");
    g.measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(60_000)); // physics steps per flight
    for (name, attitude_dt) in [("flight_60s_att1kHz", 1e-3), ("flight_60s_att500Hz", 2e-3)] {
        let (mut sim, x0, mut steps) = setup(SimConfig {
            attitude_dt,
            ..SimConfig::default()
        });
        g.bench_function(name, |b| {
            b.iter(|| {
                let log = sim
                    .run(&mut steps, black_box(&x0), black_box(FLIGHT))
                    .unwrap();
                black_box(log.position[log.position.len() - 1])
            })
        });
    }
    g.finish();

    // Per-component costs, to see where the flight time goes.
    let (sim, x0, _) = setup(SimConfig::default());
    let cmd = VelocityCommand::new(Vector3::new(1.0, -0.5, 0.2), 0.3);
    let w = sim.controller().command(&x0, &cmd);
    let decay = sim.vehicle().motor_decay(1e-3);
    c.bench_function("physics_step", |b| {
        let mut s = x0.clone();
        b.iter(|| {
            sim.vehicle().step_with(&mut s, black_box(&w), &decay);
            s.velocity[0]
        })
    });
    let sp = Setpoint::new(cmd);
    c.bench_function("controller_command", |b| {
        b.iter(|| sim.controller().command_at(black_box(&x0), black_box(&sp)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
