//! Real-time factor of the simulator: simulated seconds per wall second at 1 ms physics steps,
//! for DRAGON-like robots of N = 2, 4, 6, 8 links (`RobotParams::dragon_like`), each stepping
//! 100 ms with gravity, rotors and servos on (controller held, sensors read at 40 Hz).
//! Criterion reports the throughput in physics steps per second; × 1 ms it is the real-time
//! factor.

use aerolink_core::multilink::{JointAngles, RobotModel, RobotParams};
use aerolink_sim::{
    ActuatorCommand, HoldController, InitialState, SimConfig, SimObserver, Simulation,
};
use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};

const STEPS: u64 = 100;

fn simulation<const N: usize>() -> (Simulation<N>, HoldController<N>) {
    let model = RobotModel::new(RobotParams::<N>::dragon_like()).expect("valid model");
    let hover = model.total_mass() * model.gravity() / N as f64;
    let q = JointAngles::<N>::default();
    let initial = InitialState {
        q,
        lambda: [hover; N],
        ..InitialState::default()
    };
    let sim = Simulation::with_initial_state(model, SimConfig::default(), &initial).expect("sim");
    let mut command = ActuatorCommand::at_joints(q);
    command.lambda = [hover; N];
    (sim, HoldController { command })
}

fn bench_n<const N: usize>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
) {
    c.bench_with_input(BenchmarkId::from_parameter(N), &N, |b, _| {
        b.iter_batched(
            simulation::<N>,
            |(mut sim, mut controller)| {
                let mut observers: [&mut dyn SimObserver<N>; 0] = [];
                sim.run(STEPS as f64 * 1e-3, &mut controller, &mut observers)
                    .expect("run")
            },
            BatchSize::LargeInput,
        )
    });
}

fn realtime(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim_100_steps_of_1ms");
    group.throughput(Throughput::Elements(STEPS));
    group.sample_size(20);
    bench_n::<2>(&mut group);
    bench_n::<4>(&mut group);
    bench_n::<6>(&mut group);
    bench_n::<8>(&mut group);
    group.finish();
}

criterion_group!(benches, realtime);
criterion_main!(benches);
