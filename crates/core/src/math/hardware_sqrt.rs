//! The FPU's square-root instruction for [`super::sqrt`]: the only `unsafe` of the core, one
//! register-to-register instruction per target (no memory; it sets only the FPU's cumulative
//! exception flags, so the blocks do not claim to preserve flags). IEEE 754 requires it to be
//! correctly rounded, so every target here gives the same bits for every non-NaN result.
#![allow(unsafe_code)]

/// `sqrtsd` (SSE2 is part of the x86_64 baseline).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn sqrt(x: f64) -> f64 {
    use core::arch::x86_64::{_mm_cvtsd_f64, _mm_set_sd, _mm_sqrt_sd};
    // SAFETY: the intrinsics need SSE2, which every x86_64 processor has; they touch only
    // registers.
    unsafe {
        let v = _mm_set_sd(x);
        _mm_cvtsd_f64(_mm_sqrt_sd(v, v))
    }
}

/// `fsqrt` (the FP/SIMD unit is part of the aarch64 baseline).
#[cfg(target_arch = "aarch64")]
#[inline(always)]
pub(super) fn sqrt(x: f64) -> f64 {
    let y: f64;
    // SAFETY: one register-to-register instruction of the base architecture.
    unsafe {
        core::arch::asm!(
            "fsqrt {y:d}, {x:d}",
            x = in(vreg) x,
            y = lateout(vreg) y,
            options(pure, nomem, nostack)
        );
    }
    y
}

/// `vsqrt.f64` of the Cortex-M7's double-precision FPU (FPv5-D16). Only with the feature
/// `cortex-m7-fpu`: a `thumbv7em-none-eabihf` build for a single-precision FPU (the target's
/// default without `-C target-cpu=cortex-m7`) has no such instruction and does not assemble it.
#[cfg(all(target_arch = "arm", feature = "cortex-m7-fpu"))]
#[inline(always)]
pub(super) fn sqrt(x: f64) -> f64 {
    let y: f64;
    // SAFETY: one register-to-register FPU instruction; the feature promises the FPU has it.
    unsafe {
        core::arch::asm!(
            "vsqrt.f64 {y}, {x}",
            x = in(dreg_low16) x,
            y = lateout(dreg_low16) y,
            options(pure, nomem, nostack)
        );
    }
    y
}

/// No square-root instruction known for the target: [`super::software_sqrt`].
#[cfg(not(any(
    target_arch = "x86_64",
    target_arch = "aarch64",
    all(target_arch = "arm", feature = "cortex-m7-fpu")
)))]
#[inline(always)]
pub(super) fn sqrt(x: f64) -> f64 {
    super::software_sqrt(x)
}
