//! The `platesd` command line: argument parsing and exit codes only.

#![forbid(unsafe_code)]

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, Parser, Subcommand, ValueEnum};
use platesd::console::{self, Mode, Printer};
use platesd::driver;
use platesd::engine::Engine;
use platesd::render::{self, MessageFormat};
use platesd::solve::Timings;
use platesd::watch;

/// Exit code: no error (warnings allowed).
const EXIT_OK: u8 = 0;
/// Exit code: the model has errors.
const EXIT_MODEL_ERRORS: u8 = 1;
/// Exit code: usage or I/O failure of platesd itself.
const EXIT_FAILURE: u8 = 2;

#[derive(Parser)]
#[command(
    name = "platesd",
    version,
    about = "Timber plate structures from a `.plates` file: check it, build its artefacts, edit it live",
    disable_help_subcommand = false
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and solve, print diagnostics, write nothing.
    Check(SolveArgs),
    /// Parse, solve and write every artefact the model allows.
    Build {
        #[command(flatten)]
        args: SolveArgs,
        /// Output directory (overrides the file's `output`).
        #[arg(long, value_name = "DIR")]
        output: Option<PathBuf>,
    },
    /// Rewrite files in the canonical layout (comments kept; files with
    /// syntax errors are left alone).
    Fmt(FmtArgs),
    /// Run the language server on stdin/stdout.
    Lsp,
    /// Build, then rebuild on every change of a `.plates` file or of a
    /// geometry file it imports (FILE may be a directory: every `.plates`
    /// file under it). Ctrl-C stops.
    Watch {
        #[command(flatten)]
        args: SolveArgs,
        /// Output directory (overrides the file's `output`).
        #[arg(long, value_name = "DIR")]
        output: Option<PathBuf>,
    },
}

#[derive(Args)]
struct FmtArgs {
    /// The `.plates` files.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// Write nothing: print the files that are not formatted, and exit with
    /// 1 if there is any.
    #[arg(long)]
    check: bool,
}

#[derive(Args)]
struct SolveArgs {
    /// The `.plates` files.
    #[arg(required = true, value_name = "FILE")]
    files: Vec<PathBuf>,
    /// How diagnostics are printed.
    #[arg(long, value_enum, default_value_t = Format::Human)]
    message_format: Format,
    /// Print errors only: no warnings, no summary.
    #[arg(long, short)]
    quiet: bool,
    /// Print the time of each stage to stderr (`timing: <stage> <ms> ms`),
    /// then what the caches gave (`timing: cache parse=run …`).
    #[arg(long)]
    timings: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Human,
    Json,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                EXIT_FAILURE
            } else {
                EXIT_OK
            });
        }
    };
    let code = match cli.command {
        Command::Check(args) => run(&args, None, false),
        Command::Build { args, output } => run(&args, output, true),
        Command::Fmt(args) => fmt(&args),
        // 0 after `shutdown` then `exit`, 1 for an `exit` without
        // `shutdown` (the protocol's rule), 2 if it cannot start.
        Command::Lsp => platesd::lsp::run_stdio(),
        Command::Watch { args, output } => watch(&args, output),
    };
    ExitCode::from(code)
}

fn printer(args: &SolveArgs) -> Printer {
    Printer {
        format: match args.message_format {
            Format::Human => MessageFormat::Human,
            Format::Json => MessageFormat::Json,
        },
        quiet: args.quiet,
        timings: args.timings,
    }
}

fn run(args: &SolveArgs, output: Option<PathBuf>, build: bool) -> u8 {
    let printer = printer(args);
    let mode = if build {
        Mode::Build {
            output,
            watch: false,
            claims: console::OutputClaims::default(),
        }
    } else {
        Mode::Check
    };
    // One engine for all the files: a geometry file two sources import is
    // read by its format's reader once. Each source is solved once, so the
    // contacts are not kept per pair.
    let mut engine = Engine::one_shot();
    let mut exit = EXIT_OK;
    for path in &args.files {
        let mut timings = Timings::default();
        let source = match timings.time("read", || driver::read_source(path)) {
            Ok(s) => s,
            Err(e) => {
                unreadable(&printer, path, &e);
                exit = exit.max(EXIT_FAILURE);
                continue;
            }
        };
        let outcome = console::solve(&mut engine, &source, &printer, &mode, timings);
        if outcome.counts.errors > 0 {
            exit = exit.max(EXIT_MODEL_ERRORS);
        }
        if outcome.write_failed {
            exit = exit.max(EXIT_FAILURE);
        }
    }
    // The process ends here: what the engine holds (a 16k-plate model's
    // contours, solids and plans, a gigabyte) goes back to the system with
    // it. Freeing it block by block first took a tenth of a large check.
    std::mem::forget(engine);
    exit
}

/// A source that cannot be read: `error: …` on stderr, or under
/// `--message-format json` a diagnostic line (P0001) on stdout like every
/// other, at line 1, column 1 of the file.
fn unreadable(printer: &Printer, path: &Path, e: &driver::ReadError) {
    let file = path.display().to_string();
    match printer.format {
        MessageFormat::Json => {
            // No source text to locate in: a text of the culprit's line and
            // column stands in for it, so that the JSON has the same fields
            // as every other diagnostic.
            let (line, column) = e.at.unwrap_or((1, 1));
            let stand_in = format!(
                "{}{}",
                "\n".repeat(line.saturating_sub(1) as usize),
                " ".repeat(column.saturating_sub(1) as usize)
            );
            let at = stand_in.len();
            let d = platesd::diagnostics::Diagnostic::error(
                e.code,
                platesd::diagnostics::Span::new(at, at),
                e.message.clone(),
            )
            .with_note(e.help);
            let index = platesd::line_index::LineIndex::new(&stand_in);
            let line = render::json(&d, &file, &stand_in, &index);
            let _ = writeln!(std::io::stdout().lock(), "{line}");
        }
        MessageFormat::Human => {
            let _ = write!(std::io::stderr().lock(), "{}", e.human(&file));
        }
    }
}

/// `platesd fmt`: each file formatted in place, or only checked.
fn fmt(args: &FmtArgs) -> u8 {
    let mut exit = EXIT_OK;
    let stderr = std::io::stderr();
    for path in &args.files {
        let source = match driver::read_source(path) {
            Ok(s) => s,
            Err(e) => {
                let _ = write!(stderr.lock(), "{}", e.human(&path.display().to_string()));
                exit = exit.max(EXIT_FAILURE);
                continue;
            }
        };
        let formatted = match platesd::format::format(&source.text) {
            Ok(text) => text,
            Err(diagnostics) => {
                let mut err = stderr.lock();
                for d in &diagnostics {
                    let _ = write!(err, "{}", render::human(d, &source.display, &source.text));
                }
                let errors = diagnostics.iter().filter(|d| d.is_error()).count();
                let _ = writeln!(
                    err,
                    "`{}` has {} syntax {}: not formatted",
                    source.display,
                    errors,
                    if errors == 1 { "error" } else { "errors" }
                );
                exit = exit.max(EXIT_MODEL_ERRORS);
                continue;
            }
        };
        if formatted == source.text {
            continue;
        }
        if args.check {
            let _ = writeln!(std::io::stdout().lock(), "{}", source.display);
            exit = exit.max(EXIT_MODEL_ERRORS);
        } else if let Err(e) = replace_file(path, &formatted) {
            let _ = writeln!(
                stderr.lock(),
                "error: cannot write `{}`: {}",
                source.display,
                driver::io_reason(&e)
            );
            exit = exit.max(EXIT_FAILURE);
        }
    }
    exit
}

/// Replaces a file's content as a whole: the text goes to a temporary file
/// beside it, which is renamed over it, so that an interrupted run leaves
/// the old file or the new one, never half of each. The file keeps its
/// permissions; a symbolic link is followed, so that it stays a link.
fn replace_file(path: &Path, text: &str) -> io::Result<()> {
    let target = fs::canonicalize(path)?;
    let permissions = fs::metadata(&target)?.permissions();
    let dir = target.parent().unwrap_or(Path::new("."));
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temp = dir.join(format!(".{name}.fmt-{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&temp)?;
        f.write_all(text.as_bytes())?;
        f.set_permissions(permissions)?;
        f.sync_all()?;
        fs::rename(&temp, &target)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

/// `platesd watch`: build, then rebuild on every change until Ctrl-C.
fn watch(args: &SolveArgs, output: Option<PathBuf>) -> u8 {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    // Ctrl-C and SIGTERM end the watch normally: exit 0.
    if let Err(e) = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)) {
        let _ = writeln!(std::io::stderr().lock(), "error: cannot handle Ctrl-C: {e}");
        return EXIT_FAILURE;
    }
    let options = watch::Options {
        paths: args.files.clone(),
        output,
        printer: printer(args),
    };
    match watch::run(&options, &stop) {
        Ok(()) => EXIT_OK,
        Err(message) => {
            let _ = writeln!(std::io::stderr().lock(), "error: {message}");
            EXIT_FAILURE
        }
    }
}
