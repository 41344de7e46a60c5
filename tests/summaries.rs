//! The typed summaries read the committed campaign's `summary.json` files and write them
//! back byte for byte, so that the report reads typed data and the writers' format is the
//! one the campaign holds.

use std::path::Path;

use soilbag::lab::soilbag::SoilbagRecord;
use soilbag::lab::{dispatch, LabTest, TestKind, TestVisitor};
use soilbag::output::provenance::Stamped;

struct RoundTrip<'a>(&'a Path);

impl TestVisitor for RoundTrip<'_> {
    type Output = ();
    fn visit<T: LabTest>(self) {
        let path = self.0.join("summary.json");
        let summary = T::read_summary(self.0).unwrap_or_else(|e| panic!("{e}"));
        // A summary written since summaries carry their provenance keeps it after its fields.
        let written = match soilbag::output::read_provenance(self.0).unwrap() {
            Some(p) => serde_json::to_string_pretty(&Stamped { summary: &summary, provenance: &p }),
            None => serde_json::to_string_pretty(&summary),
        }
        .unwrap()
            + "\n";
        assert!(written == std::fs::read_to_string(&path).unwrap(), "{} does not round-trip", path.display());
    }
}

#[test]
fn committed_summaries_round_trip_through_the_typed_summaries() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper");
    for t in [TestKind::SoilBiaxial, TestKind::BagTensile, TestKind::BagFriction] {
        for e in ["reference", "rapier"] {
            let dir = root.join(t.name()).join(e);
            dispatch(t, RoundTrip(&dir));
        }
    }
    // The committed campaign's soilbag runs predate fields of today's summary; the
    // convergence study's runs are today's.
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/studies/soilbag_convergence/runs");
    for run in ["bagged_paper_25kpa_rate0.1", "unbagged_paper_25kpa_rate0.1"] {
        dispatch(TestKind::Soilbag, RoundTrip(&study.join(run)));
    }
}

#[test]
fn a_missing_field_is_an_error_naming_the_file_and_the_field() {
    let dir = std::env::temp_dir().join(format!("soilbag_summary_missing_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper/bag_tensile/reference/summary.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(committed).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("strength_n_per_m");
    std::fs::write(dir.join("summary.json"), v.to_string()).unwrap();
    let err = soilbag::lab::bag_tensile::BagTensile::read_summary(&dir).unwrap_err().to_string();
    assert!(err.contains("summary.json") && err.contains("strength_n_per_m"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn files_written_before_the_names_were_unified_still_read() {
    // `dt` became `dt_s` (as in the tensile and friction summaries) and the soilbag
    // records' `broken_bonds` became `bonds_broken`: the old names are read as aliases.
    let dir = std::env::temp_dir().join(format!("soilbag_summary_old_names_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper/soil_biaxial/reference/summary.json");
    let text = std::fs::read_to_string(committed).unwrap();
    assert!(text.contains("\"dt_s\": "));
    std::fs::write(dir.join("summary.json"), text.replace("\"dt_s\": ", "\"dt\": ")).unwrap();
    let old = soilbag::lab::soil_biaxial::SoilBiaxial::read_summary(&dir).unwrap();
    let new = serde_json::to_string_pretty(&old).unwrap() + "\n";
    assert_eq!(new, text);
    let run = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("validation/studies/soilbag_convergence/runs/bagged_paper_25kpa_rate0.1/soilbag_25kpa.csv");
    let text = std::fs::read_to_string(run).unwrap();
    let (header, rows) = text.split_once('\n').unwrap();
    assert!(header.ends_with(",bonds_broken"), "{header}");
    let last = |text: &str| -> SoilbagRecord {
        csv::Reader::from_reader(text.as_bytes()).deserialize().last().unwrap().unwrap()
    };
    let old = format!("{}\n{rows}", header.replace(",bonds_broken", ",broken_bonds"));
    let (a, b) = (last(&text), last(&old));
    assert!(a.bonds_broken > 0 && a.bonds_broken == b.bonds_broken && a.axial_strain == b.axial_strain);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bookkeeping, not physics: the seeds of the quasi-static study's preset runs at 25 kPa
/// joined into one summary give their mean and sample standard deviation, and the same seed
/// with another result is refused.
#[test]
fn seeds_join_into_their_mean_and_standard_deviation() {
    use soilbag::lab::soilbag::read_soilbag_summary;
    let runs = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/studies/soilbag_quasi_static/runs");
    let run = |seed: &str| runs.join(format!("bagged_paper_25kpa_rate0.2_local0_dashpot0.05{seed}"));
    let mut s = read_soilbag_summary(&run("")).unwrap();
    let others: Vec<(String, _)> = ["_seed2", "_seed3"]
        .iter()
        .map(|t| (run(t).display().to_string(), read_soilbag_summary(&run(t)).unwrap()))
        .collect();
    let values: Vec<f64> =
        std::iter::once(&s).chain(others.iter().map(|o| &o.1)).map(|x| x.sigma1_at_break_kpa[0]).collect();
    let seed_of =
        |dir: &str, _: &soilbag::lab::soilbag::SoilbagSummary| Some(if dir.ends_with("seed2") { 2 } else { 3 });
    s.add_seeds(&others, seed_of, 1).unwrap();
    let mean = values.iter().sum::<f64>() / 3.0;
    let sd = (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    assert_eq!(s.seeds, vec![vec![1, 2, 3]]);
    assert!((s.sigma1_at_break_kpa[0] - mean).abs() < 1e-12 && (s.sigma1_at_break_std_kpa[0] - sd).abs() < 1e-12);
    // Seed 2 again with seed 3's result.
    let clash = |_: &str, _: &soilbag::lab::soilbag::SoilbagSummary| Some(2);
    assert!(s.add_seeds(&others[1..], clash, 1).unwrap_err().to_string().contains("seed"));
}

/// The soilbag's theory lines take the soil's angle over the bag's strain at its first
/// break (0.35-0.42), not the paper's end of test (0.13-0.15); a soil test that did not
/// reach it falls back to its own residual window.
#[test]
fn the_soilbag_takes_the_soil_angle_at_the_bags_strain() {
    use soilbag::lab::soil_biaxial::{BiaxialSummary, BAG_BREAK_WINDOW};
    use soilbag::lab::soilbag::SoilPhi;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/paper/soil_biaxial/reference/summary.json");
    let mut s: BiaxialSummary = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let window = |from: f64| s.phi_windows.iter().find(|w| w.from_strain == from).unwrap().phi_deg.clone();
    let (at_bag, at_paper) = (window(BAG_BREAK_WINDOW.from), window(0.13));
    // The windows differ somewhere by more than a rounding, so the choice is seen.
    assert!(at_bag.iter().zip(&at_paper).any(|(a, b)| (a - b).abs() > 0.1), "{at_bag:?} {at_paper:?}");
    let phi = SoilPhi::from_biaxial(&s);
    for (k, p) in phi.iter().enumerate() {
        assert_eq!(p.residual_phi_deg, at_bag[k]);
    }
    s.phi_windows.clear();
    for (k, p) in SoilPhi::from_biaxial(&s).iter().enumerate() {
        let own = (s.final_deviator_kpa[k] / s.final_mean_kpa[k]).asin().to_degrees();
        assert_eq!(p.residual_phi_deg, own);
    }
}
