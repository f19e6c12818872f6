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

/// Whether AVX-512 is used: the processor has AVX-512F and AVX-512VL (512-bit registers,
/// and 32 vector registers for 256-bit instructions too), wider instructions are allowed,
/// and it is an AMD processor, where they were measured to pay (Zen 5: the 121-point sweep
/// 0.31 s against 0.45 s with AVX2, one trajectory 4 % faster, the same bytes). Intel's
/// AVX-512 processors keep AVX2: there 512-bit instructions can lower the clock, and on a
/// Xeon eight lanes measured no faster than four.
#[inline]
pub fn avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static USED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        !BASELINE_ONLY.load(Ordering::Relaxed)
            && *USED.get_or_init(|| {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && vendor() == *b"AuthenticAMD"
            })
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The processor's vendor string (`cpuid` leaf 0: ebx, edx, ecx).
#[cfg(target_arch = "x86_64")]
fn vendor() -> [u8; 12] {
    // SAFETY: `cpuid` exists on every x86-64 processor.
    #[allow(unused_unsafe)]
    let id = unsafe { std::arch::x86_64::__cpuid(0) };
    let mut name = [0u8; 12];
    name[..4].copy_from_slice(&id.ebx.to_le_bytes());
    name[4..8].copy_from_slice(&id.edx.to_le_bytes());
    name[8..].copy_from_slice(&id.ecx.to_le_bytes());
    name
}

/// Restrict the choices made from now on to the baseline instruction set (`true`), or allow
/// the processor's widest again (`false`, the default). Results do not change: this exists to
/// show that, and to measure what the wider instructions buy.
pub fn set_baseline_only(on: bool) {
    BASELINE_ONLY.store(on, Ordering::Relaxed);
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    #[test]
    fn vendor_is_the_one_the_kernel_reports() {
        let vendor = super::vendor();
        let name = std::str::from_utf8(&vendor).expect("an ASCII vendor string");
        assert!(name.bytes().all(|b| b.is_ascii_graphic()), "{name:?}");
        // Linux reports it as `vendor_id : AuthenticAMD` (or GenuineIntel, ...).
        if let Ok(info) = std::fs::read_to_string("/proc/cpuinfo") {
            let reported = info
                .lines()
                .find_map(|line| line.strip_prefix("vendor_id"))
                .map(|rest| rest.trim_start_matches([' ', '\t', ':']));
            if let Some(reported) = reported {
                assert_eq!(name, reported);
            }
        }
    }
}
