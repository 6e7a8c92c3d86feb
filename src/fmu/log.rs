//! Logging of an instance: the FMU's log categories, which of them are on, and
//! the sink that passes a message to the host in the form of its ABI.
//!
//! The categories are the model description's; errors and warnings are
//! reported unless a host switches their category off by name, the debug
//! categories (calls, events) only when logging is on.

use super::interface::LOG_CATEGORIES;
use std::ffi::CString;

/// Categories of `modelDescription.xml` that the code logs under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    StatusError,
    StatusWarning,
    Calls,
    Events,
}

impl Category {
    const ALL: [Category; 4] = [
        Category::StatusError,
        Category::StatusWarning,
        Category::Calls,
        Category::Events,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Category::StatusError => "logStatusError",
            Category::StatusWarning => "logStatusWarning",
            Category::Calls => "logCalls",
            Category::Events => "logEvents",
        }
    }

    fn is_debug(self) -> bool {
        match self {
            Category::Calls | Category::Events => true,
            Category::StatusError | Category::StatusWarning => false,
        }
    }

    fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// How serious a message is; each ABI maps it to its status codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Info,
    Warning,
    Error,
}

/// Passes a message to the host. Implemented by each ABI over its logger
/// callback; it never fails (a host without a logger gets nothing).
pub trait Sink {
    fn emit(&self, severity: Severity, category: Category, text: &str);
    /// Whether there is anybody to tell (lets [`Log`] skip formatting).
    fn connected(&self) -> bool;
}

/// `text` as a C string for a host's logger. A NUL inside would end the
/// string early and lose the rest of the message, so it is shown as `\0`.
pub fn c_string(text: &str) -> CString {
    CString::new(text.replace('\0', "\\0")).unwrap_or_default()
}

/// A sink for instances whose host gave no logger.
pub struct Silent;

impl Sink for Silent {
    fn emit(&self, _: Severity, _: Category, _: &str) {}
    fn connected(&self) -> bool {
        false
    }
}

/// The log of one instance: the sink and the categories switched on.
pub struct Log {
    sink: Box<dyn Sink>,
    enabled: [bool; 4],
}

impl Log {
    pub fn new(sink: Box<dyn Sink>, logging_on: bool) -> Log {
        let mut log = Log {
            sink,
            enabled: [true; 4],
        };
        log.set_debug(logging_on);
        log
    }

    fn set_debug(&mut self, on: bool) {
        for c in Category::ALL {
            if c.is_debug() {
                self.enabled[c as usize] = on;
            }
        }
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging`. No categories: switches
    /// the debug categories (errors and warnings stay on). With categories and
    /// `on`: exactly those are logged from now on ("only debug messages
    /// according to the categories argument shall be output", FMI 2.0 section
    /// 2.1.5); with categories and not `on`: those are switched off. An
    /// unknown name changes nothing.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.set_debug(on);
            return Ok(());
        }
        let mut found = Vec::with_capacity(categories.len());
        for name in categories {
            match Category::from_name(name) {
                Some(c) => found.push(c),
                None => {
                    return Err(format!(
                        "unknown log category \"{name}\" (known: {})",
                        LOG_CATEGORIES.join(", ")
                    ))
                }
            }
        }
        if on {
            self.enabled = [false; 4];
        }
        for c in found {
            self.enabled[c as usize] = on;
        }
        Ok(())
    }

    #[inline]
    pub fn enabled(&self, category: Category) -> bool {
        self.enabled[category as usize] && self.sink.connected()
    }

    pub fn log(&self, severity: Severity, category: Category, text: &str) {
        if self.enabled(category) {
            self.sink.emit(severity, category, text);
        }
    }

    pub fn error(&self, text: &str) {
        self.log(Severity::Error, Category::StatusError, text);
    }

    pub fn warning(&self, text: &str) {
        self.log(Severity::Warning, Category::StatusWarning, text);
    }

    pub fn event(&self, text: &str) {
        self.log(Severity::Info, Category::Events, text);
    }

    /// Every call goes through here: the check is inlined so that a disabled
    /// category costs a load and a branch.
    #[inline]
    pub fn call(&self, function: &str) {
        if self.enabled(Category::Calls) {
            self.sink.emit(Severity::Info, Category::Calls, function);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn categories_match_the_model_description() {
        let names: Vec<&str> = Category::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names, LOG_CATEGORIES);
    }

    #[test]
    fn a_nul_in_a_message_does_not_cut_it_short() {
        let c = c_string("before\0after");
        assert_eq!(c.to_str(), Ok("before\\0after"));
    }
}
