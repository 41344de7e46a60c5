//! The experiments that ship with the tool, one file per lab test in `experiments/`
//! (paper and quick versions) and sweep examples, built into the binary so that `soilbag
//! list` and `soilbag run NAME` work from anywhere.

/// Name and text of every bundled experiment.
pub const BUNDLED: &[(&str, &str)] = &[
    ("bag_friction_paper", include_str!("../../experiments/bag_friction_paper.toml")),
    ("bag_friction_quick", include_str!("../../experiments/bag_friction_quick.toml")),
    ("bag_tensile_paper", include_str!("../../experiments/bag_tensile_paper.toml")),
    ("bag_tensile_quick", include_str!("../../experiments/bag_tensile_quick.toml")),
    ("soil_biaxial_paper", include_str!("../../experiments/soil_biaxial_paper.toml")),
    ("soil_biaxial_quick", include_str!("../../experiments/soil_biaxial_quick.toml")),
    ("soilbag_paper", include_str!("../../experiments/soilbag_paper.toml")),
    ("soilbag_quick", include_str!("../../experiments/soilbag_quick.toml")),
    ("soilbag_wall_paper", include_str!("../../experiments/soilbag_wall_paper.toml")),
    ("soilbag_wall_quick", include_str!("../../experiments/soilbag_wall_quick.toml")),
    ("stacked_shear_paper", include_str!("../../experiments/stacked_shear_paper.toml")),
    ("stacked_shear_quick", include_str!("../../experiments/stacked_shear_quick.toml")),
    ("stacked_shear_strong", include_str!("../../experiments/stacked_shear_strong.toml")),
    ("sweep_soil_confining", include_str!("../../experiments/sweep_soil_confining.toml")),
    ("sweep_soilbag_strength", include_str!("../../experiments/sweep_soilbag_strength.toml")),
    ("sweep_tensile_strength", include_str!("../../experiments/sweep_tensile_strength.toml")),
];

/// The text of the bundled experiment `name`.
pub fn get(name: &str) -> Option<&'static str> {
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The names of the bundled experiments.
pub fn names() -> Vec<&'static str> {
    BUNDLED.iter().map(|(n, _)| *n).collect()
}

/// The first line of the `description` of a bundled experiment (for `soilbag list`).
pub fn description(text: &str) -> String {
    text.lines()
        .find_map(|l| {
            l.trim()
                .strip_prefix("description")
                .map(|r| r.trim_start().trim_start_matches('=').trim().trim_matches('"').to_string())
        })
        .unwrap_or_default()
}
