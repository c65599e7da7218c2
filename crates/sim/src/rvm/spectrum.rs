//! Natural frequencies from a free-vibration record: a Hann-windowed discrete Fourier transform
//! evaluated on a grid (the FFT's bins), local maxima picked, each refined by a golden-section
//! search of |X(f)| in continuous frequency (sub-bin accuracy for well separated peaks).

/// |X(f)| of the Hann-windowed, mean-removed signal sampled every `dt` \[s\], at frequency `f`
/// \[Hz\].
pub fn dft_magnitude(signal: &[f64], dt: f64, f: f64) -> f64 {
    let n = signal.len();
    if n < 2 {
        return 0.0;
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let (mut re, mut im) = (0.0, 0.0);
    let step = 2.0 * std::f64::consts::PI * f * dt;
    // Rotating phasor, re-anchored every 1024 samples to bound rounding.
    let (s1, c1) = step.sin_cos();
    let (mut s, mut c) = (0.0_f64, 1.0_f64);
    for (k, x) in signal.iter().enumerate() {
        if k.is_multiple_of(1024) {
            (s, c) = (step * k as f64).sin_cos();
        }
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
        let v = (x - mean) * w;
        re += v * c;
        im -= v * s;
        (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
    }
    (re * re + im * im).sqrt()
}

/// The `count` strongest spectral peaks in [f_lo, f_hi] \[Hz\], ascending in frequency, each
/// refined to sub-bin accuracy. The grid is the FFT's bins 1/(n dt) apart; a peak must be the
/// largest value within ±4 bins (so the Hann window's side lobes never count as peaks).
pub fn spectral_peaks(signal: &[f64], dt: f64, f_lo: f64, f_hi: f64, count: usize) -> Vec<f64> {
    let n = signal.len();
    let valid = dt > 0.0 && f_hi > f_lo;
    if n < 16 || !valid {
        return Vec::new();
    }
    let df = 1.0 / (n as f64 * dt);
    let bins = ((f_hi - f_lo) / df).ceil() as usize + 1;
    let mags: Vec<f64> = (0..bins)
        .map(|i| dft_magnitude(signal, dt, f_lo + i as f64 * df))
        .collect();
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    for i in 1..bins.saturating_sub(1) {
        let b = mags[i];
        let lo_i = i.saturating_sub(4);
        let hi_i = (i + 4).min(bins - 1);
        let is_max = (lo_i..=hi_i).all(|j| j == i || mags[j] < b);
        if is_max {
            // Golden-section refinement in [f − df, f + df].
            let (mut lo, mut hi) = (f_lo + (i as f64 - 1.0) * df, f_lo + (i as f64 + 1.0) * df);
            let g = 0.5 * (5.0_f64.sqrt() - 1.0);
            for _ in 0..40 {
                let x1 = hi - g * (hi - lo);
                let x2 = lo + g * (hi - lo);
                if dft_magnitude(signal, dt, x1) > dft_magnitude(signal, dt, x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            let f = 0.5 * (lo + hi);
            peaks.push((f, dft_magnitude(signal, dt, f)));
        }
    }
    peaks.sort_by(|x, y| y.1.total_cmp(&x.1));
    peaks.truncate(count);
    let mut f: Vec<f64> = peaks.into_iter().map(|p| p.0).collect();
    f.sort_by(f64::total_cmp);
    f
}

#[cfg(test)]
mod tests {
    //! Peaks of a sum of damped sinusoids come out at their frequencies, well inside one bin.
    use super::*;

    #[test]
    fn peaks_of_damped_sinusoids() {
        let dt = 0.002;
        let n = 10_000; // 20 s, bin 0.05 Hz
        let fs = [0.437, 2.91, 7.73];
        let s: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                fs.iter()
                    .enumerate()
                    .map(|(i, f)| {
                        (1.0 / (1.0 + i as f64))
                            * (-0.05 * t).exp()
                            * (2.0 * std::f64::consts::PI * f * t + 0.3).cos()
                    })
                    .sum()
            })
            .collect();
        let p = spectral_peaks(&s, dt, 0.1, 10.0, 3);
        assert_eq!(p.len(), 3);
        for (a, b) in p.iter().zip(fs.iter()) {
            assert!((a / b - 1.0).abs() < 2e-3, "{a} vs {b}");
        }
    }
}
