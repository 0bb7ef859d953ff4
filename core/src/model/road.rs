//! ISO 8608 random road profiles, generated along distance.
//!
//! The class line is the displacement PSD G_d(n) = G_d(n₀)(n/n₀)^(−2) (m³, one-sided, n in
//! cycles/m, n₀ = 0.1 cycles/m; ISO 8608:2016, after Dodds & Robson 1973, J. Sound Vib. 31(2)).
//! Two generators produce a sampled profile q(x_k), x_k = k Δx, on a fixed distance grid that
//! knows nothing of the solver's time step or the vehicle speed:
//!
//! - **filtered noise**: the first-order (Ornstein–Uhlenbeck) process
//!   dq/dx = −2π n₀₀ q + 2π n₀ √G_d(n₀) w(x), with w white of one-sided PSD 1 (m⁻¹ per cycle/m),
//!   whose one-sided PSD is G_d(n₀) n₀² / (n² + n₀₀²); it is advanced with its exact
//!   discretisation and started from its stationary distribution;
//! - **harmonic superposition**: q(x) = Σ A_k cos(2π n_k x + φ_k), φ_k ~ U(0, 2π), over the
//!   band [n₀₀, 2.83] cycles/m with A_k²/2 equal to the integral of G_d over the k-th bin
//!   (Da Silva 2004, Comput. Struct. 82:871), summed by one inverse FFT.
//!
//! Between grid points the profile is the Catmull–Rom cubic through the samples, so the height
//! is C¹ and [`RoadProfile::slope`] is exactly the derivative of [`RoadProfile::height_m`].
//! The derivation and the validity statements are in `docs/model/road-and-spectra.md`.

use std::f64::consts::PI;
use std::sync::{Arc, LazyLock, Mutex};

use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use realfft::{ComplexToReal, RealFftPlanner};

use crate::params::{RoadClass, RoadGenerator};

/// Reference spatial frequency n₀ of ISO 8608 (cycles/m).
pub const REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M: f64 = 0.1;

/// Lower end of the ISO 8608 band over which the class RMS values are tabulated (cycles/m).
pub const ISO_BAND_LOW_CYCLES_PER_M: f64 = 0.011;

/// Upper end of the ISO 8608 band (cycles/m); also the top of the harmonic generator.
pub const ISO_BAND_HIGH_CYCLES_PER_M: f64 = 2.83;

/// Spacing Δx of the road grid (m). Fixed, so a seed names one road at every speed and step.
pub const ROAD_GRID_SPACING_M: f64 = 0.01;

/// Smallest period of a harmonic road, in grid samples (2¹⁸ · Δx = 2621.44 m, a 120 s run at
/// 700 rpm on a 0.27 m wheel). Every request up to 2621.41 m gets this period and therefore the
/// same profile for a given seed; longer requests get the next power of two.
pub const HARMONIC_MIN_PERIOD_SAMPLES: usize = 1 << 18;

/// Geometric-mean reference PSD G_d(n₀) of a class (m³): 16·10⁻⁶ · 4^i for class index i
/// (A = 16·10⁻⁶, B = 64·10⁻⁶, …, H = 262 144·10⁻⁶), ISO 8608:2016 Table 1.
pub fn iso8608_reference_psd_m3(class: RoadClass) -> f64 {
    16.0e-6 * 4f64.powi(class.index() as i32)
}

/// Class line G_d(n) = G_d(n₀)(n/n₀)^(−2) (m³), one-sided, at spatial frequency n (cycles/m).
pub fn iso8608_psd_m3(class: RoadClass, n_cycles_per_m: f64) -> f64 {
    let ratio = n_cycles_per_m / REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
    iso8608_reference_psd_m3(class) / (ratio * ratio)
}

/// RMS height σ = √(∫_{n_lo}^{n_hi} G_d(n) dn) = √(G_d(n₀) n₀² (1/n_lo − 1/n_hi)) (m) of the
/// class line over a band (cycles/m). Over 0.011–2.83 cycles/m class A gives 3.81 mm.
pub fn iso8608_band_rms_m(class: RoadClass, n_lo: f64, n_hi: f64) -> f64 {
    band_variance_m2(iso8608_reference_psd_m3(class), n_lo, n_hi).sqrt()
}

/// ∫_{a}^{b} G₀ n₀² n⁻² dn (m²), zero for an empty band.
fn band_variance_m2(reference_psd_m3: f64, n_lo: f64, n_hi: f64) -> f64 {
    // Written so that a NaN bound also gives an empty band.
    let non_empty = n_lo > 0.0 && n_hi > n_lo;
    if !non_empty {
        return 0.0;
    }
    let n0 = REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
    reference_psd_m3 * n0 * n0 * (1.0 / n_lo - 1.0 / n_hi)
}

/// Stationary variance σ² = π G_d(n₀) n₀² / (2 n₀₀) (m²) of the first-order filtered-noise road,
/// i.e. ∫₀^∞ G_d(n₀) n₀² / (n² + n₀₀²) dn.
pub fn filtered_noise_variance_m2(class: RoadClass, cutoff_cycles_per_m: f64) -> f64 {
    let n0 = REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
    PI * iso8608_reference_psd_m3(class) * n0 * n0 / (2.0 * cutoff_cycles_per_m)
}

/// One-sided PSD G_d(n₀) n₀² / (n² + n₀₀²) (m³) of the filtered-noise road at n (cycles/m).
pub fn filtered_noise_psd_m3(class: RoadClass, cutoff_cycles_per_m: f64, n_cycles_per_m: f64) -> f64 {
    let n0 = REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
    iso8608_reference_psd_m3(class) * n0 * n0
        / (n_cycles_per_m * n_cycles_per_m + cutoff_cycles_per_m * cutoff_cycles_per_m)
}

/// Variance (m²) of the filtered-noise road inside a band (cycles/m):
/// ∫ G_d(n₀) n₀² / (n² + n₀₀²) dn = G_d(n₀) n₀² / n₀₀ · [atan(n/n₀₀)] from n_lo to n_hi.
pub fn filtered_noise_band_variance_m2(class: RoadClass, cutoff_cycles_per_m: f64, n_lo: f64, n_hi: f64) -> f64 {
    let n0 = REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M;
    let c = cutoff_cycles_per_m;
    iso8608_reference_psd_m3(class) * n0 * n0 / c * ((n_hi / c).atan() - (n_lo / c).atan())
}

/// A sampled road profile q(x) (m) on a fixed distance grid, with C¹ interpolation between the
/// samples. Cheap to clone relative to a run; immutable, hence `Send + Sync`.
#[derive(Debug, Clone)]
pub struct RoadProfile {
    /// q(k Δx) (m), k = 0, 1, …; for a harmonic road one full period.
    samples_m: Vec<f64>,
    /// Δx (m).
    spacing_m: f64,
    /// Length that was asked for (m).
    length_m: f64,
    /// Harmonic roads repeat with the period `samples_m.len() · Δx`; filtered-noise roads are
    /// held flat outside the generated stretch.
    periodic: bool,
}

impl RoadProfile {
    /// Generates a road of at least `length_m` (m) for an ISO class.
    ///
    /// `cutoff_cycles_per_m` is n₀₀ (cycles/m): the corner of the first-order filter, or the lower
    /// end of the harmonic band (whose upper end is 2.83 cycles/m). The result depends only on
    /// (class, generator, cutoff, seed) and, for harmonic roads longer than 2621.41 m, on the
    /// length; for filtered noise the first stretch never depends on the length. A `Flat` road
    /// is q ≡ 0 whatever the class and seed.
    ///
    /// # Panics
    /// If the cutoff is not a positive finite number below 2.83 cycles/m or the length is not
    /// finite and ≥ 0 (the run spec is validated before this is called).
    pub fn generate(
        class: RoadClass,
        generator: RoadGenerator,
        cutoff_cycles_per_m: f64,
        seed: u64,
        length_m: f64,
    ) -> Self {
        assert!(
            cutoff_cycles_per_m.is_finite()
                && cutoff_cycles_per_m > 0.0
                && cutoff_cycles_per_m < ISO_BAND_HIGH_CYCLES_PER_M,
            "road cutoff must be in (0, {ISO_BAND_HIGH_CYCLES_PER_M}) cycles/m, got {cutoff_cycles_per_m}"
        );
        assert!(length_m.is_finite() && length_m >= 0.0, "road length must be finite and >= 0, got {length_m}");
        let dx = ROAD_GRID_SPACING_M;
        // Three spare samples keep x = length inside a full interpolation stencil.
        let needed = (length_m / dx).ceil() as usize + 3;
        let mut rng = Pcg64::seed_from_u64(seed);
        let (samples_m, periodic) = match generator {
            RoadGenerator::FilteredNoise => {
                (filtered_noise_samples(class, cutoff_cycles_per_m, dx, needed, &mut rng), false)
            }
            RoadGenerator::Flat => (vec![0.0; needed], false),
            RoadGenerator::Harmonic => {
                let period = needed.next_power_of_two().max(HARMONIC_MIN_PERIOD_SAMPLES);
                (harmonic_samples(class, cutoff_cycles_per_m, dx, period, &mut rng), true)
            }
        };
        Self { samples_m, spacing_m: dx, length_m, periodic }
    }

    /// Height q(x) (m) at distance x (m): the Catmull–Rom cubic through the grid samples.
    /// Harmonic roads are periodic; a filtered-noise road is flat at q(0) for x < 0 and at its
    /// last sample beyond the generated stretch.
    pub fn height_m(&self, x_m: f64) -> f64 {
        let (p, t) = self.stencil(x_m);
        // Catmull–Rom: q(t) = ½[2p₁ + (p₂ − p₀)t + (2p₀ − 5p₁ + 4p₂ − p₃)t² + (−p₀ + 3p₁ − 3p₂ + p₃)t³]
        let c1 = p[2] - p[0];
        let c2 = 2.0 * p[0] - 5.0 * p[1] + 4.0 * p[2] - p[3];
        let c3 = -p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3];
        p[1] + 0.5 * t * (c1 + t * (c2 + t * c3))
    }

    /// Slope dq/dx (−) at x (m): the exact derivative of [`Self::height_m`], continuous in x, so
    /// that v · slope is the rate of change of the height seen by a wheel at speed v (m/s).
    pub fn slope(&self, x_m: f64) -> f64 {
        let (p, t) = self.stencil(x_m);
        let c1 = p[2] - p[0];
        let c2 = 2.0 * p[0] - 5.0 * p[1] + 4.0 * p[2] - p[3];
        let c3 = -p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3];
        0.5 * (c1 + t * (2.0 * c2 + 3.0 * t * c3)) / self.spacing_m
    }

    /// Running integrals of the interpolant at the grid nodes, for [`Self::integral_m2`]:
    /// element k is ∫₀^{kΔx} q(u) du (m²), k = 0 … n for a periodic road of n samples (the last
    /// is one period) and k = 0 … n − 1 otherwise. Summed in order, so bit-identical per road.
    pub fn node_integrals_m2(&self) -> Vec<f64> {
        let n = self.samples_m.len();
        let cells = if self.periodic { n } else { n - 1 };
        let mut out = Vec::with_capacity(cells + 1);
        let mut sum = 0.0;
        out.push(sum);
        for k in 0..cells {
            let (p, _) = self.stencil((k as f64 + 0.5) * self.spacing_m);
            sum += self.spacing_m * cell_integral(&p, 1.0);
            out.push(sum);
        }
        out
    }

    /// Q(x) = ∫₀ˣ q(u) du (m²), the exact antiderivative of [`Self::height_m`] (the Catmull–Rom
    /// cubic integrated piece by piece, the flat extensions of a filtered-noise road included),
    /// given `nodes` = [`Self::node_integrals_m2`] of this road.
    pub fn integral_m2(&self, nodes: &[f64], x_m: f64) -> f64 {
        let q = &self.samples_m;
        let n = q.len();
        let dx = self.spacing_m;
        let s = x_m / dx;
        if self.periodic {
            let cell = crate::numeric::floor_fast(s);
            let k = (cell as i64).rem_euclid(n as i64);
            let periods = ((cell as i64) - k) / n as i64;
            let (p, t) = self.stencil(x_m);
            return periods as f64 * nodes[n] + nodes[k as usize] + dx * cell_integral(&p, t);
        }
        if s.is_nan() || s <= 0.0 {
            return q[0] * x_m;
        }
        let last = n - 1;
        if s >= last as f64 {
            return nodes[last] + q[last] * (x_m - last as f64 * dx);
        }
        let (p, t) = self.stencil(x_m);
        nodes[s as usize] + dx * cell_integral(&p, t)
    }

    /// Grid spacing Δx (m).
    pub fn grid_spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// Length that was requested (m); heights are defined, and random, at least up to it.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The four samples around x and the fractional position t ∈ [0, 1) in the cell.
    #[inline]
    fn stencil(&self, x_m: f64) -> ([f64; 4], f64) {
        let q = &self.samples_m;
        let n = q.len();
        let s = x_m / self.spacing_m;
        if self.periodic {
            let cell = crate::numeric::floor_fast(s);
            let t = s - cell;
            let k = (cell as i64).rem_euclid(n as i64) as usize;
            let at = |j: usize| q[j % n];
            return ([at(k + n - 1), at(k), at(k + 1), at(k + 2)], t);
        }
        // Outside the generated stretch the road is held flat (all four points equal).
        if s.is_nan() || s <= 0.0 {
            return ([q[0]; 4], 0.0);
        }
        let last = n - 1;
        if s >= last as f64 {
            return ([q[last]; 4], 0.0);
        }
        // s > 0 here, so truncation is the floor.
        let k = s as usize;
        let cell = k as f64;
        let t = s - cell;
        // Linear extrapolation 2q₀ − q₁ (and its mirror at the end) gives one-sided tangents.
        let p0 = if k == 0 { 2.0 * q[0] - q[1] } else { q[k - 1] };
        let p3 = if k + 2 > last { 2.0 * q[last] - q[last - 1] } else { q[k + 2] };
        ([p0, q[k], q[k + 1], p3], t)
    }
}

/// ∫₀ᵗ of the Catmull–Rom cubic of [`RoadProfile::height_m`] over the cell coordinate (in
/// cells): p₁t + ½(c₁t²/2 + c₂t³/3 + c₃t⁴/4); over a whole cell (−p₀ + 13p₁ + 13p₂ − p₃)/24.
#[inline]
fn cell_integral(p: &[f64; 4], t: f64) -> f64 {
    let c1 = p[2] - p[0];
    let c2 = 2.0 * p[0] - 5.0 * p[1] + 4.0 * p[2] - p[3];
    let c3 = -p[0] + 3.0 * p[1] - 3.0 * p[2] + p[3];
    t * (p[1] + 0.5 * t * (0.5 * c1 + t * (c2 / 3.0 + 0.25 * t * c3)))
}

/// Exact discretisation of dq/dx = −a q + b w(x), a = 2π n₀₀, b = 2π n₀ √G_d(n₀), w of one-sided
/// PSD 1: q_{k+1} = ρ q_k + σ √(1 − ρ²) ξ_{k+1}, ρ = e^(−a Δx), σ² = b²/(4a), q₀ = σ ξ₀.
/// The samples are drawn in order, so a longer road extends a shorter one bit for bit.
fn filtered_noise_samples(class: RoadClass, cutoff: f64, dx: f64, count: usize, rng: &mut Pcg64) -> Vec<f64> {
    let sigma = filtered_noise_variance_m2(class, cutoff).sqrt();
    let a_dx = 2.0 * PI * cutoff * dx;
    let rho = (-a_dx).exp();
    // 1 − ρ² without cancellation for small a Δx.
    let innovation = sigma * (-(-2.0 * a_dx).exp_m1()).sqrt();
    let mut out = Vec::with_capacity(count);
    let first: f64 = StandardNormal.sample(rng);
    let mut q = sigma * first;
    out.push(q);
    for _ in 1..count {
        let xi: f64 = StandardNormal.sample(rng);
        q = rho * q + innovation * xi;
        out.push(q);
    }
    out
}

/// One period (`period` samples, a power of two) of Σ A_k cos(2π k j / N + φ_k) with
/// bin k at n_k = k Δn, Δn = 1/(N Δx), A_k² / 2 = ∫ G_d over [n_k ± Δn/2] ∩ [n_lo, 2.83].
/// The inverse real FFT computes x_j = Σ_k X_k e^(i2πkj/N) over both halves of the spectrum,
/// so X_k = (A_k/2) e^(iφ_k).
fn harmonic_samples(class: RoadClass, n_lo: f64, dx: f64, period: usize, rng: &mut Pcg64) -> Vec<f64> {
    let g0 = iso8608_reference_psd_m3(class);
    let n_hi = ISO_BAND_HIGH_CYCLES_PER_M;
    let dn = 1.0 / (period as f64 * dx);
    let inverse = inverse_plan(period);
    let mut spectrum = inverse.make_input_vec();
    let k_first = ((n_lo / dn - 0.5).floor().max(0.0) as usize).max(1);
    // n_hi is far below the grid's Nyquist frequency (50 cycles/m), so no bin reaches N/2.
    let k_last = ((n_hi / dn + 0.5).ceil() as usize).min(period / 2 - 1);
    for (k, bin) in spectrum.iter_mut().enumerate().take(k_last + 1).skip(k_first) {
        let lo = ((k as f64 - 0.5) * dn).max(n_lo);
        let hi = ((k as f64 + 0.5) * dn).min(n_hi);
        let power_m2 = band_variance_m2(g0, lo, hi);
        // One phase per bin in the band, drawn in increasing k, empty bins included.
        let phase = 2.0 * PI * rng.random::<f64>();
        let amplitude = (2.0 * power_m2).sqrt();
        *bin = Complex64::from_polar(0.5 * amplitude, phase);
    }
    let mut out = inverse.make_output_vec();
    let mut scratch = inverse.make_scratch_vec();
    inverse
        .process_with_scratch(&mut spectrum, &mut out, &mut scratch)
        .expect("DC and Nyquist bins are zero and the buffers have the planned sizes");
    out
}

/// Inverse real FFT plan of length n, planned once per process: planning a 2¹⁹-point transform
/// costs as much as running it, and every harmonic road of normal length uses the same size.
fn inverse_plan(n: usize) -> Arc<dyn ComplexToReal<f64>> {
    static PLANNER: LazyLock<Mutex<RealFftPlanner<f64>>> = LazyLock::new(|| Mutex::new(RealFftPlanner::new()));
    // A poisoned lock only means another thread panicked while planning; the cache is still valid.
    let mut planner = PLANNER.lock().unwrap_or_else(|e| e.into_inner());
    planner.plan_fft_inverse(n)
}
