//! The sweep journal, `DIR/journal.jsonl`: one JSON header line naming the parameters,
//! then one line per finished run (its spec and result), appended and flushed to the OS as
//! each run finishes.
//!
//! * Resume: runs already in the journal are not recomputed.
//! * A journal whose header names other parameters (a different parameter hash) or
//!   another shard is refused with an error.
//! * A run line that does not parse, or whose spec is not the spec that run has under the
//!   header's parameters, is reported as a warning and that run is recomputed; nothing
//!   else is lost. A half-written last line (the process was killed mid-write) is such a
//!   line.
//! * A journal that cannot be read, or whose header is unreadable, is an error.
//! * Every line (header and runs) ends with a CRC-32 of its canonical bytes:
//!   `{…,"crc":"89abcdef"}`, where the canonical bytes are the line with the `,"crc":…`
//!   member removed (the JSON object as serialized). A run line that parses but whose
//!   checksum is wrong or missing is a *damaged* line: on resume it is reported and its
//!   run recomputed; `merge` refuses the journal, naming the file and line. Journals
//!   written before checksums existed (their header has no `crc`) are read as *legacy*:
//!   their lines without a checksum are accepted, but a line that has one must verify.

use super::params::{Shard, SweepParams};
use super::run::{Grid, Provenance, RunOutcome, RunSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// File name of the journal inside an output folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";

/// The `format` string of a journal header.
pub const JOURNAL_FORMAT: &str = "hopdem-sweep-journal/1";

/// The first line of a journal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JournalHeader {
    /// Always [`JOURNAL_FORMAT`].
    pub format: String,
    /// Hash of everything that determines the table ([`params_hash`]).
    pub params_hash: String,
    /// The sweep parameters.
    pub params: SweepParams,
    /// The scenario for the table header ([`super::Evaluator::provenance`], with
    /// `seeds_per_cell` and `scenario_hash` set).
    pub provenance: Provenance,
    /// The evaluator's description ([`super::Evaluator::describe`]).
    pub evaluator: serde_json::Value,
    /// The share of the sweep this journal is for.
    pub shard: Shard,
}

impl JournalHeader {
    /// The header for a sweep. The provenance gets `seeds_per_cell` from the parameters
    /// and `scenario_hash` from the parameter hash. The header is passed through its JSON
    /// form once, so that a fresh sweep uses exactly the values a resumed or merged one
    /// reads back.
    pub fn new(
        params: &SweepParams,
        mut provenance: Provenance,
        evaluator: serde_json::Value,
        shard: Shard,
    ) -> Result<Self, serde_json::Error> {
        provenance.seeds_per_cell = u8::try_from(params.seeds).unwrap_or(u8::MAX);
        let hash = stamp_scenario_hash(params, &mut provenance, &evaluator)?;
        let header = JournalHeader {
            format: JOURNAL_FORMAT.to_string(),
            params_hash: hash,
            params: params.clone(),
            provenance,
            evaluator,
            shard,
        };
        serde_json::from_str(&serde_json::to_string(&header)?)
    }
}

/// One run line.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunLine {
    run: usize,
    spec: RunSpec,
    result: RunOutcome,
}

/// Sets `provenance.scenario_hash` to the parameter hash of `params`, `provenance` (with
/// the scenario hash 0) and `evaluator`, and returns that hash as text (`fnv1a64:…`).
pub fn stamp_scenario_hash(
    params: &SweepParams,
    provenance: &mut Provenance,
    evaluator: &serde_json::Value,
) -> Result<String, serde_json::Error> {
    provenance.scenario_hash = 0;
    let hash = params_hash(params, provenance, evaluator)?;
    provenance.scenario_hash =
        u64::from_str_radix(hash.trim_start_matches("fnv1a64:"), 16).unwrap_or(0);
    Ok(hash)
}

/// Hash of everything that determines a sweep's table: the axes, seeds, seed base, bed,
/// the scenario provenance and the evaluator's description — not the preset name, thread
/// count, shard or folder. FNV-1a (64 bit) over the canonical JSON of those values, as
/// `fnv1a64:` and 16 hex digits.
pub fn params_hash(
    params: &SweepParams,
    provenance: &Provenance,
    evaluator: &serde_json::Value,
) -> Result<String, serde_json::Error> {
    let canon = serde_json::json!({
        "provenance": serde_json::to_value(provenance)?,
        "omega": params.omega.values,
        "mu": params.mu.values,
        "mu_r": params.mu_r.values,
        "g": params.g.values,
        "seeds": params.seeds,
        "seed_base": params.seed_base,
        "bed": params.bed,
        "evaluator": evaluator,
    });
    // serde_json's Map is ordered by key (no `preserve_order`), so this text is canonical.
    let text = canon.to_string();
    Ok(format!("fnv1a64:{:016x}", fnv1a64(text.as_bytes())))
}

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The CRC-32 of journal lines (ISO-HDLC, as zlib's `crc32`).
const LINE_CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// The `,"crc":"` member that ends a checksummed line, before 8 hex digits and `"}`.
const CRC_TAG: &str = ",\"crc\":\"";

/// Length of `,"crc":"xxxxxxxx"}`.
const CRC_SUFFIX_LEN: usize = CRC_TAG.len() + 8 + 2;

/// A journal line with its checksum: `canonical` (one JSON object, `{…}`) with a
/// `"crc"` member of the CRC-32 of `canonical`'s bytes added at its end.
pub fn seal_line(canonical: &str) -> String {
    let crc = LINE_CRC.checksum(canonical.as_bytes());
    match canonical.strip_suffix('}') {
        Some(body) if body.len() > 1 => format!("{body}{CRC_TAG}{crc:08x}\"}}"),
        Some(body) => format!("{body}\"crc\":\"{crc:08x}\"}}"),
        None => canonical.to_string(),
    }
}

/// What a line's checksum says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LineCheck {
    /// The line ends with a `crc` member that matches its canonical bytes.
    Verified,
    /// The line has no `crc` member.
    NoChecksum,
    /// The line has a `crc` member that does not match (or is malformed).
    Mismatch(String),
}

/// Checks the checksum of one journal line (without its newline).
pub fn verify_line(line: &str) -> LineCheck {
    let n = line.len();
    if n > CRC_SUFFIX_LEN && line.ends_with("\"}") {
        let tag = n - CRC_SUFFIX_LEN;
        if line.get(tag..tag + CRC_TAG.len()) == Some(CRC_TAG) {
            let hex = line.get(tag + CRC_TAG.len()..n - 2).unwrap_or_default();
            let body = line.get(..tag).unwrap_or_default();
            let computed = LINE_CRC.checksum(format!("{body}}}").as_bytes());
            return match u32::from_str_radix(hex, 16) {
                Ok(found) if found == computed && hex.len() == 8 => LineCheck::Verified,
                Ok(_) => LineCheck::Mismatch(format!(
                    "checksum {hex} does not match the line (its bytes give {computed:08x})"
                )),
                Err(_) => LineCheck::Mismatch(format!("malformed checksum `{hex}`")),
            };
        }
    }
    // `{"crc":"…"}`: the seal of the empty object `{}`.
    if line.len() == CRC_SUFFIX_LEN && line.starts_with("{\"crc\":\"") && line.ends_with("\"}") {
        let hex = line.get(8..16).unwrap_or_default();
        let computed = LINE_CRC.checksum(b"{}");
        return match u32::from_str_radix(hex, 16) {
            Ok(found) if found == computed => LineCheck::Verified,
            _ => LineCheck::Mismatch(format!("checksum `{hex}` does not match the line")),
        };
    }
    if line.contains("\"crc\":") {
        LineCheck::Mismatch("malformed checksum member".to_string())
    } else {
        LineCheck::NoChecksum
    }
}

/// The parameter hash named by the header of the journal at `path` (`Ok(None)`: no
/// journal or an empty one). Reads the first line only.
pub fn read_header_hash(path: &Path) -> Result<Option<String>, String> {
    let f = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e.to_string()),
    };
    let mut first = String::new();
    std::io::BufReader::new(f)
        .read_line(&mut first)
        .map_err(|e| e.to_string())?;
    if first.trim().is_empty() {
        return Ok(None);
    }
    let h: JournalHeader = serde_json::from_str(first.trim_end()).map_err(|e| e.to_string())?;
    Ok(Some(h.params_hash))
}

/// Errors that stop a sweep before it runs.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The journal exists but cannot be read.
    #[error("cannot read journal {path}: {source}")]
    Unreadable {
        /// The journal.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The journal's first line is not a journal header.
    #[error(
        "journal {path} has an unreadable header ({why}); it is not a hopdem sweep journal or it is damaged — move it away to start the sweep afresh"
    )]
    BadHeader {
        /// The journal.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The journal was written for other parameters.
    #[error(
        "journal {path} was written for different parameters ({found}, this sweep is {expected}); use another --out folder, or delete the journal to discard its runs"
    )]
    OtherParams {
        /// The journal.
        path: PathBuf,
        /// Its hash.
        found: String,
        /// This sweep's hash.
        expected: String,
    },
    /// The journal was written for another shard.
    #[error(
        "journal {path} is for shard {found}, this run is shard {expected}; use one --out folder per shard"
    )]
    OtherShard {
        /// The journal.
        path: PathBuf,
        /// Its shard.
        found: Shard,
        /// This run's shard.
        expected: Shard,
    },
    /// The journal cannot be written.
    #[error("cannot write journal {path}: {source}")]
    Write {
        /// The journal.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// What a journal file held.
#[derive(Debug)]
pub struct LoadedJournal {
    /// Its header, if the file was not empty.
    pub header: Option<JournalHeader>,
    /// Valid run results, by run index.
    pub results: BTreeMap<usize, RunOutcome>,
    /// One message per line that was ignored (the run will be recomputed).
    pub warnings: Vec<String>,
    /// Whether the file's last byte is not a newline (a half-written line).
    pub ends_mid_line: bool,
    /// One message per run line that parses but fails its checksum (edited or damaged):
    /// also in `warnings` (resume recomputes the run); `merge` refuses the journal.
    pub bad_checksums: Vec<String>,
    /// Whether the journal predates line checksums (its header has none).
    pub legacy: bool,
}

/// Reads a journal. A missing file gives `Ok(None)`. The header is parsed but not compared
/// with anything; run lines are checked against the header's own parameters.
pub fn read_journal(path: &Path) -> Result<Option<LoadedJournal>, JournalError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(JournalError::Unreadable {
                path: path.to_path_buf(),
                source,
            });
        }
    };
    let mut loaded = LoadedJournal {
        header: None,
        results: BTreeMap::new(),
        warnings: Vec::new(),
        ends_mid_line: bytes.last().is_some_and(|&b| b != b'\n'),
        bad_checksums: Vec::new(),
        legacy: false,
    };
    if bytes.is_empty() {
        return Ok(Some(loaded));
    }
    let mut lines = bytes.split(|&b| b == b'\n');
    let first = lines.next().unwrap_or_default();
    let header: JournalHeader = std::str::from_utf8(first)
        .map_err(|e| e.to_string())
        .and_then(|t| {
            match verify_line(t) {
                LineCheck::Verified => {}
                LineCheck::NoChecksum => loaded.legacy = true,
                LineCheck::Mismatch(why) => return Err(format!("line 1: {why}")),
            }
            serde_json::from_str(t).map_err(|e| e.to_string())
        })
        .map_err(|why| JournalError::BadHeader {
            path: path.to_path_buf(),
            why,
        })?;
    if header.format != JOURNAL_FORMAT {
        return Err(JournalError::BadHeader {
            path: path.to_path_buf(),
            why: format!("format `{}`, expected `{JOURNAL_FORMAT}`", header.format),
        });
    }
    if let Err(e) = header.params.validate() {
        return Err(JournalError::BadHeader {
            path: path.to_path_buf(),
            why: e.to_string(),
        });
    }
    let grid = Grid::new(&header.params);
    let total = grid.runs();
    for (i, line) in lines.enumerate() {
        let lineno = i + 2;
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let text = std::str::from_utf8(line).map_err(|e| e.to_string());
        let check = match &text {
            Ok(t) => verify_line(t),
            Err(_) => LineCheck::NoChecksum,
        };
        let parsed: Result<RunLine, String> =
            text.and_then(|t| serde_json::from_str(t).map_err(|e| e.to_string()));
        let warn = |why: String| {
            format!(
                "{}:{lineno}: {why}; that run will be recomputed",
                path.display()
            )
        };
        // A line that parses without its checksum (in a checksummed journal), or with a
        // wrong one, was edited or damaged; a line that does not parse is a torn write.
        let damaged = match (&check, &parsed) {
            (LineCheck::Mismatch(why), _) => Some(why.clone()),
            (LineCheck::NoChecksum, Ok(_)) if !loaded.legacy => {
                Some("the line has no checksum".to_string())
            }
            _ => None,
        };
        if let Some(why) = damaged {
            let msg = warn(format!("line {lineno} fails its checksum ({why})"));
            loaded.bad_checksums.push(msg.clone());
            loaded.warnings.push(msg);
            continue;
        }
        let rl = match parsed {
            Ok(rl) => rl,
            Err(e) => {
                loaded.warnings.push(warn(format!("corrupted line ({e})")));
                continue;
            }
        };
        if rl.run >= total {
            loaded.warnings.push(warn(format!(
                "run {} is outside the sweep ({total} runs)",
                rl.run
            )));
            continue;
        }
        if rl.spec != grid.spec(rl.run) {
            loaded.warnings.push(warn(format!(
                "run {} has a spec that does not match the journal's parameters",
                rl.run
            )));
            continue;
        }
        let result = rl.result.sanitized();
        match loaded.results.get(&rl.run) {
            Some(prev) if *prev != result => loaded.warnings.push(format!(
                "{}:{lineno}: run {} appears twice with different results; keeping the first",
                path.display(),
                rl.run
            )),
            Some(_) => {}
            None => {
                loaded.results.insert(rl.run, result);
            }
        }
    }
    loaded.header = Some(header);
    Ok(Some(loaded))
}

/// An open journal, appended to from many threads.
#[derive(Debug)]
pub struct JournalWriter {
    path: PathBuf,
    file: Mutex<File>,
}

impl JournalWriter {
    /// Opens the journal of `dir` for this sweep: checks an existing journal against
    /// `header` and returns its runs, or starts a new one.
    pub fn open(dir: &Path, header: &JournalHeader) -> Result<(Self, LoadedJournal), JournalError> {
        let path = dir.join(JOURNAL_FILE);
        let existing = read_journal(&path)?;
        let werr = |source| JournalError::Write {
            path: path.clone(),
            source,
        };
        let mut opts = OpenOptions::new();
        opts.create(true).append(true);
        // Never append through a link planted at the journal's name.
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::custom_flags(&mut opts, libc::O_NOFOLLOW);
        let mut file = opts.open(&path).map_err(werr)?;
        let loaded = match existing {
            Some(loaded) if loaded.header.is_some() => {
                let found = loaded
                    .header
                    .as_ref()
                    .map(|h| (h.params_hash.clone(), h.shard));
                if let Some((hash, shard)) = found {
                    if hash != header.params_hash {
                        return Err(JournalError::OtherParams {
                            path,
                            found: hash,
                            expected: header.params_hash.clone(),
                        });
                    }
                    if shard != header.shard {
                        return Err(JournalError::OtherShard {
                            path,
                            found: shard,
                            expected: header.shard,
                        });
                    }
                }
                if loaded.ends_mid_line {
                    file.write_all(b"\n").map_err(werr)?;
                }
                loaded
            }
            // Missing or empty file: a fresh journal.
            _ => {
                let mut line =
                    seal_line(&serde_json::to_string(header).map_err(|e| werr(e.into()))?);
                line.push('\n');
                file.write_all(line.as_bytes()).map_err(werr)?;
                LoadedJournal {
                    header: Some(header.clone()),
                    results: BTreeMap::new(),
                    warnings: Vec::new(),
                    ends_mid_line: false,
                    bad_checksums: Vec::new(),
                    legacy: false,
                }
            }
        };
        Ok((
            JournalWriter {
                path,
                file: Mutex::new(file),
            },
            loaded,
        ))
    }

    /// Appends one finished run as a single write.
    pub fn append(&self, spec: &RunSpec, result: &RunOutcome) -> Result<(), JournalError> {
        let line = RunLine {
            run: spec.run,
            spec: spec.clone(),
            result: result.clone(),
        };
        let werr = |source| JournalError::Write {
            path: self.path.clone(),
            source,
        };
        let mut text = seal_line(&serde_json::to_string(&line).map_err(|e| werr(e.into()))?);
        text.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(text.as_bytes()).map_err(werr)?;
        f.flush().map_err(werr)
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sealed_lines_verify_and_any_change_is_caught() {
        let canonical = r#"{"run":3,"result":{"hop":{"theta_rad":0.5209,"speed_m_s":0.1}}}"#;
        let line = seal_line(canonical);
        assert!(line.starts_with(&canonical[..canonical.len() - 1]));
        assert_eq!(verify_line(&line), LineCheck::Verified);
        assert_eq!(verify_line(canonical), LineCheck::NoChecksum);
        // One digit of θ, or of the checksum itself.
        let forged = line.replace("0.5209", "0.5219");
        assert!(matches!(verify_line(&forged), LineCheck::Mismatch(_)));
        let n = line.len();
        let mut bad_crc = line.clone();
        let c = if &line[n - 3..n - 2] == "0" { "1" } else { "0" };
        bad_crc.replace_range(n - 3..n - 2, c);
        assert!(matches!(verify_line(&bad_crc), LineCheck::Mismatch(_)));
        // Malformed or misplaced checksums, and text that is not ASCII, never panic.
        for l in [
            r#"{"crc":"zz"}"#,
            r#"{"a":1,"crc":"0000000g"}"#,
            "{\"a\":\"é\",\"crc\":\"ééé\"}",
            "é\"}",
            "",
        ] {
            let _ = verify_line(l);
        }
        assert_eq!(verify_line(&seal_line("{}")), LineCheck::Verified);
    }
}
