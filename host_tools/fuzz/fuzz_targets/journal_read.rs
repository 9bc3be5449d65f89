//! Fuzzes the sweep journal reader (`host_tools::sweep::journal`): any file content must
//! read or fail with a typed error, never panic; every line's checksum check must answer;
//! and sealing any JSON object gives a line that verifies, while changing one byte of its
//! body makes it fail.
#![no_main]

use host_tools::sweep::journal::{LineCheck, read_journal, seal_line, verify_line};
use libfuzzer_sys::fuzz_target;
use std::io::Write;

fuzz_target!(|data: &[u8]| {
    let mut f = tempfile::NamedTempFile::new().expect("a temporary file");
    f.write_all(data).expect("write the input");
    let _ = read_journal(f.path());
    let text = String::from_utf8_lossy(data);
    for line in text.lines() {
        let _ = verify_line(line);
    }
    // Seal/verify round trip on an object built from the input.
    let body: String = text.chars().filter(|c| *c != '\n').take(200).collect();
    let canonical = format!("{{\"x\":{}}}", serde_json::Value::String(body.clone()));
    let sealed = seal_line(&canonical);
    assert_eq!(verify_line(&sealed), LineCheck::Verified, "{sealed}");
    if !body.is_empty() {
        let forged = sealed.replacen("\"x\":\"", "\"x\":\"~", 1);
        assert_ne!(verify_line(&forged), LineCheck::Verified, "{forged}");
    }
});
