//! The Slurm recipes on a real Slurm (issue 35): a one-node cluster (munged, slurmctld and
//! slurmd from Debian's packages, a generated `slurm.conf` in a temp dir, `proctrack/linuxproc`,
//! `task/none`) started by the test as root, and the commands of docs/scale.md submitted to it:
//! - `deploy/slurm.sbatch` as an array of 4 tiles and `deploy/mosaic.sh` on `afterok`: the mosaic
//!   equals the single map (GDAL's checksums, band names, metadata);
//! - `deploy/slurm-platforms.sbatch`: a task per platform, then the report on `afterok`: the
//!   result equals one `locomap run` byte for byte;
//! - a tile task cancelled before it starts: the mosaic job never runs and nothing is written;
//!   that index resubmitted alone (`--array=K`) with a new mosaic job completes the map.
//!
//! Every daemon is stopped by pid when the test ends, also when it fails (`Cluster`'s Drop).

mod common;

use common::{LOCOMAP, ROOT, bands_and_metadata, checksums, is_root, on_path, skip};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long any job may take before the test gives up (a demo tile takes under a second).
const JOB_TIMEOUT: Duration = Duration::from_secs(300);

/// A one-node Slurm cluster of this machine, with its files in `dir`.
struct Cluster {
    dir: tempfile::TempDir,
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    /// Starts munged, slurmctld and slurmd; None (after `skip`) where that cannot be done here.
    fn start(test: &str) -> Option<Cluster> {
        if !is_root() {
            skip(test, "a one-node Slurm needs root");
            return None;
        }
        for program in ["munged", "mungekey", "slurmctld", "slurmd", "sbatch"] {
            if !on_path(program) {
                skip(
                    test,
                    &format!("`{program}` is not installed (slurm-wlm, munge)"),
                );
                return None;
            }
        }
        let mut c = Cluster {
            dir: tempfile::tempdir().unwrap(),
            daemons: Vec::new(),
        };
        let d = c.dir.path().to_path_buf();
        for sub in ["munge", "state", "spool", "log"] {
            std::fs::create_dir_all(d.join(sub)).unwrap();
        }
        let key = d.join("munge/munge.key");
        run_ok(Command::new("mungekey").arg("-c").arg("-k").arg(&key));
        let socket = d.join("munge/socket");
        c.spawn(
            "munged",
            Command::new("munged")
                .arg("--foreground")
                .arg("--force")
                .arg(format!("--key-file={}", key.display()))
                .arg(format!("--socket={}", socket.display()))
                .arg(format!("--pid-file={}", d.join("munge/pid").display()))
                .arg(format!("--seed-file={}", d.join("munge/seed").display()))
                .arg(format!("--log-file={}", d.join("log/munged.log").display())),
        );
        wait_for("munge socket", Duration::from_secs(20), || socket.exists());
        std::fs::write(d.join("slurm.conf"), slurm_conf(&d, &socket)).unwrap();
        for daemon in ["slurmctld", "slurmd"] {
            let mut cmd = Command::new(daemon);
            cmd.arg("-D").arg("-f").arg(d.join("slurm.conf"));
            c.spawn(daemon, &mut cmd);
        }
        wait_for("the node idle", Duration::from_secs(60), || {
            c.slurm("sinfo", &["-h", "-o", "%T"]).trim() == "idle"
        });
        Some(c)
    }

    fn spawn(&mut self, name: &'static str, cmd: &mut Command) {
        let log = std::fs::File::create(self.dir.path().join(format!("log/{name}.out"))).unwrap();
        let child = cmd
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .stdin(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        self.daemons.push((name, child));
    }

    /// A Slurm client command against this cluster, in `cwd` (default the cluster's folder);
    /// its stdout, asserting success.
    fn slurm_in(&self, cwd: &Path, program: &str, args: &[&str]) -> String {
        let o = Command::new(program)
            .args(args)
            .current_dir(cwd)
            .env("SLURM_CONF", self.dir.path().join("slurm.conf"))
            .env("LOCOMAP", LOCOMAP)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{program} {args:?}: {}{}",
            String::from_utf8_lossy(&o.stderr),
            self.logs()
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    }

    fn slurm(&self, program: &str, args: &[&str]) -> String {
        self.slurm_in(self.dir.path(), program, args)
    }

    /// `sbatch --parsable ARGS` in `cwd`: the job id.
    fn sbatch(&self, cwd: &Path, args: &[&str]) -> String {
        let mut all = vec!["--parsable"];
        all.extend_from_slice(args);
        let out = self.slurm_in(cwd, "sbatch", &all);
        out.trim().split(';').next().unwrap().to_string()
    }

    /// The states of a job's tasks (one per array task), by `scontrol show job`.
    fn states(&self, job: &str) -> Vec<String> {
        self.slurm("scontrol", &["-o", "show", "job", job])
            .lines()
            .filter_map(|l| {
                l.split_whitespace()
                    .find_map(|f| f.strip_prefix("JobState="))
                    .map(str::to_string)
            })
            .collect()
    }

    /// (array task id, state) of every task record of `job` Slurm still holds.
    fn task_states(&self, job: &str) -> Vec<(String, String)> {
        let field = |l: &str, key: &str| {
            l.split_whitespace()
                .find_map(|f| f.strip_prefix(key))
                .unwrap_or("")
                .to_string()
        };
        self.slurm("scontrol", &["-o", "show", "job", job])
            .lines()
            .map(|l| (field(l, "ArrayTaskId="), field(l, "JobState=")))
            .collect()
    }

    /// Waits until every task of `job` has ended; asserts they all COMPLETED.
    fn wait_completed(&self, job: &str) {
        let ended = [
            "COMPLETED",
            "FAILED",
            "CANCELLED",
            "TIMEOUT",
            "NODE_FAIL",
            "OUT_OF_MEMORY",
        ];
        let mut states = Vec::new();
        wait_for(&format!("job {job}"), JOB_TIMEOUT, || {
            states = self.states(job);
            !states.is_empty() && states.iter().all(|s| ended.contains(&s.as_str()))
        });
        assert!(
            states.iter().all(|s| s == "COMPLETED"),
            "job {job}: {states:?}{}",
            self.logs()
        );
    }

    /// The daemons' logs, for a failure message.
    fn logs(&self) -> String {
        let mut out = String::new();
        for name in ["slurmctld.out", "slurmd.out"] {
            let text =
                std::fs::read_to_string(self.dir.path().join("log").join(name)).unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(15).collect();
            out += &format!(
                "\n--- {name} (last lines, newest first)\n{}",
                tail.join("\n")
            );
        }
        out
    }
}

impl Drop for Cluster {
    /// Stops every daemon this test started, by pid: SIGTERM, then SIGKILL after 10 s.
    fn drop(&mut self) {
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill").arg(child.id().to_string()).status();
            let start = Instant::now();
            while child.try_wait().ok().flatten().is_none() {
                if start.elapsed() > Duration::from_secs(10) {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// slurm.conf of a one-node cluster on 127.0.0.1 with two free ports, every file in `d`. The
/// node is declared with 2 CPUs and 8000 MB whatever the machine has (`config_overrides`), so
/// the recipes' `--cpus-per-task=2 --mem=…` fit on any test machine.
fn slurm_conf(d: &Path, munge_socket: &Path) -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let host = host.trim().split('.').next().unwrap().to_string();
    let port = || {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap().port()
    };
    let (ctld_port, d_port) = (port(), port());
    let p = |sub: &str| d.join(sub).display().to_string();
    format!(
        "ClusterName=locomap-test\n\
         SlurmctldHost={host}(127.0.0.1)\n\
         SlurmctldPort={ctld_port}\nSlurmdPort={d_port}\n\
         SlurmUser=root\nSlurmdUser=root\n\
         AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={}\n\
         StateSaveLocation={}\nSlurmdSpoolDir={}\n\
         SlurmctldPidFile={}\nSlurmdPidFile={}\n\
         SlurmctldLogFile={}\nSlurmdLogFile={}\n\
         ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n\
         JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n\
         SwitchType=switch/none\nMpiDefault=none\n\
         SchedulerType=sched/builtin\nSelectType=select/cons_tres\n\
         SelectTypeParameters=CR_Core_Memory\nSlurmdParameters=config_overrides\n\
         ReturnToService=2\nMinJobAge=600\n\
         NodeName={host} NodeAddr=127.0.0.1 CPUs=2 RealMemory=8000 State=UNKNOWN\n\
         PartitionName=main Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
        munge_socket.display(),
        p("state"),
        p("spool"),
        p("slurmctld.pid"),
        p("slurmd.pid"),
        p("log/slurmctld.log"),
        p("log/slurmd.log"),
    )
}

fn run_ok(cmd: &mut Command) {
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "{cmd:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn wait_for(what: &str, timeout: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// A folder for submitting jobs, as a user's would be: `deploy/` (a link to the repository's)
/// and the demo's site and tracked cost table by absolute path.
fn job_folder(parent: &Path, name: &str) -> PathBuf {
    let dir = parent.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::os::unix::fs::symlink(Path::new(ROOT).join("deploy"), dir.join("deploy")).unwrap();
    dir
}

fn demo_file(rel: &str) -> String {
    Path::new(ROOT).join(rel).display().to_string()
}

/// The single map of the demo site for the tracked table, and its checksums, bands, metadata.
fn single_map(dir: &Path) -> (Vec<String>, (Vec<String>, serde_json::Value)) {
    let whole = dir.join("whole.tif");
    let o = Command::new(LOCOMAP)
        .args([
            "-q",
            "map",
            "--site",
            &demo_file("rasters/seetal/site.toml"),
        ])
        .args(["--table", &demo_file("cost_tables/tracked/cost_table.json")])
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (checksums(&whole), bands_and_metadata(&whole))
}

/// The `sbatch` arguments of the tile array of docs/scale.md for N = 4 tiles into `tiles/`.
fn tile_array_args(array: &str) -> Vec<String> {
    vec![
        format!("--array={array}"),
        "deploy/slurm.sbatch".into(),
        "4".into(),
        demo_file("rasters/seetal/site.toml"),
        demo_file("cost_tables/tracked/cost_table.json"),
        "tiles/".into(),
    ]
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn slurm_runs_the_tile_and_platform_recipes_and_a_cancelled_tile_resubmitted() {
    let test = "slurm_runs_the_tile_and_platform_recipes_and_a_cancelled_tile_resubmitted";
    let Some(cluster) = Cluster::start(test) else {
        return;
    };
    let work = tempfile::tempdir().unwrap();
    let (whole, whole_meta) = single_map(work.path());
    assert_eq!(whole.len(), 10);

    // 1. The tiles as an array, the mosaic after them, as docs/scale.md says.
    let tiles = job_folder(work.path(), "tiles_job");
    let jid = cluster.sbatch(&tiles, &strs(&tile_array_args("1-4")));
    let mosaic = cluster.sbatch(
        &tiles,
        &[
            &format!("--dependency=afterok:{jid}"),
            "--wrap",
            "deploy/mosaic.sh 4 tiles/ map.cog",
        ],
    );
    cluster.wait_completed(&jid);
    cluster.wait_completed(&mosaic);
    assert_eq!(
        checksums(&tiles.join("map.cog")),
        whole,
        "the mosaic's pixels"
    );
    assert_eq!(
        bands_and_metadata(&tiles.join("map.cog")),
        whole_meta,
        "bands and metadata"
    );

    // 2. A tile cancelled before it could start: the array submitted held, task 3 cancelled,
    // the rest released. The mosaic's dependency can never be met: it does not run.
    let cancel = job_folder(work.path(), "cancel_job");
    let mut held = vec!["--hold".to_string()];
    held.extend(tile_array_args("1-4"));
    let jid = cluster.sbatch(&cancel, &strs(&held));
    let first_mosaic = cluster.sbatch(
        &cancel,
        &[
            &format!("--dependency=afterok:{jid}"),
            "--wrap",
            "deploy/mosaic.sh 4 tiles/ map.cog",
        ],
    );
    cluster.slurm("scancel", &[&format!("{jid}_3")]);
    cluster.slurm("scontrol", &["release", &jid]);
    let mut states = Vec::new();
    wait_for("the uncancelled tiles", JOB_TIMEOUT, || {
        states = cluster.task_states(&jid);
        states.iter().filter(|(_, s)| s == "COMPLETED").count() == 3
    });
    // Slurm drops the record of an array task cancelled while pending, or keeps it CANCELLED.
    let third: Vec<_> = states.iter().filter(|(task, _)| task == "3").collect();
    assert!(third.iter().all(|(_, s)| s == "CANCELLED"), "{states:?}");
    // Slurm re-evaluates dependencies on its scheduling passes: "Dependency" turns into
    // "DependencyNeverSatisfied" there, and the job stays pending.
    wait_for(
        "the mosaic's dependency judged never met",
        JOB_TIMEOUT,
        || {
            let reason = cluster.slurm("squeue", &["-h", "-j", &first_mosaic, "-o", "%T %r"]);
            assert!(reason.starts_with("PENDING"), "{reason:?}");
            reason.trim() == "PENDING DependencyNeverSatisfied"
        },
    );
    assert!(!cancel.join("tiles/tile_3.tif").exists() && !cancel.join("map.cog").exists());
    cluster.slurm("scancel", &[&first_mosaic]);
    // Only index 3 again, and a new mosaic on it: the map is complete.
    let again = cluster.sbatch(&cancel, &strs(&tile_array_args("3")));
    let mosaic = cluster.sbatch(
        &cancel,
        &[
            &format!("--dependency=afterok:{again}"),
            "--wrap",
            "deploy/mosaic.sh 4 tiles/ map.cog",
        ],
    );
    cluster.wait_completed(&mosaic);
    assert_eq!(
        checksums(&cancel.join("map.cog")),
        whole,
        "the resubmitted mosaic"
    );

    // 3. The platforms of a run config as an array, the report after them.
    platforms_as_an_array_then_the_report(&cluster, work.path());
}

/// Two platforms of the simulated world: `deploy/slurm-platforms.sbatch` as an array (the
/// count from `run --list-platforms`), then as the report job, equal to one `locomap run`.
fn platforms_as_an_array_then_the_report(cluster: &Cluster, work: &Path) {
    let world = work.join("world");
    locomap_sim::simulate(&world, 42, true).unwrap();
    let w = world.display().to_string();
    let text = std::fs::read_to_string(world.join("demo.toml")).unwrap();
    let text = text
        .replace("\"rasters/", &format!("\"{w}/rasters/"))
        .replace("\"recordings/", &format!("\"{w}/recordings/"))
        .replace("\"platforms/", &format!("\"{w}/platforms/"));
    let two = &text[..text.find("[[platform]]\nname = \"legged\"").unwrap()];
    let cfg = work.join("run.toml");
    std::fs::write(&cfg, two).unwrap();
    let cfg = cfg.display().to_string();

    let single = work.join("single");
    std::fs::create_dir_all(&single).unwrap();
    let o = Command::new(LOCOMAP)
        .current_dir(&single)
        .args(["-q", "run", "--config", &cfg, "--out", "result"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let jobs = job_folder(work, "platforms_job");
    let names = cluster.slurm_in(
        &jobs,
        LOCOMAP,
        &["run", "--config", &cfg, "--list-platforms"],
    );
    assert_eq!(names, "tracked\nwheeled\n");
    let n = names.lines().count();
    let array = cluster.sbatch(
        &jobs,
        &[
            &format!("--array=1-{n}"),
            "deploy/slurm-platforms.sbatch",
            &cfg,
            "result",
        ],
    );
    let report = cluster.sbatch(
        &jobs,
        &[
            &format!("--dependency=afterok:{array}"),
            "deploy/slurm-platforms.sbatch",
            &cfg,
            "result",
        ],
    );
    cluster.wait_completed(&array);
    cluster.wait_completed(&report);
    let (a, b) = (tree(&single.join("result")), tree(&jobs.join("result")));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    assert!(a.contains_key(Path::new("report.html")));
    for (k, v) in &a {
        assert!(b[k] == *v, "{} differs", k.display());
    }
}

/// Every file under `dir` (relative path → bytes).
fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}
