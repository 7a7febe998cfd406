//! `locomap table` and `table fill`.

use super::*;

#[test]
fn table_fill_completes_a_hand_edited_table() {
    // The paper's Table 6 LV column: −1 → 0.28 and 0 → 0.42 give −2 → 0.14 and −3 → 0.00.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("partial.csv");
    std::fs::write(
        &input,
        "land_cover,slope_class,cost\nLV,-1,0.28\nLV,0,0.42\nLV,1,\nL,0,\nNF,0,0.5\nNF,2,0.7\n",
    )
    .unwrap();
    let out_path = dir.path().join("filled.csv");
    ok(run_in_root(&[
        "table",
        "fill",
        "--in",
        input.to_str().unwrap(),
        "--out",
        out_path.to_str().unwrap(),
        "--site",
        "rasters/seetal/site.toml",
    ]));
    let text = std::fs::read_to_string(&out_path).unwrap();
    let row = |lc: &str, sc: i32| -> String {
        text.lines()
            .find(|l| {
                l.starts_with(&format!("{lc},")) && l.split(',').nth(2) == Some(&sc.to_string())
            })
            .unwrap()
            .to_string()
    };
    assert!(
        row("LV", -2).contains(",0.1400,extrapolated,"),
        "{}",
        row("LV", -2)
    );
    assert!(
        row("LV", -3).contains(",0.0000,extrapolated,"),
        "{}",
        row("LV", -3)
    );
    assert!(row("LV", 0).contains(",0.4200,measured,"));
    assert!(row("NF", 1).contains(",0.6000,interpolated,"));
    assert!(
        row("L", 0).contains(",1.0000,blocked,"),
        "the site says the lake is blocked"
    );
    assert!(row("HV", 0).contains(",1.0000,fallback,"), "never measured");

    // A cost outside [0, 1] names the file, row and column.
    std::fs::write(&input, "land_cover,slope_class,cost\nLV,-1,1.8\n").unwrap();
    let err = fails_with(
        run_in_root(&[
            "table",
            "fill",
            "--in",
            input.to_str().unwrap(),
            "--out",
            out_path.to_str().unwrap(),
        ]),
        1,
    );
    assert!(
        err.contains("partial.csv") && err.contains("row 1 (line 2), column `cost`"),
        "{err}"
    );
}

#[test]
fn table_names_the_platforms_it_knows() {
    let out = locomap()
        .current_dir(ROOT)
        .args(["table", "--config", "demo.toml", "--platform", "hovercraft"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`hovercraft` is not in the run config")
            && err.contains("tracked, wheeled, legged, ackermann"),
        "{err}"
    );
}
