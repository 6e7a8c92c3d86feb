//! The host's FMI 3.0 logger as the core's log sink. Unlike FMI 2.0's it is
//! not variadic: the message is passed as it is.

use super::types::*;
use crate::fmu::log::{c_string, Category, Severity, Sink};

pub struct Logger {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
}

impl Logger {
    pub fn new(callback: fmi3LogMessageCallback, environment: fmi3InstanceEnvironment) -> Logger {
        Logger {
            callback,
            environment,
        }
    }
}

impl Sink for Logger {
    fn connected(&self) -> bool {
        self.callback.is_some()
    }

    fn emit(&self, severity: Severity, category: Category, text: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        let status = match severity {
            Severity::Info => fmi3OK,
            Severity::Warning => fmi3Warning,
            Severity::Error => fmi3Error,
        };
        let text = c_string(text);
        let category = c_string(category.name());
        // SAFETY: the host promised a valid callback for the lifetime of the
        // instance; both strings are NUL-terminated and outlive the call.
        unsafe { callback(self.environment, status, category.as_ptr(), text.as_ptr()) };
    }
}
