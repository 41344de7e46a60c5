//! One run's configuration from an experiment file: the test's preset, the file's values on
//! top, and every value checked against what the lab test allows.

use super::schema::ExperimentFile;
use super::{locate, InputError, Source, SweepKey, TestConfig};
use crate::engine::EngineKind;
use crate::error::Error;
use crate::lab::bag_friction::BagFriction;
use crate::lab::bag_tensile::BagTensile;
use crate::lab::soil_biaxial::SoilBiaxial;
use crate::lab::soilbag::Soilbag;
use crate::lab::soilbag_wall::SoilbagWall;
use crate::lab::stacked_shear::StackedShear;
use crate::lab::LabTest;
use crate::lab::{Preset, TestKind};

/// The lowest porosity a packing of disks can have: the hexagonal packing of equal disks
/// (`1 - pi / (2 sqrt 3)`); graded disks at random get nowhere near it.
pub const POROSITY_FLOOR: f64 = 0.0931;

/// The configuration of one run, checked.
pub(super) fn configure(source: &Source, f: &ExperimentFile, sweep: &[SweepKey]) -> Result<TestConfig, InputError> {
    let preset = f.preset.unwrap_or(Preset::Paper);
    let engine = f.engine.unwrap_or(EngineKind::Reference);
    let at = |key: &str, message: String| InputError {
        file: source.file.clone(),
        line: sweep.iter().find(|s| s.key == key).map(|s| s.line).or_else(|| source.key_line(key).map(|l| l.0)),
        key: Some(key.into()),
        message,
    };
    if let Some(o) = &f.output {
        if let Some(s) = o.checkpoint_seconds {
            if !(s.is_finite() && s >= 0.0) {
                return Err(at(
                    "output.checkpoint_seconds",
                    format!("output.checkpoint_seconds = {s}: allowed a finite number >= 0"),
                ));
            }
        }
        if let Some(d) = &o.dir {
            if d.trim().is_empty() {
                return Err(at("output.dir", "output.dir = \"\": allowed a folder name".into()));
            }
        }
    }
    let test = f.test;
    let lab = |e: Error| match locate(source, test, sweep, &e) {
        Some(ie) => ie,
        None => InputError { file: source.file.clone(), line: None, key: None, message: e.to_string() },
    };
    let porosity_floor = |p: f64, field: &str| -> Result<(), Error> {
        if p < POROSITY_FLOOR {
            return Err(Error::invalid(
                field,
                p,
                format!(
                    ">= {POROSITY_FLOOR} (the densest packing of disks); frictionless disks of this grading jam \
                     near 0.16, and small specimens need more"
                ),
            ));
        }
        Ok(())
    };
    let no_seed = |name: &str| -> Result<(), InputError> {
        if f.seed.is_some() {
            return Err(at(
                "seed",
                format!("seed: the {name} test draws no random numbers; allowed only for soil tests"),
            ));
        }
        Ok(())
    };
    Ok(match test {
        TestKind::SoilBiaxial => {
            let mut c = SoilBiaxial::preset(preset, engine);
            if let Some(s) = &f.soil_biaxial {
                s.apply(&mut c);
            }
            if let Some(seed) = f.seed {
                c.specimen.seed = seed;
            }
            c.validate().map_err(lab)?;
            porosity_floor(c.specimen.porosity, "specimen.porosity").map_err(lab)?;
            TestConfig::SoilBiaxial(c)
        }
        TestKind::BagTensile => {
            no_seed("bag tensile")?;
            let mut c = BagTensile::preset(preset, engine);
            if let Some(s) = &f.bag_tensile {
                s.apply(&mut c);
            }
            c.validate().map_err(lab)?;
            TestConfig::BagTensile(c)
        }
        TestKind::BagFriction => {
            no_seed("bag friction")?;
            let mut c = BagFriction::preset(preset, engine);
            if let Some(s) = &f.bag_friction {
                s.apply(&mut c);
            }
            c.validate().map_err(lab)?;
            TestConfig::BagFriction(c)
        }
        TestKind::Soilbag => {
            let mut c = Soilbag::preset(preset, engine).config;
            let sec = f.soilbag.clone().unwrap_or_default();
            if let Some(soil) = &sec.soil {
                for (given, key) in [(soil.width.is_some(), "width"), (soil.height.is_some(), "height")] {
                    if given {
                        let k = format!("soilbag.soil.{key}");
                        return Err(at(
                            &k,
                            format!("{k}: the soil fills the bag, so its size follows from soilbag.bag_b and bag_h"),
                        ));
                    }
                }
            }
            sec.apply(&mut c);
            if let Some(seed) = f.seed {
                c.soil.seed = seed;
            }
            c.validate().map_err(lab)?;
            // The soil as `build_soilbag` will pack it: the inside of the bag.
            let mut soil = c.soil.clone();
            let band = if c.with_bag { 4.0 * c.bag_disk_radius } else { 0.0 };
            soil.width = c.bag_b - band;
            soil.height = c.bag_h - band;
            soil.validate()
                .map_err(|e| match e {
                    Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.width") => {
                        Error::invalid(
                            "bag_b",
                            c.bag_b,
                            format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
                        )
                    }
                    Error::InvalidInput { field, value, allowed } if field.starts_with("specimen.height") => {
                        Error::invalid(
                            "bag_h",
                            c.bag_h,
                            format!("larger than the bag's band 4 x bag_disk_radius ({value} m inside: {allowed})"),
                        )
                    }
                    e => e,
                })
                .map_err(lab)?;
            porosity_floor(c.soil.porosity, "specimen.porosity").map_err(lab)?;
            TestConfig::Soilbag(c, sec.contrast.unwrap_or(false))
        }
        TestKind::StackedShear => {
            let mut c = StackedShear::preset(preset, engine);
            let sec = f.stacked_shear.clone().unwrap_or_default();
            if let Some(bag) = &sec.bag {
                refuse_bag_keys(
                    bag,
                    "stacked_shear",
                    "the pusher's speed is shear_speed",
                    "records follow record_displacement",
                )
                .map_err(|(k, m)| at(&k, m))?;
                bag.apply(&mut c.bag);
            }
            sec.apply(&mut c);
            if let Some(seed) = f.seed {
                c.bag.soil.seed = seed;
            }
            c.engine = engine;
            c.bag.engine = engine;
            c.validate().map_err(lab)?;
            porosity_floor(c.bag.soil.porosity, "bag.specimen.porosity").map_err(lab)?;
            TestConfig::StackedShear(c)
        }
        TestKind::SoilbagWall => {
            let mut c = SoilbagWall::preset(preset, engine);
            let sec = f.soilbag_wall.clone().unwrap_or_default();
            if let Some(bag) = &sec.bag {
                refuse_bag_keys(
                    bag,
                    "soilbag_wall",
                    "the top plate's servo loads the wall",
                    "records follow record_steps",
                )
                .map_err(|(k, m)| at(&k, m))?;
            }
            sec.apply(&mut c);
            if let Some(seed) = f.seed {
                c.bag.soil.seed = seed;
            }
            c.engine = engine;
            c.bag.engine = engine;
            c.validate().map_err(lab)?;
            porosity_floor(c.bag.soil.porosity, "bag.specimen.porosity").map_err(lab)?;
            TestConfig::SoilbagWall(c)
        }
    })
}

/// Refuses the keys of `[<section>.bag]` that would do nothing there: the soil's width and
/// height (the soil fills the bag), the strain rate (`rate`) and the record strain
/// (`records`); gives the key and the message.
fn refuse_bag_keys(
    bag: &super::schema::StackBagSection,
    section: &str,
    rate: &str,
    records: &str,
) -> Result<(), (String, String)> {
    let soil = bag.soil.as_ref();
    let loading = bag.loading.as_ref();
    for (given, key, why) in [
        (soil.is_some_and(|s| s.width.is_some()), "soil.width", "the soil fills the bag"),
        (soil.is_some_and(|s| s.height.is_some()), "soil.height", "the soil fills the bag"),
        (loading.is_some_and(|l| l.strain_rate.is_some()), "loading.strain_rate", rate),
        (loading.is_some_and(|l| l.record_strain.is_some()), "loading.record_strain", records),
    ] {
        if given {
            let k = format!("{section}.bag.{key}");
            let test = section.replace('_', " ");
            return Err((k.clone(), format!("{k}: not a key of the {test}: {why}")));
        }
    }
    Ok(())
}
