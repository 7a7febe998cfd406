use super::*;
use std::fs;

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    fs::write(&p, text).unwrap();
    p
}

fn gnss_err(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "g.csv", text);
    read_gnss(&p, &ReadOptions::default(), 3.0)
        .unwrap_err()
        .to_string()
}

#[test]
fn reads_csv_and_parquet_alike() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("recordings/sample");
    let o = ReadOptions::default();
    let a = read_gnss(&root.join("gnss.csv"), &o, 3.0).unwrap();
    let b = read_gnss(&root.join("gnss.parquet"), &o, 3.0).unwrap();
    assert_eq!(a.t.len(), b.t.len());
    assert!(a.t.iter().zip(&b.t).all(|(x, y)| (x - y).abs() < 1e-3));
    assert!(a.lat.iter().zip(&b.lat).all(|(x, y)| (x - y).abs() < 1e-8));
    assert!(
        (a.stats.period_s - 0.05).abs() < 1e-6,
        "{}",
        a.stats.period_s
    );
    let i = read_imu(&root.join("imu.parquet"), &o, 3.0).unwrap();
    assert!((i.stats.period_s - 0.01).abs() < 1e-6);
    assert!(i.roll.is_none());
    check_overlap(&a, &i).unwrap();
}

#[test]
fn bad_cells_name_file_row_and_column() {
    let e = gnss_err("t,lat,lon,alt\n0,47,14,1000\n1,47,abc,1000\n");
    assert!(
        e.contains("g.csv") && e.contains("row 2 (line 3)") && e.contains("`lon`"),
        "{e}"
    );
    assert!(e.contains("`abc` is not a number"), "{e}");
    let e = gnss_err("t,lat,lon,alt\n0,47,14,1000\n1,NaN,14,1000\n");
    assert!(
        e.contains("row 2") && e.contains("`lat`") && e.contains("not finite"),
        "{e}"
    );
    let e = gnss_err("t,lat,lon,alt\n0,47,14,1000\n1,47,,1000\n");
    assert!(e.contains("empty cell"), "{e}");
    let e = gnss_err("t,lat,lon,alt\n0,47,14,1000\n1,95,14,1000\n");
    assert!(e.contains("outside [-90, 90]"), "{e}");
    let e = gnss_err("t,lat,alt\n0,47,1000\n");
    assert!(
        e.contains("column `lon`") && e.contains("missing") && e.contains("t, lat, alt"),
        "{e}"
    );
    let e = gnss_err("");
    assert!(e.contains("empty"), "{e}");
    let e = gnss_err("t,lat,lon,alt\n");
    assert!(e.contains("no data rows"), "{e}");
}

#[test]
fn time_must_not_run_backwards_and_duplicates_are_counted() {
    let e = gnss_err("t,lat,lon,alt\n0,47,14,1\n2,47,14,1\n1,47,14,1\n");
    assert!(e.contains("row 3") && e.contains("sorted by time"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "g.csv",
        "t,lat,lon,alt\n0,47,14,1\n1,47,14,1\n1,47.1,14,1\n2,47,14,1\n10,47,14,1\n",
    );
    let g = read_gnss(&p, &ReadOptions::default(), 3.0).unwrap();
    assert_eq!(g.t, vec![0.0, 1.0, 2.0, 10.0]);
    assert_eq!(g.lat[1], 47.0, "the first row of a repeated time is kept");
    assert_eq!(g.stats.duplicate_times, 1);
    assert_eq!(g.stats.rows, 5);
    assert_eq!(g.stats.gaps, vec![(2.0, 10.0)]);
}

#[test]
fn units_and_renamed_columns() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "imu.csv",
        "time_ns,wx,gy,gz,ax,ay,az,roll\n0,180,0,0,0,0,9.8,90\n10000000,90,0,0,0,0,9.8,45\n",
    );
    let mut o = ReadOptions {
        time_unit: TimeUnit::Ns,
        gyro_unit: AngleUnit::Deg,
        ..Default::default()
    };
    o.columns.insert("t".into(), "time_ns".into());
    o.columns.insert("gx".into(), "wx".into());
    let i = read_imu(&p, &o, 3.0).unwrap();
    assert_eq!(i.t, vec![0.0, 0.01]);
    assert!((i.gx[0] - std::f64::consts::PI).abs() < 1e-12);
    assert!((i.roll.unwrap()[1] - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
}

#[test]
fn streams_on_different_clocks_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let g = write(&dir, "g.csv", "t,lat,lon,alt\n0,47,14,1\n1,47,14,1\n");
    let i = write(
        &dir,
        "i.csv",
        "t,gx,gy,gz,ax,ay,az\n100,0,0,0,0,0,9.8\n101,0,0,0,0,0,9.8\n",
    );
    let o = ReadOptions::default();
    let g = read_gnss(&g, &o, 3.0).unwrap();
    let i = read_imu(&i, &o, 3.0).unwrap();
    let e = check_overlap(&g, &i).unwrap_err().to_string();
    assert!(
        e.contains("do not overlap") && e.contains("g.csv") && e.contains("i.csv"),
        "{e}"
    );
}

#[test]
fn interventions_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "iv.csv", "t_start,t_end,reason\n1,2,operator\n5,7,\n");
    let iv = read_interventions(&p, &ReadOptions::default()).unwrap();
    assert_eq!(iv.len(), 2);
    assert_eq!(iv[0].reason, "operator");
    assert_eq!((iv[1].t_start, iv[1].t_end), (5.0, 7.0));
    let p = write(&dir, "bad.csv", "t_start,t_end\n3,2\n");
    let e = read_interventions(&p, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("row 1") && e.contains("before t_start"), "{e}");
}

#[test]
fn receiver_speed_is_read_when_present() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "g.csv",
        "t,lat,lon,alt,speed_mps\n0,47,14,1,1.5\n1,47,14,1,1.5\n1,47,14,1,9\n2,47,14,1,1.25\n",
    );
    let g = read_gnss(&p, &ReadOptions::default(), 3.0).unwrap();
    // The repeated time's row goes, with its speed.
    assert_eq!(g.speed_mps, Some(vec![1.5, 1.5, 1.25]));
    let q = write(&dir, "h.csv", "t,lat,lon,alt\n0,47,14,1\n1,47,14,1\n");
    assert_eq!(
        read_gnss(&q, &ReadOptions::default(), 3.0)
            .unwrap()
            .speed_mps,
        None
    );
}
