//! Which instruction-set build of the integrator and of the model's right-hand side runs.
//!
//! Both have an AVX2 copy (same operations, no FMA, no re-association: the same bits as the
//! baseline copy, see `dynamics::simulate::run_dop853_avx2`). They must agree on the choice:
//! the AVX2 right-hand side stores its result with 32-byte writes that only the AVX2
//! integrator reads back without a store-forwarding stall, so one rule decides for both.

/// Whether the AVX2 builds may run: the CPU has AVX2 and GEARSIM_BASELINE_SIMD is not set
/// (set it to check that both builds agree). Read once per process: the right-hand side asks
/// once per segment, and reading the environment is too slow for that.
#[cfg(target_arch = "x86_64")]
pub fn use_avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| std::arch::is_x86_feature_detected!("avx2") && std::env::var_os("GEARSIM_BASELINE_SIMD").is_none())
}

/// No AVX2 build outside x86-64.
#[cfg(not(target_arch = "x86_64"))]
pub fn use_avx2() -> bool {
    false
}

#[cfg(test)]
mod tests {
    #[test]
    fn avx2_only_where_the_cpu_has_it() {
        #[cfg(target_arch = "x86_64")]
        let cpu = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let cpu = false;
        let baseline = std::env::var_os("GEARSIM_BASELINE_SIMD").is_some();
        assert_eq!(super::use_avx2(), cpu && !baseline);
    }
}
