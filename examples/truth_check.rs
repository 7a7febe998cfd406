//! Prints, per platform of demo.toml, the recovered cost table's error against the simulator's
//! truth, cell by cell where they differ most. Run: cargo run --example truth_check
use locomap::{config, pipeline, table};

fn main() -> locomap::Result<()> {
    let run = config::RunConfig::load(std::path::Path::new("demo.toml"))?;
    let site = config::SiteConfig::load(&run.resolve(&run.site))?;
    let mut rasters = locomap::terrain::raster::SiteRasters::open(&site)?;
    for p in &run.platforms {
        let data = pipeline::platform_samples(&run, &site, &mut rasters, &p.name)?;
        let t = pipeline::platform_table(data, &site)?;
        let truth = run.resolve(p.truth.as_ref().unwrap());
        let c = table::truth::compare_with_truth(&t.table, &truth)?;
        println!(
            "{}: measured MAE {:.3} over {} classes, filled MAE {:.3} over {}",
            p.name, c.measured_mae, c.measured_n, c.filled_mae, c.filled_n
        );
        let mut worst: Vec<_> = c
            .cells
            .iter()
            .filter(|c| c.traversable && c.provenance == table::Provenance::Measured)
            .collect();
        worst.sort_by(|a, b| {
            (b.cost - b.true_cost)
                .abs()
                .total_cmp(&(a.cost - a.true_cost).abs())
        });
        for w in worst.iter().take(6) {
            let cell = t.table.cell(w.land_cover, w.slope_class).unwrap();
            let abbr = &site.by_code(w.land_cover).unwrap().abbr;
            println!(
                "   {abbr:>3} {:+}: table {:.3} truth {:.3} n {} L {:?}",
                w.slope_class,
                w.cost,
                w.true_cost,
                cell.n,
                cell.l.as_ref().map(|l| l
                    .iter()
                    .map(|v| (v * 1000.0).round() / 1000.0)
                    .collect::<Vec<_>>())
            );
        }
        if let Some(s) = &t.table.scaling {
            println!(
                "   scaling {:?}",
                s.features
                    .iter()
                    .map(|f| (
                        f.feature.as_str(),
                        (f.min * 1000.0).round() / 1000.0,
                        (f.max * 1000.0).round() / 1000.0
                    ))
                    .collect::<Vec<_>>()
            );
        }
    }
    Ok(())
}
