//! The table of diagnostic codes.
//!
//! Every diagnostic meshc prints has one of these codes. Each entry says what kind of failure it
//! is (which decides the exit code) and gives a one-line title; `docs/errors.md` lists every code
//! with an example, and a test keeps the two in step. Add a code here, then document it there.

use serde::{Serialize, Serializer};

/// What a code means for the exit status (see `docs/language.md`, "Exit codes").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// A mistake in the input: exit 1.
    Input,
    /// Usage or I/O trouble: exit 2.
    Io,
    /// Well-formed but no mesh exists: exit 3.
    Infeasible,
    /// The time limit ran out with no assignment: exit 4.
    TimeLimit,
    /// A bug in meshc: exit 101.
    Internal,
    /// Warnings and notes: never change the exit status.
    Advice,
}

/// The exit status of a `meshc` run (see `docs/language.md`, "Exit codes"). Each [`Class`] but
/// `Advice` has one; the CLI and the language server return these, never bare integers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitCode {
    /// Done (warnings allowed): 0.
    Success,
    /// Errors in the input (also `fmt --check` finding a file to change): 1.
    Input,
    /// Usage or I/O error: 2.
    Usage,
    /// Well-formed but infeasible: 3.
    Infeasible,
    /// The time limit ran out with no assignment: 4.
    TimeLimit,
    /// A bug in meshc: 101.
    Internal,
}

impl ExitCode {
    /// The number the process exits with.
    pub fn code(self) -> i32 {
        match self {
            ExitCode::Success => 0,
            ExitCode::Input => 1,
            ExitCode::Usage => 2,
            ExitCode::Infeasible => 3,
            ExitCode::TimeLimit => 4,
            ExitCode::Internal => 101,
        }
    }

    /// Of two exit codes, the one to report: internal > input > usage/I/O > infeasible > time
    /// limit > success.
    pub fn most_urgent(self, other: ExitCode) -> ExitCode {
        let rank = |c: ExitCode| match c {
            ExitCode::Internal => 5,
            ExitCode::Input => 4,
            ExitCode::Usage => 3,
            ExitCode::Infeasible => 2,
            ExitCode::TimeLimit => 1,
            ExitCode::Success => 0,
        };
        if rank(other) > rank(self) {
            other
        } else {
            self
        }
    }
}

impl Class {
    /// The exit status an error of this class calls for (`Advice`: none, so success).
    pub fn exit_code(self) -> ExitCode {
        match self {
            Class::Internal => ExitCode::Internal,
            Class::Io => ExitCode::Usage,
            Class::Input => ExitCode::Input,
            Class::Infeasible => ExitCode::Infeasible,
            Class::TimeLimit => ExitCode::TimeLimit,
            Class::Advice => ExitCode::Success,
        }
    }
}

/// So that a test can say `assert_eq!(compiled.exit_code(), 3)`, as the docs number them.
impl PartialEq<i32> for ExitCode {
    fn eq(&self, other: &i32) -> bool {
        self.code() == *other
    }
}

impl std::fmt::Display for ExitCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.code())
    }
}

macro_rules! codes {
    ($($name:ident, $class:ident, $title:literal;)*) => {
        /// A diagnostic code such as `E0202`.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Code { $($name,)* }

        impl Code {
            /// Every code, in table order.
            pub const ALL: &'static [Code] = &[$(Code::$name,)*];

            pub fn as_str(self) -> &'static str {
                match self { $(Code::$name => stringify!($name),)* }
            }

            /// A short title, as in `docs/errors.md`.
            pub fn title(self) -> &'static str {
                match self { $(Code::$name => $title,)* }
            }

            pub fn class(self) -> Class {
                match self { $(Code::$name => Class::$class,)* }
            }
        }
    };
}

codes! {
    // --- input and I/O (E00xx) ---
    E0001, Io, "file cannot be read";
    E0002, Io, "file is not valid UTF-8";
    E0003, Io, "file is too large";
    E0004, Io, "output file cannot be written";
    E0005, Io, "picture cannot be rasterised";
    W0001, Advice, "file defines nothing";
    // --- syntax (E01xx) ---
    E0101, Input, "syntax error";
    E0102, Input, "number out of range";
    E0103, Input, "keyword used as a name";
    E0104, Input, "unclosed block";
    E0105, Input, "invalid interval count";
    E0106, Input, "invalid goal or size";
    E0107, Input, "attribute given twice or in conflict";
    E0108, Input, "invalid constraint";
    E0109, Input, "invalid angle";
    E0110, Input, "input exceeds a limit";
    // --- names and topology (E02xx) ---
    E0201, Input, "duplicate name";
    E0202, Input, "unknown name";
    E0203, Input, "loop does not close";
    E0204, Input, "curve used twice in one surface";
    E0205, Input, "hole not allowed by the scheme";
    E0206, Input, "curve without geometry in a loop";
    E0207, Input, "vertex is not on the surface";
    E0208, Input, "bounds in conflict";
    E0209, Input, "surface used twice in a volume";
    E0210, Input, "hexable volume is not a closed shell";
    E0211, Input, "surface faces the other way in a hexable volume";
    E0212, Input, "surface of a hexable volume is not a disk";
    W0201, Advice, "unused vertex";
    W0202, Advice, "unused curve";
    W0203, Advice, "volume is not a closed shell";
    W0204, Advice, "surface faces the other way in a volume";
    // --- geometry (E03xx) ---
    E0301, Input, "arc direction is ambiguous";
    E0302, Input, "arc in 3D needs a normal";
    E0303, Input, "arc ends are not on one circle";
    E0304, Input, "degenerate curve";
    E0305, Input, "degenerate surface";
    E0306, Input, "mixed 2D and 3D coordinates";
    E0307, Input, "circle does not close";
    W0301, Advice, "surface is not planar";
    // --- corners (E04xx) ---
    E0401, Input, "too many pinned corners";
    E0402, Infeasible, "pinned corners cannot be mapped";
    E0403, Infeasible, "no feasible corners";
    E0404, Infeasible, "submap vertex types cannot satisfy the loop rule";
    W0401, Advice, "pinned corners have no effect";
    W0402, Advice, "too many curves for exhaustive corner search";
    W0403, Advice, "submap logical shape overlaps itself";
    // --- interval assignment (E05xx) ---
    E0501, Infeasible, "no interval assignment exists";
    E0502, TimeLimit, "time limit reached before any assignment";
    W0501, Advice, "time limit reached before the optimum";
    W0502, Advice, "model is large for the exact solver";
    W0503, Advice, "time budget ran out before intervals were decided";
    E0503, Infeasible, "interval counts contradict each other";
    E0504, Infeasible, "parity or divisibility contradiction";
    E0505, Infeasible, "no whole-number interval counts";
    E0506, TimeLimit, "search for whole-number counts gave up";
    // --- exports (W06xx) ---
    W0601, Advice, "gmsh's transfinite mesh folds";
    // --- internal errors (E09xx) ---
    E0901, Internal, "assignment breaks a rule";
    E0902, Internal, "solver failure";
    E0903, Internal, "meshc crashed";
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Serialize for Code {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}
