//! `locomap run` end to end on the demo: the report and summary, byte-identical reruns, and a
//! failing platform leaving every earlier output untouched.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn locomap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
}

/// The seed-42 world with its full recordings (a fresh clone has only the committed samples),
/// generated once for both tests.
fn world() -> &'static Path {
    static W: OnceLock<tempfile::TempDir> = OnceLock::new();
    W.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        locomap_sim::simulate(dir.path(), 42, true).unwrap();
        dir
    })
    .path()
}

/// The demo run config in `dir`, its paths pointed at the generated world, edited by `edit`.
fn run_config(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let w = world().display().to_string();
    let text = std::fs::read_to_string(world().join("demo.toml")).unwrap();
    let text = text
        .replace("\"rasters/", &format!("\"{w}/rasters/"))
        .replace("\"recordings/", &format!("\"{w}/recordings/"))
        .replace("\"platforms/", &format!("\"{w}/platforms/"));
    let cfg = dir.join("run.toml");
    std::fs::write(&cfg, edit(text)).unwrap();
    cfg
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

fn run(cfg: &Path, out: &Path) -> std::process::Output {
    locomap()
        .args(["run", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .output()
        .unwrap()
}

#[test]
fn run_writes_report_summary_and_every_platform_and_reruns_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = run_config(dir.path(), |t| t);
    let out_dir = dir.path().join("result");
    let first = run(&cfg, &out_dir);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    let platforms = summary["platforms"].as_array().unwrap();
    assert_eq!(platforms.len(), 4);
    for p in platforms {
        let name = p["name"].as_str().unwrap();
        assert!(p["kept"].as_u64().unwrap() > 1000, "{name}");
        assert!(p["samples"].as_u64() > p["kept"].as_u64(), "{name}");
        assert!(p["validation"]["segments"].as_u64().unwrap() >= 3, "{name}");
        assert!(
            // Observed 0.017–0.036 (seed 42).
            p["truth"]["measured_mae"].as_f64().unwrap() < 0.05,
            "{name}"
        );
        for f in [
            "cost_table.csv",
            "cost_table.json",
            "features.csv",
            "validation.csv",
        ] {
            assert!(
                out_dir.join("cost_tables").join(name).join(f).is_file(),
                "{name}/{f}"
            );
        }
        assert!(out_dir.join(name).join("layers.tif").is_file(), "{name}");
        let route = &p["routes"][0];
        // Tracked, wheeled and legged plan; Ackermann's roads and paths on slopes were never
        // driven (fallback cost 1) and its measured costs off the dirt road saturate, so it
        // reports why there is no route (docs/method.md).
        if name == "ackermann" {
            assert!(
                route["planned"].is_null() && route["problem"].is_string(),
                "{name}: expected the reason there is no route, got {route}"
            );
        } else {
            assert!(
                route["planned"].is_object(),
                "{name}: expected a route, got {route}"
            );
        }
    }
    let files = tree(&out_dir);
    assert!(
        files[Path::new("summary.json")].trim_ascii_end() == first.stdout.trim_ascii_end(),
        "summary.json is what --json printed"
    );

    // The HTML embeds every figure; the Markdown links to files that exist.
    let html = String::from_utf8(files[Path::new("report.html")].clone()).unwrap();
    for p in platforms {
        assert!(html.contains(&format!("id=\"p-{}\"", p["name"].as_str().unwrap())));
    }
    assert!(html.contains("Table 5") && html.contains("Table 6") && html.contains("Table 7"));
    assert!(html.contains("Tables 8–9") && html.contains("Fig. 6"));
    assert!(
        !html.contains("src=\"tracked/"),
        "no figure linked instead of embedded"
    );
    let figures = html.matches("data:image/png;base64,").count();
    assert!(figures >= 4 * 5, "{figures} figures embedded");
    let md = String::from_utf8(files[Path::new("report.md")].clone()).unwrap();
    let mut links = 0;
    for part in md.split("](").skip(1) {
        let link = &part[..part.find(')').unwrap()];
        if link.starts_with('#') {
            continue;
        }
        links += 1;
        assert!(out_dir.join(link).is_file(), "report.md links {link}");
    }
    assert!(links >= 4 * 5, "{links} figures linked");

    // The same run again, verbose: a line per stage, then the summary table (not JSON), and the
    // same bytes, file for file.
    let second = locomap()
        .args(["-v", "run", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(second.status.success());
    let text = String::from_utf8_lossy(&second.stdout);
    for p in platforms {
        let name = p["name"].as_str().unwrap();
        assert!(text.contains(&format!("{name}: cost table:")), "{text}");
        assert!(text.contains(&format!("{name}: layered map:")), "{text}");
    }
    assert!(
        text.contains("report: ") && text.contains("validation   "),
        "{text}"
    );
    let again = tree(&out_dir);
    assert_eq!(
        files.keys().collect::<Vec<_>>(),
        again.keys().collect::<Vec<_>>()
    );
    for (k, v) in &files {
        assert!(v == &again[k], "{} differs between two runs", k.display());
    }
}

#[test]
fn a_failing_platform_leaves_earlier_outputs_untouched_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // Only the last platform's file is missing: the others run (in parallel) and must not land.
    let cfg = run_config(dir.path(), |t| {
        t.replace(
            "ackermann/route2_imu.parquet",
            "ackermann/route2_imu_missing.parquet",
        )
    });
    let out_dir = dir.path().join("result");
    std::fs::create_dir_all(out_dir.join("tracked")).unwrap();
    std::fs::write(out_dir.join("tracked/layers.tif"), b"an earlier run").unwrap();
    std::fs::write(out_dir.join("notes.txt"), b"the user's own file").unwrap();
    let before = tree(dir.path());
    let out = run(&cfg, &out_dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(err.contains("route2_imu_missing.parquet"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        before,
        tree(dir.path()),
        "nothing created, changed or left behind"
    );
}
