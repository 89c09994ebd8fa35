//! `cargo xtask farm --slurm`: one frame rendered by a real Slurm cluster of one node on
//! localhost, submitted exactly as `docs/many-machines.md` says, and compared bit for bit
//! with a single render.
//!
//! The cluster is Debian's `slurm-wlm` and `munge` (installed when missing and running as
//! root): a munge key, `slurm.conf` and every spool, state, log and pid file live in a
//! fresh temporary folder; `munged`, `slurmctld` and `slurmd` run in the foreground as
//! children of this process on free ports, and are stopped (jobs cancelled first, then
//! SIGTERM, then SIGKILL) on every way out, including errors. Every wait has a deadline;
//! the cluster's whole run, from its first daemon, must finish in [`BUDGET`]. The jobs run
//! the `raycast` binary they are handed (CI's: the one its workspace test run built, so no
//! second build with other features runs first).

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The time the cluster's run may take, daemons started to daemons stopped (a quiet
/// machine needs under two minutes; the job wait alone may take 400 s when loaded).
const BUDGET: Duration = Duration::from_secs(600);

/// The frame: `scenes/cornell.toml` (as in the docs) at this size.
const WIDTH: u32 = 128;
const HEIGHT: u32 = 96;

/// The bands the resubmission finds missing (as if their tasks had been killed: a killed
/// render leaves no band, its temporary file is hidden and ends in `.tmp`).
const KILLED: [u32; 2] = [3, 10];

/// Debian packages and the programs of theirs the farm runs.
const PACKAGES: [(&str, &[&str]); 2] = [
    ("munge", &["munged", "mungekey"]),
    (
        "slurm-wlm",
        &[
            "slurmctld",
            "slurmd",
            "sbatch",
            "squeue",
            "sinfo",
            "scancel",
        ],
    ),
];

/// Whether `program` is on `PATH` (or in the sbin folders daemons live in).
pub fn have(program: &str) -> bool {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin", "/sbin"].map(PathBuf::from))
        .any(|d| d.join(program).is_file())
}

/// Installs the Debian packages whose programs are missing (`apt-get update` and
/// `apt-get install -y`, only when something is missing; root only).
pub fn ensure_packages(packages: &[(&str, &[&str])]) -> Result<()> {
    let missing: Vec<&str> = packages
        .iter()
        .filter(|(_, programs)| !programs.iter().all(|p| have(p)))
        .map(|(package, _)| *package)
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !root || !have("apt-get") {
        bail!(
            "missing Debian packages {missing:?}: install them (`apt-get install {}`)",
            missing.join(" ")
        );
    }
    eprintln!("==> apt-get install -y {}", missing.join(" "));
    let run = |args: &[&str]| -> Result<()> {
        let status = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdout(Stdio::null())
            .status()
            .context("running apt-get")?;
        if !status.success() {
            bail!("apt-get {} failed", args.join(" "));
        }
        Ok(())
    };
    run(&["update", "-q"])?;
    run(&[
        &["install", "-y", "-q", "--no-install-recommends"][..],
        &missing,
    ]
    .concat())
}

/// The path of `program`, on `PATH` or in the sbin folders.
fn program(name: &str) -> PathBuf {
    ["/usr/sbin", "/sbin"]
        .iter()
        .map(|d| Path::new(d).join(name))
        .find(|p| p.is_file())
        .unwrap_or_else(|| PathBuf::from(name))
}

/// A free TCP port on localhost (bound and released at once).
fn free_port() -> Result<u16> {
    Ok(std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port())
}

/// The cluster: its folder, its daemons, and the environment its commands need.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
    deadline: Instant,
}

impl Cluster {
    /// A client command (`sbatch`, `squeue`, …) of this cluster, run in its folder.
    fn command(&self, name: &str) -> Command {
        let mut c = Command::new(program(name));
        c.env("SLURM_CONF", &self.conf).current_dir(&self.dir);
        c
    }

    /// Runs a client command; its standard output.
    fn run(&self, name: &str, args: &[&str]) -> Result<String> {
        stdout_of(self.command(name), name, args)
    }

    fn start(&mut self, name: &'static str, args: &[&str]) -> Result<()> {
        let log = std::fs::File::create(self.dir.join(format!("{name}.out")))?;
        let child = Command::new(program(name))
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .current_dir(&self.dir)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .spawn()
            .with_context(|| format!("starting {name}"))?;
        self.daemons.push((name, child));
        Ok(())
    }

    /// Waits until `done` holds, failing with `what` at the deadline (or after `limit`).
    fn wait_for(
        &mut self,
        what: &str,
        limit: Duration,
        mut done: impl FnMut(&mut Self) -> Result<bool>,
    ) -> Result<()> {
        let until = (Instant::now() + limit).min(self.deadline);
        loop {
            if done(self)? {
                return Ok(());
            }
            for (name, child) in &mut self.daemons {
                if let Some(status) = child.try_wait()? {
                    bail!("{name} exited ({status}) while waiting for {what}");
                }
            }
            if Instant::now() >= until {
                bail!("timed out waiting for {what}");
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// Waits for jobs `ids` to leave the queue; fails at once when one can never run.
    fn wait_jobs(&mut self, ids: &[&str]) -> Result<()> {
        let list = ids.join(",");
        // Slurm starts an array's tasks a scheduling pass apart (a few seconds each on one
        // node), so sixteen tasks and their merge may take well over a minute.
        self.wait_for(&format!("jobs {list}"), Duration::from_secs(400), |c| {
            // A controller busy on a loaded machine may time out a query: ask again.
            let Ok(queue) = c.run("squeue", &["-h", "-j", &list, "-o", "%i %T %r"]) else {
                return Ok(false);
            };
            if let Some(l) = queue
                .lines()
                .find(|l| l.contains("DependencyNeverSatisfied"))
            {
                bail!("a job will never run: {l} (a task failed)");
            }
            Ok(queue.trim().is_empty())
        })
    }

    /// Cancels every job, then stops the daemons: SIGTERM, and SIGKILL after 5 s.
    fn stop(&mut self) {
        if self.daemons.len() == 3 {
            let _ = self.run("scancel", &["--user=root"]);
            let until = Instant::now() + Duration::from_secs(10);
            while Instant::now() < until
                && self
                    .run("squeue", &["-h"])
                    .is_ok_and(|q| !q.trim().is_empty())
            {
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        while let Some((_, mut child)) = self.daemons.pop() {
            let _ = Command::new("kill")
                .args(["-TERM", &child.id().to_string()])
                .status();
            let until = Instant::now() + Duration::from_secs(5);
            while Instant::now() < until && child.try_wait().ok().flatten().is_none() {
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        // Job steps end a moment after their job, and may outlive a stopped slurmd: wait
        // for this cluster's, then kill those still there.
        let until = Instant::now() + Duration::from_secs(10);
        loop {
            let steps = steps_of(&self.dir, &self.conf);
            if steps.is_empty() {
                break;
            }
            if Instant::now() >= until {
                for pid in steps {
                    let _ = Command::new("kill")
                        .args(["-KILL", &pid.to_string()])
                        .status();
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The `slurmstepd` processes of this cluster: those whose working folder is inside its
/// folder (the spool, or where the job runs) or whose environment names its `slurm.conf`.
fn steps_of(dir: &Path, conf: &Path) -> Vec<u32> {
    let needle = format!("SLURM_CONF={}", conf.display());
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            let comm = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap_or_default();
            if comm.trim() != "slurmstepd" {
                return false;
            }
            let cwd = std::fs::read_link(format!("/proc/{pid}/cwd")).unwrap_or_default();
            let env = std::fs::read(format!("/proc/{pid}/environ")).unwrap_or_default();
            cwd.starts_with(dir) || env.split(|&b| b == 0).any(|v| v == needle.as_bytes())
        })
        .collect()
}

/// The `slurm.conf` of a one-node cluster on localhost. The node claims 16 CPUs
/// (`SlurmdParameters=config_overrides`), so that the script's 8-CPU tasks run two at a
/// time on any machine; processes are tracked without cgroups (`proctrack/linuxproc`,
/// `task/none`), which containers often lack.
fn slurm_conf(dir: &Path, node: &str, ports: (u16, u16)) -> String {
    let d = dir.display();
    format!(
        "ClusterName=raycastfarm
SlurmctldHost={node}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={d}/munge.socket
SlurmctldPort={}
SlurmdPort={}
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={d}/slurmctld.log
SlurmdLogFile={d}/slurmd.log
SlurmdParameters=config_overrides
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName={node} NodeAddr=127.0.0.1 CPUs=16 State=UNKNOWN
PartitionName=farm Nodes=ALL Default=YES MaxTime=INFINITE State=UP
",
        ports.0, ports.1
    )
}

/// The band files of `out`, with their modification times.
fn bands(out: &Path) -> Result<Vec<(String, std::time::SystemTime)>> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(out)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("band-") && name.ends_with(".exr") {
            v.push((name, e.metadata()?.modified()?));
        }
    }
    v.sort();
    Ok(v)
}

/// The whole farm run (see the module docs), the jobs running the binary `raycast`.
pub fn slurm(root: &Path, raycast: &Path) -> Result<()> {
    ensure_packages(&PACKAGES)?;
    let dir = std::env::temp_dir().join(format!("raycast-farm-{}", std::process::id()));
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    for sub in ["state", "spool", "out", "bin"] {
        std::fs::create_dir_all(dir.join(sub))?;
    }
    // The jobs find it as `raycast`, first on their PATH.
    let bin = dir.join("bin");
    std::os::unix::fs::symlink(raycast, bin.join("raycast"))
        .with_context(|| format!("linking {}", raycast.display()))?;
    let started = Instant::now();
    let result = run_cluster(root, &dir, &bin, started);
    if result.is_err() {
        for log in ["slurmctld.log", "slurmd.log", "munged.log"] {
            if let Ok(text) = std::fs::read_to_string(dir.join(log)) {
                let tail: Vec<&str> = text.lines().rev().take(15).collect();
                eprintln!("--- last lines of {log}:");
                for l in tail.iter().rev() {
                    eprintln!("    {l}");
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    eprintln!(
        "==> farm: done in {:.1} s, daemons stopped",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn run_cluster(root: &Path, dir: &Path, bin: &Path, started: Instant) -> Result<()> {
    let node = String::from_utf8(Command::new("hostname").arg("-s").output()?.stdout)?
        .trim()
        .to_owned();
    let conf = dir.join("slurm.conf");
    let ports = (free_port()?, free_port()?);
    std::fs::write(&conf, slurm_conf(dir, &node, ports))?;
    let key = dir.join("munge.key");
    let status = Command::new(program("mungekey"))
        .args(["--create", "--keyfile"])
        .arg(&key)
        .status()
        .context("running mungekey")?;
    if !status.success() {
        bail!("mungekey failed");
    }
    // The jobs find raycast first on PATH (sbatch passes the environment on).
    let path = std::env::join_paths(std::iter::once(bin.to_path_buf()).chain(
        std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default()),
    ))?;
    let mut c = Cluster {
        dir: dir.to_path_buf(),
        conf: conf.clone(),
        daemons: Vec::new(),
        deadline: started + BUDGET,
    };
    let d = dir.display().to_string();
    c.start(
        "munged",
        &[
            "--foreground",
            "--force",
            &format!("--key-file={d}/munge.key"),
            &format!("--socket={d}/munge.socket"),
            &format!("--pid-file={d}/munged.pid"),
            &format!("--log-file={d}/munged.log"),
            &format!("--seed-file={d}/munged.seed"),
        ],
    )?;
    c.wait_for("the munge socket", Duration::from_secs(15), |c| {
        Ok(c.dir.join("munge.socket").exists())
    })?;
    let conf_s = conf.display().to_string();
    c.start("slurmctld", &["-D", "-f", &conf_s])?;
    c.start("slurmd", &["-D", "-f", &conf_s, "-N", &node])?;
    c.wait_for("the node to be idle", Duration::from_secs(40), |c| {
        Ok(c.run("sinfo", &["-h", "-o", "%T"])
            .is_ok_and(|s| s.trim() == "idle"))
    })?;
    eprintln!(
        "==> farm: one-node Slurm cluster up on 127.0.0.1 (ports {}, {})",
        ports.0, ports.1
    );
    eprint!("$ sinfo\n{}", c.run("sinfo", &[])?);

    // The docs' commands run from the repository's root: its `docs` and `scenes` are
    // linked into the cluster's folder, where the jobs run and write.
    for sub in ["docs", "scenes"] {
        std::os::unix::fs::symlink(root.join(sub), dir.join(sub))?;
    }
    let scene = root.join("scenes/cornell.toml");
    let single = dir.join("single.exr");
    let size = [("WIDTH", WIDTH.to_string()), ("HEIGHT", HEIGHT.to_string())];
    let status = Command::new(bin.join("raycast"))
        .arg("render")
        .arg(&scene)
        .args([
            "--width", &size[0].1, "--height", &size[1].1, "--quiet", "-o",
        ])
        .arg(&single)
        .status()?;
    if !status.success() {
        bail!("the single render failed");
    }
    // The environment of every submission: raycast on PATH, the frame's size.
    let env_cluster = |c: &Cluster, name: &str| {
        let mut cmd = c.command(name);
        cmd.env("PATH", &path);
        for (k, v) in &size {
            cmd.env(k, v);
        }
        cmd
    };
    let mut farm = Farm {
        c,
        make: &env_cluster,
    };
    eprintln!("$ export WIDTH={WIDTH} HEIGHT={HEIGHT}");
    let (jid, _) = farm.submit()?;
    let out = dir.join("out");
    let frame = out.join("frame.exr");
    let first = bands(&out)?;
    eprintln!("$ ls out\n    {} bands, frame.exr", first.len());
    let log0 =
        std::fs::read_to_string(dir.join(format!("raycast-{jid}_0.log"))).unwrap_or_default();
    eprintln!("$ cat raycast-{jid}_0.log");
    for l in log0.lines() {
        eprintln!("    {l}");
    }
    let same = |a: &Path, b: &Path| -> Result<bool> { Ok(std::fs::read(a)? == std::fs::read(b)?) };
    if first.len() != 16 || !same(&frame, &single)? {
        bail!(
            "the merged frame differs from the single render ({} bands)",
            first.len()
        );
    }
    eprintln!(
        "$ cmp out/frame.exr single.exr\n    identical: {} bytes",
        std::fs::metadata(&frame)?.len()
    );

    // Tasks killed before their rename leave no band; resubmitting renders only those.
    for k in KILLED {
        std::fs::remove_file(out.join(format!("band-{k:04}.exr")))?;
    }
    std::fs::remove_file(&frame)?;
    eprintln!(
        "$ rm out/band-0003.exr out/band-0010.exr out/frame.exr   # as if tasks 3 and 10 were killed"
    );
    let (jid2, _) = farm.submit()?;
    let second = bands(&out)?;
    let rendered: Vec<u32> = (0..16)
        .filter(|k| {
            let log = std::fs::read_to_string(farm.c.dir.join(format!("raycast-{jid2}_{k}.log")))
                .unwrap_or_default();
            log.contains("wrote out/band-")
        })
        .collect();
    for k in [KILLED[0], 0] {
        let log = std::fs::read_to_string(farm.c.dir.join(format!("raycast-{jid2}_{k}.log")))
            .unwrap_or_default();
        eprintln!("$ cat raycast-{jid2}_{k}.log");
        for l in log.lines() {
            eprintln!("    {l}");
        }
    }
    let kept = first
        .iter()
        .filter(|(n, t)| second.iter().any(|(m, u)| m == n && u == t))
        .count();
    eprintln!("    resubmitted: bands {rendered:?} rendered, {kept} bands untouched");
    if rendered != KILLED || kept != 16 - KILLED.len() || !same(&frame, &single)? {
        bail!("the resubmission rendered {rendered:?} and kept {kept} bands, or its frame differs");
    }
    eprintln!("$ cmp out/frame.exr single.exr\n    identical");
    farm.c.stop();
    Ok(())
}

/// The standard output of `command` (the program `name`) run with `args`; its standard
/// error in the message when it fails.
fn stdout_of(mut command: Command, name: &str, args: &[&str]) -> Result<String> {
    let o = command
        .args(args)
        .output()
        .with_context(|| format!("running {name}"))?;
    if !o.status.success() {
        bail!(
            "{name} {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&o.stdout).into_owned())
}

/// The cluster with the submission environment.
struct Farm<'f> {
    c: Cluster,
    make: &'f dyn Fn(&Cluster, &str) -> Command,
}

impl Farm<'_> {
    /// Submits the array and the merge job exactly as `docs/many-machines.md` shows, waits
    /// for both, and returns their ids.
    fn submit(&mut self) -> Result<(String, String)> {
        let make = self.make;
        let run = |c: &Cluster, name: &str, args: &[&str]| stdout_of(make(c, name), name, args);
        eprintln!(
            "$ jid=$(sbatch --parsable docs/slurm/render-array.sbatch scenes/cornell.toml out)"
        );
        let jid = run(
            &self.c,
            "sbatch",
            &[
                "--parsable",
                "docs/slurm/render-array.sbatch",
                "scenes/cornell.toml",
                "out",
            ],
        )?;
        let jid = jid.trim().to_owned();
        eprintln!(
            "$ sbatch --dependency=afterok:$jid --wrap \"raycast merge out/band-*.exr -o out/frame.exr\""
        );
        let mid = run(
            &self.c,
            "sbatch",
            &[
                "--parsable",
                &format!("--dependency=afterok:{jid}"),
                "--wrap",
                "raycast merge out/band-*.exr -o out/frame.exr",
            ],
        )?;
        let mid = mid.trim().to_owned();
        eprintln!("    array job {jid}, merge job {mid}");
        eprint!(
            "$ squeue\n{}",
            self.c
                .run("squeue", &["-o", "%.10i %.9P %.16j %.8T %.10M %R"])
                .unwrap_or_default()
        );
        self.c.wait_jobs(&[&jid, &mid])?;
        let merge_log = std::fs::read_to_string(self.c.dir.join(format!("slurm-{mid}.out")))
            .unwrap_or_default();
        eprintln!("$ cat slurm-{mid}.out");
        for l in merge_log.lines() {
            eprintln!("    {l}");
        }
        Ok((jid, mid))
    }
}
