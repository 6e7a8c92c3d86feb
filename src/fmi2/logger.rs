//! The host's FMI 2.0 logger as the core's log sink.
//!
//! Messages are always passed as data: the logger is variadic with a printf
//! format, so the format is the constant "%s" and the text is its argument.
//! Text that contained a '%' would otherwise be read as a format.

use super::types::*;
use crate::fmu::log::{c_string, Category, Severity, Sink};
use std::ffi::CString;

pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
}

impl Logger {
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
    ) -> Logger {
        Logger {
            callback,
            environment,
            instance_name,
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
            Severity::Info => fmi2OK,
            Severity::Warning => fmi2Warning,
            Severity::Error => fmi2Error,
        };
        let text = c_string(text);
        let category = c_string(category.name());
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
}
