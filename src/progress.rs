//! Progress bars and Ctrl-C for long runs: [`with_progress`] shows a bar of simulated time on
//! the terminal (indicatif draws nothing when standard error is not one) and turns SIGINT or
//! SIGTERM into [`Flow::Stop`], so that an interrupted run still finishes its recording.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use indicatif::{ProgressBar, ProgressStyle};

use crate::scenario::Flow;

/// What to do on every control period besides recording: e.g. a progress bar; return
/// [`Flow::Stop`] to end the run. Called with the simulated time \[s\].
pub type Progress<'a> = &'a mut dyn FnMut(f64) -> Flow;

/// Set by Ctrl-C (SIGINT/SIGTERM): the running scenario stops and finishes its recording.
fn interrupted() -> &'static Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // If a handler cannot be installed (already set by an embedding program), runs simply
        // cannot be interrupted gracefully.
        let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
        flag
    })
}

/// Runs `f` with a [`Progress`] callback that shows a bar of `duration` simulated seconds
/// (moved every 100 calls) and stops the run on Ctrl-C.
pub fn with_progress<R>(duration: f64, f: impl FnOnce(Progress) -> R) -> R {
    let flag = interrupted().clone();
    let bar = ProgressBar::new((duration * 1000.0).round() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
        )
        .expect("valid template"),
    );
    let mut k = 0u64;
    let mut progress = |t: f64| {
        k += 1;
        if k.is_multiple_of(100) {
            bar.set_position((t * 1000.0).round() as u64);
        }
        if flag.load(Ordering::SeqCst) {
            Flow::Stop("interrupted".into())
        } else {
            Flow::Continue
        }
    };
    let r = f(&mut progress);
    bar.finish_and_clear();
    r
}
