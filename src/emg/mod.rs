//! EMG layer: reading recordings, filtering, windowed amplitude and spectral
//! measures, MVC normalisation, regression, cycles, Luttmann classification,
//! fatigue-rate fit and onset detection (SCIENCE.md section 4).

mod analysis;
pub mod batch;
mod classify;
mod cycles;
mod error;
pub mod filter;
mod fit_rate;
pub mod io;
mod loaded;
mod mvc;
pub mod onsets;
mod recruitment_pattern;
mod regression;
mod sections;
pub mod stats;
pub mod synth;
mod windows;

pub use analysis::{
    analyze, choose_part, preprocess, Analysis, AnalysisInput, AnalysisParams, PartRule,
};
pub use classify::{
    classify, classify_trends, trend, Classification, ClassifyParams, LuttmannClass, SlopeTest,
    Trend, DEFAULT_ALPHA,
};
pub use cycles::{
    analyze_cycles, find_phases, Cycle, CycleAnalysis, CycleParams, FlexionDirection, Phase,
    PhaseKind, PhaseSummary, PhaseTrends,
};
pub use error::EmgError;
pub use fit_rate::{fit_rate, relative_slope_pct_per_s, RateFit, RatePoint};
pub use loaded::{
    by_envelope, by_hold, by_steady_angle, by_torque, EnvelopeRule, HoldRule, LoadedPart, Span,
    SteadyAngleRule, TorqueRule, HOLD_MAX_POINTS,
};
pub use mvc::{
    force_normalise, mvc_torque, normalise, peaks, rms_reference, MvcParams, MvcTorque, Plateau,
};
pub use recruitment_pattern::{
    motion_onsets, recruitment_pattern, CyclePattern, FifthPattern, MotionDirection,
    MotionOnsetParams, MuscleOnsets, PatternParams, RecruitmentPattern, RegionCount,
};
pub use regression::{linear_regression, p_value, LinearFit};
pub use windows::{
    series_with, window_series, MedianRule, SpectralAnalyzer, WindowMeasures, WindowParams,
    WindowSeries,
};
