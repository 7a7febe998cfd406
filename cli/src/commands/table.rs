//! `locomap table` (a platform's cost table from its recordings) and `locomap table fill`
//! (fill a hand-edited table by the same rules).

use super::Global;
use locomap::Error;
use locomap::ops::table::{TableOutputs, fill_table, table_or_validation};
use locomap::table::{CostTable, FillRules};
use std::path::PathBuf;

/// Flags of `locomap table`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    /// Run config naming the site, the platform config and its recordings.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Platform name in the run config.
    #[arg(long)]
    platform: Option<String>,
    /// Output folder (default: the run config's cost_tables/<platform>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Clean by the frozen cleaning of the table in this folder (its table_state.json: the
    /// GMM mixtures and the hold-out) instead of fitting it: the batch build `table update`
    /// equals.
    #[arg(long, value_name = "DIR")]
    frozen_cleaning: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Fill the unknown cells of a hand-edited table by the same rules and provenance.
    ///
    /// Input: long CSV with land_cover (abbreviation or code), slope_class, cost (empty =
    /// unknown) and optionally provenance and slope_min_deg/slope_max_deg (the class edges;
    /// the paper's without them).
    ///
    /// Example: locomap table fill --in partial.csv --out filled.csv --site rasters/seetal/site.toml
    Fill {
        /// Partial table (long CSV or Parquet).
        #[arg(long = "in")]
        input: PathBuf,
        /// Filled table (CSV with the cost_table.csv columns).
        #[arg(long)]
        out: PathBuf,
        /// Site config: its legend names the land covers, blocked ones become 1.
        #[arg(long)]
        site: Option<PathBuf>,
        /// Never extrapolate; classes past the last known one get the fallback cost.
        #[arg(long)]
        no_extrapolate: bool,
        /// Cost of classes nothing else fills.
        #[arg(long, default_value_t = 1.0)]
        fallback: f64,
    },
    /// Add drives to a table without re-reading the ones it holds.
    ///
    /// The table's state (table_state.json, written by `locomap table` and `locomap run`) keeps
    /// its frozen cleaning and per class the count, mean, spread and extremes of every raw
    /// feature; the new drives are cleaned by the same GMM mixtures, hold nothing out, and the
    /// table is rebuilt exactly. The platform and site configs must be unchanged; tables
    /// aggregated by median or filled by a learned model are refused (they need every sample).
    ///
    /// Example: locomap table update --table cost_tables/tracked --config demo.toml --platform tracked --recordings route3
    Update {
        /// The table folder.
        #[arg(long)]
        table: PathBuf,
        /// Run config naming the site, the platform config and the recordings (the new ones
        /// among them).
        #[arg(long)]
        config: PathBuf,
        /// Platform name in the run config.
        #[arg(long)]
        platform: String,
        /// Names of the run config's recordings to add.
        #[arg(long, num_args = 1.., required = true, value_delimiter = ',')]
        recordings: Vec<String>,
        /// Output folder (default: the table folder, updated in place).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// "measured 12, interpolated 3, ..." of a table.
fn provenance_line(t: &CostTable) -> String {
    locomap::summary::join_counts(&locomap::summary::provenance_counts(t))
}

/// Builds and writes the table (or fills one) and prints its provenance counts.
///
/// Long: one arm per `table` action (fill, update, build), each mapping its flags to the library call and printing its counts.
pub fn exec(a: Args, g: &Global) -> Result<(), Error> {
    if let Some(Action::Fill {
        input,
        out,
        site,
        no_extrapolate,
        fallback,
    }) = a.action
    {
        let rules = FillRules {
            extrapolate: !no_extrapolate,
            fallback_cost: fallback,
        };
        let filled = fill_table(&input, &out, site.as_deref(), rules)?;
        if !g.quiet {
            println!("{}: {}", out.display(), provenance_line(&filled));
        }
        return Ok(());
    }
    if let Some(Action::Update {
        table,
        config,
        platform,
        recordings,
        out,
    }) = a.action
    {
        let r = locomap::ops::update::update(locomap::ops::update::UpdateJob {
            table: &table,
            config: &config,
            platform: &platform,
            recordings: &recordings,
            out: out.as_deref(),
        })?;
        if !g.quiet {
            let c = &r.classify;
            println!(
                "{platform}: added {}: {}; classified {}, off the rasters {}, on nodata {}",
                recordings.join(", "),
                locomap::pipeline::summary_line(&r.samples),
                c.classified,
                c.off_raster,
                c.nodata
            );
            println!(
                "{platform}: cost table updated in {} ({})",
                r.dir.display(),
                provenance_line(&r.table)
            );
            if !r.removed.is_empty() {
                println!(
                    "{platform}: removed what described the table before the update: {}",
                    r.removed.join(", ")
                );
            }
        }
        return Ok(());
    }
    let (Some(config), Some(platform)) = (a.config, a.platform) else {
        return Err(Error::Flag {
            flag: "--config/--platform".into(),
            message: "`locomap table` needs --config RUN.toml and --platform NAME (or the `fill` subcommand)".into(),
        });
    };
    let r = table_or_validation(
        &config,
        &platform,
        a.out.as_deref(),
        TableOutputs::Table,
        a.frozen_cleaning.as_deref(),
    )?;
    if !g.quiet {
        let c = &r.table.data.classify;
        println!(
            "{platform}: {}; classified {}, off the rasters {}, on nodata {}",
            locomap::pipeline::summary_line(&r.table.data.samples),
            c.classified,
            c.off_raster,
            c.nodata
        );
        println!(
            "{platform}: cost table written to {} ({})",
            r.dir.display(),
            provenance_line(&r.table.table)
        );
    }
    Ok(())
}
