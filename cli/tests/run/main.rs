//! `locomap run` end to end on the demo, one file per concern: the batch run and its report
//! (`batch.rs`), site init from land-cover products (`site.rs`), the survey loop (`survey.rs`),
//! the output folders under faults (`staging.rs`), learned models and table updates
//! (`models.rs`). The helpers below run the binary on a cached simulated world and read what it
//! wrote.

mod batch;
mod models;
mod site;
mod staging;
mod survey;

use std::collections::BTreeMap;

use std::path::{Path, PathBuf};

use std::process::Command;

use std::sync::OnceLock;

pub(crate) fn locomap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
}

/// The seed-42 world with its full recordings (a fresh clone has only the committed samples),
/// generated once for the test binary. It lives in Cargo's folder for test files (a static is
/// never dropped, so a temporary folder would be left behind at every run) and is replaced at
/// the next run.
pub(crate) fn world() -> &'static Path {
    static W: OnceLock<PathBuf> = OnceLock::new();
    W.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("run-world");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        locomap_sim::simulate(&dir, 42, true).unwrap();
        dir
    })
}

/// The demo run config in `dir`, its paths pointed at the generated world, edited by `edit`.
pub(crate) fn run_config(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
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
pub(crate) fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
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

/// Runs `locomap args`, asserting success; its stdout.
pub(crate) fn ok(args: &[&str]) -> String {
    let out = locomap().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

pub(crate) fn run(cfg: &Path, out: &Path) -> std::process::Output {
    locomap()
        .args(["run", "--config"])
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .output()
        .unwrap()
}

/// GDAL's own slope and aspect (Horn) of the world's DEM: the oracle for directional slopes.
pub(crate) fn gdaldem_slope_aspect(dir: &Path) -> (Vec<f32>, Vec<f32>) {
    let dem = world().join("rasters/seetal/dem.tif");
    let mut out = Vec::new();
    for what in ["slope", "aspect"] {
        let f = dir.join(format!("{what}.tif"));
        let st = Command::new("gdaldem")
            .args([what, "-q", "-alg", "Horn", "-compute_edges"])
            .arg(&dem)
            .arg(&f)
            .status()
            .unwrap();
        assert!(st.success());
        out.push(
            locomap::io::geotiff::read_band::<f32>(&f, 1)
                .unwrap()
                .values,
        );
    }
    let aspect = out.pop().unwrap();
    (out.pop().unwrap(), aspect)
}

/// The directional slope [deg] for travel towards `bearing` from gdaldem's slope and aspect
/// (the aspect is the direction the slope faces, downhill; −9999 on flat cells).
pub(crate) fn directional_deg(slope: f32, aspect: f32, bearing: f64) -> f64 {
    if aspect < 0.0 {
        return 0.0;
    }
    let t = (slope as f64).to_radians().tan() * (bearing - aspect as f64).to_radians().cos();
    (-t).atan().to_degrees()
}

/// The value at `path` in `v`: `.`-separated keys, each optionally `key[i]` (an index) or
/// `key[name]` (the element whose `name` or `platform` is `name`).
pub(crate) fn at_path<'a>(v: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    let mut cur = v;
    for seg in path.split('.') {
        let (key, pick) = match seg.split_once('[') {
            Some((k, rest)) => (k, Some(rest.trim_end_matches(']'))),
            None => (seg, None),
        };
        cur = &cur[key];
        if let Some(p) = pick {
            cur = match p.parse::<usize>() {
                Ok(i) => &cur[i],
                Err(_) => cur
                    .as_array()
                    .unwrap_or_else(|| panic!("{path}: `{key}` is no list"))
                    .iter()
                    .find(|e| e["name"] == p || e["platform"] == p)
                    .unwrap_or_else(|| panic!("{path}: no `{p}` in `{key}`")),
            };
        }
        assert!(!cur.is_null(), "{path}: `{seg}` not in the summary");
    }
    cur
}

/// Every number README.md and docs/*.md mark with `<!-- check NS: PATH = VALUE -->` for the
/// namespace `ns` (`run`: the demo config's run; `demo`: `locomap demo`, survey loop included)
/// equals the summary's value at PATH written with VALUE's decimals (a string at PATH must
/// contain VALUE), and VALUE stands in the text just before the marker (so the number a reader
/// sees is the one checked). A change that moves a number fails here until the docs say it.
pub(crate) fn marked_numbers_are_what_the_summary_says(
    summary: &serde_json::Value,
    ns: &str,
) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![root.join("README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            files.push(p);
        }
    }
    let (mut checked, mut wrong) = (0, Vec::new());
    let tag = format!("<!-- check {ns}: ");
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let mut from = 0;
        while let Some(at) = text[from..].find(&tag) {
            let start = from + at;
            let end = start + text[start..].find("-->").unwrap();
            let body = text[start + tag.len()..end].trim();
            let (path, value) = body.split_once(" = ").expect("PATH = VALUE");
            let mut lo = start.saturating_sub(1500);
            while !text.is_char_boundary(lo) {
                lo -= 1;
            }
            let before = &text[lo..start];
            let shown = before.contains(value);
            let v = at_path(summary, path.trim());
            let ok = match v {
                serde_json::Value::String(s) => s.contains(value),
                _ => {
                    let x = v.as_f64().unwrap_or_else(|| panic!("{path}: {v}"));
                    let decimals = value.split_once('.').map_or(0, |(_, d)| d.len());
                    format!("{x:.decimals$}") == value
                }
            };
            if !(ok && shown) {
                wrong.push(format!(
                    "{}: {path} = {value} (summary: {v}{})",
                    f.display(),
                    if shown {
                        ""
                    } else {
                        "; not in the text before it"
                    }
                ));
            }
            checked += 1;
            from = end;
        }
    }
    assert!(
        wrong.is_empty(),
        "marked numbers differ:\n{}",
        wrong.join("\n")
    );
    checked
}
