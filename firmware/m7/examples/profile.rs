//! Host profiling helper: runs one case of [`aerolink_m7::CASES`] (index from the first
//! argument, default 0) for the warm-up and timed steps, e.g. under
//! `valgrind --tool=callgrind` to see where a step's instructions go.
use aerolink_m7::{Runner, CASES, TIMED_STEPS, WARMUP_STEPS};

fn main() {
    let index: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0);
    let Some(case) = CASES.get(index) else {
        eprintln!("case index 0..{}", CASES.len());
        std::process::exit(2);
    };
    let mut runner = Runner::new(case).unwrap_or_else(|e| panic!("controller: {e:?}"));
    let mut lambda_sum = 0.0;
    for _ in 0..WARMUP_STEPS + TIMED_STEPS {
        let command = runner
            .step(&mut |_| {})
            .unwrap_or_else(|e| panic!("step: {e:?}"));
        lambda_sum += command.lambda.iter().sum::<f64>();
    }
    println!("{}/{}: Σλ = {lambda_sum}", case.method_name, case.pose_name);
}
