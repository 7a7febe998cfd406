//! The strips read in parallel against GDAL's own read of each whole band.

use super::*;
use gdal::raster::Buffer;

#[test]
fn strips_read_in_parallel_interleave_every_band_as_a_whole_band_read_does() {
    // 3 bands of 40 × 700 cells (2 m, EPSG:32633): with strips of 256 rows, three strips (the
    // last one short), read by the rayon workers on their own handles.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bands.tif");
    let (cols, rows, h) = (40usize, 700usize, 3usize);
    {
        let driver = gdal::DriverManager::get_driver_by_name("GTiff").unwrap();
        let mut ds = driver
            .create_with_band_type::<f32, _>(&path, cols, rows, h)
            .unwrap();
        ds.set_geo_transform(&[500_000.0, 2.0, 0.0, 5_200_000.0, 0.0, -2.0])
            .unwrap();
        ds.set_spatial_ref(&gdal::spatial_ref::SpatialRef::from_epsg(32633).unwrap())
            .unwrap();
        for k in 0..h {
            // Distinct in every cell and band; every 97th cell nodata (NaN).
            let v: Vec<f32> = (0..cols * rows)
                .map(|i| match i % 97 {
                    0 => f32::NAN,
                    _ => (i * h + k) as f32 / (cols * rows * h) as f32,
                })
                .collect();
            let mut b = ds.rasterband(k + 1).unwrap();
            b.write((0, 0), (cols, rows), &mut Buffer::new((cols, rows), v))
                .unwrap();
        }
    }
    let raster = Raster::open(&path).unwrap();
    let names: Vec<String> = (0..h).map(|k| format!("b{k}")).collect();
    let cells = CostCells {
        path: &path,
        grid: raster.grid,
        strip_cells: cols * 256,
        bands: names.iter().enumerate().collect(),
        nodata: vec![None; h],
        layout: None,
        unknown_cost: f32::INFINITY,
    };
    assert_eq!(cells.strip_rows(), 256);
    let mut ours = vec![0f32; cols * rows * h];
    assert!(cells.fill(&mut ours, |c| c).unwrap());
    // GDAL's own read of each band whole, interleaved here.
    for k in 0..h {
        let band = raster.ds.rasterband(k + 1).unwrap();
        let whole = band
            .read_as::<f32>((0, 0), (cols, rows), (cols, rows), None)
            .unwrap();
        for (i, &v) in whole.data().iter().enumerate() {
            let got = ours[i * h + k];
            assert!(
                got == v || (got.is_nan() && v.is_nan()),
                "cell {i} band {k}: {got} vs {v}"
            );
        }
    }
    let max = cells.max_finite().unwrap();
    let expected = ((cols * rows - 1) * h + h - 1) as f32 / (cols * rows * h) as f32;
    assert_eq!(max, expected);
}
