//! The `platesd` command line: argument parsing and exit codes only.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, Parser, Subcommand, ValueEnum};
use platesd::console::{self, Mode, Printer};
use platesd::driver;
use platesd::engine::Engine;
use platesd::render::MessageFormat;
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
    about = "Timber plate structures from a `.plates` file: check it, build its artefacts",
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
        }
    } else {
        Mode::Check
    };
    // One engine for all the files: a geometry file two sources import is
    // read by its format's reader once.
    let mut engine = Engine::new();
    let mut exit = EXIT_OK;
    for path in &args.files {
        let mut timings = Timings::default();
        let source = match timings.time("read", || driver::read_source(path)) {
            Ok(s) => s,
            Err(message) => {
                let _ = writeln!(std::io::stderr().lock(), "error: {message}");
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
    exit
}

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
