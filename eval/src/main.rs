//! The `smokebench` command line.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use eval::experiments::{self, RunOptions, Scale};
use std::path::PathBuf;
use std::process::ExitCode;

/// smokebench: a simulation-and-evaluation benchmark harness for robotic rangefinding in fire
/// smoke, reproducing "Rangefinding in Fire Smoke Environments".
#[derive(Parser, Debug)]
#[command(name = "smokebench", version, about, long_about = None)]
struct Cli {
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, global = true, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List experiments (or built-in scenarios), one per line: id, tab, description.
    List {
        /// List built-in scenarios instead.
        #[arg(long)]
        scenarios: bool,
    },
    /// Run one experiment into DIR/<id>/.
    Run {
        /// Experiment id (see `smokebench list`).
        id: String,
        /// Results folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Experiment seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Small and fast (CI scale).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// Everything the seed did.
        #[arg(long)]
        full: bool,
        /// Run slice K of N of a sweep's jobs, e.g. 3/8.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<(usize, usize)>,
    },
    /// Run every experiment, then write DIR/REPORT.md.
    Reproduce {
        /// Results folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Experiment seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Small and fast (CI scale).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// Everything the seed did.
        #[arg(long)]
        full: bool,
    },
    /// Write a scenario's exact truth depth (and every sensor output that exists) at a time.
    Render {
        /// Built-in scenario name or path to a scenario TOML file.
        scenario: String,
        /// Scenario time, s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        time: f64,
        /// Output folder.
        #[arg(long, default_value = "render")]
        out: PathBuf,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Rewrite DIR/REPORT.md from the experiment folders in DIR.
    Report {
        /// Results folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
    /// Measure the speed of the hot paths on this machine.
    Bench {
        /// Fewer repetitions.
        #[arg(long)]
        quick: bool,
    },
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let err = || format!("'{s}' is not K/N with 1 <= K <= N");
    let (k, n) = s.split_once('/').ok_or_else(err)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(err());
    }
    Ok((k, n))
}

fn scale(quick: bool, full: bool) -> Scale {
    if quick {
        Scale::Quick
    } else if full {
        Scale::Full
    } else {
        Scale::Default
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One clear line, not clap's usage block.
            let text = e.to_string();
            let first = text
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("invalid arguments");
            eprintln!("{first} (see smokebench --help)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("error: {}", chain.join(": "));
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(usize::from(n))
            .build_global()
            .context("cannot set up the thread pool")?;
    }
    match cli.command {
        Command::List { scenarios: true } => {
            for b in scenarios::builtin_scenarios() {
                let description = toml::from_str::<toml::Table>(b.toml)
                    .ok()
                    .and_then(|t| t.get("description").and_then(|d| d.as_str()).map(str::to_string))
                    .unwrap_or_default();
                println!("{}\t{}", b.name, description);
            }
        }
        Command::List { scenarios: false } => {
            for e in experiments::all() {
                println!("{}\t{}", e.id(), e.description());
            }
        }
        Command::Run {
            id,
            out,
            seed,
            quick,
            full,
            shard,
        } => {
            let Some(experiment) = experiments::find(&id) else {
                let known: Vec<&str> = experiments::all().iter().map(|e| e.id()).collect();
                anyhow::bail!("unknown experiment '{id}' (known: {})", known.join(", "));
            };
            let options = RunOptions {
                seed,
                scale: scale(quick, full),
                shard,
            };
            let dir = experiments::run_into(experiment, &out, &options)?;
            eprintln!("{id}: wrote {}", dir.display());
        }
        Command::Reproduce {
            out,
            seed,
            quick,
            full,
        } => {
            let options = RunOptions {
                seed,
                scale: scale(quick, full),
                shard: None,
            };
            for experiment in experiments::all() {
                let started = std::time::Instant::now();
                let dir = experiments::run_into(experiment, &out, &options)
                    .with_context(|| format!("experiment {}", experiment.id()))?;
                eprintln!(
                    "{}: wrote {} in {:.1} s",
                    experiment.id(),
                    dir.display(),
                    started.elapsed().as_secs_f64()
                );
            }
            eval::report::write_report(
                &out,
                &format!(
                    "Generated by `smokebench reproduce{}` (seed {seed}, smokebench {}).",
                    if quick {
                        " --quick"
                    } else if full {
                        " --full"
                    } else {
                        ""
                    },
                    env!("CARGO_PKG_VERSION")
                ),
            )?;
            eprintln!("wrote {}", out.join("REPORT.md").display());
        }
        Command::Render {
            scenario,
            time,
            out,
            seed,
        } => {
            let files = eval::render::render(&scenario, time, seed, &out)?;
            for f in files {
                println!("{}", f.display());
            }
        }
        Command::Report { out } => {
            eval::report::write_report(
                &out,
                "Written by `smokebench report` from the experiment folders here.",
            )?;
            eprintln!("wrote {}", out.join("REPORT.md").display());
        }
        Command::Bench { quick } => {
            for f in eval::bench::run(quick)? {
                println!("{:<40} {:>10.2} {:<8} ({})", f.name, f.value, f.unit, f.detail);
            }
        }
    }
    Ok(())
}
