//! `table.bin`: round trip, and every single-byte change or truncation is rejected.

use crate::common;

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

#[test]
fn cell_stats_inverts_core_cell() {
    use hop_core::table::{Cell, HopValues, Validity};
    use host_tools::sweep::FailKind;
    use host_tools::sweep::aggregate::{CellStats, CellValidity};
    use host_tools::table_file::{cell_stats, core_cell};
    let hop = |validity| {
        let mut c = Cell::hop(
            HopValues {
                theta_deg: 38.5,
                speed_m_s: 0.12,
                vx_m_s: 0.075,
                vy_m_s: 0.094,
            },
            1.25,
            0.01,
            2,
        );
        c.validity = validity;
        c
    };
    for c in [
        hop(Validity::Hop),
        hop(Validity::Mixed),
        Cell::no_hop(Validity::Stuck, 0),
        Cell::no_hop(Validity::Timeout, 0),
        Cell::no_hop(Validity::NumericalFailure, 0),
    ] {
        let s = cell_stats(&c, 2).unwrap();
        assert_eq!(s.seeds, 2);
        assert!(s.vx_spread_m_s.is_nan() && s.vy_spread_m_s.is_nan());
        assert_eq!(core_cell(&s), c, "{s:?}");
    }
    assert!(cell_stats(&Cell::no_hop(Validity::NotComputed, 0), 2).is_none());
    // Every failure without its own validity is stored as `NumericalFailure` and reads
    // back as `numerical`.
    let numerical = cell_stats(&Cell::no_hop(Validity::NumericalFailure, 0), 2).unwrap();
    for kind in FailKind::ALL {
        let failed = CellStats {
            validity: CellValidity::Failed(kind),
            ..numerical.clone()
        };
        let c = core_cell(&failed);
        assert_eq!(c.validity, Validity::of_no_hop(kind.reason()), "{kind}");
        let back = cell_stats(&c, 2).unwrap().validity;
        match kind.name() {
            "stuck" | "timeout" => assert_eq!(back, failed.validity),
            _ => assert_eq!(back, numerical.validity, "{kind}"),
        }
    }
}

/// `compare-tables` of a table with itself finds no difference; tables of other axes are
/// refused before anything is written.
#[test]
fn compare_tables_of_a_table_with_itself_and_of_other_axes() {
    let fixtures =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/firmware/fixtures");
    let table = fixtures.join("table.bin");
    let out = std::env::temp_dir().join(format!("hopdem_compare_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = |b: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_host-tools"))
            .args([
                "compare-tables",
                table.to_str().unwrap(),
                b.to_str().unwrap(),
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let same = run(&table);
    assert!(
        same.status.success(),
        "{}",
        String::from_utf8_lossy(&same.stderr)
    );
    let md = std::fs::read_to_string(out.join("comparison.md")).unwrap();
    assert!(md.contains("mean Δθ +0.00°, mean Δv +0.0 %"), "{md}");
    assert!(md.contains("θ in 0, v in 0"), "{md}");
    assert!(out.join("comparison.png").exists() && out.join("comparison.csv").exists());
    let _ = std::fs::remove_dir_all(&out);
    let other = run(&fixtures.join("patch_table.bin"));
    assert!(!other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("different axes"));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_committed_full_bed_table_is_the_pool_of_its_seed_tables() {
    // tables/paper_quick_8seeds is `pool-tables` of the three seed ranges in docs/study:
    // pooling them again gives its cells, bit for bit, and it holds 12 hop cells of 8
    // seeds. (The header's scenario hash is not compared: it differs between a working
    // tree and a clean clone.)
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let parts = [
        "docs/study/paper_quick_table/table.bin",
        "docs/study/paper_quick_table_seeds2_3/table.bin",
        "docs/study/paper_quick_table_seeds4_7/table.bin",
    ]
    .iter()
    .map(|p| host_tools::seed_pool::read_sweep_table(&root.join(p)).unwrap())
    .collect::<Vec<_>>();
    let pooled = host_tools::seed_pool::pool_tables(parts).unwrap();
    let committed = std::fs::read(root.join("tables/paper_quick_8seeds/table.bin")).unwrap();
    let (again, _) = decode(&encode(&pooled).unwrap()).unwrap();
    let (table, _) = decode(&committed).unwrap();
    assert_eq!(again.cells, table.cells);
    assert_eq!(table.provenance.seeds_per_cell, 8);
    assert_eq!(table.cells.len(), 12);
}
