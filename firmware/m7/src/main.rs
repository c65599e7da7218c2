//! Cortex-M7 firmware: runs aerolink-core's `FlightController::step` for every case of
//! [`aerolink_m7::CASES`] under QEMU (`mps2-an500`, `-icount shift=0`) and prints, through
//! semihosting, the SysTick calibration, one JSON line per case (instruction counts per step and
//! per stage, allocation iterations, peak stack) and every step's command as f64 bit patterns
//! (`cmd` lines), which the host check compares with the x86 step. Built with the feature `unit`
//! it instead measures the unit of cost, one 6×12 minimum-norm solve by Cholesky
//! ([`aerolink_m7::UnitSolve`]), which the host check divides every case by.
//!
//! Under `-icount shift=0` one instruction is one nanosecond of virtual time and SysTick (core
//! clock) ticks at a fixed rate; the firmware measures that rate with a loop of known length.
#![cfg_attr(target_os = "none", no_std)]
#![cfg_attr(target_os = "none", no_main)]

#[cfg(target_os = "none")]
mod m7 {
    use cortex_m::peripheral::syst::SystClkSource;
    use cortex_m::peripheral::SYST;
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};

    /// SysTick counts down over 24 bits.
    const SYST_MASK: u32 = 0x00FF_FFFF;
    /// Iterations of the two calibration loops (2 instructions per iteration).
    const CALIBRATION_SHORT: u32 = 100_000;
    const CALIBRATION_LONG: u32 = 1_100_000;

    fn now() -> u32 {
        SYST::get_current()
    }

    fn elapsed(start: u32, end: u32) -> u32 {
        start.wrapping_sub(end) & SYST_MASK
    }

    /// `n` iterations of `subs; bne`: exactly 2n instructions.
    #[inline(never)]
    fn known_loop(n: u32) {
        // SAFETY: register-only loop, no memory access.
        unsafe {
            core::arch::asm!(
                "1:",
                "subs {0}, {0}, #1",
                "bne 1b",
                inout(reg) n => _,
                options(nomem, nostack)
            );
        }
    }

    fn ticks_of_loop(n: u32) -> u32 {
        let t0 = now();
        known_loop(n);
        let t1 = now();
        elapsed(t0, t1)
    }

    fn instructions(ticks: u64, per_tick_milli: u64) -> u64 {
        (ticks * per_tick_milli + 500) / 1000
    }

    /// The `unit` image (feature `unit`).
    #[cfg(feature = "unit")]
    mod unit {
        use super::{elapsed, instructions, now};
        use aerolink_m7::UnitSolve;
        use cortex_m_semihosting::hprintln;

        /// Repetitions of the unit solve timed together (SysTick resolves 40 instructions).
        const UNIT_REPETITIONS: u64 = 100;

        /// Instructions of one [`UnitSolve::solve`], the mean of [`UNIT_REPETITIONS`] timed
        /// together; `None` if a solve fails or misses `A x = b`.
        #[inline(never)]
        fn unit_instructions(unit: &UnitSolve, per_tick_milli: u64) -> Option<u64> {
            let mut ok = true;
            let start = now();
            for _ in 0..UNIT_REPETITIONS {
                let x = core::hint::black_box(unit).solve();
                ok &= core::hint::black_box(x).is_some();
            }
            let end = now();
            let x = unit.solve()?;
            (ok && unit.residual(&x) <= 1e-9).then(|| {
                instructions(u64::from(elapsed(start, end)), per_tick_milli) / UNIT_REPETITIONS
            })
        }

        /// The `unit` image: prints the instructions of one [`UnitSolve::solve`]; whether it
        /// succeeded. A separate image, so that the solve's code does not change what the
        /// compiler inlines in the cases' image (a second call site of the core's kinematics cost
        /// every case ≈ 240 instructions a step).
        pub(super) fn report(per_tick_milli: u64) -> bool {
            let unit = UnitSolve::new()
                .ok()
                .and_then(|u| unit_instructions(&u, per_tick_milli));
            match unit {
                Some(u) => hprintln!(
                    "{{\"unit\":{{\"name\":\"min_norm_cholesky_6x12\",\"instructions\":{},\"repetitions\":{}}}}}",
                    u,
                    UNIT_REPETITIONS
                ),
                None => hprintln!(
                    "{{\"unit\":{{\"name\":\"min_norm_cholesky_6x12\",\"error\":\"solve failed\"}}}}"
                ),
            }
            unit.is_some()
        }
    }

    /// The cases' image (the default).
    #[cfg(not(feature = "unit"))]
    mod cases {
        use super::{elapsed, instructions, now};
        use aerolink_core::control::StageMark;
        use aerolink_m7::{
            command_bits, Case, Runner, CASES, TIMED_STEPS, VALUES_PER_STEP, WARMUP_STEPS,
        };
        use cortex_m_semihosting::{hprint, hprintln};

        /// The pattern written over the free stack before a case (stack painting).
        const PAINT: u32 = 0xC0DE_F00D;

        extern "C" {
            /// End of `.bss`/heap start = lowest address the stack may grow to (cortex-m-rt).
            static _stack_end: u32;
        }

        fn stack_pointer() -> usize {
            cortex_m::register::msp::read() as usize
        }

        /// Paints the free stack below the caller's frame; returns the painted range's bottom.
        #[inline(never)]
        fn paint_stack() -> usize {
            // `_stack_end` is a linker symbol; only its address is taken.
            let bottom = core::ptr::addr_of!(_stack_end) as usize;
            let top = stack_pointer().saturating_sub(256) & !3;
            let mut p = bottom;
            while p < top {
                // SAFETY: [bottom, top) lies between the end of .bss and this function's frame,
                // which no live data uses (single thread, no interrupts enabled).
                unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
                p += 4;
            }
            bottom
        }

        /// Lowest address whose paint was overwritten since [`paint_stack`].
        #[inline(never)]
        fn lowest_touched(bottom: usize) -> usize {
            let mut p = bottom;
            // SAFETY: reads within the painted range below the live stack.
            while unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
                p += 4;
            }
            p
        }

        struct CaseResult {
            total: [u32; TIMED_STEPS],
            stages: [u64; 6],
            /// Sums over the timed steps of the stage-1 and stage-2 iterations.
            iterations: [u64; 2],
            stack_bytes: usize,
            failed: bool,
        }

        /// `value / divisor` with two decimals, as `(whole, hundredths)`.
        fn ratio(value: u64, divisor: u64) -> (u64, u64) {
            let hundredths = (value * 100 + divisor / 2) / divisor.max(1);
            (hundredths / 100, hundredths % 100)
        }

        #[inline(never)]
        fn run_case(
            case: &Case,
            commands: &mut [[u64; VALUES_PER_STEP]; WARMUP_STEPS + TIMED_STEPS],
        ) -> CaseResult {
            let mut result = CaseResult {
                total: [0; TIMED_STEPS],
                stages: [0; 6],
                iterations: [0; 2],
                stack_bytes: 0,
                failed: false,
            };
            let Ok(mut runner) = Runner::new(case) else {
                result.failed = true;
                return result;
            };
            let bottom = paint_stack();
            let mut sp_at_call = 0usize;
            for (i, slot) in commands.iter_mut().enumerate() {
                let mut marks = [0u32; 6];
                let start = now();
                sp_at_call = sp_at_call.max(stack_pointer());
                let step = runner.step(&mut |m: StageMark| {
                    if let Some(t) = marks.get_mut(m.index()) {
                        *t = now();
                    }
                });
                let end = now();
                match step {
                    Ok(command) => *slot = command_bits(&command),
                    Err(_) => {
                        result.failed = true;
                        return result;
                    }
                }
                if let Some(timed) = i.checked_sub(WARMUP_STEPS) {
                    if let Some(t) = result.total.get_mut(timed) {
                        *t = elapsed(start, end);
                    }
                    let iterations = runner.last_iterations();
                    result.iterations[0] += iterations.stage1 as u64;
                    result.iterations[1] += iterations.stage2 as u64;
                    let mut previous = start;
                    for (sum, mark) in result.stages.iter_mut().zip(marks.iter()) {
                        *sum += u64::from(elapsed(previous, *mark));
                        previous = *mark;
                    }
                }
            }
            result.stack_bytes = sp_at_call.saturating_sub(lowest_touched(bottom));
            result
        }

        /// The cases' image: runs and prints every case of [`CASES`]; whether all ran.
        pub(super) fn report(per_tick_milli: u64) -> bool {
            let mut all_ok = true;
            let mut commands = [[0u64; VALUES_PER_STEP]; WARMUP_STEPS + TIMED_STEPS];
            for case in CASES.iter() {
                let r = run_case(case, &mut commands);
                if r.failed {
                    hprintln!(
                        "{{\"case\":\"{}/{}\",\"error\":\"step failed\"}}",
                        case.method_name,
                        case.pose_name
                    );
                    all_ok = false;
                    continue;
                }
                let sum: u64 = r.total.iter().map(|t| u64::from(*t)).sum();
                let max = r.total.iter().copied().max().unwrap_or(0);
                let min = r.total.iter().copied().min().unwrap_or(0);
                let steps = TIMED_STEPS as u64;
                let mean = instructions(sum, per_tick_milli) / steps;
                let max = instructions(u64::from(max), per_tick_milli);
                let (it1, it2) = (ratio(r.iterations[0], steps), ratio(r.iterations[1], steps));
                hprint!(
                    "{{\"case\":\"{}/{}\",\"method\":\"{}\",\"pose\":\"{}\",\"warmup_steps\":{},\"timed_steps\":{},\"instructions_mean\":{},\"instructions_min\":{},\"instructions_max\":{},\"iterations_mean\":{{\"stage1\":{}.{:02},\"stage2\":{}.{:02}}},\"peak_stack_bytes\":{},\"stages_mean\":{{",
                    case.method_name,
                    case.pose_name,
                    case.method_name,
                    case.pose_name,
                    WARMUP_STEPS,
                    TIMED_STEPS,
                    mean,
                    instructions(u64::from(min), per_tick_milli),
                    max,
                    it1.0,
                    it1.1,
                    it2.0,
                    it2.1,
                    r.stack_bytes
                );
                for (i, (mark, ticks)) in StageMark::ALL.iter().zip(r.stages.iter()).enumerate() {
                    hprint!(
                        "{}\"{}\":{}",
                        if i == 0 { "" } else { "," },
                        mark.as_str(),
                        instructions(*ticks, per_tick_milli) / steps
                    );
                }
                hprintln!("}}");
                for (k, bits) in commands.iter().enumerate() {
                    hprint!("cmd {}/{} {}", case.method_name, case.pose_name, k + 1);
                    for b in bits.iter() {
                        hprint!(" {:016x}", b);
                    }
                    hprintln!("");
                }
            }
            all_ok
        }
    }

    #[entry]
    fn main() -> ! {
        let Some(peripherals) = cortex_m::Peripherals::take() else {
            debug::exit(debug::EXIT_FAILURE);
            loop {
                cortex_m::asm::wfi();
            }
        };
        let mut syst = peripherals.SYST;
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(SYST_MASK);
        syst.clear_current();
        syst.enable_counter();
        // Calibration: the difference of two loops of known length cancels the overhead.
        let short = ticks_of_loop(CALIBRATION_SHORT);
        let long = ticks_of_loop(CALIBRATION_LONG);
        let loop_instructions = 2 * u64::from(CALIBRATION_LONG - CALIBRATION_SHORT);
        let loop_ticks = u64::from(long.saturating_sub(short)).max(1);
        // Instructions per tick in thousandths.
        let per_tick_milli = (loop_instructions * 1000 + loop_ticks / 2) / loop_ticks;
        hprintln!(
            "{{\"calibration\":{{\"loop_instructions\":{},\"loop_ticks\":{},\"instructions_per_tick\":{}.{:03}}}}}",
            loop_instructions,
            loop_ticks,
            per_tick_milli / 1000,
            per_tick_milli % 1000
        );
        #[cfg(feature = "unit")]
        let all_ok = unit::report(per_tick_milli);
        #[cfg(not(feature = "unit"))]
        let all_ok = cases::report(per_tick_milli);
        debug::exit(if all_ok {
            debug::EXIT_SUCCESS
        } else {
            debug::EXIT_FAILURE
        });
        loop {
            cortex_m::asm::wfi();
        }
    }

    /// Halts: reports the failure to the host (QEMU exits non-zero), then stops for good.
    #[panic_handler]
    fn panic(_info: &core::panic::PanicInfo) -> ! {
        cortex_m::interrupt::disable();
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!("aerolink-m7 is firmware: build it for thumbv7em-none-eabihf (scripts/m7-bench)");
    std::process::exit(2);
}
