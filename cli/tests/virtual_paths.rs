//! Rasters on GDAL's virtual file systems (issue 35): a tile job (`locomap map --tile I/N`, what
//! `deploy/tile.sh` runs) reads its site's DEM and land cover from `/vsizip/` (a zip archive)
//! and from `/vsicurl/` (served by a throw-away HTTP server on the loopback, with the range
//! requests object storage answers), and writes the same tile as from plain paths (GDAL's
//! checksums of every band). A missing file on a virtual file system is refused by name.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

/// Tile 2 of 2 of the tracked platform's map on `site`, written to `out`; returns the output.
fn tile(site: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_locomap"))
        .current_dir(ROOT)
        .args(["-q", "map", "--site"])
        .arg(site)
        .args([
            "--table",
            "cost_tables/tracked/cost_table.json",
            "--tile",
            "2/2",
        ])
        .arg("--out")
        .arg(out)
        // GDAL would otherwise list the server's "directory" to look for side-car files.
        .env("GDAL_DISABLE_READDIR_ON_OPEN", "EMPTY_DIR")
        .output()
        .unwrap()
}

fn checksums(raster: &Path) -> Vec<String> {
    let o = Command::new("gdalinfo")
        .arg("-checksum")
        .arg(raster)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter(|l| l.trim_start().starts_with("Checksum="))
        .map(|l| l.trim().to_string())
        .collect()
}

/// The demo site's config with its two raster paths replaced.
fn site_with(dir: &Path, name: &str, dem: &str, land_cover: &str) -> PathBuf {
    let text = std::fs::read_to_string(Path::new(ROOT).join("rasters/seetal/site.toml")).unwrap();
    let text = text
        .replace("dem = \"dem.tif\"", &format!("dem = \"{dem}\""))
        .replace(
            "land_cover = \"land_cover.tif\"",
            &format!("land_cover = \"{land_cover}\""),
        );
    assert!(text.contains(dem) && text.contains(land_cover));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Serves the files of `dir` over HTTP/1.1 on 127.0.0.1 (HEAD, GET and single byte ranges,
/// one request per connection) until the test process ends; returns the base URL.
fn serve(dir: PathBuf) -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || answer(stream, &dir));
        }
    });
    url
}

fn answer(mut stream: TcpStream, dir: &Path) {
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    let mut request = String::new();
    if reader.read_line(&mut request).is_err() {
        return;
    }
    let mut range = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).unwrap_or(0) == 0 || line.trim().is_empty() {
            break;
        }
        if let Some(v) = line.to_ascii_lowercase().strip_prefix("range: bytes=") {
            let (a, b) = v.trim().split_once('-').unwrap();
            range = Some((a.parse::<usize>().unwrap(), b.parse::<usize>().ok()));
        }
    }
    let mut parts = request.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let file = dir.join(target.trim_start_matches('/'));
    let Ok(body) = std::fs::read(&file)
        .map_err(|_| ())
        .and_then(|b| if file.is_file() { Ok(b) } else { Err(()) })
    else {
        let _ = stream
            .write_all(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
        return;
    };
    let (status, slice, extra) = match range {
        Some((a, b)) if a < body.len() => {
            let end = b.unwrap_or(body.len() - 1).min(body.len() - 1);
            let cr = format!("Content-Range: bytes {a}-{end}/{}\r\n", body.len());
            ("206 Partial Content", &body[a..=end], cr)
        }
        _ => ("200 OK", &body[..], String::new()),
    };
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Length: {}\r\nAccept-Ranges: bytes\r\n{extra}Connection: close\r\n\r\n",
        slice.len()
    );
    let _ = stream.write_all(head.as_bytes());
    if method != "HEAD" {
        let _ = stream.write_all(slice);
    }
    let _ = reader.read(&mut [0u8; 0]);
}

#[test]
fn a_tile_job_reads_its_rasters_from_a_zip_archive_and_over_http() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seetal = Path::new(ROOT).join("rasters/seetal");
    let plain = tile(&seetal.join("site.toml"), &d.join("plain.tif"));
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    let expected = checksums(&d.join("plain.tif"));
    assert_eq!(expected.len(), 10, "every band of the map");

    // /vsizip/: both rasters inside one archive, written by `zip` (not by GDAL or locomap).
    let o = Command::new("zip")
        .arg("-jq")
        .arg(d.join("site.zip"))
        .arg(seetal.join("dem.tif"))
        .arg(seetal.join("land_cover.tif"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "zip: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let zip = format!("/vsizip/{}", d.join("site.zip").display());
    let site = site_with(
        d,
        "zip.toml",
        &format!("{zip}/dem.tif"),
        &format!("{zip}/land_cover.tif"),
    );
    let o = tile(&site, &d.join("zip.tif"));
    assert!(
        o.status.success(),
        "/vsizip/: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(checksums(&d.join("zip.tif")), expected, "/vsizip/");

    // /vsicurl/: the rasters over HTTP with range requests.
    let url = serve(seetal.clone());
    let site = site_with(
        d,
        "http.toml",
        &format!("/vsicurl/{url}/dem.tif"),
        &format!("/vsicurl/{url}/land_cover.tif"),
    );
    let o = tile(&site, &d.join("http.tif"));
    assert!(
        o.status.success(),
        "/vsicurl/: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(checksums(&d.join("http.tif")), expected, "/vsicurl/");

    // A name the archive or the server does not hold: refused by name, nothing written.
    for (name, dem) in [
        ("zip_missing.toml", format!("{zip}/no_dem.tif")),
        ("http_missing.toml", format!("/vsicurl/{url}/no_dem.tif")),
    ] {
        let land_cover = seetal.join("land_cover.tif");
        let site = site_with(d, name, &dem, land_cover.to_str().unwrap());
        let out = d.join(format!("{name}.tif"));
        let o = tile(&site, &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(
            err.contains(&dem) && err.contains("virtual file system"),
            "{err}"
        );
        assert!(!out.exists() && !err.contains("panicked"), "{err}");
    }
}
