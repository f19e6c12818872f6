//! The vector instructions hot loops are compiled for, chosen at run time. A loop compiled
//! for wider registers runs the same IEEE operations in the same order (no fused multiply-add,
//! no reassociation), so every choice gives the same bits; only the speed differs.

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicU8, Ordering};

/// The widest instructions hot loops may use, one choice for the whole process (for the
/// command line, the environment variable `RIDECHAOS_ISA`: `auto`, `avx512`, `avx2` or
/// `baseline`). Every choice gives the same bits; this exists to show that, and to measure
/// on the machine at hand what each choice buys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Widest {
    /// The widest instructions where they were measured to pay: AVX-512 on AMD processors
    /// that have it, else AVX2 where the processor has it.
    #[default]
    Auto,
    /// AVX-512 (F and VL) wherever the processor has it, whatever its vendor; else AVX2.
    Avx512,
    /// AVX2 at most: what Intel processors use under [`Widest::Auto`] (with four vehicles
    /// per lane group instead of eight).
    Avx2,
    /// The baseline instruction set only (SSE2 on x86-64).
    Baseline,
}

impl Widest {
    /// Every choice, in the order of its names.
    pub const ALL: [Widest; 4] = [Widest::Auto, Widest::Avx512, Widest::Avx2, Widest::Baseline];

    /// Its name, as [`FromStr`] reads it.
    pub fn name(self) -> &'static str {
        match self {
            Widest::Auto => "auto",
            Widest::Avx512 => "avx512",
            Widest::Avx2 => "avx2",
            Widest::Baseline => "baseline",
        }
    }

    /// Whether this processor has the instructions the choice names (`auto` and `baseline`
    /// always hold).
    pub fn is_available(self) -> bool {
        match self {
            Widest::Auto | Widest::Baseline => true,
            Widest::Avx2 => has_avx2(),
            Widest::Avx512 => has_avx512(),
        }
    }
}

impl fmt::Display for Widest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Widest {
    type Err = String;

    /// One of `auto`, `avx512`, `avx2`, `baseline` (case-insensitive).
    fn from_str(s: &str) -> Result<Self, String> {
        Widest::ALL
            .into_iter()
            .find(|w| w.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                let names: Vec<&str> = Widest::ALL.iter().map(|w| w.name()).collect();
                format!(
                    "unknown instruction set {s:?}: expected one of {}",
                    names.join(", ")
                )
            })
    }
}

/// Set by [`set_widest`], as `Widest as u8`.
static WIDEST: AtomicU8 = AtomicU8::new(Widest::Auto as u8);

/// Restrict (or widen) the instructions chosen from now on: an integration loop chooses
/// when it starts, a model's right-hand side when the model is built (so set this first).
/// Results do not change.
pub fn set_widest(widest: Widest) {
    WIDEST.store(widest as u8, Ordering::Relaxed);
}

/// Reads `name` (as [`Widest`]'s [`FromStr`]) and, where this processor has those
/// instructions, makes it the choice ([`set_widest`]); the message of an error names the
/// choices it allows.
pub fn choose(name: &str) -> Result<Widest, String> {
    let widest: Widest = name.parse()?;
    if !widest.is_available() {
        let available: Vec<&str> = Widest::ALL
            .into_iter()
            .filter(|w| w.is_available())
            .map(Widest::name)
            .collect();
        return Err(format!(
            "this processor has no {widest} instructions: choose one of {}",
            available.join(", ")
        ));
    }
    set_widest(widest);
    Ok(widest)
}

/// The choice [`set_widest`] made last ([`Widest::Auto`] by default).
pub fn widest() -> Widest {
    match WIDEST.load(Ordering::Relaxed) {
        x if x == Widest::Avx512 as u8 => Widest::Avx512,
        x if x == Widest::Avx2 as u8 => Widest::Avx2,
        x if x == Widest::Baseline as u8 => Widest::Baseline,
        _ => Widest::Auto,
    }
}

/// The widest instructions in use under the current choice: [`Widest::Avx512`],
/// [`Widest::Avx2`] or [`Widest::Baseline`] (never `Auto`).
pub fn in_use() -> Widest {
    if avx512() {
        Widest::Avx512
    } else if avx2() {
        Widest::Avx2
    } else {
        Widest::Baseline
    }
}

/// Whether AVX2 (256-bit registers) is used: the processor has it and [`widest`] allows it.
#[inline]
pub fn avx2() -> bool {
    widest() != Widest::Baseline && has_avx2()
}

/// Whether AVX-512 is used: the processor has AVX-512F and AVX-512VL (512-bit registers,
/// and 32 vector registers for 256-bit instructions too), and [`widest`] is
/// [`Widest::Avx512`], or [`Widest::Auto`] on an AMD processor, where they were measured to
/// pay (Zen 5: the 121-point sweep 0.31 s against 0.45 s with AVX2, one trajectory 4 %
/// faster, the same bytes). Intel's AVX-512 processors keep AVX2 under `Auto`: there 512-bit
/// instructions can lower the clock, and on a Xeon eight lanes measured no faster than four.
#[inline]
pub fn avx512() -> bool {
    match widest() {
        Widest::Auto => has_avx512() && is_amd(),
        Widest::Avx512 => has_avx512(),
        Widest::Avx2 | Widest::Baseline => false,
    }
}

/// Whether the processor has AVX2.
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether the processor has AVX-512F and AVX-512VL.
fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether the processor is AMD's (read once).
fn is_amd() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static AMD: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *AMD.get_or_init(|| vendor() == *b"AuthenticAMD")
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

#[cfg(test)]
mod choice_tests {
    use super::*;

    #[test]
    fn every_choice_reads_back_from_its_name() {
        for w in Widest::ALL {
            assert_eq!(w.name().parse::<Widest>(), Ok(w));
            assert_eq!(w.to_string().to_uppercase().parse::<Widest>(), Ok(w));
        }
        let err = "avx-512".parse::<Widest>().unwrap_err();
        assert!(err.contains("\"avx-512\""), "{err}");
        assert!(err.contains("auto, avx512, avx2, baseline"), "{err}");
        assert!("".parse::<Widest>().is_err());
    }

    /// What each choice allows, on whatever processor runs the test; `Auto` again after.
    #[test]
    fn a_narrower_choice_turns_the_wider_instructions_off() {
        set_widest(Widest::Baseline);
        assert_eq!(
            (widest(), avx2(), avx512()),
            (Widest::Baseline, false, false)
        );
        set_widest(Widest::Avx2);
        assert_eq!((avx2(), avx512()), (has_avx2(), false));
        set_widest(Widest::Avx512);
        assert_eq!((avx2(), avx512()), (has_avx2(), has_avx512()));
        // `choose` sets what the processor has, and refuses the rest unchanged.
        assert_eq!(choose("baseline"), Ok(Widest::Baseline));
        assert_eq!(widest(), Widest::Baseline);
        match choose("avx512") {
            Ok(w) => assert!(has_avx512() && w == Widest::Avx512 && widest() == w),
            Err(e) => {
                assert!(
                    !has_avx512() && e.contains("no avx512") && e.contains("baseline"),
                    "{e}"
                );
                assert_eq!(widest(), Widest::Baseline);
            }
        }
        assert!(choose("avx-512").is_err());
        assert_eq!(choose("auto"), Ok(Widest::Auto));
        assert_eq!(widest(), Widest::Auto);
        assert!(!avx512() || has_avx512() && is_amd());
        assert!(Widest::Auto.is_available() && Widest::Baseline.is_available());
        assert_eq!(Widest::Avx512.is_available(), has_avx512());
    }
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
