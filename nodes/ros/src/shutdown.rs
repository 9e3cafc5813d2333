//! Graceful shutdown on SIGINT/SIGTERM, or after a bounded run time.

use std::time::Duration;

use tokio::sync::watch;

/// Why the node stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// SIGINT.
    Interrupt,
    /// SIGTERM.
    Terminate,
    /// The run time limit (`VSR_RUN_SECS` or a parameter) passed.
    TimeLimit,
    /// Asked to stop from inside.
    Requested,
    /// The process named by `VSR_PARENT_PID` is no longer this process's parent (a launcher that
    /// was SIGKILLed cannot stop its children).
    ParentGone,
}

/// The variable a supervisor sets to its own PID so that its children stop when it is gone.
pub const PARENT_PID_VAR: &str = "VSR_PARENT_PID";

/// How often a child checks that its supervisor still lives.
const PARENT_POLL: Duration = Duration::from_millis(500);

/// A cloneable "stop now" flag that tasks can await.
#[derive(Clone)]
pub struct Shutdown {
    tx: watch::Sender<bool>,
    rx: watch::Receiver<bool>,
}

impl Default for Shutdown {
    fn default() -> Self {
        Self::new()
    }
}

impl Shutdown {
    /// A new, not yet triggered flag.
    pub fn new() -> Self {
        let (tx, rx) = watch::channel(false);
        Self { tx, rx }
    }

    /// Triggers it.
    pub fn trigger(&self) {
        let _ = self.tx.send(true);
    }

    /// True once triggered.
    pub fn is_triggered(&self) -> bool {
        *self.rx.borrow()
    }

    /// Resolves when triggered.
    pub async fn wait(&self) {
        let mut rx = self.rx.clone();
        while !*rx.borrow_and_update() {
            if rx.changed().await.is_err() {
                return;
            }
        }
    }
}

/// `VSR_RUN_SECS` as a duration (used by tests so every node exits by itself); a value that is not
/// a positive number of seconds a `Duration` can hold is ignored.
pub fn run_limit_from_env() -> Option<Duration> {
    std::env::var("VSR_RUN_SECS")
        .ok()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
}

/// `VSR_PARENT_PID`, if it names a process.
fn supervisor_from_env() -> Option<u32> {
    std::env::var(PARENT_PID_VAR)
        .ok()
        .and_then(|s| s.trim().parse::<u32>().ok())
        .filter(|p| *p > 1)
}

/// Resolves once this process's parent is no longer `pid` (it died and the process was
/// re-parented); never without a `pid`.
async fn parent_gone(pid: Option<u32>) {
    let Some(pid) = pid else {
        return std::future::pending().await;
    };
    #[cfg(unix)]
    loop {
        if std::os::unix::process::parent_id() != pid {
            return;
        }
        tokio::time::sleep(PARENT_POLL).await;
    }
    #[cfg(not(unix))]
    std::future::pending().await
}

/// Waits for SIGINT, SIGTERM, the time limit, the end of the supervisor named by
/// `VSR_PARENT_PID`, or `shutdown`, and then triggers `shutdown`.
pub async fn wait_for_stop(shutdown: &Shutdown, limit: Option<Duration>) -> StopReason {
    let limit_fut = async {
        match limit {
            Some(d) => tokio::time::sleep(d).await,
            None => std::future::pending::<()>().await,
        }
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(e) => {
                tracing::warn!("cannot install SIGTERM handler: {e}");
                std::future::pending::<()>().await
            }
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    let reason = tokio::select! {
        r = tokio::signal::ctrl_c() => match r {
            Ok(()) => StopReason::Interrupt,
            Err(_) => { std::future::pending::<()>().await; StopReason::Interrupt }
        },
        _ = term => StopReason::Terminate,
        _ = limit_fut => StopReason::TimeLimit,
        _ = parent_gone(supervisor_from_env()) => StopReason::ParentGone,
        _ = shutdown.wait() => StopReason::Requested,
    };
    shutdown.trigger();
    reason
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn time_limit_and_trigger() {
        let s = Shutdown::new();
        let r = wait_for_stop(&s, Some(Duration::from_millis(20))).await;
        assert_eq!(r, StopReason::TimeLimit);
        assert!(s.is_triggered());
        s.wait().await;
        let s2 = Shutdown::new();
        let s3 = s2.clone();
        tokio::spawn(async move { s3.trigger() });
        assert_eq!(wait_for_stop(&s2, None).await, StopReason::Requested);
    }

    #[tokio::test]
    async fn a_parent_that_is_not_ours_counts_as_gone() {
        let parent = std::os::unix::process::parent_id();
        let watch = tokio::time::timeout(Duration::from_secs(5), parent_gone(Some(parent + 1)));
        assert!(
            watch.await.is_ok(),
            "another PID than the parent's is gone at once"
        );
        let ours = tokio::time::timeout(Duration::from_millis(1200), parent_gone(Some(parent)));
        assert!(ours.await.is_err(), "the live parent is not gone");
    }
}
