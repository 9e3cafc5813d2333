//! Child processes of `vsr launch`: started, their output prefixed with their name, restarted with
//! backoff when they die, and stopped (SIGTERM, then SIGKILL after a grace period).
//!
//! Only the PIDs this supervisor spawned are signalled, and only while the child is not yet reaped
//! (so the PID cannot have been reused).

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Supervisor errors.
#[derive(Debug, thiserror::Error)]
pub enum SuperviseError {
    /// A child could not be started at all.
    #[error("cannot start {name} ({program}): {source}")]
    Spawn {
        /// Child name.
        name: String,
        /// Program.
        program: String,
        /// Why.
        source: std::io::Error,
    },
}

/// Arguments of the n-th restart (n ≥ 1) from the first start's arguments.
pub type RestartArgs = fn(&[String], u32) -> Vec<String>;

/// What to run for one child.
#[derive(Debug, Clone)]
pub struct ChildSpec {
    /// Name used as log prefix (`sim_1`, `optimiser`, …).
    pub name: String,
    /// Program.
    pub program: PathBuf,
    /// Arguments of the first start.
    pub args: Vec<String>,
    /// Arguments of the n-th restart (n ≥ 1), if they differ (the recorder needs a new bag).
    pub restart_args: Option<RestartArgs>,
    /// Extra environment.
    pub env: Vec<(String, String)>,
}

/// Backoff before the n-th restart (n ≥ 1): 1 s, 2 s, 4 s, … capped at 30 s.
pub fn backoff(n: u32) -> Duration {
    Duration::from_secs(1u64 << n.saturating_sub(1).min(5)).min(Duration::from_secs(30))
}

/// A child that ran this long is considered healthy: its backoff starts over.
const HEALTHY_AFTER: Duration = Duration::from_secs(60);

struct Slot {
    spec: ChildSpec,
    child: Mutex<Option<Child>>,
    restarts: AtomicU32,
    crashes: AtomicU32,
}

/// Runs and watches a set of children.
pub struct Supervisor {
    slots: Vec<Arc<Slot>>,
    stopping: Arc<AtomicBool>,
    threads: Mutex<Vec<std::thread::JoinHandle<()>>>,
    out: Arc<Mutex<()>>,
}

/// Per child: how often it crashed and was restarted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChildReport {
    /// Child name.
    pub name: String,
    /// Unexpected exits.
    pub crashes: u32,
    /// Restarts.
    pub restarts: u32,
}

/// Prints one line with a `[name]` prefix to stderr, lines of different children not mixed.
fn say(lock: &Mutex<()>, name: &str, line: &str) {
    let _g = lock.lock().unwrap_or_else(|e| e.into_inner());
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "[{name}] {line}");
}

fn pump(lock: Arc<Mutex<()>>, name: String, r: impl Read + Send + 'static) {
    std::thread::spawn(move || {
        for line in BufReader::new(r).lines() {
            match line {
                Ok(l) => say(&lock, &name, &l),
                Err(_) => break,
            }
        }
    });
}

impl Supervisor {
    /// Starts every child and a watcher thread for each.
    pub fn start(specs: Vec<ChildSpec>) -> Result<Arc<Supervisor>, SuperviseError> {
        let sup = Arc::new(Supervisor {
            slots: specs
                .into_iter()
                .map(|spec| {
                    Arc::new(Slot {
                        spec,
                        child: Mutex::new(None),
                        restarts: AtomicU32::new(0),
                        crashes: AtomicU32::new(0),
                    })
                })
                .collect(),
            stopping: Arc::new(AtomicBool::new(false)),
            threads: Mutex::new(Vec::new()),
            out: Arc::new(Mutex::new(())),
        });
        for slot in &sup.slots {
            sup.spawn(slot, &slot.spec.args)?;
        }
        for slot in &sup.slots {
            let s = Arc::clone(&sup);
            let slot = Arc::clone(slot);
            let h = std::thread::spawn(move || s.watch(&slot));
            sup.threads
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(h);
        }
        Ok(sup)
    }

    /// Prints a line of the launcher itself.
    pub fn say(&self, line: &str) {
        say(&self.out, "launch", line);
    }

    fn spawn(&self, slot: &Slot, args: &[String]) -> Result<(), SuperviseError> {
        let spec = &slot.spec;
        let mut cmd = Command::new(&spec.program);
        cmd.args(args)
            .envs(spec.env.iter().map(|(k, v)| (k, v)))
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // Own process group: a Ctrl-C in the terminal reaches the launcher only, which then stops
        // the children in order instead of all of them racing. Being out of the launcher's group,
        // a child would outlive a SIGKILLed launcher; `VSR_PARENT_PID` makes it stop by itself
        // when its parent is gone (`vsr_ros::shutdown::wait_for_stop`).
        #[cfg(unix)]
        {
            use std::os::unix::process::CommandExt;
            cmd.process_group(0);
            cmd.env(
                vsr_ros::shutdown::PARENT_PID_VAR,
                std::process::id().to_string(),
            );
        }
        let mut child = cmd.spawn().map_err(|source| SuperviseError::Spawn {
            name: spec.name.clone(),
            program: spec.program.display().to_string(),
            source,
        })?;
        if let Some(o) = child.stdout.take() {
            pump(Arc::clone(&self.out), spec.name.clone(), o);
        }
        if let Some(e) = child.stderr.take() {
            pump(Arc::clone(&self.out), spec.name.clone(), e);
        }
        self.say(&format!("started {} (pid {})", spec.name, child.id()));
        *slot.child.lock().unwrap_or_else(|e| e.into_inner()) = Some(child);
        Ok(())
    }

    /// Polls one child; on an exit that was not asked for, reports it and restarts it with backoff.
    fn watch(&self, slot: &Slot) {
        let mut started = Instant::now();
        let mut streak = 0u32;
        loop {
            std::thread::sleep(Duration::from_millis(100));
            let status: Option<ExitStatus> = {
                let mut g = slot.child.lock().unwrap_or_else(|e| e.into_inner());
                match g.as_mut().map(|c| c.try_wait()) {
                    None => return,
                    Some(Ok(Some(s))) => {
                        *g = None;
                        Some(s)
                    }
                    Some(Ok(None)) => None,
                    Some(Err(e)) => {
                        self.say(&format!("cannot watch {}: {e}", slot.spec.name));
                        *g = None;
                        return;
                    }
                }
            };
            let Some(status) = status else { continue };
            if self.stopping.load(Ordering::SeqCst) {
                return;
            }
            slot.crashes.fetch_add(1, Ordering::SeqCst);
            if started.elapsed() > HEALTHY_AFTER {
                streak = 0;
            }
            streak += 1;
            let n = slot.restarts.load(Ordering::SeqCst) + 1;
            let wait = backoff(streak);
            self.say(&format!(
                "{} exited unexpectedly ({status}); restarting in {:.0} s",
                slot.spec.name,
                wait.as_secs_f64()
            ));
            let t = Instant::now();
            while t.elapsed() < wait {
                if self.stopping.load(Ordering::SeqCst) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let args = match slot.spec.restart_args {
                Some(f) => f(&slot.spec.args, n),
                None => slot.spec.args.clone(),
            };
            // Checked again under the lock: stop() must not miss a child started after it looked.
            let g = slot.child.lock().unwrap_or_else(|e| e.into_inner());
            if self.stopping.load(Ordering::SeqCst) {
                return;
            }
            drop(g);
            match self.spawn(slot, &args) {
                Ok(()) => {
                    slot.restarts.store(n, Ordering::SeqCst);
                    started = Instant::now();
                }
                Err(e) => {
                    self.say(&format!("{e}; giving up on it"));
                    return;
                }
            }
        }
    }

    /// Children that are running now.
    pub fn running(&self) -> Vec<(String, u32)> {
        self.slots
            .iter()
            .filter_map(|s| {
                let g = s.child.lock().unwrap_or_else(|e| e.into_inner());
                g.as_ref().map(|c| (s.spec.name.clone(), c.id()))
            })
            .collect()
    }

    /// SIGKILLs the running child `name`, which is then reported and restarted like any crash;
    /// for a child that is alive but no longer answers. False if no such child runs.
    pub fn kill(&self, name: &str) -> bool {
        self.slots.iter().filter(|s| s.spec.name == name).any(|s| {
            let mut g = s.child.lock().unwrap_or_else(|e| e.into_inner());
            g.as_mut().is_some_and(|c| c.kill().is_ok())
        })
    }

    /// Stops every child: SIGTERM to all (in the given order, the last ones last), wait up to
    /// `grace` for them to exit, then SIGKILL the rest. Returns crash and restart counts.
    pub fn stop(&self, grace: Duration) -> Vec<ChildReport> {
        self.stopping.store(true, Ordering::SeqCst);
        for slot in &self.slots {
            let g = slot.child.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(c) = g.as_ref() {
                terminate(c);
            }
        }
        let t = Instant::now();
        loop {
            let mut alive = Vec::new();
            for slot in &self.slots {
                let mut g = slot.child.lock().unwrap_or_else(|e| e.into_inner());
                if let Some(c) = g.as_mut() {
                    match c.try_wait() {
                        Ok(Some(s)) => {
                            if !s.success() {
                                self.say(&format!("{} stopped ({s})", slot.spec.name));
                            }
                            *g = None;
                        }
                        _ => alive.push(slot.spec.name.clone()),
                    }
                }
            }
            if alive.is_empty() {
                break;
            }
            if t.elapsed() >= grace {
                self.say(&format!(
                    "still running after {:.0} s, killing: {}",
                    grace.as_secs_f64(),
                    alive.join(", ")
                ));
                for slot in &self.slots {
                    let mut g = slot.child.lock().unwrap_or_else(|e| e.into_inner());
                    if let Some(mut c) = g.take() {
                        let _ = c.kill();
                        let _ = c.wait();
                    }
                }
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let threads: Vec<_> = self
            .threads
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .drain(..)
            .collect();
        for h in threads {
            let _ = h.join();
        }
        self.slots
            .iter()
            .map(|s| ChildReport {
                name: s.spec.name.clone(),
                crashes: s.crashes.load(Ordering::SeqCst),
                restarts: s.restarts.load(Ordering::SeqCst),
            })
            .collect()
    }
}

/// SIGTERM to a child that has not been reaped (its PID cannot have been reused). Uses kill(1),
/// so the crate needs no libc binding.
fn terminate(c: &Child) {
    let sent = Command::new("kill")
        .args(["-TERM", &c.id().to_string()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if !matches!(sent, Ok(s) if s.success()) {
        tracing::debug!("kill -TERM {} failed: {sent:?}", c.id());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_and_caps() {
        assert_eq!(backoff(1), Duration::from_secs(1));
        assert_eq!(backoff(2), Duration::from_secs(2));
        assert_eq!(backoff(4), Duration::from_secs(8));
        assert_eq!(backoff(30), Duration::from_secs(30));
    }

    fn sh(name: &str, script: &str) -> ChildSpec {
        ChildSpec {
            name: name.into(),
            program: "/bin/sh".into(),
            args: vec!["-c".into(), script.into()],
            restart_args: None,
            env: Vec::new(),
        }
    }

    #[test]
    fn restarts_a_crashed_child_and_stops_all() {
        let sup = Supervisor::start(vec![
            sh("crasher", "exit 3"),
            sh("sleeper", "exec sleep 30"),
        ])
        .expect("start");
        // First restart after 1 s.
        std::thread::sleep(Duration::from_millis(1600));
        let running = sup.running();
        assert!(running.iter().any(|(n, _)| n == "sleeper"));
        let t = Instant::now();
        let report = sup.stop(Duration::from_secs(5));
        assert!(
            t.elapsed() < Duration::from_secs(4),
            "SIGTERM must end sleep"
        );
        let crasher = report
            .iter()
            .find(|r| r.name == "crasher")
            .expect("crasher");
        assert!(crasher.crashes >= 1 && crasher.restarts >= 1, "{report:?}");
        let sleeper = report
            .iter()
            .find(|r| r.name == "sleeper")
            .expect("sleeper");
        assert_eq!((sleeper.crashes, sleeper.restarts), (0, 0));
        assert!(sup.running().is_empty());
    }

    #[test]
    fn kills_a_child_that_ignores_sigterm() {
        let sup =
            Supervisor::start(vec![sh("stubborn", "trap '' TERM; exec sleep 30")]).expect("start");
        std::thread::sleep(Duration::from_millis(300));
        let t = Instant::now();
        sup.stop(Duration::from_millis(700));
        assert!(t.elapsed() < Duration::from_secs(3));
        assert!(sup.running().is_empty());
    }
}
