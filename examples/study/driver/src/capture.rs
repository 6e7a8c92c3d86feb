//! The FMU's log messages, kept per thread for the error that a failing call
//! raises.
//!
//! The FMU calls its logger during the call that logs, on the calling thread:
//! fmi-sys's C shim formats the variadic message and hands it to the `log`
//! crate, whose logger this module installs. A thread keeps every error
//! message since it last cleared them (an error ends a run, so there are few)
//! and the last few messages of the other levels (warnings can come at every
//! step).

use log::{Level, LevelFilter, Log, Metadata, Record};
use std::cell::RefCell;
use std::collections::VecDeque;

/// Error messages kept per thread at most (the first ones).
const MAX_ERRORS: usize = 16;
/// Messages of the other levels kept per thread (the last ones).
const MAX_OTHERS: usize = 4;

#[derive(Default)]
struct Messages {
    errors: Vec<String>,
    others: VecDeque<String>,
}

thread_local! {
    static MESSAGES: RefCell<Messages> = RefCell::new(Messages::default());
}

struct Capture;

static CAPTURE: Capture = Capture;

impl Log for Capture {
    fn enabled(&self, _: &Metadata) -> bool {
        true
    }

    fn log(&self, record: &Record) {
        // the target is the instance's name (fmi-sys sets it)
        let text = format!("{}: {}", record.target(), record.args());
        // try_with: a message logged while the thread ends is dropped
        let _ = MESSAGES.try_with(|m| {
            let mut m = m.borrow_mut();
            if record.level() == Level::Error {
                if m.errors.len() < MAX_ERRORS {
                    m.errors.push(text);
                }
            } else {
                if m.others.len() == MAX_OTHERS {
                    m.others.pop_front();
                }
                m.others.push_back(text);
            }
        });
    }

    fn flush(&self) {}
}

/// Installs the capture as the process's logger. False if another logger was
/// installed first (the FMU's messages then go there).
pub fn install() -> bool {
    let ok = log::set_logger(&CAPTURE).is_ok();
    if ok {
        log::set_max_level(LevelFilter::Trace);
    }
    ok
}

/// Forgets this thread's messages.
pub fn clear() {
    let _ = MESSAGES.try_with(|m| {
        let mut m = m.borrow_mut();
        m.errors.clear();
        m.others.clear();
    });
}

/// This thread's messages since the last clear, for an error text: the error
/// messages if there are any, else the last others; then forgets them.
pub fn take() -> Vec<String> {
    MESSAGES
        .try_with(|m| {
            let mut m = m.borrow_mut();
            let out = if m.errors.is_empty() {
                m.others.drain(..).collect()
            } else {
                std::mem::take(&mut m.errors)
            };
            m.errors.clear();
            m.others.clear();
            out
        })
        .unwrap_or_default()
}
