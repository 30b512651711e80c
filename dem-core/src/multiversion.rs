//! [`multiversioned!`](crate::multiversioned): one loop compiled for AVX-512, AVX2 and the
//! default target, the widest the processor has chosen at run time.

/// Defines `fn name(args)` (no return value) whose body is compiled three times on x86-64 —
/// with AVX-512F, with AVX2, and for the default target — and run in the widest variant the
/// processor supports (elsewhere, the default one only).
///
/// For short, hot loops over slices: the default x86-64 target has two-lane vectors only. Rust
/// never contracts `a·b + c` into a fused multiply-add, so the three variants of plain IEEE
/// arithmetic give the same bits.
///
/// ```
/// dem_core::multiversioned! {
///     /// `y += a·x`.
///     pub fn axpy(y: &mut [f64], x: &[f64], a: f64) {
///         y.iter_mut().zip(x).for_each(|(y, x)| *y += a * x);
///     }
/// }
/// let mut y = [1.0, 2.0];
/// axpy(&mut y, &[1.0, 1.0], 0.5);
/// assert_eq!(y, [1.5, 2.5]);
/// ```
#[macro_export]
macro_rules! multiversioned {
    ($(#[$attr:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$attr])*
        $vis fn $name($($arg: $ty),*) {
            #[inline(always)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) {
                    body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor supports AVX-512F (checked just above).
                    return unsafe { avx512($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor supports AVX2 (checked just above).
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}
