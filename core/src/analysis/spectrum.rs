//! Spectra of sampled signals: Hann amplitude spectrum, Welch power and cross spectral
//! densities (Welch 1967, IEEE Trans. Audio Electroacoust. 15(2):70), and the H1 transfer
//! estimate with its coherence (Bendat & Piersol 2010, Random Data, 4th ed., §9.1).
//!
//! Conventions: one-sided spectra, frequencies k f_s / L for k = 0 ..= L/2, the periodic Hann
//! window w_j = ½ − ½ cos(2π j / L), and cross spectra S_uy = E[U* Y], so that H1 = S_uy / S_uu is
//! the gain from u to y. Derivations in `docs/model/road-and-spectra.md`.

use std::f64::consts::PI;
use std::sync::{Arc, LazyLock, Mutex};

use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};

/// A one-sided spectrum: `values[k]` at `frequency_hz[k]` (Hz). The unit of `values` is that of
/// the function that built it (amplitude: the signal's unit; PSD: unit²/Hz).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spectrum {
    pub frequency_hz: Vec<f64>,
    pub values: Vec<f64>,
}

/// Amplitude spectrum of a whole record: the mean is removed, a Hann window applied, and
/// |X_k| is scaled by 2/Σw (1/Σw at DC and Nyquist), so a sine A sin(2π f t) centred on a bin
/// shows a peak of exactly A (between bins the Hann scalloping loss is at most 15 %).
/// Records shorter than two samples give an empty spectrum.
pub fn amplitude_spectrum(x: &[f64], sample_rate_hz: f64) -> Spectrum {
    let n = x.len();
    if n < 2 {
        return Spectrum { frequency_hz: Vec::new(), values: Vec::new() };
    }
    let cached = hann_of_len(n);
    let (window, gain) = (&cached.0, cached.1);
    let mean = x.iter().sum::<f64>() / n as f64;
    let fft = forward_plan(n);
    let mut input: Vec<f64> = x.iter().zip(window.iter()).map(|(v, w)| (v - mean) * w).collect();
    let mut output = fft.make_output_vec();
    fft.process(&mut input, &mut output).expect("buffers have the planned sizes");
    let values = output.iter().enumerate().map(|(k, c)| one_sided_factor(k, n) * c.norm() / gain).collect();
    Spectrum { frequency_hz: frequencies(n, sample_rate_hz), values }
}

/// A Hann window's samples and their sum.
type HannWindow = (Vec<f64>, f64);

/// The Hann window of length n and its sum, from a process-wide cache of the last few lengths:
/// the dashboard takes spectra of the same length for every signal of every run, and n
/// cosines cost more than the FFT itself (8000 samples: ≈ 0.15 ms against ≈ 0.03 ms).
fn hann_of_len(n: usize) -> Arc<HannWindow> {
    /// The last few windows made, by length.
    type Kept = Mutex<Vec<(usize, Arc<HannWindow>)>>;
    static CACHE: LazyLock<Kept> = LazyLock::new(Mutex::default);
    const KEPT: usize = 8;
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, w)) = cache.iter().find(|(len, _)| *len == n) {
        return w.clone();
    }
    let window = hann(n);
    let gain: f64 = window.iter().sum();
    let entry = Arc::new((window, gain));
    if cache.len() >= KEPT {
        cache.remove(0);
    }
    cache.push((n, entry.clone()));
    entry
}

/// Welch power spectral density (unit²/Hz): segments of `segment_len` samples with 50 % overlap,
/// each with its mean removed and a Hann window, P_k = c_k |X_k|² / (f_s Σw²) averaged over the
/// segments, c_k = 2 except at DC and Nyquist. Σ_k P_k Δf ≈ variance.
///
/// `segment_len` is clipped to the record length; fewer than two samples give an empty spectrum.
pub fn welch_psd(x: &[f64], sample_rate_hz: f64, segment_len: usize) -> Spectrum {
    match Welch::new(x.len(), sample_rate_hz, segment_len) {
        None => Spectrum { frequency_hz: Vec::new(), values: Vec::new() },
        Some(mut welch) => {
            let values = welch.auto(x);
            Spectrum { frequency_hz: welch.frequencies(), values }
        }
    }
}

/// Welch cross spectral density S_uy = c_k E[U_k* Y_k] / (f_s Σw²) (unit_u·unit_y/Hz), with the
/// same segmenting and scaling as [`welch_psd`]; S_xx of a signal with itself is its PSD.
/// Returns (frequencies in Hz, S_uy). The records are truncated to the shorter one.
pub fn welch_cross_spectrum(
    u: &[f64],
    y: &[f64],
    sample_rate_hz: f64,
    segment_len: usize,
) -> (Vec<f64>, Vec<Complex64>) {
    let len = u.len().min(y.len());
    match Welch::new(len, sample_rate_hz, segment_len) {
        None => (Vec::new(), Vec::new()),
        Some(mut welch) => {
            let (_, _, s_uy) = welch.all(&u[..len], &y[..len]);
            (welch.frequencies(), s_uy)
        }
    }
}

/// Estimated frequency response from u to y with its ordinary coherence.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TransferEstimate {
    /// Frequencies (Hz).
    pub frequency_hz: Vec<f64>,
    /// |H1| (unit_y / unit_u).
    pub magnitude: Vec<f64>,
    /// arg H1 (rad), in (−π, π].
    pub phase_rad: Vec<f64>,
    /// γ² = |S_uy|² / (S_uu S_yy) (−), in [0, 1].
    pub coherence: Vec<f64>,
}

impl TransferEstimate {
    /// The largest 20 log₁₀|H| (dB) at the frequencies in [`f_min_hz`, `f_max_hz`]; −∞ (f64::MIN)
    /// if none falls there.
    pub fn largest_db_between(&self, f_min_hz: f64, f_max_hz: f64) -> f64 {
        self.frequency_hz
            .iter()
            .zip(&self.magnitude)
            .filter(|(f, _)| (f_min_hz..=f_max_hz).contains(*f))
            .map(|(_, &m)| to_db(m))
            .fold(f64::MIN, f64::max)
    }
}

/// H1 estimate H1 = S_uy / S_uu from Welch spectra (unbiased by noise on y), with the coherence
/// γ² = |S_uy|² / (S_uu S_yy). Where S_uu (or S_yy for γ²) is zero the value is reported as 0.
/// The records are truncated to the shorter one.
pub fn transfer_h1(u: &[f64], y: &[f64], sample_rate_hz: f64, segment_len: usize) -> TransferEstimate {
    let len = u.len().min(y.len());
    let Some(mut welch) = Welch::new(len, sample_rate_hz, segment_len) else {
        return TransferEstimate {
            frequency_hz: Vec::new(),
            magnitude: Vec::new(),
            phase_rad: Vec::new(),
            coherence: Vec::new(),
        };
    };
    let (s_uu, s_yy, s_uy) = welch.all(&u[..len], &y[..len]);
    let mut magnitude = Vec::with_capacity(s_uu.len());
    let mut phase_rad = Vec::with_capacity(s_uu.len());
    let mut coherence = Vec::with_capacity(s_uu.len());
    for ((&uu, &yy), &uy) in s_uu.iter().zip(&s_yy).zip(&s_uy) {
        let h = if uu > 0.0 { uy / uu } else { Complex64::new(0.0, 0.0) };
        magnitude.push(h.norm());
        phase_rad.push(h.arg());
        let g = if uu > 0.0 && yy > 0.0 { (uy.norm_sqr() / (uu * yy)).min(1.0) } else { 0.0 };
        coherence.push(g);
    }
    TransferEstimate { frequency_hz: welch.frequencies(), magnitude, phase_rad, coherence }
}

/// Level in decibels, 20 log₁₀ |H| (dB); −∞ for a zero magnitude.
pub fn to_db(magnitude: f64) -> f64 {
    20.0 * magnitude.log10()
}

/// Forward real FFT plan of length n from a process-wide planner, which keeps every plan it
/// made: a dashboard recomputes spectra of the same lengths many times.
fn forward_plan(n: usize) -> Arc<dyn RealToComplex<f64>> {
    static PLANNER: LazyLock<Mutex<RealFftPlanner<f64>>> = LazyLock::new(|| Mutex::new(RealFftPlanner::new()));
    // A poisoned lock only means another thread panicked while planning; the cache is still valid.
    let mut planner = PLANNER.lock().unwrap_or_else(|e| e.into_inner());
    planner.plan_fft_forward(n)
}

/// Periodic Hann window of length n: w_j = ½ − ½ cos(2π j / n).
fn hann(n: usize) -> Vec<f64> {
    (0..n).map(|j| 0.5 - 0.5 * (2.0 * PI * j as f64 / n as f64).cos()).collect()
}

/// Bins k = 0 ..= n/2 at k f_s / n (Hz).
fn frequencies(n: usize, sample_rate_hz: f64) -> Vec<f64> {
    (0..=n / 2).map(|k| k as f64 * sample_rate_hz / n as f64).collect()
}

/// Folding of the negative frequencies onto the one-sided spectrum: 2 except at DC and, for
/// even n, at Nyquist, which have no mirror bin.
fn one_sided_factor(k: usize, n: usize) -> f64 {
    if k == 0 || (n.is_multiple_of(2) && k == n / 2) { 1.0 } else { 2.0 }
}

/// Segmenting, windowing and FFT shared by the Welch estimators.
struct Welch {
    len: usize,
    seg: usize,
    hop: usize,
    sample_rate_hz: f64,
    window: Vec<f64>,
    /// c_k / (f_s Σw² · number of segments), the scaling of each bin's average.
    scale: Vec<f64>,
    fft: Arc<dyn RealToComplex<f64>>,
    input: Vec<f64>,
    scratch: Vec<Complex64>,
}

impl Welch {
    fn new(len: usize, sample_rate_hz: f64, segment_len: usize) -> Option<Self> {
        let seg = segment_len.min(len);
        if seg < 2 {
            return None;
        }
        let hop = seg / 2;
        let segments = (len - seg) / hop + 1;
        let window = hann(seg);
        let energy: f64 = window.iter().map(|w| w * w).sum();
        let scale =
            (0..=seg / 2).map(|k| one_sided_factor(k, seg) / (sample_rate_hz * energy * segments as f64)).collect();
        let fft = forward_plan(seg);
        let input = fft.make_input_vec();
        let scratch = fft.make_scratch_vec();
        Some(Self { len, seg, hop, sample_rate_hz, window, scale, fft, input, scratch })
    }

    fn frequencies(&self) -> Vec<f64> {
        frequencies(self.seg, self.sample_rate_hz)
    }

    fn segment_starts(&self) -> impl Iterator<Item = usize> + use<> {
        let (seg, hop, len) = (self.seg, self.hop, self.len);
        (0..=(len - seg) / hop).map(move |i| i * hop)
    }

    /// FFT of one segment after removing its mean and windowing.
    fn transform(&mut self, segment: &[f64], out: &mut [Complex64]) {
        let mean = segment.iter().sum::<f64>() / segment.len() as f64;
        for ((slot, v), w) in self.input.iter_mut().zip(segment).zip(&self.window) {
            *slot = (v - mean) * w;
        }
        self.fft.process_with_scratch(&mut self.input, out, &mut self.scratch).expect("buffers have the planned sizes");
    }

    fn auto(&mut self, x: &[f64]) -> Vec<f64> {
        let mut acc = vec![0.0; self.seg / 2 + 1];
        let mut spec = self.fft.make_output_vec();
        for start in self.segment_starts() {
            self.transform(&x[start..start + self.seg], &mut spec);
            for (a, c) in acc.iter_mut().zip(&spec) {
                *a += c.norm_sqr();
            }
        }
        acc.iter().zip(&self.scale).map(|(a, s)| a * s).collect()
    }

    /// (S_uu, S_yy, S_uy) in one pass over the segments.
    fn all(&mut self, u: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<Complex64>) {
        let bins = self.seg / 2 + 1;
        let (mut s_uu, mut s_yy) = (vec![0.0; bins], vec![0.0; bins]);
        let mut s_uy = vec![Complex64::new(0.0, 0.0); bins];
        let mut fu = self.fft.make_output_vec();
        let mut fy = self.fft.make_output_vec();
        for start in self.segment_starts() {
            self.transform(&u[start..start + self.seg], &mut fu);
            self.transform(&y[start..start + self.seg], &mut fy);
            for k in 0..bins {
                s_uu[k] += fu[k].norm_sqr();
                s_yy[k] += fy[k].norm_sqr();
                s_uy[k] += fu[k].conj() * fy[k];
            }
        }
        for k in 0..bins {
            let s = self.scale[k];
            s_uu[k] *= s;
            s_yy[k] *= s;
            s_uy[k] *= s;
        }
        (s_uu, s_yy, s_uy)
    }
}
