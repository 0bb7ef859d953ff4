//! The run spec's choices: the enums that pick a model, a longitudinal model and the solver's
//! methods (the road's choices are the parameters', `crate::params`). Each variant's serde name
//! is what links, the CLI and the page spell.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which quarter-car model runs (the paper's comparison, spec §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
pub enum ModelVariant {
    /// Three masses; UMP from the instantaneous eccentricity is fed back.
    #[schemars(title = "HDD-AS (UMP fed back)")]
    #[serde(rename = "hdd-as")]
    HddAs,
    /// Same three masses; UMP computed at the static e₀ and applied from outside.
    #[schemars(title = "Traditional 3-DOF (UMP at e₀)")]
    #[serde(rename = "traditional-3dof")]
    Traditional3Dof,
    /// Motor lumped into the unsprung mass; UMP at e₀ applied to it from outside.
    #[schemars(title = "Traditional 2-DOF (motor in the unsprung mass)")]
    #[serde(rename = "traditional-2dof")]
    Traditional2Dof,
}

impl ModelVariant {
    pub const ALL: [ModelVariant; 3] = [Self::HddAs, Self::Traditional3Dof, Self::Traditional2Dof];
    pub fn name(self) -> &'static str {
        match self {
            Self::HddAs => "hdd-as",
            Self::Traditional3Dof => "traditional-3dof",
            Self::Traditional2Dof => "traditional-2dof",
        }
    }

    /// Whether the stator and the rotor are separate masses that move against each other on the
    /// bearing. Without (traditional 2-DOF, one unsprung mass) the eccentricity stays at e₀, the
    /// UMP at its static value, and there is no rotor–stator mode.
    pub fn has_rotor_stator_motion(self) -> bool {
        !matches!(self, Self::Traditional2Dof)
    }
}

/// Longitudinal dynamics of the vehicle (spec §5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LongitudinalModel {
    /// Vehicle speed held at the reference (bench drum); mean slip ≈ 0.
    #[schemars(title = "Prescribed speed (bench drum)")]
    PrescribedSpeed,
    /// The quarter vehicle has its own longitudinal degree of freedom,
    /// (m_s + m_st + m_r) v̇ = F_x − ½ ρ C_dA v²/4, so the tyre carries the drag and F_x has a mean.
    #[schemars(title = "Vehicle speed as a degree of freedom")]
    VehicleDof,
}

/// How the solver finds the instant a free-wheeling diode's current reaches zero
/// (`core/src/solver/stepper.rs`; `docs/model.md` §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentZeroSearch {
    /// Run-spec versions 1–3: four regula-falsi trials (RK4 steps of trial lengths) every time.
    #[schemars(title = "Four secant trials")]
    FourSecantTrials,
    /// A quadratic through the current at the step's start, its slope there and its value at
    /// the step's end gives the first trial; Illinois regula falsi refines it only while the
    /// current there is above 10⁻⁴ of the current at the start (one trial in the runs measured).
    #[schemars(title = "Quadratic first trial")]
    Quadratic,
    /// The root of the current's cubic in the step's dense output: no trial step at all; the
    /// state at the root is read from the same dense output.
    #[schemars(title = "Root of the dense output")]
    DenseOutput,
}

/// How the solver finds the instant the rotor touches the stator (`core/src/solver/stepper.rs`;
/// `docs/model.md` §8), at which the run stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ContactSearch {
    /// Run-spec versions 1–5: the gap is checked at every step's start, and the run stops at
    /// the first step that starts in contact, with the |e| it has there (past the gap by up to
    /// what a step moves it: 2.17 mm for a 2 mm gap at 1 ms).
    #[schemars(title = "At the steps' starts")]
    StepStart,
    /// The instant |e| reaches the gap is the root of the step's dense output (the cubic the
    /// free-wheel ends are read from), found without a trial step: the run stops there, at
    /// |e| = g.
    #[schemars(title = "Located in the dense output")]
    DenseOutput,
}

/// How the solver's RK4 step follows from `time_step_s` (`docs/parameters.md`, `time_step_rule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TimeStepRule {
    /// Run-spec versions 1–4: the step is `time_step_s`, whose rate must be a whole multiple of
    /// the output rate.
    #[schemars(title = "Fixed step")]
    Fixed,
    /// The longest whole fraction of the output period that is at most `time_step_s` and keeps
    /// λh ≤ 2 for the rate λ at which the tyre's slip relaxes (RK4 is stable on a real
    /// eigenvalue for λh < 2.79): λ = C_s r²/(J v) (+ C_s/(m v) with the vehicle DOF), J the
    /// inertia the tyre turns (the wheel's, or the tread ring's), v the reference speed. At
    /// the defaults that is 1 ms from 130 rpm, 0.5 ms from 65 rpm and 1/3 ms below.
    #[schemars(title = "Slip-limited step")]
    SlipLimited,
}

/// How the six indices average their signals over the index window
/// (`core/src/solver/window_integrals.rs`; `docs/model.md` §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum IndexAveraging {
    /// Run-spec versions 1–4: one sample at the start of every solver step. A ripple whose
    /// period is a whole number of steps (500 rpm at a 0.5 ms step) folds onto the mean square,
    /// so the step has to stay short for the indices, not for the solution.
    #[schemars(title = "Samples at the steps")]
    StepSamples,
    /// Time averages: two-point Gauss–Legendre quadrature on every RK4 sub-step's dense
    /// output (between switching events, where the solution is smooth), so the indices are
    /// integrals over time and no longer depend on where the steps fall in the ripple.
    #[schemars(title = "Time averages of the dense output")]
    DenseOutputGauss,
}
