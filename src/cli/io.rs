//! What every subcommand reads and writes: a source file (or stdin) within the size limit,
//! diagnostics in the chosen format, stdout that tolerates a closed pipe, and output files
//! written atomically.
//!
//! In: paths and documents. Out: [`Source`]s, bytes on stdout/stderr, files.

use super::args::{CommonArgs, Format};
use crate::codes::Code;
use crate::diagnostic::{self, Diagnostic, Label};
use crate::limits::MAX_FILE_BYTES;
use crate::source::{Source, Span};
use crate::{compile, Compiled, Options, Stage};
use std::io::{Read, Write};

/// Read a file (or stdin for `-`) into a [`Source`], or explain why not.
// Called once per file, so the large error (it carries the source for rendering) costs nothing.
#[allow(clippy::result_large_err)]
pub fn read_source(path: &str) -> Result<Source, (Source, Diagnostic)> {
    // One byte past the limit is read, to tell a file of exactly the limit from a larger one
    // without reading (or holding) all of a huge one.
    // `size` is the file's length when known: the buffer is then allocated once at its final
    // size (grown by doubling, an 11 MB file held 16 MB).
    let read_limited = |reader: &mut dyn Read, size: u64| {
        let mut buf = Vec::with_capacity(size.min(MAX_FILE_BYTES) as usize + 1);
        reader
            .take(MAX_FILE_BYTES + 1)
            .read_to_end(&mut buf)
            .map(|_| buf)
    };
    let (name, bytes) = if path == "-" {
        (
            "<stdin>".to_string(),
            read_limited(&mut std::io::stdin(), 0),
        )
    } else {
        let file = std::fs::File::open(path);
        (
            path.to_string(),
            file.and_then(|mut f| {
                let size = f.metadata().map_or(0, |m| m.len());
                read_limited(&mut f, size)
            }),
        )
    };
    let bytes = match bytes {
        Ok(b) => b,
        Err(e) => {
            let reason = match e.kind() {
                std::io::ErrorKind::NotFound => "no such file".to_string(),
                std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
                _ => e.to_string(),
            };
            let d = Diagnostic::new(
                Code::E0001,
                format!("cannot read `{name}`: {reason}"),
                Label::bare(Span::new(0, 0)),
            )
            .with_help("check the path; use `-` to read standard input");
            return Err((Source::new(name, ""), d));
        }
    };
    if bytes.len() as u64 > MAX_FILE_BYTES {
        let d = Diagnostic::new(
            Code::E0003,
            format!(
                "`{name}` is larger than the {} MiB meshc reads",
                MAX_FILE_BYTES >> 20
            ),
            Label::bare(Span::new(0, 0)),
        )
        .with_help("split the model into several files");
        return Err((Source::new(name, ""), d));
    }
    match String::from_utf8(bytes) {
        Ok(text) => Ok(Source::new(name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bad = e.utf8_error().error_len().unwrap_or(1);
            let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
            // In the lossy text, the first bad byte became U+FFFD (3 bytes) at the same offset.
            let _ = bad;
            let d = Diagnostic::at(
                Code::E0002,
                format!("`{name}` is not valid UTF-8"),
                Span::new(at, at + '\u{FFFD}'.len_utf8()),
                format!("invalid byte at offset {at}"),
            )
            .with_help("save the file as UTF-8; .mesh files are text");
            Err((Source::new(name, text), d))
        }
    }
}

/// Print diagnostics for one source in the chosen format. JSON is collected by the caller.
pub(super) fn print_diagnostics(source: &Source, diagnostics: &[Diagnostic], common: &CommonArgs) {
    let stderr = std::io::stderr();
    let mut err = stderr.lock();
    match common.format {
        Format::Text => {
            let color = common.color();
            let renderer = diagnostic::TextRenderer::new(source);
            for d in diagnostics {
                let _ = err.write_all(renderer.render(d, color).as_bytes());
            }
        }
        Format::Short => {
            for d in diagnostics {
                let _ = writeln!(err, "{}", diagnostic::render_short(source, d));
            }
        }
        Format::Json => {}
    }
}

/// Run the pipeline on every file given, collecting each source with its result.
pub(super) fn compile_files(
    files: &[String],
    options: &Options,
    until: Stage,
) -> Vec<(Source, Compiled)> {
    files
        .iter()
        .map(|path| match read_source(path) {
            Ok(source) => {
                let compiled = compile(&source, options, until);
                (source, compiled)
            }
            Err((source, d)) => (
                source,
                Compiled {
                    diagnostics: vec![d],
                    ..Compiled::default()
                },
            ),
        })
        .collect()
}

/// Write to stdout. A reader that stops early (`meshc solve m.mesh | head`) closes the pipe;
/// that is no reason to panic, so write errors are ignored here.
pub(super) fn out(text: &str) {
    let mut stdout = std::io::stdout().lock();
    let _ = stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush());
}

/// Write to stdout as `write` produces it (buffered), ignoring write errors as [`out`] does.
pub(super) fn out_with(write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) {
    let _ = write_buffered(std::io::stdout().lock(), write);
}

/// `write` into `to` through a 64 KB buffer, flushed at the end.
fn write_buffered(
    to: impl Write,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::with_capacity(1 << 16, to);
    write(&mut w).and_then(|()| w.flush())
}

/// Write to `path` through a temporary file in the same directory, so readers never see a
/// half-written file and an existing one survives any failure: `write` fills the temporary
/// file (buffered), which replaces `path` only once complete and synced.
///
/// A symbolic link is written through (its target is replaced, the link stays), and a path
/// that is not a regular file (`/dev/null`, `/dev/stdout`, a named pipe) is written in place:
/// renaming over it would put a regular file where the device or pipe was — which, for
/// `/dev/null`, breaks every later program on the machine that reads it.
pub(super) fn write_atomically(
    path: &str,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), Box<Diagnostic>> {
    let fail = |e: std::io::Error| {
        Diagnostic::new(
            Code::E0004,
            format!("cannot write `{path}`: {e}"),
            Label::bare(Span::new(0, 0)),
        )
        .with_help("check that the directory exists and is writable")
    };
    let target = written_through_links(std::path::Path::new(path));
    if std::fs::metadata(&target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .map_err(fail)?;
        return write_buffered(file, write).map_err(|e| Box::new(fail(e)));
    }
    let target = target.as_path();
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let mut file = tempfile::NamedTempFile::new_in(&dir).map_err(fail)?;
    write_buffered(file.as_file_mut(), write).map_err(fail)?;
    file.as_file().sync_all().map_err(fail)?;
    // A temporary file is private (0600); give the result the permissions an ordinary new file
    // gets, or keep those of the file it replaces.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(target).map_or(0o644, |m| m.permissions().mode() & 0o777);
        file.as_file()
            .set_permissions(std::fs::Permissions::from_mode(mode))
            .map_err(fail)?;
    }
    file.persist(target).map_err(|e| fail(e.error))?;
    Ok(())
}

/// The file that writing `path` should change: `path` itself, or, where it is a symbolic link,
/// what the link points to (through every link of a chain; a dangling link's target is where
/// the new file goes).
fn written_through_links(path: &std::path::Path) -> std::path::PathBuf {
    let mut at = path.to_path_buf();
    // A bounded walk, so that a loop of links ends (the write then fails with the OS's error).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(&at) {
                Ok(next) => {
                    at = match at.parent() {
                        Some(dir) if next.is_relative() => dir.join(next),
                        _ => next,
                    }
                }
                Err(_) => break,
            },
            _ => break,
        }
    }
    at
}
