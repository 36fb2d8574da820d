//! Fatigue classification after Luttmann et al. (2000) from the trends of
//! EMG amplitude (RMS) and median power frequency (SCIENCE.md 4, step 9):
//!
//! | RMS  | MPF  | class            |
//! |------|------|------------------|
//! | up   | down | fatigue          |
//! | up   | up   | force increase   |
//! | down | up   | recovery         |
//! | down | down | force decrease   |
//!
//! This is the joint analysis of EMG spectrum and amplitude (JASA).
//!
//! Significance: by default ([`ClassifyParams::default`]) a slope counts
//! only when its two-sided p-value (Student's t of the regression,
//! [`crate::emg::regression`]) is below alpha = 0.05 ([`SlopeTest::TTest`]);
//! a quadrant is claimed only when BOTH slopes are significant, otherwise
//! the class is [`LuttmannClass::NoSignificantTrend`]. With
//! [`SlopeTest::SignOnly`] (the study's rule, [`ClassifyParams::sign_only`])
//! a slope counts by its sign alone and only an exactly zero slope is flat.
//!
//! The p-values treat the windows as independent; successive windows of
//! EMG are correlated, so the nominal level is optimistic rather than
//! conservative: a slope near alpha deserves caution either way.

use serde::Serialize;

use crate::emg::regression::LinearFit;

/// Direction of a fitted trend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Trend {
    /// Increasing.
    Up,
    /// Decreasing.
    Down,
    /// Zero, or not significant under the chosen test.
    Flat,
}

/// The four Luttmann quadrants, or none.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LuttmannClass {
    /// RMS up, MPF down.
    Fatigue,
    /// RMS up, MPF up.
    ForceIncrease,
    /// RMS down, MPF up.
    Recovery,
    /// RMS down, MPF down.
    ForceDecrease,
    /// At least one trend is flat or not significant under the slope test.
    NoSignificantTrend,
}

impl LuttmannClass {
    /// Words for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            Self::Fatigue => "fatigue (RMS up, MPF down)",
            Self::ForceIncrease => "force increase (RMS up, MPF up)",
            Self::Recovery => "recovery (RMS down, MPF up)",
            Self::ForceDecrease => "force decrease (RMS down, MPF down)",
            Self::NoSignificantTrend => "no significant trend (a slope is flat or not significant)",
        }
    }
}

/// How a slope's direction is decided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum SlopeTest {
    /// By its sign (the study's rule).
    SignOnly,
    /// Flat unless the slope's two-sided p-value is below `alpha`.
    TTest {
        /// Significance level, e.g. 0.05.
        alpha: f64,
    },
}

/// Classification parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClassifyParams {
    /// Decision rule for each slope.
    pub slope_test: SlopeTest,
}

/// The default significance level of [`ClassifyParams::default`].
pub const DEFAULT_ALPHA: f64 = 0.05;

impl Default for ClassifyParams {
    /// Both slopes significant at alpha = 0.05 ([`DEFAULT_ALPHA`]).
    fn default() -> Self {
        Self {
            slope_test: SlopeTest::TTest {
                alpha: DEFAULT_ALPHA,
            },
        }
    }
}

impl ClassifyParams {
    /// The study's rule: the signs of the slopes, whatever their p-values.
    pub fn sign_only() -> Self {
        Self {
            slope_test: SlopeTest::SignOnly,
        }
    }
}

/// Result of the classification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Classification {
    /// The quadrant.
    pub class: LuttmannClass,
    /// Trend of the RMS.
    pub rms_trend: Trend,
    /// Trend of the median power frequency.
    pub mpf_trend: Trend,
    /// The test that decided the trends (`None` when they were given).
    pub slope_test: Option<SlopeTest>,
}

/// Direction of one fitted slope under `test`.
pub fn trend(fit: &LinearFit, test: SlopeTest) -> Trend {
    let significant = match test {
        SlopeTest::SignOnly => true,
        SlopeTest::TTest { alpha } => fit.slope_p_value < alpha,
    };
    if !significant || fit.slope == 0.0 || fit.slope.is_nan() {
        Trend::Flat
    } else if fit.slope > 0.0 {
        Trend::Up
    } else {
        Trend::Down
    }
}

/// Classifies from the RMS and MPF regressions against time.
pub fn classify(rms: &LinearFit, mpf: &LinearFit, params: &ClassifyParams) -> Classification {
    Classification {
        slope_test: Some(params.slope_test),
        ..classify_trends(trend(rms, params.slope_test), trend(mpf, params.slope_test))
    }
}

/// Classifies from two trends.
pub fn classify_trends(rms_trend: Trend, mpf_trend: Trend) -> Classification {
    let class = match (rms_trend, mpf_trend) {
        (Trend::Up, Trend::Down) => LuttmannClass::Fatigue,
        (Trend::Up, Trend::Up) => LuttmannClass::ForceIncrease,
        (Trend::Down, Trend::Up) => LuttmannClass::Recovery,
        (Trend::Down, Trend::Down) => LuttmannClass::ForceDecrease,
        _ => LuttmannClass::NoSignificantTrend,
    };
    Classification {
        class,
        rms_trend,
        mpf_trend,
        slope_test: None,
    }
}
