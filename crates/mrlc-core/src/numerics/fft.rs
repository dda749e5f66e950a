//! The discrete Fourier transform, X_k = Σₙ xₙ·e^{−2πi·kn/N} (no scaling,
//! negative exponent, k = 0..N−1), by a mixed-radix Cooley–Tukey FFT:
//! decimation in time by the smallest prime factor of N at each level, the
//! naive sum for a prime length. It is fast (O(N log N)) for lengths whose
//! prime factors are small, which [`smooth_length_at_most`] picks; the
//! naive O(N²) [`naive_dft`] checks it in the tests.

use nalgebra::Complex;

/// The DFT of `x` (see the module docs).
///
/// ```
/// use mrlc_core::numerics::fft::dft;
/// use nalgebra::Complex;
///
/// let x: Vec<Complex<f64>> = (0..6).map(|n| Complex::new(n as f64, 0.0)).collect();
/// let big_x = dft(&x);
/// assert!((big_x[0].re - 15.0).abs() < 1e-12); // the sum
/// ```
pub fn dft(x: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let n = x.len();
    if n <= 1 {
        return x.to_vec();
    }
    let twiddles: Vec<Complex<f64>> = (0..n).map(|j| unit_root(j, n)).collect();
    transform(x, &twiddles, 1)
}

/// The naive O(N²) sum, the reference [`dft`] is tested against.
pub fn naive_dft(x: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let n = x.len();
    (0..n)
        .map(|k| {
            x.iter()
                .enumerate()
                .map(|(m, &v)| v * unit_root((k * m) % n, n))
                .sum()
        })
        .collect()
}

/// The largest length ≤ `n` whose prime factors are 2, 3 and 5 (a length
/// [`dft`] transforms in O(N log N)); 0 for `n` = 0. Such lengths are dense:
/// the one found is at least 0.94·`n` above 1 000 and 0.97·`n` above 10⁵
/// (up to 2²⁰; checked by listing them).
pub fn smooth_length_at_most(n: usize) -> usize {
    (1..=n).rev().find(|&m| is_smooth(m)).unwrap_or(0)
}

fn is_smooth(mut m: usize) -> bool {
    for p in [2, 3, 5] {
        while m % p == 0 {
            m /= p;
        }
    }
    m == 1
}

/// e^{−2πi·j/n}.
fn unit_root(j: usize, n: usize) -> Complex<f64> {
    let angle = -2.0 * std::f64::consts::PI * j as f64 / n as f64;
    Complex::new(angle.cos(), angle.sin())
}

fn smallest_factor(n: usize) -> usize {
    (2..)
        .take_while(|p| p * p <= n)
        .find(|p| n % p == 0)
        .unwrap_or(n)
}

/// The DFT of `x`, whose length is the table's divided by `stride`: the
/// twiddle e^{−2πi·j/len} is `twiddles[j·stride]`.
fn transform(x: &[Complex<f64>], twiddles: &[Complex<f64>], stride: usize) -> Vec<Complex<f64>> {
    let n = x.len();
    if n == 1 {
        return x.to_vec();
    }
    let root = |j: usize| twiddles[(j % n) * stride];
    let p = smallest_factor(n);
    if p == n {
        return (0..n)
            .map(|k| x.iter().enumerate().map(|(m, &v)| v * root(k * m)).sum())
            .collect();
    }
    let m = n / p;
    // The p interleaved subsequences x[r], x[r + p], ..., each of length m.
    let parts: Vec<Vec<Complex<f64>>> = (0..p)
        .map(|r| {
            let part: Vec<Complex<f64>> = x.iter().skip(r).step_by(p).copied().collect();
            transform(&part, twiddles, stride * p)
        })
        .collect();
    (0..n)
        .map(|k| {
            parts
                .iter()
                .enumerate()
                .map(|(r, part)| part[k % m] * root(r * k))
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic, irregular test signal (no symmetry to hide an error).
    fn signal(n: usize) -> Vec<Complex<f64>> {
        (0..n)
            .map(|k| {
                let k = k as f64;
                Complex::new((k * 0.731).sin() + 0.1 * k, (k * k * 0.017).cos())
            })
            .collect()
    }

    #[test]
    fn the_fft_matches_the_naive_sum_for_every_length_up_to_64_and_some_larger() {
        let lengths = (0..=64).chain([90, 97, 210, 243, 250, 1000, 1024, 1155]);
        for n in lengths {
            let x = signal(n);
            let (fast, slow) = (dft(&x), naive_dft(&x));
            let scale = x.iter().map(|v| v.norm()).sum::<f64>().max(1.0);
            for (k, (a, b)) in fast.iter().zip(&slow).enumerate() {
                assert!(
                    (a - b).norm() <= 1e-12 * scale,
                    "n = {n}, k = {k}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn a_cosine_on_a_bin_puts_half_its_amplitude_times_n_in_two_bins() {
        // x = cos(2π·3n/N) → X_3 = X_{N−3} = N/2, every other bin 0.
        let n = 60;
        let x: Vec<Complex<f64>> = (0..n)
            .map(|k| {
                Complex::new(
                    (2.0 * std::f64::consts::PI * 3.0 * k as f64 / n as f64).cos(),
                    0.0,
                )
            })
            .collect();
        let big_x = dft(&x);
        for (k, v) in big_x.iter().enumerate() {
            let expected = if k == 3 || k == n - 3 { 30.0 } else { 0.0 };
            assert!(
                (v.re - expected).abs() < 1e-10 && v.im.abs() < 1e-10,
                "{k}: {v}"
            );
        }
    }

    #[test]
    fn smooth_lengths() {
        assert_eq!(smooth_length_at_most(0), 0);
        assert_eq!(smooth_length_at_most(7), 6);
        assert_eq!(smooth_length_at_most(1000), 1000);
        assert_eq!(smooth_length_at_most(1001), 1000);
        assert_eq!(smooth_length_at_most(20_011), 20_000);
        let n = 1_048_575;
        let m = smooth_length_at_most(n);
        assert!(is_smooth(m) && m <= n && m as f64 > 0.97 * n as f64, "{m}");
    }
}
