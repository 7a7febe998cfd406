//! `locomap features` and `ingest` on the sample recording and on bags.

use super::*;

#[test]
fn features_on_the_sample_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("samples.parquet");
    let out = locomap()
        .current_dir(ROOT)
        .args([
            "features",
            "--gnss",
            "recordings/sample/gnss.csv",
            "--imu",
            "recordings/sample/imu.parquet",
            "--platform",
            "platforms/tracked.toml",
            "--site",
            "rasters/seetal/site.toml",
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("kept")
            && stdout.contains("of 119 samples")
            && stdout.contains("EPSG:32633"),
        "{stdout}"
    );
    let cols =
        locomap::io::columns::read_numeric_columns(&out_path, &["t", "x", "y", "speed_mps"], &[])
            .unwrap();
    assert_eq!(cols.required[0].len(), 119);
    // The sample drives in UTM 33N around 469 km E, 5216 km N.
    assert!(
        (cols.required[1][0] - 469_150.0).abs() < 2_000.0
            && (cols.required[2][0] - 5_215_700.0).abs() < 2_000.0
    );
}

#[test]
fn features_refuses_bad_input_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let gnss = std::fs::read_to_string(format!("{ROOT}/recordings/sample/gnss.csv")).unwrap();
    let mut lines: Vec<String> = gnss.lines().map(String::from).collect();
    lines[40] = lines[40].replacen(",47.", ",forty-seven.", 1);
    let bad = dir.path().join("gnss.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    let out_path = dir.path().join("samples.csv");
    let out = locomap()
        .args([
            "features",
            "--gnss",
            bad.to_str().unwrap(),
            "--imu",
            &format!("{ROOT}/recordings/sample/imu.csv"),
            "--out",
            out_path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("gnss.csv") && err.contains("row 40 (line 41)") && err.contains("`lat`"),
        "{err}"
    );
    assert!(!out_path.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no partial files"
    );
}

/// `features` on the fixture bag of the whole drive writes the same samples, byte for byte
/// (Parquet: full f64), as on the CSV pair the fixture script wrote beside it; `ingest` writes recordings that read
/// back to the same samples, and a run config may name a bag directly.
#[test]
fn bags_give_the_samples_of_their_csv_pair() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let bags = format!("{root}/tests/fixtures/bags");
    let dir = tempfile::tempdir().unwrap();
    // 15 s of driving is too short for the GMM filter: the tracked platform without it.
    let platform = dir.path().join("tracked.toml");
    let text = std::fs::read_to_string(format!("{root}/platforms/tracked.toml")).unwrap();
    std::fs::write(&platform, text.replace("[gmm]", "[gmm]\nenabled = false")).unwrap();
    let features = |out: &str, inputs: &[String]| {
        let path = dir.path().join(out);
        let o = locomap()
            .arg("features")
            .args(inputs)
            .args(["--platform", platform.to_str().unwrap()])
            .args(["--out", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(path).unwrap()
    };
    let csv = features(
        "csv.parquet",
        &[
            "--gnss".into(),
            format!("{bags}/drive_gnss.csv"),
            "--imu".into(),
            format!("{bags}/drive_imu.csv"),
        ],
    );
    assert!(csv.len() > 1000);
    // The whole drive is one container; every storage kind reads the same streams bit for
    // bit (the library's bag tests, on the short drive), so the same samples.
    let got = features(
        "bag.parquet",
        &["--bag".into(), format!("{bags}/drive_mcap_zstd")],
    );
    assert!(
        got == csv,
        "drive_mcap_zstd: samples differ from the CSV pair's"
    );
    let ingested = dir.path().join("ingested");
    let o = locomap()
        .args(["ingest", "--bag", &format!("{bags}/drive_mcap_zstd")])
        .args(["--out", ingested.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("/imu/data") && stdout.contains("1500"),
        "{stdout}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("/fix_velocity"));
    let back = features(
        "ingested.parquet",
        &[
            "--gnss".into(),
            ingested.join("gnss.parquet").display().to_string(),
            "--imu".into(),
            ingested.join("imu.parquet").display().to_string(),
        ],
    );
    assert!(back == csv, "ingested recordings give other samples");
    let names: Vec<String> = std::fs::read_dir(&ingested)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    let run = dir.path().join("run.toml");
    std::fs::write(
        &run,
        format!(
            "site = \"{root}/rasters/seetal/site.toml\"\noutput = \"out\"\n[[platform]]\n\
             name = \"tracked\"\nconfig = \"{}\"\n[[platform.recording]]\nname = \"day1\"\n\
             bag = \"{bags}/drive_mcap_zstd\"\nimu_topic = \"/imu/data\"\n",
            platform.display()
        ),
    )
    .unwrap();
    let o = locomap()
        .args(["check", run.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
