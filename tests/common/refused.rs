//! Bad input on the command line, for the `cli_*` test files that check a refusal (included by
//! path beside [`crate::cli`]).

use crate::cli::{run, stderr};

/// Runs `args`, expects bad input (exit code 2, one line on standard error) and returns the line.
pub(crate) fn refused(args: &[&str]) -> String {
    let o = run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?} is bad input: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(o.stdout.is_empty(), "nothing on standard output");
    err.trim_end().to_owned()
}
