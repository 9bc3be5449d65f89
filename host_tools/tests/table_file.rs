//! `table.bin`: round trip, and every single-byte change or truncation is rejected.

mod common;

use common::{Synthetic, tmp};
use host_tools::sweep::params::{ParamOverrides, resolve_params};
use host_tools::sweep::{RunOptions, run_sweep};
use host_tools::table_file::{decode, encode};

#[test]
fn round_trip_and_damage() {
    let p = resolve_params(
        None,
        &ParamOverrides {
            omega: Some("500,2000".into()),
            mu: Some("0.1,0.7".into()),
            seeds: Some(2),
            ..Default::default()
        },
    )
    .unwrap();
    let dir = tmp("table-file");
    let r = run_sweep(&p, &Synthetic::new(), &dir, &RunOptions::default()).unwrap();
    let table = r.table.unwrap();
    let bytes = encode(&table).unwrap();
    assert_eq!(std::fs::read(dir.join("table.bin")).unwrap(), bytes);
    let (back, info) = decode(&bytes).unwrap();
    assert_eq!(back.encode().unwrap(), bytes);
    assert_eq!(info.size, bytes.len());
    assert_eq!(back.cells.len(), table.cells.len());
    assert_eq!(back.axis_values()[0], vec![500.0, 2000.0]);
    assert_eq!(back.provenance.seeds_per_cell, 2);
    for i in 0..bytes.len() {
        for bit in [0x01u8, 0x80] {
            let mut b = bytes.clone();
            b[i] ^= bit;
            assert!(
                decode(&b).is_err(),
                "flip of bit {bit:#x} in byte {i} not detected"
            );
        }
    }
    for n in 0..bytes.len() {
        assert!(
            decode(&bytes[..n]).is_err(),
            "truncation to {n} bytes not detected"
        );
    }
    let mut long = bytes.clone();
    long.push(0);
    assert!(decode(&long).is_err());
}
