//! The system C compiler at its strictest C99, shared by the test files that compile generated C
//! (included by path).

use std::process::Command;

/// `cc -std=c99 -Wall -Wextra -pedantic -Werror -O2`: every warning an error.
pub(crate) fn strict_cc() -> Command {
    let mut cc = Command::new("cc");
    cc.args([
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-pedantic",
        "-Werror",
        "-O2",
    ]);
    cc
}
