//! Group statistics (SCIENCE.md section 4, step 13) against published
//! worked examples.
//!
//! Every expected number below was also recomputed independently with
//! SciPy 1.17.1 (`scipy.stats.f_oneway`, `scipy.stats.tukey_hsd`,
//! `scipy.stats.studentized_range`) and statsmodels 0.15.0
//! (`pairwise_tukeyhsd`) in a scratch Python environment outside the
//! repository; the tests themselves need no Python.

use myofatigue::emg::stats::{
    one_way_anova, studentized_range_cdf, studentized_range_quantile, summaries, summary,
    tukey_hsd, Group,
};
use myofatigue::emg::EmgError;

/// NIST/SEMATECH e-Handbook of Statistical Methods, section 7.4.3.3
/// ("The ANOVA table and tests of hypotheses about means"): three
/// treatments, five observations each.
fn nist_groups() -> Vec<Group> {
    vec![
        Group::new("1", vec![6.9, 5.4, 5.8, 4.6, 4.0]),
        Group::new("2", vec![8.3, 6.8, 7.8, 9.2, 6.5]),
        Group::new("3", vec![8.0, 10.5, 8.1, 6.9, 9.3]),
    ]
}

/// R's `PlantGrowth` data set (Dobson 1983, "An Introduction to Statistical
/// Modelling", table 7.1): dried plant weight under a control and two
/// treatments, ten plants each.
fn plant_growth() -> Vec<Group> {
    vec![
        Group::new(
            "ctrl",
            vec![4.17, 5.58, 5.18, 6.11, 4.50, 4.61, 5.17, 4.53, 5.33, 5.14],
        ),
        Group::new(
            "trt1",
            vec![4.81, 4.17, 4.41, 3.59, 5.87, 3.83, 6.03, 4.89, 4.32, 4.69],
        ),
        Group::new(
            "trt2",
            vec![6.31, 5.12, 5.54, 5.50, 5.37, 5.29, 4.92, 6.15, 5.80, 5.26],
        ),
    ]
}

/// The NIST example's ANOVA table: SS treatments 27.897, SS error 17.452,
/// MS 13.949 and 1.454, F = 9.59 with (2, 12) degrees of freedom (the
/// handbook prints three decimals; tolerance 5e-4). p = 0.0032482 from
/// SciPy (the handbook only compares F with F(0.05; 2, 12) = 3.89).
#[test]
fn one_way_anova_reproduces_the_nist_handbook_table() {
    let a = one_way_anova(&nist_groups()).unwrap();
    assert_eq!((a.df_between, a.df_within), (2, 12));
    assert!((a.ss_between - 27.897).abs() < 5e-4, "{}", a.ss_between);
    assert!((a.ss_within - 17.452).abs() < 5e-4, "{}", a.ss_within);
    assert!((a.ms_between - 13.949).abs() < 5e-4, "{}", a.ms_between);
    assert!((a.ms_within - 1.454).abs() < 5e-4, "{}", a.ms_within);
    assert!((a.f - 9.591107).abs() < 1e-5, "{}", a.f);
    assert!((a.p_value - 0.0032482226).abs() < 1e-8, "{}", a.p_value);
}

/// R's documented analysis of `PlantGrowth` (`anova(lm(weight ~ group))`):
/// F = 4.846 on (2, 27) df, p = 0.01591 (tolerances 5e-4 and 5e-6).
#[test]
fn one_way_anova_reproduces_the_plant_growth_example() {
    let a = one_way_anova(&plant_growth()).unwrap();
    assert_eq!((a.df_between, a.df_within), (2, 27));
    assert!((a.f - 4.846).abs() < 5e-4, "{}", a.f);
    assert!((a.p_value - 0.01591).abs() < 5e-6, "{}", a.p_value);
}

/// Group means and sample SDs (n - 1) of `PlantGrowth`: ctrl 5.032 +- 0.5831,
/// trt1 4.661 +- 0.7937, trt2 5.526 +- 0.4426 (Dobson's table; 1e-4).
#[test]
fn summaries_give_the_mean_and_sample_sd_of_each_load_case() {
    let s = summaries(&plant_growth()).unwrap();
    let expected = [(5.032, 0.58309), (4.661, 0.79368), (5.526, 0.44257)];
    for (got, (m, sd)) in s.iter().zip(expected) {
        assert_eq!(got.n, 10);
        assert!((got.mean - m).abs() < 1e-9, "{got:?}");
        assert!((got.sd - sd).abs() < 1e-4, "{got:?}");
    }
}

/// A one-value group has no sample SD: a typed error naming the group.
#[test]
fn summary_of_a_single_value_is_an_error_naming_the_group() {
    let err = summary(&Group::new("60 %", vec![1.0])).unwrap_err();
    assert!(matches!(
        err,
        EmgError::TooFewPoints {
            needed: 2,
            got: 1,
            ..
        }
    ));
    assert!(err.to_string().contains("60 %"));
}

/// Critical values of the studentized range against the classic tables
/// (e.g. Montgomery, Design and Analysis of Experiments, table VII;
/// NIST handbook 7.4.7.1 uses q(0.05; 3, 12) = 3.77): q(0.95; 3, 12) = 3.77,
/// q(0.95; 5, 20) = 4.23, q(0.99; 3, 12) = 5.05, q(0.95; 4, 60) = 3.74,
/// q(0.95; 10, 30) = 4.82 (tables give 2 decimals: tolerance 5e-3), and to
/// SciPy's digits (1e-6).
#[test]
fn studentized_range_quantiles_match_the_printed_tables() {
    let cases = [
        (0.95, 3, 12.0, 3.77, 3.772928966),
        (0.95, 5, 20.0, 4.23, 4.231856749),
        (0.99, 3, 12.0, 5.05, 5.045934725),
        (0.95, 4, 60.0, 3.74, 3.737089226),
        (0.95, 10, 30.0, 4.82, 4.824141286),
    ];
    for (p, k, df, table, scipy) in cases {
        let q = studentized_range_quantile(p, k, df).unwrap();
        assert!((q - table).abs() < 5e-3, "q({p}; {k}, {df}) = {q}");
        assert!((q - scipy).abs() < 1e-6, "q({p}; {k}, {df}) = {q}");
    }
}

/// CDF values printed in R's documentation examples of the distributional
/// package: ptukey(4, nmeans = 6, df = 5) = 0.8017144 and
/// ptukey(4, nmeans = 2, df = 4) = 0.9525787 (SciPy: 0.80171436,
/// 0.95257934; R's own accuracy is ~1e-6, tolerance 2e-6).
#[test]
fn studentized_range_cdf_matches_published_values() {
    let a = studentized_range_cdf(4.0, 6, 5.0).unwrap();
    let b = studentized_range_cdf(4.0, 2, 4.0).unwrap();
    assert!((a - 0.8017144).abs() < 2e-6, "{a}");
    assert!((b - 0.9525787).abs() < 2e-6, "{b}");
}

/// For two means and infinite df the studentized range is |Z1 - Z2| with
/// Z ~ N(0, 1), so P(Q <= q) = 2 Phi(q / sqrt 2) - 1 = erf(q / 2)
/// (analytic; tolerance 1e-9).
#[test]
fn studentized_range_of_two_means_with_infinite_df_is_a_scaled_normal() {
    for q in [0.5, 1.0, 2.0, 3.5] {
        let got = studentized_range_cdf(q, 2, f64::INFINITY).unwrap();
        let exact = statrs::function::erf::erf(q / 2.0);
        assert!((got - exact).abs() < 1e-9, "q = {q}: {got} vs {exact}");
    }
}

/// Tukey HSD on the NIST example (handbook 7.4.7.1): differences of means
/// 2.38, 3.22 and 0.84, simultaneous 95 % intervals +-2.033 (handbook:
/// (0.347, 4.413), (1.187, 5.253), (-1.193, 2.873); statsmodels 0.3452 to
/// 4.4148 etc.), p = 0.02234, 0.00314, 0.53130 (SciPy), so the first two
/// pairs differ at alpha = 0.05 and the last does not. Tolerances: 1e-9 on
/// differences, 1e-3 on the interval ends, 1e-5 on p.
#[test]
fn tukey_hsd_reproduces_the_nist_handbook_intervals() {
    let t = tukey_hsd(&nist_groups(), 0.05).unwrap();
    assert_eq!(t.comparisons.len(), 3);
    let expected = [
        (2.38, 0.3452, 4.4148, 0.02234041, true),
        (3.22, 1.1852, 5.2548, 0.00313935, true),
        (0.84, -1.1948, 2.8748, 0.53130339, false),
    ];
    for (c, (d, lo, hi, p, sig)) in t.comparisons.iter().zip(expected) {
        assert!((c.mean_difference - d).abs() < 1e-9, "{c:?}");
        assert!((c.ci_low - lo).abs() < 1e-3, "{c:?}");
        assert!((c.ci_high - hi).abs() < 1e-3, "{c:?}");
        assert!((c.p_value - p).abs() < 1e-5, "{c:?}");
        assert_eq!(c.significant, sig, "{c:?}");
    }
    assert!((t.q_critical - 3.7729).abs() < 1e-4);
    let q12 = &t.comparisons[0];
    assert!(
        (q12.q - 2.38 / (1.454333 / 5.0_f64).sqrt()).abs() < 1e-4,
        "{q12:?}"
    );
}

/// R's `TukeyHSD(aov(weight ~ group, PlantGrowth))`: p adj 0.3908711
/// (trt1-ctrl), 0.1979960 (trt2-ctrl), 0.0120064 (trt2-trt1); only the
/// last is significant at 0.05 (tolerance 1e-5).
#[test]
fn tukey_hsd_reproduces_r_plant_growth_p_values() {
    let t = tukey_hsd(&plant_growth(), 0.05).unwrap();
    let expected = [
        (-0.371, 0.3908711, false),
        (0.494, 0.1979960, false),
        (0.865, 0.0120064, true),
    ];
    for (c, (d, p, sig)) in t.comparisons.iter().zip(expected) {
        assert!((c.mean_difference - d).abs() < 1e-9, "{c:?}");
        assert!((c.p_value - p).abs() < 1e-5, "{c:?}");
        assert_eq!(c.significant, sig);
    }
}

/// Unequal group sizes use the Tukey-Kramer standard error. PlantGrowth
/// with trt1 cut to 7 and trt2 to 9 plants: p = 0.52845, 0.22389, 0.03876
/// and interval (0.0405, 1.7249) for trt2-trt1 (SciPy `tukey_hsd` and
/// statsmodels; no printed source, tolerance 1e-4).
#[test]
fn tukey_hsd_handles_unequal_group_sizes_like_tukey_kramer() {
    let mut g = plant_growth();
    g[1].values.truncate(7);
    g[2].values.truncate(9);
    let t = tukey_hsd(&g, 0.05).unwrap();
    let p: Vec<f64> = t.comparisons.iter().map(|c| c.p_value).collect();
    for (got, want) in p.iter().zip([0.52844888, 0.22389499, 0.03875982]) {
        assert!((got - want).abs() < 1e-4, "{p:?}");
    }
    let last = &t.comparisons[2];
    assert!((last.ci_low - 0.04046889).abs() < 1e-4, "{last:?}");
    assert!((last.ci_high - 1.72492794).abs() < 1e-4, "{last:?}");
}

/// Identical values in every group leave F undefined: a typed error, not NaN.
#[test]
fn anova_of_constant_groups_is_a_typed_error() {
    let g = vec![
        Group::new("a", vec![1.0, 1.0]),
        Group::new("b", vec![2.0, 2.0]),
    ];
    assert!(matches!(
        one_way_anova(&g),
        Err(EmgError::Statistics { .. })
    ));
}
