//! The README's "Your own data" steps, run as written (issue 33 §4): the code block is taken
//! from README.md and run by bash in an empty folder with `locomap` on the PATH, on stand-ins a
//! new user would bring, written by GDAL's tools and rosbags, never by locomap's writers:
//! - `drive_2024-05-03/`: the committed ROS 2 bag written by rosbags (tests/fixtures/bags/drive_mcap_zstd);
//! - `dem.tif`: the demo DEM through `gdal_translate` at 3× the cells (3000², so the README's 8
//!   tiles fit), `ESA_WorldCover_…_Map.tif`: WorldCover code 10 on it (gdal_translate -scale);
//! - `region.osm.pbf`: an OpenStreetMap extract with one track (OSM XML, which GDAL's OSM driver
//!   reads by its content);
//! - `experts/hut-to-pass.gpx`: a line written by `ogr2ogr -f GPX`;
//! - `platforms/husky.toml`: platforms/tracked.toml with `name = "husky"` (step 4's "copy").
//!
//! One change to the block, said here: the bag fixture holds 15 s of driving, too little for a
//! table (the GMM filter needs 20 samples), so the run config's `bag` line becomes the README's
//! own alternative (`gnss = …`, `imu = …`) on a 29-minute drive of the demo's expert path
//! (`locomap simulate --drive`). Every other line runs as the README prints it.

use std::path::Path;
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn ok(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "{cmd:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The first fenced code block after the heading `heading` in README.md.
fn block_after(readme: &str, heading: &str) -> String {
    let at = readme
        .find(heading)
        .unwrap_or_else(|| panic!("{heading} not in README"));
    let rest = &readme[at..];
    let start = rest.find("```\n").unwrap() + 4;
    let end = start + rest[start..].find("```").unwrap();
    rest[start..end].to_string()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// A way with `highway=track` across the demo site, as OSM XML.
const OSM: &str = r#"<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6" generator="locomap test">
  <node id="1" lat="47.0940" lon="14.5930" version="1"/>
  <node id="2" lat="47.0950" lon="14.5950" version="1"/>
  <node id="3" lat="47.0960" lon="14.5970" version="1"/>
  <way id="10" version="1"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="track"/></way>
</osm>
"#;

#[test]
fn the_readme_your_own_data_steps_run_as_written() {
    let root = Path::new(ROOT);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = |n: &str| d.join(n).display().to_string();
    copy_dir(
        &root.join("tests/fixtures/bags/drive_mcap_zstd"),
        &d.join("drive_2024-05-03"),
    );
    let dem = root.join("rasters/seetal/dem.tif").display().to_string();
    ok(Command::new("gdal_translate").args([
        "-q",
        "-outsize",
        "300%",
        "300%",
        "-r",
        "bilinear",
        &dem,
        &p("dem.tif"),
    ]));
    ok(Command::new("gdal_translate").args([
        "-q",
        "-ot",
        "Byte",
        "-scale",
        "-100000",
        "100000",
        "10",
        "10",
        "-a_nodata",
        "none",
        &p("dem.tif"),
        &p("ESA_WorldCover_10m_2021_v200_N45E012_Map.tif"),
    ]));
    std::fs::write(d.join("region.osm.pbf"), OSM).unwrap();
    std::fs::create_dir_all(d.join("experts")).unwrap();
    std::fs::write(
        d.join("expert.geojson"),
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"name":"hut-to-pass"},"geometry":{"type":"LineString","coordinates":[[14.5940,47.0930],[14.6000,47.0960],[14.6065,47.0985]]}}]}"#,
    )
    .unwrap();
    ok(Command::new("ogr2ogr").args([
        "-f",
        "GPX",
        &p("experts/hut-to-pass.gpx"),
        &p("expert.geojson"),
        "-nlt",
        "LINESTRING",
        "-lco",
        "FORCE_GPX_TRACK=YES",
    ]));
    std::fs::create_dir_all(d.join("platforms")).unwrap();
    let tracked = std::fs::read_to_string(root.join("platforms/tracked.toml")).unwrap();
    assert!(tracked.contains("\nname = \"tracked\""));
    std::fs::write(
        d.join("platforms/husky.toml"),
        tracked.replacen("\nname = \"tracked\"", "\nname = \"husky\"", 1),
    )
    .unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_locomap"));
    ok(Command::new(bin).current_dir(d).args([
        "-q",
        "simulate",
        "--drive",
        root.join("recordings/tracked/experts/expert_1.geojson")
            .to_str()
            .unwrap(),
        "--platform",
        "tracked",
        "--name",
        "day1",
        "--seed",
        "42",
        "--out",
        "drives",
    ]));

    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let steps = block_after(&readme, "## Your own data");
    let bag_line = steps
        .lines()
        .find(|l| l.starts_with("bag = \"drive_2024-05-03\""))
        .expect("the run config names the bag");
    let steps = steps
        .replace(
            bag_line,
            "gnss = \"drives/day1_gnss.parquet\"\nimu = \"drives/day1_imu.parquet\"",
        )
        .replace("gnss_topic = \"/fix\"\n", "")
        .replace("imu_topic = \"/imu/data\"\n", "");
    let region = block_after(&readme, "A whole region");
    assert!(region.trim().starts_with("deploy/local.sh"), "{region}");
    let script = format!(
        "set -euo pipefail\n{steps}\n{}\n",
        region.replace(
            "deploy/local.sh",
            &root.join("deploy/local.sh").display().to_string()
        )
    );
    std::fs::write(d.join("steps.sh"), &script).unwrap();
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = ok(Command::new("bash")
        .arg("steps.sh")
        .current_dir(d)
        .env("PATH", path));
    for f in [
        "recordings/husky/day1/gnss.parquet",
        "recordings/husky/day1/imu.parquet",
        "highways.gpkg",
        "mysite/site.toml",
        "mysite/land_cover.tif",
        "out/mysite/report.html",
        "out/mysite/husky/layers.tif",
        "out/mysite/husky/route_hut-to-pass.geojson",
        "cost_tables/husky/cost_table.json",
        "husky.cog",
    ] {
        assert!(
            d.join(f).is_file(),
            "{f} not written; the steps printed:\n{out}"
        );
    }
    assert!(out.contains("run.toml: ok"), "{out}");
}

/// Every fenced block in README.md whose first line is `locomap plan` or `locomap corridor`
/// on `out/demo/…`, joined across its `\` line ends (a block that also shows output keeps its
/// first command only).
fn tour_commands(readme: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = readme;
    while let Some(start) = rest.find("```\n") {
        let body = &rest[start + 4..];
        let end = body.find("```").unwrap();
        let block = &body[..end];
        rest = &body[end + 3..];
        let first = block.lines().next().unwrap_or("");
        if (first.starts_with("locomap plan ") || first.starts_with("locomap corridor "))
            && first.contains("out/demo/")
        {
            let mut command = String::new();
            for line in block.lines() {
                command += line.trim_end_matches('\\');
                if !line.ends_with('\\') {
                    break;
                }
            }
            out.push(command);
        }
    }
    out
}

/// The README's tour commands on the demo's run (`plan` with a turn cost, off the grid, the
/// Ackermann platform's refusal, `corridor`) run by bash in the simulated world after
/// `locomap run`, as a user who ran `make demo` would; the any-angle paragraph's numbers are
/// the route's own.
#[test]
fn the_readme_tour_commands_run_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path();
    locomap_sim::simulate(world, 42, true).unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_locomap"));
    ok(Command::new(bin).current_dir(world).args([
        "-q",
        "run",
        "--config",
        "demo.toml",
        "--out",
        "out/demo",
    ]));
    let readme = std::fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap();
    let commands = tour_commands(&readme);
    assert!(commands.len() >= 4, "{commands:?}");
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for command in &commands {
        let o = Command::new("bash")
            .args(["-c", command])
            .current_dir(world)
            .env("PATH", &path)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        if command.contains("ackermann") {
            // The README shows this one refused: exit 2, the sentence it prints.
            assert_eq!(o.status.code(), Some(2), "{command}: {err}");
            assert!(err.contains("no route from (469163.0, 5215971.0)"), "{err}");
        } else {
            assert!(o.status.success(), "{command}: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    // The any-angle block (the default route, drawn into any_angle.png) wrote route.geojson
    // last among the plans that write it.
    let any = commands
        .iter()
        .rposition(|c| c.contains("any_angle.png"))
        .unwrap();
    assert!(
        commands[any + 1..]
            .iter()
            .all(|c| !c.contains("route.geojson"))
    );
    let route: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(world.join("route.geojson")).unwrap())
            .unwrap();
    let p = &route["features"][0]["properties"];
    let num = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k}: {p}"));
    for claim in [
        format!(
            "it turns {} times instead of {}",
            num("bearing_changes"),
            num("grid_bearing_changes")
        ),
        format!("is {:.0} m shorter", num("grid_length_m") - num("length_m")),
        format!(
            "at a cost of {:.1} instead of {:.1}",
            num("cost"),
            num("grid_cost")
        ),
    ] {
        assert!(readme.contains(&claim), "README lacks `{claim}`");
    }
}
