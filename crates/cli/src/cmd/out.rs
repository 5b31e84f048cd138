//! Standard output of the commands, a line at a time. A reader that stops early
//! (`phantasis run ... | head`) has what it wanted: the closed pipe ends the output quietly
//! and the command keeps its exit status, where `println!` would panic. Any other write
//! error is the command's error.

use std::fmt::Arguments;
use std::io::{ErrorKind, Write};

/// Writes `text` to standard output; a closed pipe is not an error.
pub fn text(text: &str) -> std::io::Result<()> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        written => written,
    }
}

/// Writes `text` and a newline to standard output, as [`text`] does.
pub fn line(text: Arguments<'_>) -> std::io::Result<()> {
    self::text(&format!("{text}\n"))
}

/// `println!` for the commands: [`line`] with the format arguments, returning its result.
macro_rules! outln {
    () => {
        $crate::cmd::out::line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::cmd::out::line(format_args!($($arg)*))
    };
}
pub(crate) use outln;
