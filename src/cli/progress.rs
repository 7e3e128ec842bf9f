//! Progress of a long command on stderr: a bar on a terminal; off a terminal (a log, CI, a
//! pipe) one line at the first report and then at most every [`LINE_EVERY`], so that a job's
//! log shows where it is; nothing with `--quiet`.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Off a terminal, the least time between two progress lines.
pub const LINE_EVERY: Duration = Duration::from_secs(5);

/// Where progress goes.
pub enum Progress {
    /// `--quiet`.
    Hidden,
    /// A terminal: an `indicatif` bar.
    Bar(indicatif::ProgressBar),
    /// Not a terminal: lines, `name: message (done/total, elapsed)`.
    Lines {
        /// The command's name, the lines' prefix.
        name: &'static str,
        /// Since when, the last line's time, the position and length.
        state: Mutex<LineState>,
    },
}

/// What a line-by-line progress knows.
pub struct LineState {
    start: Instant,
    last: Option<Instant>,
    position: u64,
    length: u64,
}

impl Progress {
    /// Progress of command `name` (`template`: the bar's `indicatif` template on a terminal).
    pub fn new(name: &'static str, show: bool, template: &str) -> Progress {
        if !show {
            return Progress::Hidden;
        }
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(0);
            bar.set_style(
                indicatif::ProgressStyle::with_template(template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            return Progress::Bar(bar);
        }
        Progress::Lines {
            name,
            state: Mutex::new(LineState {
                start: Instant::now(),
                last: None,
                position: 0,
                length: 0,
            }),
        }
    }

    /// The work's size.
    pub fn set_length(&self, n: u64) {
        match self {
            Progress::Bar(b) => b.set_length(n),
            Progress::Lines { state, .. } => lock(state).length = n,
            Progress::Hidden => {}
        }
    }

    /// Work done.
    pub fn set_position(&self, n: u64) {
        match self {
            Progress::Bar(b) => b.set_position(n),
            Progress::Lines { state, .. } => lock(state).position = n,
            Progress::Hidden => {}
        }
    }

    /// Where the work is, in words (a line off a terminal, if it is time for one).
    pub fn set_message(&self, message: impl Into<String>) {
        match self {
            Progress::Bar(b) => b.set_message(message.into()),
            Progress::Lines { name, state } => {
                let mut s = lock(state);
                let now = Instant::now();
                if s.last.is_some_and(|t| now.duration_since(t) < LINE_EVERY) {
                    return;
                }
                s.last = Some(now);
                let count = if s.length > 0 {
                    format!("{}/{}, ", s.position, s.length)
                } else {
                    String::new()
                };
                eprintln!(
                    "{name}: {} ({count}{:.0} s)",
                    message.into(),
                    now.duration_since(s.start).as_secs_f64()
                );
            }
            Progress::Hidden => {}
        }
    }

    /// Done: the bar cleared (lines stay in the log).
    pub fn finish(&self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

fn lock(state: &Mutex<LineState>) -> std::sync::MutexGuard<'_, LineState> {
    state.lock().unwrap_or_else(|e| e.into_inner())
}
