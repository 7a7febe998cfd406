//! Config loading: defaults, unknown keys, ranges, types, legends.

use super::*;
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const MINIMAL: &str = r#"
[platform]
name = "tracked"
locomotion = "tracked"
mass_kg = 295
length_m = 1.2
width_m = 1.2
max_speed_mps = 2
"#;

#[test]
fn minimal_platform_gets_paper_defaults() {
    let d = tempfile::tempdir().unwrap();
    let cfg = PlatformConfig::load(&write(d.path(), "p.toml", MINIMAL)).unwrap();
    assert_eq!(cfg.table.min_samples, 6);
    assert_eq!(cfg.slope_class_count(), 7);
    assert_eq!(cfg.cost.weights()[&FeatureName::Velocity], 1.0);
    assert_eq!(cfg.cost.weights()[&FeatureName::Smoothness], 0.5);
    assert_eq!(cfg.gmm.density_threshold, 0.01);
}

#[test]
fn unknown_key_names_line_and_key() {
    let d = tempfile::tempdir().unwrap();
    let text = format!("{MINIMAL}\n[table]\nmin_sample = 6\n");
    let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(err.contains("p.toml"), "{err}");
    assert!(err.contains("min_sample"), "{err}");
    assert!(err.contains("line 11"), "{err}");
}

#[test]
fn out_of_range_weight_names_key_and_range() {
    let d = tempfile::tempdir().unwrap();
    let text = format!("{MINIMAL}\n[cost.profiles.balanced]\nvelocity = -1\n");
    let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("cost.profiles.balanced.velocity = -1: must be in [0, 10]"),
        "{err}"
    );
}

#[test]
fn edges_must_increase() {
    let d = tempfile::tempdir().unwrap();
    let text = format!("{MINIMAL}\n[table]\nslope_edges_deg = [-45, 3, -3, 45]\n");
    let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(err.contains("strictly increasing"), "{err}");
}

#[test]
fn wrong_type_is_reported() {
    let d = tempfile::tempdir().unwrap();
    let text = MINIMAL.replace("mass_kg = 295", "mass_kg = \"heavy\"");
    let err = PlatformConfig::load(&write(d.path(), "p.toml", &text))
        .unwrap_err()
        .to_string();
    assert!(err.contains("line 5"), "{err}");
}

#[test]
fn legend_rejects_duplicate_codes_and_bad_colours() {
    let d = tempfile::tempdir().unwrap();
    let text = r##"
[site]
name = "x"
dem = "dem.tif"
land_cover = "lc.tif"
crs = "EPSG:32633"
[[legend]]
code = 1
abbr = "NF"
name = "Natural forest"
color = "#00ff00"
[[legend]]
code = 1
abbr = "SL"
name = "Shrubland"
color = "green"
"##;
    let err = SiteConfig::load(&write(d.path(), "site.toml", text))
        .unwrap_err()
        .to_string();
    assert!(err.contains("legend[1].code = 1: duplicate code"), "{err}");
    assert!(err.contains("legend[1].color"), "{err}");
}

#[test]
fn window_reach_defaults_to_half_the_period() {
    let d = tempfile::tempdir().unwrap();
    let text = format!("{MINIMAL}\n[window]\nperiod_s = 2\n");
    let cfg = PlatformConfig::load(&write(d.path(), "p.toml", &text)).unwrap();
    assert_eq!((cfg.window.before_s(), cfg.window.after_s()), (1.0, 1.0));
    // Given values are kept, each on its own.
    let text = format!("{MINIMAL}\n[window]\nperiod_s = 2\nbefore_s = 0.3\n");
    let cfg = PlatformConfig::load(&write(d.path(), "p.toml", &text)).unwrap();
    assert_eq!((cfg.window.before_s(), cfg.window.after_s()), (0.3, 1.0));
    // The paper's T = 1 s gives a = b = 0.5 s.
    let cfg = PlatformConfig::load(&write(d.path(), "p.toml", MINIMAL)).unwrap();
    assert_eq!((cfg.window.before_s(), cfg.window.after_s()), (0.5, 0.5));
}

#[test]
fn paper_constants_are_the_defaults() {
    let p = PlatformConfig::generic();
    assert_eq!(p.table.slope_edges_deg, paper::SLOPE_EDGES_DEG);
    assert_eq!(p.table.min_samples, 6);
    assert_eq!(p.gmm.density_threshold, 0.01);
    assert_eq!(p.window.period_s, 1.0);
    assert!(p.cost.limits.values().all(|&l| l == 0.95));
}

#[test]
fn both_slope_readings() {
    // A 20° slope rising to the east (∂z/∂x = tan 20°).
    let g = (20f64.to_radians().tan(), 0.0);
    let deg = |m: SlopeMode, (e, n): (f64, f64)| m.tangent(g, (e, n)).atan().to_degrees();
    let (north, east, west) = ((0.0, 1.0), (1.0, 0.0), (-1.0, 0.0));
    // Driving across it (north): level along the heading, the full slope (uphill sign) read
    // literally.
    assert!(deg(SlopeMode::AlongHeading, north).abs() < 1e-12);
    assert!((deg(SlopeMode::TerrainSigned, north) - 20.0).abs() < 1e-9);
    // Up and down the fall line both readings agree.
    for m in [SlopeMode::AlongHeading, SlopeMode::TerrainSigned] {
        assert!((deg(m, east) - 20.0).abs() < 1e-9);
        assert!((deg(m, west) + 20.0).abs() < 1e-9);
    }
    // Bearing 330°, 60° off the downhill fall line (west): −atan(tan 20° · cos 60°) vs −20°.
    let h = (330f64.to_radians().sin(), 330f64.to_radians().cos());
    let along = deg(SlopeMode::AlongHeading, h);
    assert!((along + (20f64.to_radians().tan() * 0.5).atan().to_degrees()).abs() < 1e-9);
    assert!((deg(SlopeMode::TerrainSigned, h) + 20.0).abs() < 1e-9);
    // The config key.
    let d = tempfile::tempdir().unwrap();
    let text = format!("{MINIMAL}\n[table]\nslope_mode = \"terrain_signed\"\n");
    let cfg = PlatformConfig::load(&write(d.path(), "p.toml", &text)).unwrap();
    assert_eq!(cfg.table.slope_mode, SlopeMode::TerrainSigned);
    assert_eq!(
        PlatformConfig::generic().table.slope_mode,
        SlopeMode::AlongHeading
    );
}

/// A config is checked as what its tables say, whatever its name and folder; a file that does
/// not parse falls back to its name.
#[test]
fn config_kind_follows_the_contents_then_the_name() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let kind = |p: &std::path::Path| super::ConfigKind::of(p);
    assert_eq!(
        kind(&write("mybot.toml", "[platform]\nname = \"x\"\n")),
        super::ConfigKind::Platform
    );
    assert_eq!(
        kind(&write("area.toml", "[site]\ndem = \"d.tif\"\n")),
        super::ConfigKind::Site
    );
    assert_eq!(
        kind(&write(
            "field.toml",
            "site = \"s.toml\"\n[[platform]]\nname = \"a\"\n"
        )),
        super::ConfigKind::Run
    );
    assert_eq!(
        kind(&write("site.toml", "not = [toml")),
        super::ConfigKind::Site
    );
    assert_eq!(
        kind(&write("other.toml", "not = [toml")),
        super::ConfigKind::Run
    );
}

/// Table 7's rows against a legend without DR and AM (a WorldCover-like site): the rows name
/// what they lack, and whether any of their land covers is left.
#[test]
fn table7_rows_name_the_land_covers_a_legend_lacks() {
    let d = tempfile::tempdir().unwrap();
    let mut text = String::from(
        "[site]\nname = \"x\"\ndem = \"dem.tif\"\nland_cover = \"lc.tif\"\ncrs = \"EPSG:32633\"\n",
    );
    for (code, abbr) in ["NF", "RO", "LV", "MV", "HV", "SL", "P"].iter().enumerate() {
        text += &format!(
            "[[legend]]\ncode = {}\nabbr = \"{abbr}\"\nname = \"{abbr}\"\ncolor = \"#00ff00\"\n",
            code + 1
        );
    }
    let site = SiteConfig::load(&write(d.path(), "site.toml", &text)).unwrap();
    let rows = table7_segments();
    let missing: Vec<(&str, Vec<&str>)> = rows
        .iter()
        .map(|s| (s.description.as_str(), s.missing_from(&site)))
        .filter(|(_, m)| !m.is_empty())
        .collect();
    let names: Vec<&str> = missing.iter().map(|(d, _)| *d).collect();
    assert_eq!(
        names,
        [
            "DR, negative slope",
            "AM, RO, positive slope",
            "AM, RO, negative slope",
            "Ways (RO, DR, P), various slopes"
        ]
    );
    assert_eq!(missing[0].1, ["DR"]);
    assert_eq!(missing[1].1, ["AM"]);
}
