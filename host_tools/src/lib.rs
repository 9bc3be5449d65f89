//! # host-tools
//!
//! Ground tools for hopdem: table sweeps (`build-table`, `merge`), table inspection,
//! plots and the planner on the host. The binary `host-tools` is a thin command-line
//! layer over this library; tests drive the library directly with their own evaluators.

pub mod bed_preset;
pub mod cmd;
pub mod evaluator;
pub mod law_check;
pub mod outfile;
pub mod output;
pub mod plot;
pub mod scenario;
pub mod seed_pool;
pub mod snapshot;
pub mod study;
pub mod sweep;
pub mod table_file;
pub mod threads;
pub mod util;

/// `git describe --always --dirty` of the source tree at build time.
pub const GIT_DESCRIBE: &str = env!("HOPDEM_GIT_DESCRIBE");
