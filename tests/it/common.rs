//! Shared helpers of the root crate's tests: running the `aerolink` binary, in the foreground
//! ([`aerolink`]) or as a child process with bounded waits ([`spawn`], [`signal`], [`finish`],
//! [`ChildGuard`]).

use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Bound of every wait for a child (a hung child fails the test instead of hanging it).
pub const PATIENCE: Duration = Duration::from_secs(60);

/// Runs the `aerolink` binary with `args` in the repository root and returns its output.
pub fn aerolink(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerolink"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run aerolink")
}

/// Starts the `aerolink` binary with `args`, standard output and error piped.
pub fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_aerolink"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start aerolink")
}

/// Sends `sig` (e.g. `"-INT"`) to `child` with `kill`; whether `kill` succeeded.
pub fn signal(child: &Child, sig: &str) -> bool {
    Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .is_ok_and(|s| s.success())
}

/// Waits (bounded) for the child; kills it after [`PATIENCE`].
pub fn finish(mut child: Child) -> Output {
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// A child process that is killed when dropped.
pub struct ChildGuard(Option<Child>);

impl ChildGuard {
    /// [`spawn`], killed on drop.
    pub fn spawn(args: &[&str]) -> Self {
        Self(Some(spawn(args)))
    }

    /// Sends `sig` (see [`signal`]; a failure is ignored: the process may have ended).
    pub fn signal(&self, sig: &str) {
        if let Some(c) = self.0.as_ref() {
            let _ = signal(c, sig);
        }
    }

    /// Waits (bounded, [`finish`]) for the exit; returns the exit code, standard output and
    /// standard error.
    pub fn finish(mut self) -> (Option<i32>, String, String) {
        let out = finish(self.0.take().expect("child"));
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }
}

impl Drop for ChildGuard {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
