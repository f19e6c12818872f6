//! The vector instructions hot loops are compiled for, chosen at run time. A loop compiled
//! for wider registers runs the same IEEE operations in the same order (no fused multiply-add,
//! no reassociation), so every choice gives the same bits; only the speed differs.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by [`set_baseline_only`].
static BASELINE_ONLY: AtomicBool = AtomicBool::new(false);

/// Whether the processor has AVX2 (256-bit registers) and wider instructions are allowed.
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !BASELINE_ONLY.load(Ordering::Relaxed) && std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether the processor has AVX-512F and AVX-512VL (512-bit registers, and 32 vector
/// registers for 256-bit instructions too) and wider instructions are allowed.
#[inline]
pub fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !BASELINE_ONLY.load(Ordering::Relaxed)
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Restrict the choices made from now on to the baseline instruction set (`true`), or allow
/// the processor's widest again (`false`, the default). Results do not change: this exists to
/// show that, and to measure what the wider instructions buy.
pub fn set_baseline_only(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}
