//! The benchmark flight, shared by `benches/closed_loop.rs` and `examples/flight_digest.rs` (the
//! bit-identity and instruction-count tool must fly exactly what the benchmark times).
use it2fpid::control::{GeometricGains, VelocityCommand, VelocityController, VelocitySteps};
use it2fpid::sim::{SimConfig, Simulator};
use it2fpid::uav::{State, Y6Params, Y6};
use nalgebra::Vector3;

/// Simulated time of the benchmark flight \[s\].
pub const FLIGHT: f64 = 60.0;

/// The default Y6 and geometric controller at `config`, log buffers sized for [`FLIGHT`]; hover
/// at the origin; a step schedule of velocity commands (a change every 10 s).
pub fn setup(config: SimConfig) -> (Simulator, State, VelocitySteps) {
    let v = Y6::new(Y6Params::default()).unwrap();
    let c = VelocityController::new(&v, GeometricGains::for_vehicle(v.params())).unwrap();
    let mut sim = Simulator::new(v, c, config).unwrap();
    sim.reserve(FLIGHT).unwrap();
    let x0 = State {
        rotor_speeds: sim.vehicle().hover_rotor_speeds().unwrap(),
        ..State::default()
    };
    let steps = VelocitySteps::new(
        vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0],
        vec![
            VelocityCommand::new(Vector3::new(1.0, 0.0, 0.0), 0.0),
            VelocityCommand::new(Vector3::new(0.0, 2.0, 0.5), 0.5),
            VelocityCommand::new(Vector3::new(-3.0, -1.0, -0.5), 0.0),
            VelocityCommand::new(Vector3::new(0.0, 0.0, 1.0), -0.5),
            VelocityCommand::new(Vector3::new(5.0, 5.0, 0.0), 0.0),
            VelocityCommand::default(),
        ],
    )
    .unwrap();
    (sim, x0, steps)
}
