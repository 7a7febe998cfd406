//! The cost-table readers (cost_table.json, the long CSV `table fill` and `map` read) on
//! arbitrary bytes, then filling what was read: errors, never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use locomap::table::{self, FillRules, LandCover};
mod common;

fuzz_target!(|data: &[u8]| {
    let json = common::input_file("cost_table.json", data);
    let _ = table::io::read_cost_table_json(&json);
    let legend: Vec<LandCover> = ["NF", "DR", "P", "WR"]
        .iter()
        .enumerate()
        .map(|(k, a)| LandCover {
            code: k as u8 + 1,
            abbr: a.to_string(),
            name: a.to_string(),
            blocked: *a == "WR",
        })
        .collect();
    let edges = locomap::config::paper::slope_edges_deg();
    let csv = common::input_file("partial.csv", data);
    if let Ok(p) = table::io::read_partial(&csv, Some(&legend), &edges) {
        let rules = FillRules {
            extrapolate: true,
            fallback_cost: 1.0,
        };
        let t = table::fill_partial(&legend, &p.slope_edges_deg, &p.known, &p.attempted, rules);
        assert!(t.cells.iter().all(|c| (0.0..=1.0).contains(&c.cost)));
    }
});
