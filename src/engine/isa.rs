//! The instruction set a step runs on. The step is compiled twice: for the baseline of the
//! target and, on x86-64, for AVX2 too, chosen at run time from what the processor has. The
//! AVX2 step executes about a fifth fewer instructions (three-operand forms, no register
//! copies) and gives the same bits: both use only IEEE additions, multiplications,
//! divisions and square roots in the same order, and no fused multiply-add.

/// An instruction set of the step.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Isa {
    /// What every processor of the target has (SSE2 on x86-64).
    Baseline,
    /// x86-64 with AVX2.
    Avx2,
}

impl Isa {
    /// The best instruction set this processor has.
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Isa::Avx2;
        }
        Isa::Baseline
    }

    /// `self`, or the baseline if this processor lacks it.
    pub fn or_baseline(self) -> Isa {
        if self == Isa::Avx2 && Isa::detect() != Isa::Avx2 {
            Isa::Baseline
        } else {
            self
        }
    }

    /// Runs `f` compiled for this instruction set: what `f` inlines (the step's loops are
    /// inlined into it) is compiled for it too.
    #[inline(always)]
    pub(crate) fn run<R>(self, f: impl FnOnce() -> R) -> R {
        match self {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: an `Isa::Avx2` is only made where the processor has AVX2 (`detect`,
            // `or_baseline`).
            Isa::Avx2 => unsafe { run_avx2(f) },
            _ => f(),
        }
    }
}

/// `f`, compiled with AVX2.
///
/// # Safety
/// The processor has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}
