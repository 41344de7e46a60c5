//! The validation campaign at the quick preset: both engines run every test of the paper,
//! the report and every figure are written, and the engines agree.

use soilbag::lab::{Preset, TestKind};
use soilbag::validation::report::{Status, FIGURES};
use soilbag::validation::{run_campaign, Campaign, RunInfo};

#[test]
fn quick_campaign_writes_the_report_and_the_engines_agree() {
    let root = std::env::temp_dir().join(format!("soilbag_validation_quick_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut c = Campaign::full(Preset::Quick, &root);
    c.quiet = true;
    let report = run_campaign(&c).unwrap();
    let text = std::fs::read_to_string(&report.path).unwrap();
    for f in FIGURES {
        assert!(report.figures.iter().any(|x| x == f), "figure {f} not made");
        let bytes = std::fs::metadata(root.join("figures").join(f)).unwrap().len();
        assert!(bytes > 10_000, "{f} is only {bytes} bytes");
        assert!(text.contains(&format!("(figures/{f})")), "{f} not embedded in the report");
    }
    // Every run recorded where it came from.
    for t in TestKind::campaign() {
        for e in [soilbag::EngineKind::Reference, soilbag::EngineKind::Rapier] {
            let info = RunInfo::read(&soilbag::validation::run_dir(&root, Preset::Quick, t, e)).unwrap();
            assert_eq!((info.test.as_str(), info.engine.as_str()), (t.name(), e.name()));
        }
    }
    assert!(!report.checks.iter().any(|c| c.status == Status::NotRun), "a check was not run");
    for id in ["S6", "T5", "F5", "B6"] {
        let c = report.check(id).unwrap();
        assert_eq!(c.status, Status::Pass, "engine agreement {id}: {} {}", c.what, c.expected);
    }
    // The bag-strip and friction checks hold at the quick preset too.
    for id in ["T1", "T2", "T3", "T4", "F1", "F2", "F3", "F4", "B3", "B4", "B5", "S3", "S4", "S5"] {
        let c = report.check(id).unwrap();
        assert_eq!(c.status, Status::Pass, "{id}: {} = {:?}", c.what, c.values);
    }
    let _ = std::fs::remove_dir_all(&root);
}
