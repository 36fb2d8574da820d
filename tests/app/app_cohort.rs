//! The Cohort tab: a cohort's runs table opened, its families and loads
//! shown, a run opened as the current set-up.

use myofatigue::app::{HeadlessUi, Tab, Workbench};
use myofatigue::cohort::{Cohort, RunOptions, Shard};
use myofatigue::sim::SimConfig;

/// 2 drawn subjects x 2 isometric biceps loads of 3 s.
const PLAN: &str = r#"
name = "tab"
seed = 11
dt_s = 0.05

[subjects.draw]
count = 2
sex = "male"
height_m = { mean = 1.814, sd = 0.066 }
mass_kg = { mean = 80.1, sd = 12.0 }
strength_factor = { mean = 2.34, sd = 0.53 }

[[trials]]
kind = "elbow"
contraction = "isometric"
group = "biceps"
loads = [30, 50]
duration = 3.0
"#;

/// The tab lists the family, and a run's "Open" makes that run's subject
/// and load the workbench's set-up (the same set-up the cohort ran).
#[test]
fn a_cohort_run_opens_as_the_current_set_up() {
    let dir = std::env::temp_dir().join(format!("myofatigue-app-cohort-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, PLAN).unwrap();
    let cohort = Cohort::load(&plan).unwrap();
    let out = dir.join("results");
    let options = RunOptions {
        shard: Shard::ALL,
        threads: Some(1),
        resume: false,
    };
    cohort.run(&out, &options, &|_| {}).unwrap();

    let mut wb = Workbench::new(SimConfig::elbow_isometric(50.0, 20.0)).expect("set-up");
    wb.cohort_state().open(&out.join("cohort.parquet"));
    assert_eq!(wb.cohort_state().error, None);
    wb.view_mut().tab = Tab::Cohort;
    let mut ui =
        HeadlessUi::new([1000, 700], 1.0).unwrap_or_else(|e| panic!("no headless UI: {e}"));
    ui.attach(&mut wb);
    let before = ui.render(&mut wb, 3).expect("frame");
    if std::env::var_os("MYOFATIGUE_KEEP_PICTURES").is_some() {
        before
            .save(std::env::temp_dir().join("app_cohort_before.png"))
            .unwrap();
    }
    assert!(ui.shows_text("4 runs of 2 subjects."), "{:?}", ui.texts());
    assert!(ui.shows_text("elbow-isometric-biceps"), "{:?}", ui.texts());
    // The file row's button, then one per run.
    let mut opens = ui.find_widgets("Open");
    assert_eq!(opens.len(), 5, "{:?}", ui.texts());
    opens.sort_by(|a, b| a.rect.top().total_cmp(&b.rect.top()));
    assert!(
        opens.iter().all(|w| w.rect.right() <= 1000.0),
        "every button in view"
    );
    // Run 3 (the fifth button from the top): the second subject at 50 %.
    ui.click(&mut wb, opens[4].rect.center()).expect("click");
    let expected = wb.cohort_state().config_of(3).expect("config");
    assert_eq!(wb.config(), &expected);
    assert_eq!(wb.config().subject, cohort.subjects[1].subject);
    let img = ui.render(&mut wb, 2).expect("frame");
    let distinct: std::collections::BTreeSet<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 50, "{} colours", distinct.len());
    if std::env::var_os("MYOFATIGUE_KEEP_PICTURES").is_some() {
        img.save(std::env::temp_dir().join("app_cohort_tab.png"))
            .unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
