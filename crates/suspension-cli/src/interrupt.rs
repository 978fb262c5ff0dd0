//! SIGINT/SIGTERM during a checkpointed run (issue 16): the first signal asks the running
//! optimisation to stop after its current generation and save its checkpoint; a second
//! signal, or any signal while nothing checkpoints, terminates at once (exit 130 / 143, as
//! the default action would; every output file is written atomically, so none is left
//! half-written). After a graceful stop the process starts no further experiment: the
//! experiment loop asks [`stop_code`] after each one and exits with the signal's code,
//! leaving a shard's manifest `running` (collect then names what is left to resubmit).
//!
//! Built on `signal-hook`'s flags (a handler that only stores to an atomic).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Flags {
    /// True while no checkpointed run is active: a signal then terminates at once.
    idle: Arc<AtomicBool>,
    /// Set by the first signal during a checkpointed run.
    requested: Arc<AtomicBool>,
    /// Active checkpointed runs.
    active: AtomicUsize,
    /// The exit code of the last signal received (130 SIGINT, 143 SIGTERM), 0 if none.
    code: Arc<AtomicUsize>,
}

fn flags() -> &'static Flags {
    static FLAGS: std::sync::OnceLock<Flags> = std::sync::OnceLock::new();
    FLAGS.get_or_init(|| Flags {
        idle: Arc::new(AtomicBool::new(true)),
        requested: Arc::new(AtomicBool::new(false)),
        active: AtomicUsize::new(0),
        code: Arc::new(AtomicUsize::new(0)),
    })
}

/// Installs the handlers (once, at start). A failure leaves the default actions (the run
/// is then killed by a signal as before, losing at most the last checkpoint interval).
pub fn install() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    use signal_hook::flag;
    let f = flags();
    for (sig, code) in [(SIGINT, 130), (SIGTERM, 143)] {
        // Order matters: the conditions are read before the flag is set by this signal.
        let ok = flag::register_conditional_shutdown(sig, code, Arc::clone(&f.idle)).is_ok()
            && flag::register_conditional_shutdown(sig, code, Arc::clone(&f.requested)).is_ok()
            && flag::register_usize(sig, Arc::clone(&f.code), code as usize).is_ok()
            && flag::register(sig, Arc::clone(&f.requested)).is_ok();
        if !ok {
            eprintln!("note: cannot install the signal {sig} handler; a signal kills the run");
        }
    }
}

/// The exit code (130 for SIGINT, 143 for SIGTERM) when a signal asked the process to
/// stop; a checkpointed run has then saved its checkpoint and the caller starts nothing more.
pub fn stop_code() -> Option<u8> {
    let f = flags();
    if !f.requested.load(Ordering::SeqCst) {
        return None;
    }
    Some(match f.code.load(Ordering::SeqCst) {
        0 => 143,
        c => u8::try_from(c).unwrap_or(143),
    })
}

/// Marks a checkpointed run as active while alive.
pub struct Guard(());

impl Guard {
    /// A run starts: signals now ask it to stop.
    pub fn new() -> Self {
        let f = flags();
        f.active.fetch_add(1, Ordering::SeqCst);
        f.idle.store(false, Ordering::SeqCst);
        Guard(())
    }

    /// Whether a signal asked the run to stop.
    pub fn requested(&self) -> bool {
        flags().requested.load(Ordering::SeqCst)
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        let f = flags();
        if f.active.fetch_sub(1, Ordering::SeqCst) == 1 {
            f.idle.store(true, Ordering::SeqCst);
        }
    }
}
