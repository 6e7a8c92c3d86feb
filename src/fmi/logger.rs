//! The host's logger, with the FMU's log categories.
//!
//! Messages are always passed as data: the logger is variadic with a printf
//! format, so the format is the constant "%s" and the text is its argument.
//! Text that contained a '%' would otherwise be read as a format.

use super::model_description::LOG_CATEGORIES;
use super::types::*;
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

    /// Debug categories are those switched by `loggingOn`; errors and warnings
    /// are reported unless a host turns their category off by name.
    fn is_debug(self) -> bool {
        matches!(self, Category::Calls | Category::Events)
    }

    fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// Where messages go. Without a host logger (NULL in the callbacks) the instance
/// works and logs nothing.
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; 4],
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Logger {
        let mut logger = Logger {
            callback,
            environment,
            instance_name,
            enabled: [true; 4],
        };
        logger.set_debug(logging_on);
        logger
    }

    fn set_debug(&mut self, on: bool) {
        for c in Category::ALL {
            if c.is_debug() {
                self.enabled[c as usize] = on;
            }
        }
    }

    /// `fmi2SetDebugLogging`. No categories: switches the debug categories
    /// (errors and warnings stay on). With categories and `on`: exactly those
    /// are logged from now on ("only debug messages according to the categories
    /// argument shall be output", FMI 2.0 section 2.1.5); with categories and
    /// not `on`: those are switched off. An unknown name changes nothing.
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
        self.callback.is_some() && self.enabled[category as usize]
    }

    pub fn log(&self, status: fmi2Status, category: Category, text: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let text = CString::new(text.replace('\0', "\\0")).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        // SAFETY: the host promised a valid logger for the lifetime of the
        // instance; every pointer passed is a valid NUL-terminated string that
        // outlives the call.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    pub fn error(&self, text: &str) {
        self.log(fmi2Error, Category::StatusError, text);
    }

    pub fn warning(&self, text: &str) {
        self.log(fmi2Warning, Category::StatusWarning, text);
    }

    pub fn event(&self, text: &str) {
        self.log(fmi2OK, Category::Events, text);
    }

    /// Every call goes through here: the check is inlined so that a disabled
    /// category costs a load and a branch.
    #[inline]
    pub fn call(&self, text: &str) {
        if self.enabled(Category::Calls) {
            self.log(fmi2OK, Category::Calls, text);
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
}
