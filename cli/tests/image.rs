//! The Kubernetes recipe (issue 35): `deploy/k8s-job.yaml` checked against the Kubernetes API's
//! schema by `kubernetes-validate --strict` (from PyPI, installed by `scripts/setup.sh --test`),
//! and a runtime image of the locally built binary, assembled from scratch with buildah (`vfs`
//! storage, `chroot` isolation, as root): `locomap --version` and one tile run inside it as
//! the image's non-root user and equal the same tile run here. Base images cannot be pulled on
//! this machine, so that image is not the one `deploy/Containerfile` builds (docs/scale.md says
//! what of the Containerfile stays untested); its pieces are checked statically here.

mod common;

use common::{LOCOMAP, ROOT, checksums, is_root, on_path, skip};
use std::path::{Path, PathBuf};
use std::process::Command;

/// `kubernetes-validate` from `LOCOMAP_TOOLS` (default ~/.cache/locomap-tools) or the PATH.
fn kubernetes_validate() -> Option<PathBuf> {
    let tools = std::env::var_os("LOCOMAP_TOOLS")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/locomap-tools")))?;
    let venv = tools.join("bin/kubernetes-validate");
    if venv.is_file() {
        return Some(venv);
    }
    on_path("kubernetes-validate").then(|| PathBuf::from("kubernetes-validate"))
}

#[test]
fn the_kubernetes_manifests_pass_the_api_schema() {
    let test = "the_kubernetes_manifests_pass_the_api_schema";
    let Some(validate) = kubernetes_validate() else {
        return skip(test, "kubernetes-validate is not installed");
    };
    let manifest = Path::new(ROOT).join("deploy/k8s-job.yaml");
    let check = |file: &Path| {
        Command::new(&validate)
            .args(["--strict", "--kubernetes-version", "1.33.0"])
            .arg(file)
            .output()
            .unwrap()
    };
    let o = check(&manifest);
    let out = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{out}");
    assert_eq!(out.matches("passed for resource job/").count(), 2, "{out}");
    // The validator is not blind: a misspelt field and a wrong type fail it.
    let text = std::fs::read_to_string(&manifest).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (name, broken) in [
        (
            "misspelt",
            text.replace("completionMode:", "completionMod:"),
        ),
        ("type", text.replace("backoffLimit: 2", "backoffLimit: two")),
    ] {
        assert_ne!(broken, text, "{name}: nothing replaced");
        let f = dir.path().join(format!("{name}.yaml"));
        std::fs::write(&f, broken).unwrap();
        assert!(!check(&f).status.success(), "{name} passed the schema");
    }
}

/// What the Containerfile promises, read from it: two stages, the binary built `--locked` and
/// copied into the runtime stage with deploy/ as the working directory, a non-root user; the
/// image name the Kubernetes Jobs use is the one docs/scale.md builds.
#[test]
fn the_containerfile_builds_the_image_the_jobs_name() {
    let root = Path::new(ROOT);
    let cf = std::fs::read_to_string(root.join("deploy/Containerfile")).unwrap();
    let stages: Vec<&str> = cf.lines().filter(|l| l.starts_with("FROM ")).collect();
    assert_eq!(stages.len(), 2, "{stages:?}");
    assert!(stages[0].ends_with(" AS build"));
    assert!(cf.contains("cargo build --release --locked -p locomap-cli"));
    assert!(cf.contains("COPY --from=build /src/target/release/locomap /usr/local/bin/locomap"));
    assert!(
        cf.contains("COPY deploy/ /opt/locomap/deploy/") && cf.contains("WORKDIR /opt/locomap")
    );
    let user = cf.lines().rfind(|l| l.starts_with("USER ")).unwrap();
    assert!(!user.contains(" 0") && !user.contains("root"), "{user}");
    let yaml = std::fs::read_to_string(root.join("deploy/k8s-job.yaml")).unwrap();
    let scale = std::fs::read_to_string(root.join("docs/scale.md")).unwrap();
    for image in yaml
        .lines()
        .filter_map(|l| l.trim().strip_prefix("image: "))
    {
        assert!(
            scale.contains(&format!("-t {image}")),
            "docs/scale.md builds no {image}"
        );
    }
}

/// buildah with its storage in `store` (vfs: no overlay module or fuse needed).
fn buildah(store: &Path, args: &[&str]) -> String {
    let o = Command::new("buildah")
        .args(["--storage-driver", "vfs", "--root"])
        .arg(store.join("root"))
        .arg("--runroot")
        .arg(store.join("run"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "buildah {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

/// The shared libraries `binary` loads, by `ldd` (the loader included).
fn ldd_closure(binary: &Path) -> Vec<PathBuf> {
    let o = Command::new("ldd").arg(binary).output().unwrap();
    assert!(o.status.success());
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| {
            let path = match l.split_once("=>") {
                Some((_, right)) => right.split_whitespace().next(),
                None => l.split_whitespace().next(),
            }?;
            path.starts_with('/').then(|| PathBuf::from(path))
        })
        .collect()
}

/// Copies `from` (a file or folder) to the same absolute path under `root`, links followed.
fn copy_into(root: &Path, from: &Path) {
    let o = Command::new("cp")
        .args(["-rL", "--parents"])
        .arg(from)
        .arg(root)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cp {}: {}",
        from.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Fills the mounted root file system of a scratch container: the binary (debug info
/// stripped), bash, env and mkdir (what deploy/tile.sh and its `#!/usr/bin/env bash` run),
/// their libraries, GDAL's and PROJ's
/// data, deploy/, and a user 10001.
fn assemble(root: &Path, work: &Path) {
    let binary = work.join("locomap");
    let o = Command::new("objcopy")
        .arg("--strip-debug")
        .arg(LOCOMAP)
        .arg(&binary)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tools = ["/bin/bash", "/bin/mkdir", "/usr/bin/env"].map(PathBuf::from);
    let programs: Vec<PathBuf> = std::iter::once(binary.clone())
        .chain(tools.clone())
        .collect();
    let mut libs: Vec<PathBuf> = programs.iter().flat_map(|p| ldd_closure(p)).collect();
    libs.sort();
    libs.dedup();
    for lib in &libs {
        copy_into(root, lib);
    }
    for data in ["/usr/share/gdal", "/usr/share/proj"] {
        copy_into(root, Path::new(data));
    }
    for dir in [
        "usr/local/bin",
        "usr/bin",
        "bin",
        "etc",
        "tmp",
        "opt/locomap",
    ] {
        std::fs::create_dir_all(root.join(dir)).unwrap();
    }
    std::fs::copy(&binary, root.join("usr/local/bin/locomap")).unwrap();
    for tool in &tools {
        let to = root.join(tool.strip_prefix("/").unwrap());
        std::fs::copy(tool, to).unwrap();
    }
    let o = Command::new("cp")
        .arg("-r")
        .arg(Path::new(ROOT).join("deploy"))
        .arg(root.join("opt/locomap/"))
        .output()
        .unwrap();
    assert!(o.status.success());
    std::fs::write(
        root.join("etc/passwd"),
        "locomap:x:10001:10001::/opt/locomap:/bin/bash\n",
    )
    .unwrap();
    std::fs::write(root.join("etc/group"), "locomap:x:10001:\n").unwrap();
}

#[test]
fn a_runtime_image_of_the_local_binary_runs_a_tile_as_a_non_root_user() {
    let test = "a_runtime_image_of_the_local_binary_runs_a_tile_as_a_non_root_user";
    if !is_root() {
        return skip(
            test,
            "buildah with vfs storage and chroot isolation needs root",
        );
    }
    for program in ["buildah", "objcopy", "ldd"] {
        if !on_path(program) {
            return skip(test, &format!("`{program}` is not installed"));
        }
    }
    let work = tempfile::tempdir().unwrap();
    let store = work.path().join("store");
    let ctr = buildah(&store, &["from", "scratch"]);
    let mount = PathBuf::from(buildah(&store, &["mount", &ctr]));
    assemble(&mount, work.path());
    buildah(&store, &["umount", &ctr]);
    buildah(
        &store,
        &[
            "config",
            "--workingdir",
            "/opt/locomap",
            "--user",
            "10001:10001",
            "--env",
            "PATH=/usr/local/bin:/bin",
            "--env",
            "GDAL_DATA=/usr/share/gdal",
            "--env",
            "PROJ_DATA=/usr/share/proj",
            &ctr,
        ],
    );
    buildah(&store, &["commit", "-q", &ctr, "localhost/locomap:test"]);
    let run = buildah(&store, &["from", "localhost/locomap:test"]);

    let version = buildah(
        &store,
        &[
            "run",
            "--isolation",
            "chroot",
            &run,
            "--",
            "locomap",
            "--version",
        ],
    );
    assert_eq!(version, format!("locomap {}", env!("CARGO_PKG_VERSION")));
    assert_eq!(
        buildah(
            &store,
            &[
                "run",
                "--isolation",
                "chroot",
                &run,
                "--",
                "bash",
                "-c",
                "echo $UID"
            ]
        ),
        "10001"
    );

    // One tile of the demo map inside the image, its inputs and outputs on a volume, started
    // as deploy/k8s-job.yaml starts it (`bash -c "deploy/tile.sh …"` in the working directory).
    let data = work.path().join("data");
    std::fs::create_dir_all(&data).unwrap();
    for f in ["site.toml", "dem.tif", "land_cover.tif"] {
        std::fs::copy(Path::new(ROOT).join("rasters/seetal").join(f), data.join(f)).unwrap();
    }
    std::fs::copy(
        Path::new(ROOT).join("cost_tables/tracked/cost_table.json"),
        data.join("table.json"),
    )
    .unwrap();
    let o = Command::new("chmod")
        .args(["-R", "a+rwX"])
        .arg(&data)
        .output()
        .unwrap();
    assert!(o.status.success());
    let volume = format!("{}:/data", data.display());
    buildah(
        &store,
        &[
            "run",
            "--isolation",
            "chroot",
            "-v",
            &volume,
            &run,
            "--",
            "bash",
            "-c",
            "deploy/tile.sh 1 2 /data/site.toml /data/table.json /data/tiles --threads 2",
        ],
    );
    let here = work.path().join("here.tif");
    let o = Command::new(LOCOMAP)
        .args(["-q", "map", "--site"])
        .arg(data.join("site.toml"))
        .arg("--table")
        .arg(data.join("table.json"))
        .args(["--tile", "1/2", "--out"])
        .arg(&here)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let inside = data.join("tiles/tile_1.tif");
    assert_eq!(checksums(&inside), checksums(&here));
    use std::os::unix::fs::MetadataExt;
    assert_eq!(
        std::fs::metadata(&inside).unwrap().uid(),
        10001,
        "written by the image's user"
    );
    buildah(&store, &["rm", "--all"]);
    buildah(&store, &["rmi", "--all", "--force"]);
}

/// The mosaic Job's own command (from deploy/k8s-job.yaml, its volume and pause swapped for
/// the test's): with a tile missing it keeps retrying and writes nothing; once the last tile
/// appears it joins them and exits 0; with a tile of another map it stops at once with exit 1.
#[test]
fn the_mosaic_job_retries_until_every_tile_is_there() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path();
    for (name, resampling) in [("dem.tif", "bilinear"), ("land_cover.tif", "nearest")] {
        let o = Command::new("gdal_translate")
            .args(["-q", "-outsize", "200%", "200%", "-r", resampling])
            .arg(Path::new(ROOT).join("rasters/seetal").join(name))
            .arg(data.join(name))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::copy(
        Path::new(ROOT).join("rasters/seetal/site.toml"),
        data.join("site.toml"),
    )
    .unwrap();
    let yaml = std::fs::read_to_string(Path::new(ROOT).join("deploy/k8s-job.yaml")).unwrap();
    let docs: Vec<serde_yaml_ng::Value> = serde_yaml_ng::Deserializer::from_str(&yaml)
        .map(|d| serde::Deserialize::deserialize(d).unwrap())
        .collect();
    let n = docs[0]["spec"]["completions"].as_u64().unwrap();
    let command = docs[1]["spec"]["template"]["spec"]["containers"][0]["args"][0]
        .as_str()
        .unwrap();
    assert!(command.contains("sleep 30"), "{command}");
    let command = command
        .replace("/data/", &format!("{}/", data.display()))
        .replace("sleep 30", "sleep 0.2");
    let tile = |i: u64, table: &str| {
        let o = Command::new(LOCOMAP)
            .current_dir(ROOT)
            .args(["-q", "map", "--site"])
            .arg(data.join("site.toml"))
            .args(["--table", table, "--tile", &format!("{i}/{n}"), "--out"])
            .arg(data.join(format!("tiles/tile_{i}.tif")))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let tracked = "cost_tables/tracked/cost_table.json";
    for i in 1..n {
        tile(i, tracked);
    }
    let start = || {
        Command::new("bash")
            .args(["-c", &command])
            .current_dir(ROOT)
            .env("LOCOMAP", LOCOMAP)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap()
    };
    let map = data.join("map.cog");
    let mut job = start();
    std::thread::sleep(std::time::Duration::from_secs(2));
    assert!(
        job.try_wait().unwrap().is_none(),
        "the mosaic Job gave up with a tile missing"
    );
    assert!(!map.exists());
    tile(n, tracked);
    let status = job.wait().unwrap();
    assert!(status.success() && map.is_file(), "{status:?}");
    // Tile n of another platform's map: refused (exit 1), not retried.
    std::fs::remove_file(&map).unwrap();
    tile(n, "cost_tables/wheeled/cost_table.json");
    let mut job = start();
    let status = job.wait().unwrap();
    assert_eq!(status.code(), Some(1));
    assert!(!map.exists());
}
