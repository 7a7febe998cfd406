//! The bad-input corpus (`cli/tests/bad_inputs/cases.toml`): every case runs the `locomap` binary on a
//! broken input in a fresh folder and checks the exit code, that the message names the file, the
//! place and the field, that nothing panicked, and that no file was created or modified.
//!
//! A case lists its arguments (`{dir}` is its folder, `{root}` the repository), the files it
//! writes first (inline text, or a repository file with lines cut and text replaced, or a raster
//! made from a repository raster by `gdal_translate` options, or Parquet from inline CSV), the
//! expected exit code and the fragments stderr must contain.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The repository root (the demo inputs live there).
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Corpus {
    case: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    args: Vec<String>,
    exit: i32,
    stderr: Vec<String>,
    #[serde(default)]
    files: BTreeMap<String, FileSpec>,
}

#[derive(Deserialize)]
#[serde(untagged, deny_unknown_fields)]
enum FileSpec {
    Text(String),
    Derived {
        from: String,
        /// Keep only the first N lines.
        #[serde(default)]
        lines: Option<usize>,
        #[serde(default)]
        replace: Vec<(String, String)>,
    },
    Raster {
        raster_from: String,
        gdal_translate: Vec<String>,
    },
    Parquet {
        parquet_from_csv: String,
    },
    /// A binary repository file (a bag), its first `keep_bytes` bytes, ASCII strings replaced
    /// by strings of the same length.
    Binary {
        binary_from: String,
        #[serde(default)]
        keep_bytes: Option<usize>,
        #[serde(default)]
        replace_bytes: Vec<(String, String)>,
    },
}

fn expand(s: &str, dir: &Path) -> String {
    s.replace("{dir}", &dir.display().to_string())
        .replace("{root}", ROOT)
}

/// Long: one match arm per kind of corpus file (text, derived, raster, bag, parquet), each a few lines.
fn write_file(dir: &Path, name: &str, spec: &FileSpec) {
    let path = dir.join(name);
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).unwrap();
    }
    match spec {
        FileSpec::Text(t) => std::fs::write(&path, expand(t, dir)).unwrap(),
        FileSpec::Derived {
            from,
            lines,
            replace,
        } => {
            let mut text = std::fs::read_to_string(Path::new(ROOT).join(from)).unwrap();
            if let Some(n) = lines {
                text = text.lines().take(*n).map(|l| format!("{l}\n")).collect();
            }
            for (a, b) in replace {
                assert!(text.contains(a.as_str()), "{name}: `{a}` not in {from}");
                text = text.replace(a.as_str(), &expand(b, dir));
            }
            std::fs::write(&path, text).unwrap();
        }
        FileSpec::Raster {
            raster_from,
            gdal_translate,
        } => {
            let out = std::process::Command::new("gdal_translate")
                .arg("-q")
                .args(gdal_translate)
                .arg(Path::new(ROOT).join(raster_from))
                .arg(&path)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{name}: gdal_translate: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        FileSpec::Parquet { parquet_from_csv } => {
            use locomap::io::table::{TableColumn, write_table};
            let mut lines = parquet_from_csv.lines();
            let header: Vec<&str> = lines.next().unwrap().split(',').collect();
            let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
            let columns: Vec<TableColumn> = header
                .iter()
                .enumerate()
                .map(|(j, h)| {
                    let cells: Vec<&str> = rows.iter().map(|r| r[j]).collect();
                    if cells.iter().all(|c| c.parse::<f64>().is_ok()) {
                        TableColumn::f64(h, cells.iter().map(|c| c.parse().unwrap()).collect(), 9)
                    } else {
                        TableColumn::text(h, cells.iter().map(|c| c.to_string()).collect())
                    }
                })
                .collect();
            write_table(&path, &columns).unwrap();
        }
        FileSpec::Binary {
            binary_from,
            keep_bytes,
            replace_bytes,
        } => {
            let mut bytes = std::fs::read(Path::new(ROOT).join(binary_from)).unwrap();
            if let Some(n) = keep_bytes {
                bytes.truncate(*n);
            }
            for (a, b) in replace_bytes {
                assert_eq!(a.len(), b.len(), "{name}: replacements keep the length");
                let hits: Vec<usize> = (0..bytes.len().saturating_sub(a.len() - 1))
                    .filter(|&i| bytes[i..].starts_with(a.as_bytes()))
                    .collect();
                assert!(!hits.is_empty(), "{name}: `{a}` not in {binary_from}");
                for i in hits {
                    bytes[i..i + b.len()].copy_from_slice(b.as_bytes());
                }
            }
            std::fs::write(&path, bytes).unwrap();
        }
    }
}

/// Every file under `dir` with its bytes and modification time.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, std::time::SystemTime)> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let p = e.path();
            if p.is_dir() {
                out.insert(p.clone(), (Vec::new(), std::time::UNIX_EPOCH));
                todo.push(p);
            } else {
                let modified = e.metadata().unwrap().modified().unwrap();
                out.insert(p.clone(), (std::fs::read(&p).unwrap(), modified));
            }
        }
    }
    out
}

#[test]
fn every_bad_input_is_refused_clearly_without_writing_anything() {
    let text =
        std::fs::read_to_string(Path::new(ROOT).join("cli/tests/bad_inputs/cases.toml")).unwrap();
    let corpus: Corpus = toml::from_str(&text).unwrap();
    assert!(corpus.case.len() >= 30, "{} cases", corpus.case.len());
    // The README's count is this corpus's.
    let readme = std::fs::read_to_string(Path::new(ROOT).join("README.md")).unwrap();
    let said = format!("a corpus of {} cases", corpus.case.len());
    assert!(readme.contains(&said), "README.md should say `{said}`");
    let mut failures = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    for case in &corpus.case {
        assert!(names.insert(&case.name), "two cases named {}", case.name);
        let dir = tempfile::tempdir().unwrap();
        for (name, spec) in &case.files {
            write_file(dir.path(), name, spec);
        }
        let before = snapshot(dir.path());
        let repo_tables = snapshot(&Path::new(ROOT).join("cost_tables"));
        let args: Vec<String> = case.args.iter().map(|a| expand(a, dir.path())).collect();
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_locomap"))
            .args(&args)
            .current_dir(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        let mut problems = Vec::new();
        if out.status.code() != Some(case.exit) {
            problems.push(format!(
                "exit {:?}, expected {}",
                out.status.code(),
                case.exit
            ));
        }
        for want in &case.stderr {
            let want = expand(want, dir.path());
            if !err.contains(&want) {
                problems.push(format!("stderr lacks `{want}`"));
            }
        }
        if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
            problems.push("panicked".into());
        }
        if snapshot(dir.path()) != before {
            problems.push("files were created or changed".into());
        }
        if snapshot(&Path::new(ROOT).join("cost_tables")) != repo_tables {
            problems.push("the repository's cost_tables/ changed".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {}\n    stderr: {}",
                case.name,
                problems.join("; "),
                err.trim().replace('\n', "\n            ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        corpus.case.len(),
        failures.join("\n")
    );
}
