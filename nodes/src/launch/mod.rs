//! `vsr launch`: the whole suite on one host, in one command.
//!
//! Starts, each as its own process (this executable with `node …`), `--sims` sim nodes (`sim_1`
//! runs the live robot and publishes `/clock` and markers; the others only evaluate), the
//! optimiser, the repertoire (store `--store`, default `./vsr-store`) and the recorder (bag
//! `bags/<UTC timestamp>/`). Their output is prefixed with their name. On a store without an
//! archive for a `--bootstrap-terrains` terrain it first has the optimiser build one (MAP-Elites,
//! `--bootstrap-budget` evaluations), showing progress; then it reports the flat terrain so the
//! live robot runs the served gait, prints how to call the suite, and serves until Ctrl-C,
//! SIGTERM or `--duration`. A child that dies is reported and restarted with backoff; on stop
//! every child gets SIGTERM, and SIGKILL after `--grace` seconds. Children run in their own process
//! groups (a terminal's Ctrl-C reaches only the launcher, which stops them in order); with
//! `--duration` they also get `VSR_RUN_SECS` as a backstop should the launcher itself be killed.

pub mod bootstrap;
pub mod supervisor;

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context as _;
use clap::Args;

use supervisor::{ChildSpec, Supervisor};

/// Options of `vsr launch`.
#[derive(Debug, Clone, Args)]
pub struct LaunchArgs {
    /// Number of sim nodes (ids 1..=N).
    #[arg(long, default_value_t = 2)]
    pub sims: u32,
    /// Archive store directory of the repertoire.
    #[arg(long, default_value = "vsr-store")]
    pub store: PathBuf,
    /// Parent directory of the bag (`<bags>/<UTC timestamp>/`).
    #[arg(long, default_value = "bags")]
    pub bags: PathBuf,
    /// Do not start the recorder.
    #[arg(long)]
    pub no_record: bool,
    /// Evaluations of each bootstrap MAP-Elites run (0: no bootstrap).
    #[arg(long, default_value_t = 400)]
    pub bootstrap_budget: u32,
    /// Batch size of the bootstrap runs.
    #[arg(long, default_value_t = 20)]
    pub bootstrap_batch: u32,
    /// Seed of the bootstrap runs.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Terrains that get a repertoire when the store has none for them.
    #[arg(long, value_delimiter = ',', default_value = "flat,spiky")]
    pub bootstrap_terrains: Vec<String>,
    /// Episode length of evaluations and of the live robot, s.
    #[arg(long, default_value_t = 25.0)]
    pub episode: f64,
    /// Stop after this many seconds (counted from the start, bootstrap included).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seconds between SIGTERM and SIGKILL when stopping the children.
    #[arg(long, default_value_t = 10.0)]
    pub grace: f64,
    /// The `vsr` executable the children run (default: this one).
    #[arg(long, hide = true)]
    pub exe: Option<PathBuf>,
}

/// Errors of `vsr launch` that are the user's input.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// A bad option value.
    #[error("{0}")]
    BadOption(String),
}

fn positive(name: &str, v: f64) -> Result<Duration, LaunchError> {
    if v.is_finite() && v > 0.0 && v < 1e9 {
        Ok(Duration::from_secs_f64(v))
    } else {
        Err(LaunchError::BadOption(format!(
            "--{name} must be a positive number of seconds, got {v}"
        )))
    }
}

/// The recorder to run: the `recorder` executable next to this one, else `<this> record`.
fn recorder_command(exe: &Path) -> (PathBuf, Vec<String>) {
    let sibling = exe.with_file_name(format!("recorder{}", std::env::consts::EXE_SUFFIX));
    if sibling.is_file() {
        (sibling, Vec::new())
    } else {
        (exe.to_path_buf(), vec!["record".into()])
    }
}

/// The recorder's arguments for its n-th restart: a fresh bag `<bag>-restart<n>`.
fn recorder_restart(args: &[String], n: u32) -> Vec<String> {
    let mut a = args.to_vec();
    if let Some(i) = a.iter().position(|x| x == "--out") {
        if let Some(v) = a.get_mut(i + 1) {
            *v = format!("{v}-restart{n}");
        }
    }
    a
}

fn param(name: &str, value: impl std::fmt::Display) -> [String; 2] {
    ["-p".into(), format!("{name}:={value}")]
}

/// The children of the suite, in stop order (the recorder last, so it sees the others leave).
pub fn plan(a: &LaunchArgs, exe: &Path, bag: &Path) -> Vec<ChildSpec> {
    let node = |name: &str, args: Vec<String>| ChildSpec {
        name: name.into(),
        program: exe.to_path_buf(),
        args,
        restart_args: None,
        env: Vec::new(),
    };
    let mut children = Vec::new();
    for id in 1..=a.sims.max(1) {
        let mut args: Vec<String> =
            vec!["node".into(), "sim".into(), "--id".into(), id.to_string()];
        args.push("--ros-args".into());
        args.extend(param("episode_s", a.episode));
        if id > 1 {
            args.extend(param("live", false));
            args.extend(param("publish_clock", false));
        }
        children.push(node(&format!("sim_{id}"), args));
    }
    let mut opt: Vec<String> = vec!["node".into(), "optimiser".into(), "--ros-args".into()];
    opt.extend(param("episode_s", a.episode));
    children.push(node("optimiser", opt));
    let mut rep: Vec<String> = vec!["node".into(), "repertoire".into(), "--ros-args".into()];
    rep.extend(param("store", a.store.display()));
    rep.extend(param("eval_timeout_s", 10.0));
    children.push(node("repertoire", rep));
    if !a.no_record {
        let (program, mut args) = recorder_command(exe);
        args.push("--out".into());
        args.push(bag.display().to_string());
        children.push(ChildSpec {
            name: "recorder".into(),
            program,
            args,
            restart_args: Some(recorder_restart),
            env: Vec::new(),
        });
    }
    children
}

/// `bags/<YYYY_MM_DD-HH_MM_SS>` under `parent` (UTC), as `ros2 bag record` names its output;
/// a suffix is added if that directory exists.
pub fn bag_dir(parent: &Path) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let stem = utc_stamp(secs);
    let mut dir = parent.join(&stem);
    let mut n = 1;
    while dir.exists() {
        n += 1;
        dir = parent.join(format!("{stem}-{n}"));
    }
    dir
}

/// `YYYY_MM_DD-HH_MM_SS` for seconds since the Unix epoch (UTC).
pub fn utc_stamp(secs: u64) -> String {
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Runs the suite until Ctrl-C, SIGTERM or `--duration`.
pub fn run_launch(a: &LaunchArgs) -> anyhow::Result<()> {
    let duration = a.duration.map(|d| positive("duration", d)).transpose()?;
    let grace = positive("grace", a.grace)?;
    positive("episode", a.episode)?;
    if a.sims == 0 || a.sims > 64 {
        return Err(
            LaunchError::BadOption(format!("--sims must be 1..=64, got {}", a.sims)).into(),
        );
    }
    let exe = match &a.exe {
        Some(e) => e.clone(),
        None => std::env::current_exe().context("cannot find this executable")?,
    };
    std::fs::create_dir_all(&a.store)
        .with_context(|| format!("cannot create the store {}", a.store.display()))?;
    let bag = bag_dir(&a.bags);
    if !a.no_record {
        std::fs::create_dir_all(&a.bags)
            .with_context(|| format!("cannot create {}", a.bags.display()))?;
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    // Signal handlers first: a Ctrl-C while children start must not kill the launcher alone.
    let stop = vsr_ros::Shutdown::new();
    let stop2 = stop.clone();
    let stopper = rt.spawn(async move { vsr_ros::shutdown::wait_for_stop(&stop2, duration).await });
    let mut children = plan(a, &exe, &bag);
    if let Some(d) = duration {
        // Backstop: with a time limit the children stop by themselves even if the launcher is
        // SIGKILLed (they run in their own process groups, so nothing else would stop them).
        let limit = (d + grace + Duration::from_secs(30)).as_secs_f64();
        for c in &mut children {
            c.env.push(("VSR_RUN_SECS".into(), format!("{limit:.0}")));
        }
    }
    let sup = Supervisor::start(children)?;
    sup.say(&format!(
        "suite starting: {} sim node(s), optimiser, repertoire (store {}){}",
        a.sims,
        a.store.display(),
        if a.no_record {
            String::new()
        } else {
            format!(", recorder (bag {})", bag.display())
        }
    ));
    let served = rt.block_on(bootstrap::bootstrap_and_serve(a, &sup, &stop));
    match &served {
        Ok(_serving) => {
            let reason = rt.block_on(stopper).ok();
            sup.say(&format!("stopping ({reason:?})"));
        }
        Err(e) => sup.say(&format!("bootstrap failed: {e:#}; stopping")),
    }
    stop.trigger();
    let report = sup.stop(grace);
    for r in report.iter().filter(|r| r.crashes > 0) {
        sup.say(&format!(
            "{}: {} unexpected exit(s), {} restart(s)",
            r.name, r.crashes, r.restarts
        ));
    }
    if !a.no_record {
        sup.say(&format!("bag closed: {}", bag.display()));
    }
    // The launcher's node (and its latched terrain report) lives until every child has stopped.
    let served = served.map(drop);
    rt.shutdown_timeout(Duration::from_secs(2));
    served
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct T {
        #[command(flatten)]
        a: LaunchArgs,
    }

    #[test]
    fn plan_has_every_node_once() {
        let t = T::parse_from(["t", "--sims", "3", "--episode", "3", "--store", "/tmp/s"]);
        let p = plan(&t.a, Path::new("/x/vsr"), Path::new("bags/b"));
        let names: Vec<_> = p.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "sim_1",
                "sim_2",
                "sim_3",
                "optimiser",
                "repertoire",
                "recorder"
            ]
        );
        let live_off = |c: &ChildSpec| c.args.iter().any(|x| x == "live:=false");
        assert!(!live_off(&p[0]) && live_off(&p[1]) && live_off(&p[2]));
        assert!(p[4].args.iter().any(|x| x == "store:=/tmp/s"));
        assert!(p[3].args.iter().any(|x| x == "episode_s:=3"));
        let rec = p.last().expect("recorder");
        assert_eq!(rec.args[rec.args.len() - 2..], ["--out", "bags/b"]);
        let r = recorder_restart(&rec.args, 2);
        assert_eq!(r.last().map(String::as_str), Some("bags/b-restart2"));
    }

    #[test]
    fn stamps_are_utc_civil_dates() {
        assert_eq!(utc_stamp(0), "1970_01_01-00_00_00");
        assert_eq!(utc_stamp(1_709_210_096), "2024_02_29-12_34_56");
    }

    #[test]
    fn bad_options_are_errors() {
        let t = T::parse_from(["t", "--duration=-1"]);
        assert!(run_launch(&t.a).is_err());
        let t = T::parse_from(["t", "--sims", "0"]);
        assert!(run_launch(&t.a).is_err());
    }
}
