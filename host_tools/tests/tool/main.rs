//! host-tools end to end, one test binary: the command line (`cli`, `simulate_cli`,
//! `plan_cli`, `patch_study_cli`), sweeps and their journals (`sweep`), no-hop reasons
//! from run to table (`no_hop`), table files, the contact-law check, and refusals of bad
//! input, forged journals and unsafe writes (`robust`). One binary instead of one per
//! file, so the tool's library is linked once. Run one group with
//! `cargo test -p host-tools --test tool robust`.

mod cli;
mod common;
mod law_check;
mod no_hop;
mod patch_study_cli;
mod plan_cli;
mod robust;
mod simulate_cli;
mod sweep;
mod table_file;
