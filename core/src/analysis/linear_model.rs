//! Linearised quarter-car models about static equilibrium: matrices, modes and frequency responses.
//!
//! Displacements are measured from static equilibrium, so gravity and preloads drop out and the
//! motion obeys
//!
//! ```text
//! M ẍ + C ẋ + K x = b_q q + b_q̇ q̇ + b_u u
//! ```
//!
//! with q the road height (m) and u the UMP force (N). For the three-mass models
//! x = (z_s, z_st, z_r):
//!
//! ```text
//!     ⎡m_s          ⎤       ⎡ c  −c     ⎤       ⎡ k   −k                 ⎤
//! M = ⎢    m_st     ⎥   C = ⎢−c   c     ⎥   K = ⎢−k   k + k_b'   −k_b'    ⎥
//!     ⎣         m_r ⎦       ⎣         c_t⎦       ⎣    −k_b'       k_b' + k_t⎦
//!
//! b_q = (0, 0, k_t),  b_q̇ = (0, 0, c_t),  b_u = (0, +1, −1)
//! ```
//!
//! where k is the air spring's linear stiffness k₁ + k₂ and k_b' = k_b − k_ump for the HDD-AS
//! model: the UMP grows with the eccentricity e = z_st − z_r at a rate k_ump and pushes the
//! stator further away from the rotor, i.e. it acts as a negative bearing stiffness. The
//! traditional 3-DOF model keeps k_b' = k_b and treats the UMP as an outside force. The
//! traditional 2-DOF model merges stator and rotor into one unsprung mass m_u = m_st + m_r on the
//! tyre, x = (z_s, z_u), b_u = (0, 1).
//!
//! Modes: undamped frequencies and shapes solve the generalised symmetric problem
//! K φ = ω² M φ (through M^-1/2 K M^-1/2); damped frequencies and damping ratios come from the
//! eigenvalues λ of the first-order system ẏ = A y, A = [[0, I], [−M⁻¹K, −M⁻¹C]], λ = −ζω_n ± iω_d.

use nalgebra::{DMatrix, DVector, Schur, SymmetricEigen};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::model::air_spring::AirSpring;
use crate::run_spec::{ModelVariant, RunSpec};

/// How a damped mode moves: the form of its eigenvalues of the state matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModeKind {
    /// A conjugate pair λ = −ζω_n ± iω_d: a decaying oscillation at ω_d.
    Underdamped,
    /// Two real roots λ₁, λ₂: the mode creeps back without oscillating, with the time constants
    /// −1/λ₁ and −1/λ₂ (it has no damped frequency).
    Overdamped,
}

/// One mode of the linearised model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Readable name: "body", "wheel hop" or "rotor–stator" (vertical), or "tread ring" (the
    /// rim turning against the rigid-ring tyre's belt on k_θ, with that tyre only;
    /// [`RingRotation`]).
    pub name: String,
    /// Undamped natural frequency (Hz), √(ω²)/2π of K φ = ω² M φ. Negative (−√|ω²|/2π) when
    /// ω² < 0, i.e. when the stiffness is not positive definite (k_ump ≥ k_b) and the mode
    /// diverges statically.
    pub natural_frequency_hz: f64,
    /// Whether the damped mode oscillates (a conjugate pair) or not (two real roots).
    pub kind: ModeKind,
    /// Damped natural frequency ω_d/2π = |Im λ|/2π (Hz) of an underdamped mode; `None` (JSON
    /// `null`) for an overdamped one, which does not oscillate.
    pub damped_frequency_hz: Option<f64>,
    /// Of an overdamped mode, the time constants τ = −1/λ of its two real roots (s), shorter
    /// first; a negative τ is a growth time (the root is positive). `None` when underdamped.
    pub time_constants_s: Option<[f64; 2]>,
    /// Modal damping ratio ζ = −Re λ / |λ| (-). For an overdamped mode (two real roots λ₁, λ₂)
    /// it is −(λ₁ + λ₂) / (2√(λ₁λ₂)) ≥ 1; 0 for a mode without restoring force (ω_n = 0).
    pub damping_ratio: f64,
    /// Undamped mode shape over the degrees of freedom, largest entry scaled to 1.
    pub shape: Vec<f64>,
    /// Names of the degrees of freedom, in the order of `shape`.
    pub dofs: Vec<String>,
    /// Modulus of the damped eigenvalue |λ|/2π = ω_n/2π of the damped system (Hz). It differs
    /// from `natural_frequency_hz` because the damper also couples the masses.
    pub damped_natural_frequency_hz: f64,
    /// The other modes this damped mode has merged with. Modes i and j have merged when the
    /// damped motion of either holds a share of at least [`MERGED_SHARE`] of the other's
    /// undamped shape (the share is the mass-weighted MAC of the damped eigenvector with the
    /// undamped shape; the shares of all undamped shapes in one motion sum to 1). Empty for a
    /// mode whose damped motion is still its own. Heavy suspension damping locks body and wheel
    /// together, so the "body" pair then oscillates as body and wheel on the tyre, above the
    /// body's undamped frequency.
    pub merged_with: Vec<String>,
    /// Whether the mode decays (every eigenvalue of it has Re λ ≤ 0 and ω² ≥ 0).
    pub stable: bool,
}

impl Mode {
    /// How the damped mode moves, in words: "1.0746 Hz" (its damped frequency),
    /// "overdamped (τ₁ = 0.0040 s, τ₂ = 0.4023 s)", followed by " merged with wheel hop" when
    /// it has merged with other modes.
    pub fn damped_motion_text(&self) -> String {
        let motion = match (self.kind, self.damped_frequency_hz, self.time_constants_s) {
            (ModeKind::Overdamped, _, Some([t1, t2])) => format!("overdamped (τ₁ = {t1:.4} s, τ₂ = {t2:.4} s)"),
            (_, Some(f), _) => format!("{f:.4} Hz"),
            _ => "—".to_string(),
        };
        if self.merged_with.is_empty() {
            motion
        } else {
            format!("{motion}, merged with {}", self.merged_with.join(", "))
        }
    }
}

/// Share of a damped mode's motion (mass-weighted MAC, −) in another undamped mode from which
/// the two count as merged.
pub const MERGED_SHARE: f64 = 0.25;

/// Input of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrfInput {
    /// Road height q (responses per m of q).
    Road,
    /// UMP force pair: +1 N on the stator, −1 N on the rotor (2-DOF: +1 N on the unsprung mass).
    Ump,
}

/// Output of a frequency response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrfOutput {
    /// Suspension deflection z_s − z_st (2-DOF: z_s − z_u) (m).
    SuspensionDeflection,
    /// Tyre dynamic load k_t (z_r − q) + c_t (ż_r − q̇) (N); z_u in place of z_r for the 2-DOF model.
    /// (Its serde name keeps the spelling it was published with.)
    #[serde(rename = "TireDynamicLoad")]
    TyreDynamicLoad,
    /// Sprung-mass acceleration z̈_s (m/s²).
    SprungAccel,
    /// Eccentricity change z_st − z_r (m); identically 0 for the 2-DOF model, which has no bearing.
    Eccentricity,
    /// Dynamic force through the bearing, k_b (z_r − z_st) on the stator (N): the physical
    /// spring k_b, not k_b − k_ump, so with the UMP as the input it is the force the pull makes
    /// the bearing pass on. Identically 0 for the 2-DOF model, which has no bearing.
    BearingForce,
}

/// The linearised quarter car of one run spec. Matrices are in SI units, ordered as `dof_names`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// Model variant the matrices describe.
    pub variant: ModelVariant,
    /// Names of the degrees of freedom (absolute vertical displacements, m).
    pub dof_names: Vec<&'static str>,
    /// Mass matrix M (kg).
    pub mass_kg: DMatrix<f64>,
    /// Damping matrix C (N·s/m).
    pub damping_ns_per_m: DMatrix<f64>,
    /// Stiffness matrix K (N/m).
    pub stiffness_n_per_m: DMatrix<f64>,
    /// Generalised force per metre of road height, b_q (N/m).
    pub road_stiffness_input_n_per_m: DVector<f64>,
    /// Generalised force per unit road velocity, b_q̇ (N·s/m).
    pub road_damping_input_ns_per_m: DVector<f64>,
    /// Generalised force per newton of UMP, b_u (-).
    pub ump_input: DVector<f64>,
    /// Air-spring linear stiffness k = k₁ + k₂ (N/m).
    pub air_spring_stiffness_n_per_m: f64,
    /// Suspension damping c (N·s/m).
    pub suspension_damping_ns_per_m: f64,
    /// Net bearing stiffness between stator and rotor, k_b − k_ump for HDD-AS, k_b for the
    /// traditional 3-DOF model, 0 (no bearing) for the 2-DOF model (N/m).
    pub net_bearing_stiffness_n_per_m: f64,
    /// The bearing's own stiffness k_b, 0 for the 2-DOF model (N/m).
    pub bearing_stiffness_n_per_m: f64,
    /// Tyre stiffness k_t (N/m).
    pub tire_stiffness_n_per_m: f64,
    /// Tyre damping c_t (N·s/m).
    pub tire_damping_ns_per_m: f64,
    /// Sprung mass m_s (kg).
    pub sprung_mass_kg: f64,
    /// The tread ring's rotation with the rigid-ring tyre (`None` with the brush tyre): its
    /// mode is listed after the vertical ones.
    pub ring: Option<RingRotation>,
}

/// Cap on the QR sweeps of the eigen-solvers; a 6×6 system converges in a few dozen.
const MAX_ITERATIONS: usize = 10_000;

/// Index of the body in every variant.
const BODY: usize = 0;
/// Index of the stator (the unsprung mass for the 2-DOF model).
const STATOR: usize = 1;

impl LinearModel {
    /// The linearised model of `spec` (its own variant), with the UMP entering as the negative
    /// stiffness k_ump = ∂F_y/∂e of the spec's motor, from the shared UMP-model cache (building
    /// the field model costs milliseconds; a sweep reuses it).
    pub fn for_spec(spec: &RunSpec) -> Self {
        Self::new(spec, crate::model::ump_model::shared_ump_model(&spec.motor).stiffness_n_per_m())
    }

    /// Builds M, C, K and the input vectors for `spec.model`. `ump_stiffness_n_per_m` is the
    /// UMP gradient dF_ump/de (N/m); only the HDD-AS model uses it (k_b' = k_b − k_ump).
    pub fn new(spec: &RunSpec, ump_stiffness_n_per_m: f64) -> Self {
        let v = &spec.vehicle;
        let k = AirSpring::new(v).stiffness_n_per_m();
        let c = spec.damping_ns_per_m;
        let (kt, ct) = (v.tire_stiffness_n_per_m, v.tire_damping_ns_per_m);
        let (ms, mst, mr) = (v.sprung_mass_kg, v.stator_mass_kg, v.rotor_mass_kg);
        let base = |variant, dof_names, kb: f64, mass_kg, damping, stiffness, road_k, road_c, ump| LinearModel {
            variant,
            dof_names,
            mass_kg,
            damping_ns_per_m: damping,
            stiffness_n_per_m: stiffness,
            road_stiffness_input_n_per_m: road_k,
            road_damping_input_ns_per_m: road_c,
            ump_input: ump,
            air_spring_stiffness_n_per_m: k,
            suspension_damping_ns_per_m: c,
            net_bearing_stiffness_n_per_m: kb,
            bearing_stiffness_n_per_m: match spec.model {
                ModelVariant::Traditional2Dof => 0.0,
                _ => v.bearing_stiffness_n_per_m,
            },
            tire_stiffness_n_per_m: kt,
            tire_damping_ns_per_m: ct,
            sprung_mass_kg: ms,
            ring: RingRotation::for_spec(spec),
        };
        match spec.model {
            ModelVariant::Traditional2Dof => base(
                spec.model,
                vec!["sprung", "unsprung"],
                0.0,
                DMatrix::from_diagonal(&DVector::from_vec(vec![ms, mst + mr])),
                DMatrix::from_row_slice(2, 2, &[c, -c, -c, c + ct]),
                DMatrix::from_row_slice(2, 2, &[k, -k, -k, k + kt]),
                DVector::from_vec(vec![0.0, kt]),
                DVector::from_vec(vec![0.0, ct]),
                DVector::from_vec(vec![0.0, 1.0]),
            ),
            ModelVariant::HddAs | ModelVariant::Traditional3Dof => {
                let kb = match spec.model {
                    ModelVariant::HddAs => v.bearing_stiffness_n_per_m - ump_stiffness_n_per_m,
                    _ => v.bearing_stiffness_n_per_m,
                };
                base(
                    spec.model,
                    vec!["sprung", "stator", "rotor"],
                    kb,
                    DMatrix::from_diagonal(&DVector::from_vec(vec![ms, mst, mr])),
                    DMatrix::from_row_slice(3, 3, &[c, -c, 0.0, -c, c, 0.0, 0.0, 0.0, ct]),
                    DMatrix::from_row_slice(3, 3, &[k, -k, 0.0, -k, k + kb, -kb, 0.0, -kb, kb + kt]),
                    DVector::from_vec(vec![0.0, 0.0, kt]),
                    DVector::from_vec(vec![0.0, 0.0, ct]),
                    DVector::from_vec(vec![0.0, 1.0, -1.0]),
                )
            }
        }
    }

    /// Names of the degrees of freedom, in matrix order.
    pub fn dof_names(&self) -> &[&'static str] {
        &self.dof_names
    }

    /// Nominal damping ratio of the body on the air spring alone, ζ₀ = c / (2√(k m_s)) (-).
    pub fn nominal_damping_ratio(&self) -> f64 {
        self.suspension_damping_ns_per_m / (2.0 * (self.air_spring_stiffness_n_per_m * self.sprung_mass_kg).sqrt())
    }

    /// Index of the mass that touches the road (the rotor, or the unsprung mass for 2-DOF).
    fn contact_index(&self) -> usize {
        self.dof_names.len() - 1
    }

    /// Undamped modes (ω² in rad²/s², M-orthonormal shapes), ascending in ω².
    ///
    /// Solves K φ = ω² M φ as the symmetric problem (M^-1/2 K M^-1/2) v = ω² v, φ = M^-1/2 v, which
    /// keeps the shapes exactly M-orthogonal. `None` if the iteration does not converge.
    pub fn undamped_modes(&self) -> Option<Vec<(f64, DVector<f64>)>> {
        let inv_sqrt_m = DMatrix::from_diagonal(&self.mass_kg.diagonal().map(|m| 1.0 / m.sqrt()));
        let reduced = &inv_sqrt_m * &self.stiffness_n_per_m * &inv_sqrt_m;
        let symmetric = (&reduced + reduced.transpose()) * 0.5;
        let eigen = SymmetricEigen::try_new(symmetric, f64::EPSILON, MAX_ITERATIONS)?;
        let mut modes: Vec<(f64, DVector<f64>)> = (0..eigen.eigenvalues.len())
            .map(|j| (eigen.eigenvalues[j], &inv_sqrt_m * eigen.eigenvectors.column(j)))
            .collect();
        modes.sort_by(|a, b| a.0.total_cmp(&b.0));
        Some(modes)
    }

    /// The 2n eigenvalues of the state matrix, from its real Schur form; `None` if the
    /// iteration does not converge.
    pub fn state_eigenvalues(&self) -> Option<DVector<Complex64>> {
        Schur::try_new(self.state_matrix(), f64::EPSILON, MAX_ITERATIONS).map(|schur| schur.complex_eigenvalues())
    }

    /// First-order system matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] for the state y = (x, ẋ).
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let n = self.dof_names.len();
        let inv_m = DMatrix::from_diagonal(&self.mass_kg.diagonal().map(|m| 1.0 / m));
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&inv_m * &self.stiffness_n_per_m));
        a.view_mut((n, n), (n, n)).copy_from(&(-&inv_m * &self.damping_ns_per_m));
        a
    }

    /// Whether every mass is positive and every matrix entry finite. The iterative eigen-solvers
    /// need this: on NaN or infinite entries they do not converge.
    pub fn is_well_posed(&self) -> bool {
        self.mass_kg.diagonal().iter().all(|m| m.is_finite() && *m > 0.0)
            && self.stiffness_n_per_m.iter().chain(self.damping_ns_per_m.iter()).all(|x| x.is_finite())
    }

    /// Modes of an ill-posed model: the default names, every number NaN, `stable = false`.
    fn undefined_modes(&self) -> Vec<Mode> {
        let n = self.dof_names.len();
        let names: &[&str] = if n == 3 { &["body", "wheel hop", "rotor–stator"] } else { &["body", "wheel hop"] };
        names
            .iter()
            .map(|name| Mode {
                name: name.to_string(),
                natural_frequency_hz: f64::NAN,
                kind: ModeKind::Underdamped,
                damped_frequency_hz: Some(f64::NAN),
                time_constants_s: None,
                damping_ratio: f64::NAN,
                shape: vec![f64::NAN; n],
                dofs: self.dof_names.iter().map(|s| s.to_string()).collect(),
                damped_natural_frequency_hz: f64::NAN,
                merged_with: Vec::new(),
                stable: false,
            })
            .collect()
    }

    /// Whether every eigenvalue of the state matrix has Re λ ≤ 0 (up to rounding); false for a
    /// model that is not [`well posed`](Self::is_well_posed).
    pub fn is_stable(&self) -> bool {
        let Some(eig) = self.is_well_posed().then(|| self.state_eigenvalues()).flatten() else {
            return false;
        };
        let scale = eig.iter().map(|l| l.norm()).fold(1.0, f64::max);
        eig.iter().all(|l| l.re <= 1e-9 * scale)
    }

    /// The vertical modes sorted by undamped frequency and named "body", "wheel hop",
    /// "rotor–stator", then, with the rigid-ring tyre, the [`tread ring`](RingRotation::mode)'s
    /// rotational mode. A model that is not [`well posed`](Self::is_well_posed) gets NaN modes.
    /// The rotation does not act back on the vertical motion (it sees the vertical loads only
    /// through f F_z, a term of its input), so the state matrix of the two together is block
    /// triangular and its eigenvalues are those of the two blocks: each block's modes are
    /// modes of the whole.
    pub fn modes(&self) -> Vec<Mode> {
        let mut modes = self.vertical_modes();
        modes.extend(self.ring.as_ref().map(RingRotation::mode));
        modes
    }

    /// The vertical modes alone (see [`Self::modes`]).
    ///
    /// Each undamped shape is matched to the damped eigenvalue (a conjugate pair, or two real
    /// roots when overdamped) whose displacement eigenvector resembles it most in the mass-weighted
    /// modal assurance criterion |φᵀMψ|² / (φᵀMφ · ψᴴMψ), so the pairing survives any damping.
    pub fn vertical_modes(&self) -> Vec<Mode> {
        let solved = self.is_well_posed().then(|| self.undamped_modes().zip(self.damped_units())).flatten();
        let Some((undamped, singles)) = solved else {
            return self.undefined_modes();
        };
        let units = self.assign_units(&undamped, singles);
        let names = self.mode_names(&undamped);
        let dofs: Vec<String> = self.dof_names.iter().map(|s| s.to_string()).collect();
        let two_pi = 2.0 * std::f64::consts::PI;
        let scale = units.iter().flat_map(|u| &u.roots).map(|l| l.norm()).fold(1.0, f64::max);
        // Rounding of the eigenvalues of A is of order ε‖A‖; anything larger is a real growth rate.
        let tol = 1e-9 * scale;
        let shapes: Vec<&DVector<f64>> = undamped.iter().map(|(_, phi)| phi).collect();
        undamped
            .iter()
            .enumerate()
            .zip(&units)
            .map(|((index, (omega_sq, shape)), unit)| {
                let roots = &unit.roots;
                let (omega_n, zeta, kind, omega_d, time_constants_s) = match roots.as_slice() {
                    [l] => (l.norm(), -l.re / l.norm(), ModeKind::Underdamped, Some(l.im.abs()), None),
                    [a, b] => {
                        // Two real roots of one overdamped (or divergent) mode: λ₁λ₂ = ω_n², λ₁+λ₂ = −2ζω_n.
                        let omega_n = (a.re * b.re).abs().sqrt();
                        let zeta = if omega_n > 1e-6 * scale { -(a.re + b.re) / (2.0 * omega_n) } else { 0.0 };
                        let (t1, t2) = (-1.0 / a.re, -1.0 / b.re);
                        let taus = if t1.abs() <= t2.abs() { [t1, t2] } else { [t2, t1] };
                        (omega_n, zeta, ModeKind::Overdamped, None, Some(taus))
                    }
                    _ => unreachable!("a unit holds one complex root or two real roots"),
                };
                // An undamped system's roots sit on the imaginary axis up to rounding.
                let zeta = if zeta.abs() < 1e-10 { 0.0 } else { zeta };
                let decays = roots.iter().all(|l| l.re <= tol);
                let largest = shape.iter().copied().fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
                let scaled: Vec<f64> = shape.iter().map(|x| if largest != 0.0 { x / largest } else { *x }).collect();
                // Merging is mutual: modes i and j have merged when either one's damped motion
                // holds a share of at least MERGED_SHARE of the other's undamped shape.
                let merged_with = (0..shapes.len())
                    .filter(|&j| j != index)
                    .filter(|&j| {
                        unit.share_in(self, shapes[j]) >= MERGED_SHARE
                            || units[j].share_in(self, shapes[index]) >= MERGED_SHARE
                    })
                    .map(|j| names[j].to_string())
                    .collect();
                Mode {
                    name: names[index].to_string(),
                    natural_frequency_hz: omega_sq.signum() * omega_sq.abs().sqrt() / two_pi,
                    kind,
                    damped_frequency_hz: omega_d.map(|w| w / two_pi),
                    time_constants_s,
                    damping_ratio: zeta,
                    shape: scaled,
                    dofs: dofs.clone(),
                    damped_natural_frequency_hz: omega_n / two_pi,
                    merged_with,
                    stable: decays && *omega_sq >= 0.0,
                }
            })
            .collect()
    }

    /// The eigenvalues of A as single-root candidates with their displacement eigenvectors: each
    /// conjugate pair once (Im λ > 0) and every real root; `assign_units` pairs the real ones.
    fn damped_units(&self) -> Option<Vec<DampedUnit>> {
        let eig = self.state_eigenvalues()?;
        let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max).max(1e-300);
        // A pair closer to the real axis than this is a double real root split by rounding.
        let tol = 1e-6 * scale;
        let mut complex = Vec::new();
        let mut real = Vec::new();
        for l in eig.iter() {
            if l.im > tol {
                complex.push(*l);
            } else if l.im.abs() <= tol {
                real.push(Complex64::new(l.re, 0.0));
            }
        }
        Some(
            complex
                .into_iter()
                .chain(real)
                .map(|l| DampedUnit { roots: vec![l], vectors: vec![self.displacement_eigenvector(l)] })
                .collect(),
        )
    }

    /// Null vector ψ of the quadratic pencil (λ²M + λC + K) ψ = 0: the displacement part of the
    /// state-space eigenvector of λ.
    fn displacement_eigenvector(&self, lambda: Complex64) -> DVector<Complex64> {
        let to_c = |m: &DMatrix<f64>| m.map(|x| Complex64::new(x, 0.0));
        let pencil = to_c(&self.mass_kg) * (lambda * lambda)
            + to_c(&self.damping_ns_per_m) * lambda
            + to_c(&self.stiffness_n_per_m);
        let svd = pencil.svd(false, true);
        let v_t = svd.v_t.expect("requested V^H");
        let smallest = (0..svd.singular_values.len())
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .expect("non-empty pencil");
        v_t.row(smallest).transpose().map(|z| z.conj())
    }

    /// Mass-weighted modal assurance criterion between a real shape φ and a complex vector ψ.
    fn mac(&self, phi: &DVector<f64>, psi: &DVector<Complex64>) -> f64 {
        let m = self.mass_kg.diagonal();
        let cross: Complex64 = (0..phi.len()).map(|i| psi[i] * (m[i] * phi[i])).sum();
        let phi_norm: f64 = (0..phi.len()).map(|i| m[i] * phi[i] * phi[i]).sum();
        let psi_norm: f64 = (0..phi.len()).map(|i| m[i] * psi[i].norm_sqr()).sum();
        if phi_norm > 0.0 && psi_norm > 0.0 { cross.norm_sqr() / (phi_norm * psi_norm) } else { 0.0 }
    }

    /// Pairs the real roots into overdamped modes and gives each undamped mode one unit, choosing
    /// the pairing and assignment with the largest summed MAC. Returns the units in the order of
    /// `undamped`.
    fn assign_units(&self, undamped: &[(f64, DVector<f64>)], singles: Vec<DampedUnit>) -> Vec<DampedUnit> {
        let (complex, real): (Vec<DampedUnit>, Vec<DampedUnit>) =
            singles.into_iter().partition(|u| u.roots[0].im != 0.0);
        let n = undamped.len();
        let mut best: Option<(f64, Vec<DampedUnit>)> = None;
        for pairing in perfect_matchings(real.len()) {
            let mut candidates: Vec<DampedUnit> = complex.clone();
            for (a, b) in pairing {
                candidates.push(DampedUnit {
                    roots: vec![real[a].roots[0], real[b].roots[0]],
                    vectors: vec![real[a].vectors[0].clone(), real[b].vectors[0].clone()],
                });
            }
            if candidates.len() != n {
                continue;
            }
            let score = |mode: usize, unit: &DampedUnit| {
                unit.vectors.iter().map(|psi| self.mac(&undamped[mode].1, psi)).sum::<f64>() / unit.vectors.len() as f64
            };
            for perm in permutations(n) {
                let total: f64 = perm.iter().enumerate().map(|(mode, &u)| score(mode, &candidates[u])).sum();
                if best.as_ref().is_none_or(|(b, _)| total > *b) {
                    best = Some((total, perm.iter().map(|&u| candidates[u].clone()).collect()));
                }
            }
        }
        // 2n finite eigenvalues always form n units; only non-finite parameters get here.
        best.map(|(_, units)| units).unwrap_or_else(|| {
            let nan = Complex64::new(f64::NAN, f64::NAN);
            vec![DampedUnit { roots: vec![nan], vectors: vec![DVector::from_element(n, nan)] }; n]
        })
    }

    /// Names each undamped mode by the mass that dominates its shape: the body mode has the
    /// largest share of kinetic energy in m_s; of the others, the one whose stator and rotor move
    /// most against each other is the rotor–stator mode and the other is wheel hop.
    fn mode_names(&self, undamped: &[(f64, DVector<f64>)]) -> Vec<&'static str> {
        let m = self.mass_kg.diagonal();
        let body_share = |phi: &DVector<f64>| {
            let total: f64 = (0..phi.len()).map(|i| m[i] * phi[i] * phi[i]).sum();
            m[BODY] * phi[BODY] * phi[BODY] / total
        };
        let body = (0..undamped.len())
            .max_by(|&a, &b| body_share(&undamped[a].1).total_cmp(&body_share(&undamped[b].1)))
            .expect("at least two modes");
        let mut names = vec!["wheel hop"; undamped.len()];
        names[body] = "body";
        if undamped.len() == 3 {
            let rotor = self.contact_index();
            // In-phase motion gives +½, opposite motion −½.
            let phase = |phi: &DVector<f64>| {
                let (a, b) = (phi[STATOR], phi[rotor]);
                let sum = a * a + b * b;
                if sum > 0.0 { a * b / sum } else { 0.0 }
            };
            let rotor_stator = (0..3)
                .filter(|&j| j != body)
                .min_by(|&a, &b| phase(&undamped[a].1).total_cmp(&phase(&undamped[b].1)))
                .expect("two non-body modes");
            names[rotor_stator] = "rotor–stator";
        }
        names
    }

    /// Complex frequency response H(f) from `input` to `output` at each frequency (Hz), from
    /// (K − ω²M + iωC) X = B(ω) with B = b_q + iω b_q̇ (road) or b_u (UMP). Units: the output's
    /// unit per m of road height or per N of UMP. A frequency at which the dynamic stiffness is
    /// singular (an undamped resonance hit exactly) gives NaN.
    pub fn frequency_response(&self, input: FrfInput, output: FrfOutput, frequency_hz: &[f64]) -> Vec<Complex64> {
        let n = self.dof_names.len();
        let i = Complex64::i();
        let contact = self.contact_index();
        frequency_hz
            .iter()
            .map(|&f| {
                let w = 2.0 * std::f64::consts::PI * f;
                let z = DMatrix::from_fn(n, n, |r, c| {
                    Complex64::new(
                        self.stiffness_n_per_m[(r, c)] - w * w * self.mass_kg[(r, c)],
                        w * self.damping_ns_per_m[(r, c)],
                    )
                });
                let (force, road) = match input {
                    FrfInput::Road => (
                        DVector::from_fn(n, |r, _| {
                            self.road_stiffness_input_n_per_m[r] + i * w * self.road_damping_input_ns_per_m[r]
                        }),
                        Complex64::new(1.0, 0.0),
                    ),
                    FrfInput::Ump => (self.ump_input.map(|x| Complex64::new(x, 0.0)), Complex64::new(0.0, 0.0)),
                };
                let Some(x) = z.lu().solve(&force) else {
                    return Complex64::new(f64::NAN, f64::NAN);
                };
                match output {
                    FrfOutput::SuspensionDeflection => x[BODY] - x[STATOR],
                    FrfOutput::TyreDynamicLoad => {
                        (self.tire_stiffness_n_per_m + i * w * self.tire_damping_ns_per_m) * (x[contact] - road)
                    }
                    FrfOutput::SprungAccel => -w * w * x[BODY],
                    FrfOutput::Eccentricity if n == 3 => x[STATOR] - x[contact],
                    FrfOutput::BearingForce if n == 3 => self.bearing_stiffness_n_per_m * (x[contact] - x[STATOR]),
                    FrfOutput::Eccentricity | FrfOutput::BearingForce => Complex64::new(0.0, 0.0),
                }
            })
            .collect()
    }
}

/// Candidate modal unit: one complex root (Im > 0) or two real roots, with displacement vectors.
#[derive(Debug, Clone)]
struct DampedUnit {
    roots: Vec<Complex64>,
    vectors: Vec<DVector<Complex64>>,
}

impl DampedUnit {
    /// Share (mass-weighted MAC, mean over the unit's roots) of the undamped shape `phi` in this
    /// unit's motion.
    fn share_in(&self, model: &LinearModel, phi: &DVector<f64>) -> f64 {
        self.vectors.iter().map(|psi| model.mac(phi, psi)).sum::<f64>() / self.vectors.len() as f64
    }
}

/// All ways to split 0..count (count even) into unordered pairs.
fn perfect_matchings(count: usize) -> Vec<Vec<(usize, usize)>> {
    fn rec(rest: &[usize]) -> Vec<Vec<(usize, usize)>> {
        let Some((&first, tail)) = rest.split_first() else {
            return vec![Vec::new()];
        };
        let mut out = Vec::new();
        for (j, &partner) in tail.iter().enumerate() {
            let others: Vec<usize> = tail.iter().enumerate().filter(|&(k, _)| k != j).map(|(_, &x)| x).collect();
            for mut m in rec(&others) {
                m.push((first, partner));
                out.push(m);
            }
        }
        out
    }
    if count % 2 == 1 {
        return Vec::new();
    }
    rec(&(0..count).collect::<Vec<_>>())
}

/// All orderings of 0..n.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for p in permutations(n - 1) {
        for pos in 0..=p.len() {
            let mut q = p.clone();
            q.insert(pos, n - 1);
            out.push(q);
        }
    }
    out
}

/// `count` frequencies (Hz) spaced evenly in log f from `f_min` to `f_max`, both included.
/// Empty unless 0 < f_min ≤ f_max and both are finite; a single point gives `[f_min]`.
pub fn log_frequencies_hz(f_min: f64, f_max: f64, count: usize) -> Vec<f64> {
    if !(f_min > 0.0 && f_max >= f_min && f_max.is_finite()) || count == 0 {
        return Vec::new();
    }
    if count == 1 {
        return vec![f_min];
    }
    let (a, b) = (f_min.ln(), f_max.ln());
    (0..count).map(|j| (a + (b - a) * j as f64 / (count - 1) as f64).exp()).collect()
}

/// Level 20·log₁₀|H| (dB) of a magnitude |H|; the same as [`super::spectrum::to_db`].
pub use super::spectrum::to_db as decibels;

/// Name of the tread ring's rotational mode in [`LinearModel::modes`].
pub const TREAD_RING: &str = "tread ring";

/// The rotation of rim and tread ring with the rigid-ring tyre (`core/src/model/tread_ring.rs`),
/// linearised about the steady run at the spec's speed: the rim (with the rotor) turns against
/// the ring on the torsional spring k_θ and damper c_θ, the tyre's slip ties the ring to the
/// road, and the motor, fed by the speed loop, drives the rim. With the state
/// y = (i, ω, φ, ω_ring, ∫e_ω [, v]), i the current of the conducting phase pair (A), ω the
/// rim's speed, φ = θ_rim − θ_ring the twist and e_ω = ω_ref − ω the speed error:
///
/// ```text
/// 2L₁ di/dt      = −2R i − (K_p + 2K_e) ω + K_i ∫e_ω          (u* = K_p e_ω + K_i ∫e_ω, back-EMF 2K_e ω)
/// J_wheel dω/dt  = 2K_e i − k_θ φ − c_θ (ω − ω_ring) − B ω
/// dφ/dt          = ω − ω_ring
/// J_ring dω_ring/dt = k_θ φ + c_θ (ω − ω_ring) − c_t ω_ring [+ (C_s r/v) δv]
/// d∫e_ω/dt       = −ω
/// m dv/dt        = (C_s r/v) ω_ring − (C_s/v + ¼ρC_dA v) δv    (vehicle DOF only)
/// ```
///
/// about the two-phase conduction of the trapezoidal BLDC drive (`docs/model.md` §2, averaged
/// over the commutation: the pair's torque 2K_e i, its back-EMF 2K_e ω), at zero slip, where
/// the brush force's slope is C_s (its value at the static load, for either contact length) and
/// the slip s = (ω_ring r − v)/max(ω_ring r, v, v_min) gives the tyre's moment r F_x the slope
/// c_t = C_s r²/max(v, v_min) (N·m·s/rad) in ω_ring: to the ring the road is a damper. When the
/// steady command reaches the DC-link voltage (or 0) the loop is saturated and its gains drop
/// out (K_p = K_i = 0). The mode is the complex pair of the state matrix whose eigenvector
/// holds the largest share of the twist's energy ½k_θ|φ|² (of ½(2L₁)|i|² + ½J_wheel|ω|² +
/// ½k_θ|φ|² + ½J_ring|ω_ring|² + ½m|δv|²); two real roots when it is overdamped.
///
/// Closed forms it reduces to (tested): with the road, the motor and the loop removed (c_t = 0,
/// K_e = K_p = K_i = 0, B = 0) the free two-inertia mode (1/2π)√(k_θ(1/J_ring + 1/J_wheel))
/// (40.05 Hz at the defaults) with ζ = c_θ/(2√(k_θ J_eff)); with the ring held (c_t → ∞) and
/// the motor removed, (1/2π)√(k_θ/J_wheel) (28.3 Hz). The default motor and speed loop stiffen
/// the rim: 32.0 Hz at 500 rpm (29 Hz with the loop's gains at zero, the back-EMF's damping
/// alone; `docs/model.md` §6).
#[derive(Debug, Clone, PartialEq)]
pub struct RingRotation {
    /// J_wheel = J − J_ring, rotor and rim (kg·m²).
    pub wheel_inertia_kg_m2: f64,
    /// J_ring (kg·m²).
    pub ring_inertia_kg_m2: f64,
    /// k_θ (N·m/rad).
    pub stiffness_n_m_per_rad: f64,
    /// c_θ (N·m·s/rad).
    pub damping_n_m_s_per_rad: f64,
    /// c_t = C_s r²/max(v, v_min), the slope of the tyre's moment r F_x in ω_ring (N·m·s/rad).
    pub road_damping_n_m_s_per_rad: f64,
    /// B, the rotor's bearing and seal drag (N·m·s/rad).
    pub friction_n_m_s_per_rad: f64,
    /// Phase resistance R (Ω).
    pub resistance_ohm: f64,
    /// Phase inductance L₁ (H).
    pub inductance_h: f64,
    /// Back-EMF constant K_e of one phase on its flat top (V·s/rad).
    pub emf_constant_v_s_per_rad: f64,
    /// Speed-loop K_p (V·s/rad), 0 when the loop is saturated.
    pub speed_kp_v_s_per_rad: f64,
    /// Speed-loop K_i (V/rad), 0 when the loop is saturated.
    pub speed_ki_v_per_rad: f64,
    /// With the vehicle DOF: the quarter mass m (kg), the slope C_s r/max(v, v_min) of F_x in
    /// ω_ring (N·s/rad) and its slope −(C_s/max(v, v_min) + ¼ρC_dA v) in v together with the
    /// drag's (N·s/m).
    pub vehicle: Option<RingVehicle>,
}

/// The vehicle-speed state's part of [`RingRotation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingVehicle {
    /// Quarter mass m_s + m_st + m_r (kg).
    pub mass_kg: f64,
    /// ∂F_x/∂ω_ring = C_s r/max(v, v_min) (N·s/rad).
    pub force_per_ring_speed_n_s_per_rad: f64,
    /// −∂(F_x − drag)/∂v = C_s/max(v, v_min) + ¼ρC_dA v (N·s/m).
    pub force_damping_ns_per_m: f64,
}

impl RingRotation {
    /// The ring of `spec` linearised at its speed, `None` with the brush tyre.
    pub fn for_spec(spec: &RunSpec) -> Option<Self> {
        if spec.vehicle.tyre_model != crate::params::TyreModel::RigidRing {
            return None;
        }
        let v = &spec.vehicle;
        let m = &spec.motor;
        let ring = crate::model::tread_ring::TreadRing::new(v, m.inertia_kg_m2);
        let speed = spec.vehicle_speed_mps();
        let slip_denominator = speed.max(v.slip_min_speed_mps);
        let cs = v.slip_stiffness_n();
        let r = v.rolling_radius_m;
        let vehicle_dof = spec.longitudinal == crate::run_spec::LongitudinalModel::VehicleDof;
        // The steady command, as the run starts (`Plant::initial_state`): the current that
        // carries the tyre's moment and the drag, and the voltage that drives it.
        let omega = speed / r;
        let drag = if vehicle_dof { v.quarter_drag_n(speed) } else { 0.0 };
        let steady_torque =
            (drag + v.rolling_resistance_coeff * v.static_tyre_load_n()) * r + m.friction_n_m_s_per_rad * omega;
        let current = steady_torque / (2.0 * m.emf_constant_v_s_per_rad);
        let command = 2.0 * m.phase_resistance_ohm * current + 2.0 * m.emf_constant_v_s_per_rad * omega;
        let open = !(command > 0.0 && command < m.dc_link_voltage_v);
        Some(Self {
            wheel_inertia_kg_m2: ring.wheel_inertia_kg_m2,
            ring_inertia_kg_m2: ring.ring_inertia_kg_m2,
            stiffness_n_m_per_rad: ring.stiffness_n_m_per_rad,
            damping_n_m_s_per_rad: ring.damping_n_m_s_per_rad,
            road_damping_n_m_s_per_rad: cs * r * r / slip_denominator,
            friction_n_m_s_per_rad: m.friction_n_m_s_per_rad,
            resistance_ohm: m.phase_resistance_ohm,
            inductance_h: m.inductance_h,
            emf_constant_v_s_per_rad: m.emf_constant_v_s_per_rad,
            speed_kp_v_s_per_rad: if open { 0.0 } else { m.speed_kp_v_s_per_rad },
            speed_ki_v_per_rad: if open { 0.0 } else { m.speed_ki_v_per_rad },
            vehicle: vehicle_dof.then(|| RingVehicle {
                mass_kg: v.quarter_mass_kg(),
                force_per_ring_speed_n_s_per_rad: cs * r / slip_denominator,
                force_damping_ns_per_m: cs / slip_denominator
                    + 0.25 * v.air_density_kg_per_m3 * v.drag_area_m2 * speed.abs(),
            }),
        })
    }

    /// Names of the state's components, in [`Self::state_matrix`]'s order.
    pub fn state_names(&self) -> Vec<&'static str> {
        let mut names = vec!["current", "rim speed", "twist", "ring speed", "speed-error integral"];
        if self.vehicle.is_some() {
            names.push("vehicle speed");
        }
        names
    }

    /// The state matrix A of ẏ = A y (SI units, the state as in the type's description).
    pub fn state_matrix(&self) -> DMatrix<f64> {
        let n = if self.vehicle.is_some() { 6 } else { 5 };
        let (two_l, two_r, two_ke) =
            (2.0 * self.inductance_h, 2.0 * self.resistance_ohm, 2.0 * self.emf_constant_v_s_per_rad);
        let (jw, jr) = (self.wheel_inertia_kg_m2, self.ring_inertia_kg_m2);
        let (k, c, ct) = (self.stiffness_n_m_per_rad, self.damping_n_m_s_per_rad, self.road_damping_n_m_s_per_rad);
        let mut a = DMatrix::zeros(n, n);
        // Current: 2L₁ di/dt = −2R i − (K_p + 2K_e) ω + K_i ∫e_ω.
        a[(0, 0)] = -two_r / two_l;
        a[(0, 1)] = -(self.speed_kp_v_s_per_rad + two_ke) / two_l;
        a[(0, 4)] = self.speed_ki_v_per_rad / two_l;
        // Rim.
        a[(1, 0)] = two_ke / jw;
        a[(1, 1)] = -(c + self.friction_n_m_s_per_rad) / jw;
        a[(1, 2)] = -k / jw;
        a[(1, 3)] = c / jw;
        // Twist.
        a[(2, 1)] = 1.0;
        a[(2, 3)] = -1.0;
        // Ring.
        a[(3, 1)] = c / jr;
        a[(3, 2)] = k / jr;
        a[(3, 3)] = -(c + ct) / jr;
        // Speed-error integral (a saturated loop has K_i = 0, and the integral drops out).
        a[(4, 1)] = -1.0;
        if let Some(veh) = &self.vehicle {
            // The tyre's moment r F_x falls with v as F_x does: ∂(r F_x)/∂v = −C_s r/max(v, v_min).
            // The ring: r F_x falls with v as F_x does, ∂(r F_x)/∂v = −C_s r/max(v, v_min), the same
            // number as ∂F_x/∂ω_ring.
            a[(3, 5)] = veh.force_per_ring_speed_n_s_per_rad / jr;
            a[(5, 3)] = veh.force_per_ring_speed_n_s_per_rad / veh.mass_kg;
            a[(5, 5)] = -veh.force_damping_ns_per_m / veh.mass_kg;
        }
        a
    }
    /// Energy weights of the state's components: ½ w |y_j|² is the energy (J) the component
    /// stores (2L₁ for the pair's current, the inertias, k_θ for the twist, m for the vehicle's
    /// speed; 0 for the integral, which stores none).
    fn energy_weights(&self) -> Vec<f64> {
        let mut w = vec![
            2.0 * self.inductance_h,
            self.wheel_inertia_kg_m2,
            self.stiffness_n_m_per_rad,
            self.ring_inertia_kg_m2,
            0.0,
        ];
        if let Some(veh) = &self.vehicle {
            w.push(veh.mass_kg);
        }
        w
    }

    /// Share of the twist's energy in the motion of eigenvector `psi` (-).
    fn twist_share(&self, psi: &DVector<Complex64>) -> f64 {
        let w = self.energy_weights();
        let total: f64 = psi.iter().zip(&w).map(|(z, w)| w * z.norm_sqr()).sum();
        if total > 0.0 { self.stiffness_n_m_per_rad * psi[2].norm_sqr() / total } else { 0.0 }
    }

    /// The tread ring's mode, named [`TREAD_RING`]: the natural frequency is |λ|/2π of the
    /// chosen eigenvalue λ of [`Self::state_matrix`] (there is no undamped counterpart: the
    /// road's hold on the ring is a damper), the damped frequency Im λ/2π, ζ = −Re λ/|λ|. The
    /// shape is over the angles of rim and ring (θ = ω/λ), the rim's real and the largest
    /// entry 1. NaN numbers when the eigen-solver fails (non-finite parameters).
    pub fn mode(&self) -> Mode {
        let two_pi = 2.0 * std::f64::consts::PI;
        let a = self.state_matrix();
        let dofs = vec!["rim".to_string(), "tread ring".to_string()];
        let finite = a.iter().all(|x| x.is_finite());
        let eig = finite.then(|| Schur::try_new(a.clone(), f64::EPSILON, MAX_ITERATIONS)).flatten();
        let Some(eig) = eig.map(|s| s.complex_eigenvalues()) else {
            return Mode {
                name: TREAD_RING.to_string(),
                natural_frequency_hz: f64::NAN,
                kind: ModeKind::Underdamped,
                damped_frequency_hz: Some(f64::NAN),
                time_constants_s: None,
                damping_ratio: f64::NAN,
                shape: vec![f64::NAN; 2],
                dofs,
                damped_natural_frequency_hz: f64::NAN,
                merged_with: Vec::new(),
                stable: false,
            };
        };
        let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max).max(1e-300);
        let vector = |l: Complex64| null_vector(&a, l);
        let mut pairs: Vec<(Complex64, DVector<Complex64>, f64)> = eig
            .iter()
            // A pair closer to the real axis than this (relative to itself: the road's hold can
            // put a real root orders of magnitude above the ring's) is a double real root split
            // by rounding.
            .filter(|l| l.im > 1e-6 * l.norm())
            .map(|&l| {
                let psi = vector(l);
                let share = self.twist_share(&psi);
                (l, psi, share)
            })
            .collect();
        pairs.sort_by(|x, y| y.2.total_cmp(&x.2));
        let mut reals: Vec<(Complex64, DVector<Complex64>, f64)> = eig
            .iter()
            .filter(|l| l.im.abs() <= 1e-6 * l.norm())
            .map(|&l| {
                let l = Complex64::new(l.re, 0.0);
                let psi = vector(l);
                let share = self.twist_share(&psi);
                (l, psi, share)
            })
            .collect();
        reals.sort_by(|x, y| y.2.total_cmp(&x.2));
        let (roots, psi) = match pairs.first() {
            Some((l, psi, _)) => (vec![*l], psi.clone()),
            None => (vec![reals[0].0, reals[1].0], reals[0].1.clone()),
        };
        let (omega_n, zeta, kind, damped, taus) = match roots.as_slice() {
            [l] => (l.norm(), -l.re / l.norm(), ModeKind::Underdamped, Some(l.im / two_pi), None),
            [p, q] => {
                let omega_n = (p.re * q.re).abs().sqrt();
                let (t1, t2) = (-1.0 / p.re, -1.0 / q.re);
                let taus = if t1.abs() <= t2.abs() { [t1, t2] } else { [t2, t1] };
                (omega_n, -(p.re + q.re) / (2.0 * omega_n), ModeKind::Overdamped, None, Some(taus))
            }
            _ => unreachable!("one complex root or two real ones"),
        };
        // Angles from the speeds: θ = ω/λ; the rim's made real, the largest scaled to 1.
        let lambda = roots[0];
        let angles = [psi[1] / lambda, psi[3] / lambda];
        let rim_phase =
            if angles[0].norm() > 0.0 { angles[0].conj() / angles[0].norm() } else { Complex64::new(1.0, 0.0) };
        let real: Vec<f64> = angles.iter().map(|z| (z * rim_phase).re).collect();
        let largest = real.iter().copied().fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
        let shape = real.iter().map(|x| if largest != 0.0 { x / largest } else { *x }).collect();
        Mode {
            name: TREAD_RING.to_string(),
            natural_frequency_hz: omega_n / two_pi,
            kind,
            damped_frequency_hz: damped,
            time_constants_s: taus,
            damping_ratio: zeta,
            shape,
            dofs,
            damped_natural_frequency_hz: omega_n / two_pi,
            merged_with: Vec::new(),
            stable: roots.iter().all(|l| l.re <= 1e-9 * scale),
        }
    }
}

/// Null vector of A − λI (the eigenvector of λ), from the smallest singular value.
fn null_vector(a: &DMatrix<f64>, lambda: Complex64) -> DVector<Complex64> {
    let n = a.nrows();
    let shifted = a.map(|x| Complex64::new(x, 0.0)) - DMatrix::from_diagonal_element(n, n, lambda);
    let svd = shifted.svd(false, true);
    let v_t = svd.v_t.expect("requested V^H");
    let smallest = (0..svd.singular_values.len())
        .min_by(|&p, &q| svd.singular_values[p].total_cmp(&svd.singular_values[q]))
        .expect("non-empty matrix");
    v_t.row(smallest).transpose().map(|z| z.conj())
}
