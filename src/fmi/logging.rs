//! Messages to the importer's logger callback, filtered by the standard
//! FMI 2.0 log categories.
//!
//! The callback is a C variadic function taking a printf-style format. The
//! text is formatted in Rust and passed as the format itself, every `%`
//! doubled and no further arguments: an importer that expands the format
//! (vsnprintf) shows the text exactly, and one that shows the format as it is
//! (many ctypes-based masters) still shows readable text instead of `%s`.

use ::fmi::fmi2::binding::{
    fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Status, fmi2Status_fmi2Discard,
    fmi2Status_fmi2Error, fmi2Status_fmi2Fatal, fmi2Status_fmi2OK, fmi2Status_fmi2Pending,
    fmi2Status_fmi2Warning,
};
use std::ffi::CString;

/// The log categories declared in `<LogCategories>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    StatusPending,
    All,
}

impl Category {
    pub const ALL: [Category; 7] = [
        Category::Events,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
        Category::StatusPending,
        Category::All,
    ];

    pub const fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
            Category::StatusPending => "logStatusPending",
            Category::All => "logAll",
        }
    }

    pub const fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "Life-cycle events: instantiation, initialization, foot changes, gait and mass changes, reset"
            }
            Category::StatusWarning => "Messages of calls returning fmi2Warning",
            Category::StatusDiscard => "Messages of calls returning fmi2Discard",
            Category::StatusError => "Messages of calls returning fmi2Error",
            Category::StatusFatal => "Messages of calls returning fmi2Fatal",
            Category::StatusPending => "Messages of calls returning fmi2Pending (never: steps are synchronous)",
            Category::All => "Every message",
        }
    }

    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The category of a message that explains a call's return status.
    pub fn for_status(status: fmi2Status) -> Category {
        match status {
            s if s == fmi2Status_fmi2Warning => Category::StatusWarning,
            s if s == fmi2Status_fmi2Discard => Category::StatusDiscard,
            s if s == fmi2Status_fmi2Error => Category::StatusError,
            s if s == fmi2Status_fmi2Fatal => Category::StatusFatal,
            s if s == fmi2Status_fmi2Pending => Category::StatusPending,
            _ => Category::Events,
        }
    }

    fn bit(self) -> u8 {
        1 << (self as u8)
    }
}

/// The importer's logger and which categories are switched on.
#[derive(Debug)]
pub struct Logger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: u8,
}

impl Logger {
    /// `logging_on` as passed to `fmi2Instantiate`: every category when
    /// true; otherwise only errors and fatal errors are reported.
    pub fn new(
        callback: fmi2CallbackLogger,
        environment: fmi2ComponentEnvironment,
        instance_name: CString,
        logging_on: bool,
    ) -> Self {
        let enabled = if logging_on {
            Self::all_bits()
        } else {
            Category::StatusError.bit() | Category::StatusFatal.bit()
        };
        Self {
            callback,
            environment,
            instance_name,
            enabled,
        }
    }

    fn all_bits() -> u8 {
        Category::ALL.iter().fold(0, |bits, c| bits | c.bit())
    }

    /// `fmi2SetDebugLogging`. With no categories, every category is switched
    /// to `logging_on`. With categories and `logging_on`, exactly those are
    /// switched on; without `logging_on`, those are switched off. Unknown
    /// names are left alone, reported as a warning (through the settings in
    /// force before the call, so that the warning is not switched off by the
    /// call it explains) and returned.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Vec<String> {
        let unknown: Vec<String> = categories
            .iter()
            .filter(|name| Category::from_name(name).is_none())
            .map(|name| (*name).to_owned())
            .collect();
        if !unknown.is_empty() {
            self.status(
                fmi2Status_fmi2Warning,
                &format!(
                    "fmi2SetDebugLogging: unknown log categories ignored: {}",
                    unknown.join(", ")
                ),
            );
        }
        if categories.is_empty() {
            self.enabled = if logging_on { Self::all_bits() } else { 0 };
            return Vec::new();
        }
        let bits = categories
            .iter()
            .filter_map(|name| Category::from_name(name))
            .fold(0, |bits, c| bits | c.bit());
        if logging_on {
            self.enabled = bits;
        } else {
            self.enabled &= !bits;
        }
        unknown
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled & (category.bit() | Category::All.bit()) != 0
    }

    /// Sends `message` if its category is on and the importer gave a logger.
    pub fn log(&self, status: fmi2Status, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let format = printf_literal(message);
        let category = CString::new(category.name()).unwrap_or_default();
        // SAFETY: the importer's callback receives NUL-terminated strings
        // that outlive the call, and the format, whose only directives are
        // `%%`, consumes no variadic argument.
        unsafe {
            callback(
                self.environment,
                self.instance_name.as_ptr(),
                status,
                category.as_ptr(),
                format.as_ptr(),
            );
        }
    }

    /// An informational message (category `logEvents`).
    pub fn event(&self, message: &str) {
        self.log(fmi2Status_fmi2OK, Category::Events, message);
    }

    /// A message explaining a call's return status.
    pub fn status(&self, status: fmi2Status, message: &str) {
        self.log(status, Category::for_status(status), message);
    }
}

/// A printf format that prints `text` exactly: every `%` doubled, and a NUL
/// (which would end the C string early) replaced by a space.
pub fn printf_literal(text: &str) -> CString {
    let escaped = text.replace('\0', " ").replace('%', "%%");
    // No NUL is left, so this cannot fail.
    CString::new(escaped).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printf_literal_doubles_every_percent() {
        assert_eq!(printf_literal("100% %s %%d"), c"100%% %%s %%%%d".to_owned());
        assert_eq!(printf_literal("a\0b"), c"a b".to_owned());
    }

    #[test]
    fn category_switching() {
        let mut logger = Logger::new(None, std::ptr::null_mut(), CString::default(), false);
        assert!(logger.is_enabled(Category::StatusError));
        assert!(!logger.is_enabled(Category::Events));
        assert!(logger
            .set_debug_logging(true, &["logEvents", "nonsense"])
            .contains(&"nonsense".to_owned()));
        assert!(logger.is_enabled(Category::Events));
        assert!(!logger.is_enabled(Category::StatusError));
        logger.set_debug_logging(true, &["logAll"]);
        assert!(logger.is_enabled(Category::StatusWarning));
        logger.set_debug_logging(false, &[]);
        assert!(!logger.is_enabled(Category::StatusFatal));
        logger.set_debug_logging(true, &[]);
        logger.set_debug_logging(false, &["logEvents", "logAll"]);
        assert!(!logger.is_enabled(Category::Events));
        assert!(logger.is_enabled(Category::StatusError));
        // A NULL callback is never called.
        logger.status(fmi2Status_fmi2Error, "no logger: nothing happens");
    }
}
