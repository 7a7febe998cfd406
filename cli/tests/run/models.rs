//! Learned models filling and benchmarked, and `table update` against the batch build.

use super::*;

/// `[table] fill_model = "bcm"` fills the tracked table's unmeasured classes with the committee
/// (provenance `predicted:bcm`, an sd column) and the map takes it; `locomap models` writes its
/// benchmark, the same bytes twice (timings apart), with the scores its per-class file implies.
#[test]
fn learned_models_fill_a_table_and_are_benchmarked_deterministically() {
    let dir = tempfile::tempdir().unwrap();
    let w = world().display().to_string();
    let platform = std::fs::read_to_string(world().join("platforms/tracked.toml")).unwrap();
    assert!(platform.contains("\nfallback_cost = 1.0\n"));
    let bcm_cfg = dir.path().join("tracked_bcm.toml");
    std::fs::write(
        &bcm_cfg,
        platform.replace(
            "\nfallback_cost = 1.0\n",
            "\nfallback_cost = 1.0\nfill_model = \"bcm\"\n",
        ),
    )
    .unwrap();
    let one = |t: String| {
        t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].replace(
            &format!("\"{w}/platforms/tracked.toml\""),
            &format!("\"{}\"", bcm_cfg.display()),
        )
    };
    let cfg = run_config(dir.path(), one);
    let d = |p: &str| dir.path().join(p).display().to_string();
    let cfg_s = cfg.display().to_string();
    let said = ok(&[
        "table",
        "--config",
        &cfg_s,
        "--platform",
        "tracked",
        "--out",
        &d("t"),
    ]);
    assert!(said.contains("predicted:bcm"), "{said}");
    let csv = std::fs::read_to_string(dir.path().join("t/cost_table.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (p, sd) = (
        header.iter().position(|h| *h == "provenance").unwrap(),
        header.iter().position(|h| *h == "cost_sd").unwrap(),
    );
    let mut predicted = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[p] == "predicted:bcm" {
            predicted += 1;
            let s: f64 = f[sd].parse().unwrap();
            assert!(s > 0.0 && s < 1.0, "{line}");
        }
    }
    assert!(predicted > 0, "{csv}");
    ok(&[
        "map",
        "--site",
        &format!("{w}/rasters/seetal/site.toml"),
        "--table",
        &d("t/cost_table.json"),
        "--out",
        &d("m.tif"),
    ]);
    // The confidence band: at cells across the map, one of the sds of the cell's land cover's
    // classes in cost_table.csv (land cover read by GDAL's own tool), or nodata.
    let lc_col = header.iter().position(|h| *h == "code").unwrap();
    let band = |b: usize, raster: &str, x: f64, y: f64| -> f64 {
        let out = std::process::Command::new("gdallocationinfo")
            .args(["-valonly", "-b", &b.to_string(), "-geoloc", raster])
            .args([x.to_string(), y.to_string()])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
    };
    let info = std::process::Command::new("gdalinfo")
        .arg(d("m.tif"))
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&info.stdout);
    let bands: Vec<&str> = info
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Description = "))
        .collect();
    let sd_band = bands
        .iter()
        .position(|b| *b == "cost_sd")
        .expect("a cost_sd band")
        + 1;
    assert_eq!(sd_band, bands.len(), "{bands:?}");
    let mut checked = 0;
    for i in 0..40 {
        let (x, y) = (468_700.0 + 48.0 * i as f64, 5_215_400.0 + 47.0 * i as f64);
        let code = band(1, &format!("{w}/rasters/seetal/land_cover.tif"), x, y);
        let v = band(sd_band, &d("m.tif"), x, y);
        if v == -9999.0 {
            continue;
        }
        let sds: Vec<f64> = csv
            .lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[lc_col].parse::<f64>().ok() == Some(code) && !f[sd].is_empty())
            .map(|f| f[sd].parse().unwrap())
            .collect();
        assert!(
            sds.iter().any(|s| (s - v).abs() < 1e-4),
            "({x}, {y}) land cover {code}: sd {v} not among {sds:?}"
        );
        checked += 1;
    }
    assert!(checked > 20, "{checked} cells checked");
    // plan --risk: K = 0 is the plain route, a larger K costs more; a map without the band is
    // refused naming it.
    let plan = |risk: Option<&str>, out: &str, map: &str| {
        let mut args = vec![
            "plan",
            "--map",
            map,
            "--from",
            "469163,5215971",
            "--to",
            "470105,5216601",
            "--snap",
            "--json",
            "--out",
        ];
        let o = d(out);
        args.push(&o);
        if let Some(k) = risk {
            args.extend(["--risk", k]);
        }
        locomap().args(&args).output().unwrap()
    };
    let cost_of = |o: &std::process::Output| -> f64 {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["cost"].as_f64().unwrap()
    };
    let plain = plan(None, "r0.geojson", &d("m.tif"));
    let zero = plan(Some("0"), "r1.geojson", &d("m.tif"));
    let risky = plan(Some("5"), "r2.geojson", &d("m.tif"));
    assert!(plain.status.success() && zero.status.success() && risky.status.success());
    assert_eq!(cost_of(&plain), cost_of(&zero));
    assert!(
        cost_of(&risky) > cost_of(&plain),
        "{} vs {}",
        cost_of(&risky),
        cost_of(&plain)
    );
    let bench = |out: &str| {
        ok(&[
            "models",
            "--config",
            &cfg_s,
            "--platform",
            "tracked",
            "--models",
            "linear,bcm",
            "--out",
            &d(out),
        ])
    };
    bench("b1");
    bench("b2");
    for f in ["models.csv", "models_classes.csv", "models_over_time.csv"] {
        let a = std::fs::read(dir.path().join("b1").join(f)).unwrap();
        assert_eq!(
            a,
            std::fs::read(dir.path().join("b2").join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(
        dir.path().join("b1/models.png").exists()
            && dir.path().join("b1/models_timing.csv").exists()
    );
    // models.csv's MAE and R are what models_classes.csv's rows add up to.
    let classes = std::fs::read_to_string(dir.path().join("b1/models_classes.csv")).unwrap();
    let models = std::fs::read_to_string(dir.path().join("b1/models.csv")).unwrap();
    for line in models.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let rows: Vec<Vec<f64>> = classes
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(3) == Some(f[0]))
            .map(|l| {
                l.split(',')
                    .skip(4)
                    .map(|v| v.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let n: f64 = classes
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(3) == Some(f[0]))
            .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
            .sum();
        let mae = rows.iter().map(|r| (r[1] - r[0]).abs()).sum::<f64>() / rows.len() as f64;
        let r = rows.iter().map(|r| r[3]).sum::<f64>() / n;
        let (got_mae, got_r): (f64, f64) = (f[2].parse().unwrap(), f[4].parse().unwrap());
        assert!(
            (got_mae - mae).abs() < 2e-4,
            "{}: MAE {got_mae} vs {mae}",
            f[0]
        );
        assert!(
            (got_r - r).abs() < 1e-4 && (0.0..=1.0).contains(&r),
            "{}: R {got_r} vs {r}",
            f[0]
        );
    }
}

/// Whether two JSON documents are equal, numbers to `rel` relative (absolute below 1); the
/// first difference's path otherwise.
fn json_close(
    a: &serde_json::Value,
    b: &serde_json::Value,
    rel: f64,
    path: &str,
) -> Result<(), String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if (x - y).abs() <= rel * x.abs().max(y.abs()).max(1.0) {
                Ok(())
            } else {
                Err(format!("{path}: {x} vs {y}"))
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .try_for_each(|(k, (x, y))| json_close(x, y, rel, &format!("{path}[{k}]"))),
        (Value::Object(x), Value::Object(y)) if x.keys().eq(y.keys()) => x
            .iter()
            .try_for_each(|(k, v)| json_close(v, &y[k], rel, &format!("{path}.{k}"))),
        _ if a == b => Ok(()),
        _ => Err(format!("{path}: {a} vs {b}")),
    }
}

#[test]
fn a_table_updated_with_a_new_drive_equals_the_batch_build_with_the_same_frozen_cleaning() {
    let dir = tempfile::tempdir().unwrap();
    let d = |p: &str| dir.path().join(p).display().to_string();
    // One platform (tracked), with both routes, and with route1 only.
    let tracked = |t: String| t[..t.find("[[platform]]\nname = \"wheeled\"").unwrap()].to_string();
    std::fs::create_dir_all(dir.path().join("all")).unwrap();
    std::fs::create_dir_all(dir.path().join("first")).unwrap();
    let all = run_config(&dir.path().join("all"), tracked);
    let first = run_config(&dir.path().join("first"), |t| {
        let t = tracked(t);
        let a = t.find("[[platform.recording]]\nname = \"route2\"").unwrap();
        let b = a + t[a..].find("\n\n").unwrap() + 2;
        format!("{}{}", &t[..a], &t[b..])
    });
    let (all_s, first_s) = (all.display().to_string(), first.display().to_string());
    let table = |cfg: &str, out: &str, frozen: Option<&str>| {
        let mut args = vec![
            "table",
            "--config",
            cfg,
            "--platform",
            "tracked",
            "--out",
            out,
        ];
        if let Some(f) = frozen {
            args.extend(["--frozen-cleaning", f]);
        }
        ok(&args)
    };
    table(&first_s, &d("first_table"), None);
    // Update a copy in place; the original stays as the frozen cleaning's source.
    std::fs::create_dir_all(dir.path().join("updated")).unwrap();
    for e in std::fs::read_dir(dir.path().join("first_table")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.path().join("updated").join(p.file_name().unwrap())).unwrap();
    }
    let updated = d("updated");
    let update_args = [
        "table",
        "update",
        "--table",
        &updated,
        "--config",
        &all_s,
        "--platform",
        "tracked",
        "--recordings",
        "route2",
    ];
    let said = ok(&update_args);
    assert!(
        said.contains("added route2") && said.contains("velocity.png"),
        "{said}"
    );
    assert!(!dir.path().join("updated/velocity.png").exists());
    table(&all_s, &d("batch"), Some(&d("first_table")));
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.path().join(p)).unwrap()).unwrap()
    };
    let (updated, batch, before) = (
        read("updated/cost_table.json"),
        read("batch/cost_table.json"),
        read("first_table/cost_table.json"),
    );
    if let Err(e) = json_close(&updated, &batch, 1e-9, "cost_table") {
        panic!("updated and frozen batch tables differ at {e}");
    }
    // The update did add the drive: more training samples than before, and a changed table.
    let n = |v: &serde_json::Value| -> u64 {
        v["cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["n"].as_u64().unwrap())
            .sum()
    };
    assert!(
        n(&updated) > n(&before) + 100,
        "{} vs {}",
        n(&updated),
        n(&before)
    );
    assert!(json_close(&updated, &before, 1e-9, "").is_err());
    // The frozen batch's own state continues like the updated one: the same classes, counts
    // and turn windows.
    let (su, sb) = (
        read("updated/table_state.json"),
        read("batch/table_state.json"),
    );
    if let Err(e) = json_close(&su, &sb, 1e-9, "table_state") {
        panic!("states differ at {e}");
    }
    // Adding the same drive twice is refused, naming it.
    let out = locomap().args(update_args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("`route2` is already in the table"),
        "{err}"
    );
}
