//! A table's state for `table update` (`crate::table::state`): built from a table, and the
//! table rebuilt from it; the frozen GMM mixtures it carries.

use super::*;

/// A table state's GMM mixtures, checked against the platform's enabled features.
pub(crate) fn frozen_mixtures(
    state: &crate::table::state::TableState,
    platform: &PlatformConfig,
) -> Result<
    Vec<(
        crate::features::Sensor,
        Vec<FeatureName>,
        clean::GaussianMixture,
    )>,
> {
    let invalid =
        |m: String| crate::Error::Invalid(format!("{}: {m}", crate::table::state::STATE_FILE));
    if platform.gmm.enabled == state.cleaning.gmm.is_empty() {
        return Err(invalid(format!(
            "the frozen cleaning has {} GMM mixture(s) but the platform config has the GMM \
             filter {}",
            state.cleaning.gmm.len(),
            if platform.gmm.enabled { "on" } else { "off" }
        )));
    }
    state
        .cleaning
        .gmm
        .iter()
        .map(|f| {
            let bad = !f
                .features
                .iter()
                .all(|x| platform.features.enabled.contains(x));
            if bad || f.features.len() != f.mixture.scaling.len() {
                return Err(invalid(format!(
                    "the {:?} mixture is over {:?}, not the platform's enabled features",
                    f.sensor, f.features
                )));
            }
            let m = clean::GaussianMixture::from_parts(&f.mixture).map_err(invalid)?;
            Ok((f.sensor, f.features.clone(), m))
        })
        .collect()
}

/// The state `table update` continues from: the table's frozen cleaning and the sufficient
/// statistics of its training samples ([`crate::table::state`]).
pub fn table_state(t: &PlatformTable) -> crate::table::state::TableState {
    use crate::table::state::*;
    let data = &t.data;
    let (platform_sha, site_sha) = data.files.sha256();
    let names: Vec<String> = data.recordings.iter().map(|(n, _)| n.clone()).collect();
    let window = &data.platform.window;
    let mut state = TableState {
        version: STATE_VERSION,
        platform: t.table.platform.clone(),
        method: data.platform.method,
        platform_config_sha256: platform_sha,
        site_config_sha256: site_sha,
        epsg: data.epsg,
        window_s: window.before_s() + window.after_s(),
        features: t.table.features.clone(),
        cleaning: FrozenCleaning {
            gmm: data
                .filters
                .iter()
                .map(|f| FrozenFilter {
                    sensor: f.sensor,
                    features: f.features.clone(),
                    mixture: f.mixture.to_parts(),
                })
                .collect(),
            holdout: t
                .holdout
                .segments
                .iter()
                .map(|seg| {
                    let (first, last) = (
                        &data.samples[seg.samples[0]],
                        &data.samples[seg.samples[seg.samples.len() - 1]],
                    );
                    HeldOutSegment {
                        recording: names[first.recording].clone(),
                        description: seg.description,
                        t_first: first.t,
                        t_last: last.t,
                        samples: seg.samples.len(),
                        length_m: seg.length_m,
                    }
                })
                .collect(),
            unmatched: t.holdout.unmatched.clone(),
        },
        recordings: names,
        classes: Vec::new(),
        attempted: data.attempted.iter().copied().collect(),
        straight: Vec::new(),
        turning: Vec::new(),
    };
    state.add_samples(&t.samples, &data.in_place_land_covers);
    state
}

/// Why a platform's table cannot be updated from its state, if it cannot: median aggregation
/// and a learned `fill_model` need every sample (the message names the key).
pub(crate) fn updatable(p: &PlatformConfig) -> std::result::Result<(), String> {
    if p.table.aggregate == crate::config::Aggregate::Median {
        return Err(
            "[table] aggregate = \"median\": a median cannot be updated from the kept statistics \
             (count, mean, spread); rebuild the table from every recording with `locomap table`"
                .into(),
        );
    }
    if p.table.fill_model != crate::models::ModelKind::Linear {
        return Err(format!(
            "[table] fill_model = \"{}\": a learned model is fitted on every sample's cost, \
             which new drives rescale; rebuild the table from every recording with `locomap table`",
            p.table.fill_model.as_str()
        ));
    }
    Ok(())
}

/// The table of a state (after `table update` added drives to it): scaling, bins and turn
/// costs from the sufficient statistics, costed and filled by the same rules as
/// [`table_from_samples`]. Refuses what the statistics cannot give: median aggregation and a
/// learned `fill_model` (both need every sample).
pub fn table_from_state(
    state: &crate::table::state::TableState,
    p: &PlatformConfig,
    site: &crate::config::SiteConfig,
    config_hash: String,
) -> Result<(crate::table::Bins, crate::table::CostTable)> {
    use crate::table::*;
    updatable(p).map_err(crate::Error::Invalid)?;
    let features = p.features.enabled.clone();
    if features != state.features {
        return Err(crate::Error::Invalid(format!(
            "{}: the table has features {:?}, the platform config enables {:?}",
            state::STATE_FILE,
            state.features,
            features
        )));
    }
    let scaling = state.scaling()?;
    let model = CostFunction::from_config(&p.cost, &features)?;
    let bins = state.bins(&scaling);
    let land_covers: Vec<LandCover> = site.legend.iter().map(LandCover::from).collect();
    let attempted: std::collections::BTreeSet<(u8, i32)> =
        state.attempted.iter().copied().collect();
    let mut table = build_table(
        &bins,
        &scaling,
        &model,
        &table_inputs(p, &land_covers, &attempted, config_hash),
    );
    let windows: Vec<turns::TurnWindow> = state
        .turning
        .iter()
        .map(|r| r.window(&scaling, &model, &table, state.window_s))
        .collect();
    let codes: Vec<u8> = land_covers.iter().map(|l| l.code).collect();
    table.turn_costs = turns::estimate_from(
        &state.straight_speeds(),
        &windows,
        &codes,
        p.table.min_samples,
    );
    Ok((bins, table))
}
