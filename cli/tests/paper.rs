//! `run --paper` end to end (issue 32): on the simulated world (tracked and wheeled), every
//! platform is built by the paper's method, the keys its config set otherwise are named as
//! overridden (summary, warnings), the table carries the paper's slope reading, and the report
//! ends with the side-by-side table against the paper's Tables 5–9, its numbers the run's own.

use std::path::Path;
use std::process::Command;

#[test]
fn a_paper_run_names_what_it_overrode_and_sets_itself_beside_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path();
    locomap_sim::simulate(world, 42, true).unwrap();
    let text = std::fs::read_to_string(world.join("demo.toml")).unwrap();
    let two = &text[..text.find("[[platform]]\nname = \"legged\"").unwrap()];
    std::fs::write(world.join("two.toml"), two).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_locomap"))
        .current_dir(world)
        .args([
            "-q", "run", "--config", "two.toml", "--paper", "--out", "pp", "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let report = std::fs::read_to_string(world.join("pp/report.md")).unwrap();
    let section = &report[report.find("## Against the paper").expect("the section")..];
    for p in summary["platforms"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        assert_eq!(p["method"], "paper", "{name}");
        // The demo's configs set these three otherwise (docs/method.md says why).
        let keys: Vec<&str> = p["overridden_by_paper"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["key"].as_str().unwrap())
            .collect();
        assert_eq!(
            keys,
            [
                "features.velocity_estimator",
                "window.min_speed_mps",
                "table.slope_mode"
            ],
            "{name}"
        );
        let warnings = p["warnings"].as_array().unwrap();
        for k in &keys {
            assert!(
                warnings
                    .iter()
                    .any(|w| w.as_str().unwrap().contains(&format!("overrides {k} ="))),
                "{name}: no warning for {k}"
            );
        }
        let table: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                Path::new(world).join(format!("pp/cost_tables/{name}/cost_table.json")),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(table["slope_mode"], "terrain_signed", "{name}");
        assert_eq!(table["method"], "paper", "{name}");
        // Its side-by-side table: this run's validation error and route beside the paper's.
        let robot = if name == "tracked" { "Rovo3" } else { "Husky" };
        let caption = format!("**{name} (method paper) beside the paper's {robot}**");
        let at = section
            .find(&caption)
            .unwrap_or_else(|| panic!("{caption}"));
        let rows = &section[at..];
        let rows = &rows[..rows[caption.len()..]
            .find("**")
            .map_or(rows.len(), |e| e + caption.len())];
        let e = p["validation"]["error_vs_actual_pct"].as_f64().unwrap();
        let (paper_e, paper_len) = if name == "tracked" {
            ("20.24", "765.03")
        } else {
            ("24.47", "612.94")
        };
        assert!(
            rows.contains(&format!("| validation error e [%] | {e:.2} | {paper_e} |")),
            "{rows}"
        );
        let route = &p["routes"][0]["planned"];
        let len = route["length_m"].as_f64().unwrap();
        assert!(
            rows.contains(&format!(
                "| planned route length [m] | {len:.1} | {paper_len} |"
            )),
            "{rows}"
        );
        if name == "wheeled" {
            assert!(
                rows.contains("| 55 |") && rows.contains("| 15 |"),
                "Husky's Tables 5–6: {rows}"
            );
        }
    }
}
