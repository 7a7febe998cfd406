//! The table state `locomap table update` reads (table_state.json, `ops::update::read_state`)
//! on arbitrary bytes, then what the update computes from it before any recording is read:
//! the scaling, the bins, the frozen hold-out and the GMM mixtures. Errors, never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use locomap::clean::GaussianMixture;
mod common;

fuzz_target!(|data: &[u8]| {
    let file = common::input_file("table_state.json", data);
    let Ok(state) = locomap::ops::update::read_state(file.parent().unwrap()) else {
        return;
    };
    if let Ok(scaling) = state.scaling() {
        let bins = state.bins(&scaling);
        assert!(bins.cells.values().all(|b| b.l.len() == state.features.len()));
    }
    let _ = state.cleaning.holdout_in(&[], &state.recordings);
    for f in &state.cleaning.gmm {
        if let Ok(m) = GaussianMixture::from_parts(&f.mixture) {
            let _ = m.log_density(&vec![0.5; f.mixture.scaling.len()]);
        }
    }
});
