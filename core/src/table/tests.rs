//! Tests of the table codec: round trip, golden bytes, corruption and truncation.

use super::*;
use proptest::prelude::*;

fn hop(theta_deg: f32, speed_m_s: f32) -> Cell {
    let t = theta_deg.to_radians();
    Cell::hop(
        HopValues {
            theta_deg,
            speed_m_s,
            vx_m_s: speed_m_s * t.sin(),
            vy_m_s: speed_m_s * t.cos(),
        },
        0.8,
        0.05 * speed_m_s,
        4,
    )
}

fn sample_table() -> Table<64> {
    let axes = Axes::new(
        &[500.0, 1000.0, 2000.0],
        &[0.1, 0.4, 0.7],
        &[0.1, 0.3],
        &[1e-4],
    )
    .unwrap();
    Table::from_fn(axes, Provenance::design_defaults(), |i, p| {
        if i.omega == 0 && i.mu == 0 {
            Cell::no_hop(Validity::Stuck, 4)
        } else if i.omega == 0 && i.mu == 1 {
            let mut c = hop(5.0, 0.001);
            c.validity = Validity::Mixed;
            c.seeds_used = 2;
            c
        } else {
            hop(
                10.0 + 30.0 * p.mu + 5.0 * p.mu_r,
                1e-4 * p.omega_rad_s * (0.5 + p.mu),
            )
        }
    })
    .unwrap()
}

fn encode<const N: usize>(t: &Table<N>) -> std::vec::Vec<u8> {
    let mut buf = std::vec![0u8; t.encoded_len().unwrap()];
    let n = t.encode(&mut buf).unwrap();
    assert_eq!(n, buf.len());
    buf
}

extern crate std;

#[test]
fn round_trip_gives_the_same_table() {
    let t = sample_table();
    let bytes = encode(&t);
    assert_eq!(bytes.len(), 14 + t.encoded_len().unwrap() - 14);
    let back = Table::<64>::decode(&bytes).unwrap();
    assert_eq!(back, t);
    // Into a larger capacity as well.
    let bigger = Table::<1000>::decode(&bytes).unwrap();
    assert_eq!(bigger.cells(), t.cells());
    let h = Table::<64>::decode_header(&bytes).unwrap();
    assert!(h.crc_ok());
    assert_eq!(h.cell_count, 18);
    assert_eq!(h.encoded_len, bytes.len());
    assert_eq!(h.axes, *t.axes());
    assert_eq!(h.provenance, *t.provenance());
    // Cells are 26 bytes each.
    let header_len = format::postcard_len(&format::HeaderRef {
        axes: t.axes(),
        provenance: t.provenance(),
        cell_count: 18,
    })
    .unwrap();
    assert_eq!(bytes.len(), PREFIX_LEN + header_len + 18 * 26 + CRC_LEN);
}

#[test]
fn lookup_by_indices_follows_the_documented_order() {
    let t = sample_table();
    assert_eq!(t.cell(0, 0, 0, 0).unwrap().validity, Validity::Stuck);
    assert_eq!(t.cell(0, 1, 0, 0).unwrap().validity, Validity::Mixed);
    // omega fastest: flat 1 is (1, 0, 0, 0).
    assert_eq!(t.cells()[1], *t.cell(1, 0, 0, 0).unwrap());
    assert_eq!(t.cells()[3], *t.cell(0, 1, 0, 0).unwrap());
    assert_eq!(t.cells()[9], *t.cell(0, 0, 1, 0).unwrap());
    assert!(t.cell(3, 0, 0, 0).is_none());
    assert!(t.cell(0, 0, 0, 1).is_none());
    assert!(t.cell(usize::MAX, usize::MAX, 0, 0).is_none());
    let e = Table::<64>::empty();
    assert!(e.cell(0, 0, 0, 0).is_none());
    assert!(e.view().is_none());
    assert!(e.encoded_len().is_err());
}

fn tiny_table() -> Table<1> {
    let axes = Axes::new(&[1000.0], &[0.5], &[0.25], &[1.0]).unwrap();
    let mut engine_version = heapless::String::new();
    engine_version.push_str("v1").unwrap();
    let prov = Provenance {
        rover_side_m: 0.5,
        rover_mass_kg: 1.0,
        corner_radius_m: 0.0,
        wheel_inertia_kg_m2: 2.0,
        spin_up_s: 0.0,
        youngs_modulus_pa: 0.0,
        poisson_ratio: 0.0,
        density_kg_m3: 0.0,
        restitution: 0.5,
        mean_radius_m: 0.0,
        radius_spread: 0.0,
        bed_spheres: 300,
        bed_width_m: 1.0,
        slab_factor: 0.25,
        seeds_per_cell: 4,
        engine_version,
        scenario_hash: 0x1234,
    };
    Table::new(axes, prov, &[Cell::no_hop(Validity::Stuck, 4)]).unwrap()
}

/// The encoding of a 1-cell table, pinned byte by byte (postcard `loopback.rs` style).
#[rustfmt::skip]
const TINY_GOLDEN: [u8; 121] = [
    b'H', b'O', b'P', b'T',     // magic
    0x01, 0x00,                 // format version 1
    0x6B, 0x00, 0x00, 0x00,     // body length 107
    // header: axes, each varint length + f32 LE
    0x01, 0x00, 0x00, 0x7A, 0x44, // omega = [1000.0]
    0x01, 0x00, 0x00, 0x00, 0x3F, // mu = [0.5]
    0x01, 0x00, 0x00, 0x80, 0x3E, // mu_r = [0.25]
    0x01, 0x00, 0x00, 0x80, 0x3F, // g = [1.0]
    // provenance
    0x00, 0x00, 0x00, 0x3F,     // rover side 0.5
    0x00, 0x00, 0x80, 0x3F,     // mass 1.0
    0x00, 0x00, 0x00, 0x00,     // corner radius 0
    0x00, 0x00, 0x00, 0x40,     // wheel inertia 2.0
    0x00, 0x00, 0x00, 0x00,     // spin-up 0
    0x00, 0x00, 0x00, 0x00,     // E
    0x00, 0x00, 0x00, 0x00,     // nu
    0x00, 0x00, 0x00, 0x00,     // rho
    0x00, 0x00, 0x00, 0x3F,     // e 0.5
    0x00, 0x00, 0x00, 0x00,     // mean radius
    0x00, 0x00, 0x00, 0x00,     // radius spread
    0xAC, 0x02,                 // bed spheres 300 (varint)
    0x00, 0x00, 0x80, 0x3F,     // bed width 1.0
    0x00, 0x00, 0x80, 0x3E,     // slab factor 0.25
    0x04,                       // seeds per cell
    0x02, b'v', b'1',           // engine version "v1"
    0xB4, 0x24,                 // scenario hash 0x1234 (varint)
    0x01,                       // cell count 1 (varint)
    // cell 0: six f32 zero, seeds_used 4, validity Stuck (index 2)
    0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,  0, 0, 0, 0,
    0x04, 0x02,
    // CRC-32/ISO-HDLC of bytes 4..117, LE
    0x72, 0x68, 0x15, 0x2F,
];

#[test]
fn golden_bytes_of_a_tiny_table() {
    let t = tiny_table();
    let bytes = encode(&t);
    assert_eq!(
        CRC.checksum(&TINY_GOLDEN[4..117]).to_le_bytes(),
        TINY_GOLDEN[117..],
        "the golden CRC is the standard CRC-32 of bytes 4..117"
    );
    assert_eq!(bytes.as_slice(), TINY_GOLDEN.as_slice());
    assert_eq!(Table::<1>::decode(&TINY_GOLDEN).unwrap(), t);
}

#[test]
fn every_single_byte_change_is_refused() {
    let t = sample_table();
    let bytes = encode(&t);
    for pos in 0..bytes.len() {
        for flip in [0x01u8, 0x10, 0x80, 0xFF] {
            let mut b = bytes.clone();
            b[pos] ^= flip;
            let err = Table::<64>::decode(&b).unwrap_err();
            match pos {
                0..4 => assert_eq!(err, TableError::BadMagic, "byte {pos}"),
                4..6 => assert!(
                    matches!(err, TableError::Version { .. }),
                    "byte {pos}: {err:?}"
                ),
                6..10 => assert!(
                    matches!(
                        err,
                        TableError::Truncated { .. } | TableError::TrailingBytes { .. }
                    ),
                    "byte {pos}: {err:?}"
                ),
                _ => assert!(matches!(err, TableError::Crc { .. }), "byte {pos}: {err:?}"),
            }
        }
    }
}

#[test]
fn every_truncation_is_an_error() {
    let bytes = encode(&sample_table());
    for len in 0..bytes.len() {
        let err = Table::<64>::decode(&bytes[..len]).unwrap_err();
        assert!(
            matches!(err, TableError::Truncated { .. }),
            "length {len}: {err:?}"
        );
        assert!(Table::<64>::decode_header(&bytes[..len]).is_err());
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        Table::<64>::decode(&longer),
        Err(TableError::TrailingBytes { extra: 1 })
    );
}

#[test]
fn a_table_larger_than_the_capacity_is_too_large() {
    let bytes = encode(&sample_table());
    assert_eq!(
        Table::<17>::decode(&bytes),
        Err(TableError::TooLarge {
            needed: 18,
            capacity: 17
        })
    );
    assert!(Table::<18>::decode(&bytes).is_ok());
    let axes = sample_table().axes().clone();
    assert_eq!(
        Table::<4>::new(axes.clone(), Provenance::design_defaults(), &[]),
        Err(TableError::TooLarge {
            needed: 18,
            capacity: 4
        })
    );
    assert_eq!(
        Table::<64>::new(axes, Provenance::design_defaults(), &[hop(1.0, 1.0)]),
        Err(TableError::CellCount {
            found: 1,
            expected: 18
        })
    );
}

#[test]
fn wrong_version_and_magic_are_named() {
    let mut bytes = encode(&sample_table());
    bytes[4] = 7;
    assert_eq!(
        Table::<64>::decode(&bytes),
        Err(TableError::Version {
            found: 7,
            supported: FORMAT_VERSION
        })
    );
    bytes[0] = b'X';
    assert_eq!(Table::<64>::decode(&bytes), Err(TableError::BadMagic));
}

/// Rewrites the CRC after a deliberate edit, to reach the checks behind it.
fn reseal(bytes: &mut [u8]) {
    let n = bytes.len();
    let crc = CRC.checksum(&bytes[4..n - 4]);
    bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
}

#[test]
fn bad_cells_behind_a_valid_crc_are_refused() {
    let t = sample_table();
    let bytes = encode(&t);
    let first_cell = bytes.len() - 4 - 18 * 26;
    // Cell 4 is a hop; make its speed NaN.
    let mut b = bytes.clone();
    let at = first_cell + 4 * 26 + 4;
    b[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    reseal(&mut b);
    assert_eq!(
        Table::<64>::decode(&b),
        Err(TableError::BadCell { index: 4 })
    );
    // Unknown validity variant.
    let mut b = bytes.clone();
    b[first_cell + 25] = 99;
    reseal(&mut b);
    assert_eq!(
        Table::<64>::decode(&b),
        Err(TableError::Malformed(Part::Cells))
    );
    // A NaN in a Stuck cell is not read, and is accepted.
    let mut b = bytes.clone();
    b[first_cell..first_cell + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    reseal(&mut b);
    assert!(Table::<64>::decode(&b).is_ok());
    // Building a table with a bad hop cell is refused too.
    let mut cells = std::vec::Vec::from(t.cells());
    cells[5].theta_spread_deg = -1.0;
    assert_eq!(
        Table::<64>::new(t.axes().clone(), t.provenance().clone(), &cells),
        Err(TableError::BadCell { index: 5 })
    );
}

#[test]
fn unsorted_axes_behind_a_valid_crc_are_refused() {
    let mut bytes = encode(&tiny_table()).to_vec();
    // Make the tiny table's mu axis NaN and reseal.
    bytes[16..20].copy_from_slice(&f32::NAN.to_le_bytes());
    reseal(&mut bytes);
    assert_eq!(
        Table::<1>::decode(&bytes),
        Err(TableError::BadAxes(AxesError::NonFinite(Axis::Mu)))
    );
    // Cell count in the header (last header byte) disagreeing with the axes.
    let mut bytes = encode(&tiny_table()).to_vec();
    bytes[90] = 2;
    reseal(&mut bytes);
    assert_eq!(
        Table::<1>::decode(&bytes),
        Err(TableError::CellCount {
            found: 2,
            expected: 1
        })
    );
}

#[test]
fn overlong_varints_behind_a_valid_crc_are_refused() {
    // The fuzzer's find: the g axis length 1 written as the overlong varint 0x81 0x00.
    let mut b = std::vec::Vec::from(&TINY_GOLDEN[..117]);
    b.insert(25, 0x81);
    b[26] = 0x00;
    b[6] += 1;
    b.extend_from_slice(&[0; 4]);
    reseal(&mut b);
    assert_eq!(
        Table::<1>::decode(&b),
        Err(TableError::Malformed(Part::Header))
    );
    // The Stuck validity of the cell as 0x82 0x00.
    let mut b = std::vec::Vec::from(&TINY_GOLDEN[..117]);
    b[116] = 0x82;
    b.push(0x00);
    b[6] += 1;
    b.extend_from_slice(&[0; 4]);
    reseal(&mut b);
    assert_eq!(
        Table::<1>::decode(&b),
        Err(TableError::Malformed(Part::Cells))
    );
}

#[test]
fn decode_into_leaves_the_table_unchanged_on_error() {
    let good = sample_table();
    let mut t = good.clone();
    let mut bad = encode(&good);
    let n = bad.len();
    bad[n - 30] ^= 1;
    assert!(t.decode_into(&bad).is_err());
    assert_eq!(t, good);
    let mut slot = Table::<64>::empty();
    slot.decode_into(&encode(&good)).unwrap();
    assert_eq!(slot, good);
}

#[test]
fn encode_into_a_short_buffer_is_an_error() {
    let t = sample_table();
    let need = t.encoded_len().unwrap();
    for len in [0, 5, 10, need / 2, need - 1] {
        let mut buf = std::vec![0u8; len];
        assert_eq!(
            t.encode(&mut buf),
            Err(TableError::BufferTooSmall {
                needed: need as u32,
                available: len as u32
            })
        );
    }
    let mut buf = std::vec![0u8; need + 10];
    assert_eq!(t.encode(&mut buf), Ok(need));
}

fn arb_axis(lo: f32, max_len: usize) -> impl Strategy<Value = std::vec::Vec<f32>> {
    proptest::collection::vec(0.01f32..10.0, 1..=max_len).prop_map(move |steps| {
        let mut x = lo;
        steps
            .iter()
            .map(|s| {
                x += s;
                x
            })
            .collect()
    })
}

fn arb_cell() -> impl Strategy<Value = Cell> {
    (
        -80.0f32..80.0,
        0.0f32..5.0,
        -5.0f32..5.0,
        0.0f32..5.0,
        0u8..6,
        1u8..=255,
    )
        .prop_map(|(th, v, vx, vy, kind, seeds)| {
            let validity = [
                Validity::Hop,
                Validity::Mixed,
                Validity::Stuck,
                Validity::Timeout,
                Validity::NumericalFailure,
                Validity::NotComputed,
            ][kind as usize];
            if validity.has_values() {
                let mut c = Cell::hop(
                    HopValues {
                        theta_deg: th,
                        speed_m_s: v,
                        vx_m_s: vx,
                        vy_m_s: vy,
                    },
                    v * 0.1,
                    v * 0.2,
                    seeds,
                );
                c.validity = validity;
                c
            } else {
                Cell::no_hop(validity, seeds)
            }
        })
}

fn arb_table() -> impl Strategy<Value = Table<256>> {
    (
        arb_axis(0.0, 4),
        arb_axis(-0.01, 4),
        arb_axis(-0.01, 4),
        arb_axis(0.0, 2),
    )
        .prop_flat_map(|(o, m, r, g)| {
            let n = o.len() * m.len() * r.len() * g.len();
            (
                Just((o, m, r, g)),
                proptest::collection::vec(arb_cell(), n),
                any::<u64>(),
            )
        })
        .prop_map(|((o, m, r, g), cells, hash)| {
            let axes = Axes::new(&o, &m, &r, &g).unwrap();
            let mut prov = Provenance::design_defaults();
            prov.scenario_hash = hash;
            Table::new(axes, prov, &cells).unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_tables_round_trip(t in arb_table()) {
        let bytes = encode(&t);
        prop_assert_eq!(Table::<256>::decode(&bytes).unwrap(), t);
    }

    #[test]
    fn flips_and_truncations_never_panic(
        t in arb_table(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), 1u8..=255), 1..6),
        cut in any::<prop::sample::Index>(),
    ) {
        let bytes = encode(&t);
        let mut b = bytes.clone();
        for (i, x) in &flips {
            let at = i.index(b.len());
            b[at] ^= x;
        }
        let changed = b != bytes;
        let r = Table::<256>::decode(&b);
        if changed {
            prop_assert!(r.is_err(), "a changed table decoded: {:?}", flips);
        }
        let _ = Table::<256>::decode_header(&b);
        let len = cut.index(b.len());
        prop_assert!(Table::<256>::decode(&b[..len]).is_err());
        let _ = Table::<4>::decode(&b);
    }

    #[test]
    fn arbitrary_bytes_never_panic(mut b in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = Table::<64>::decode(&b);
        // With a valid prefix, to reach the postcard stages.
        if b.len() >= 14 {
            b[..4].copy_from_slice(&MAGIC);
            b[4..6].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
            let l = (b.len() - 14) as u32;
            b[6..10].copy_from_slice(&l.to_le_bytes());
            reseal(&mut b);
            let _ = Table::<64>::decode(&b);
            let _ = Table::<64>::decode_header(&b);
        }
    }
}

#[test]
fn lent_cells_decode_and_encode_as_the_inline_table_does() {
    let t = sample_table();
    let bytes = encode(&t);
    // Encoding from the parts gives the inline table's bytes.
    let mut again =
        std::vec![0u8; super::encoded_len(t.axes(), t.provenance(), t.cells()).unwrap()];
    let n = super::encode(t.axes(), t.provenance(), t.cells(), &mut again).unwrap();
    assert_eq!(&again[..n], &bytes[..]);
    // Decoding into a longer lent slice fills its front and leaves the rest.
    let filler = Cell::NOT_COMPUTED;
    let mut cells = std::vec![filler; 20];
    let d = super::decode(&bytes, &mut cells).unwrap();
    assert_eq!(d.cells, 18);
    assert_eq!(&cells[..18], t.cells());
    assert_eq!(cells[18], filler);
    assert_eq!(&d.axes, t.axes());
    assert_eq!(&d.provenance, t.provenance());
    let view = TableView::new(&d.axes, &d.provenance, &cells[..d.cells]).unwrap();
    assert_eq!(Some(view), t.view());
    // Too few cells: refused, and the slice is untouched.
    let mut short = std::vec![filler; 17];
    assert_eq!(
        super::decode(&bytes, &mut short),
        Err(TableError::TooLarge {
            needed: 18,
            capacity: 17
        })
    );
    assert!(short.iter().all(|c| *c == filler));
    // A corrupted cell is refused before any cell is written.
    let mut bad = bytes.clone();
    let last = bad.len() - CRC_LEN - 1;
    bad[last] ^= 0x55;
    reseal(&mut bad);
    let mut cells = std::vec![filler; 18];
    assert!(super::decode(&bad, &mut cells).is_err());
    assert!(cells.iter().all(|c| *c == filler));
    // A view needs one cell per grid point.
    assert!(TableView::new(&d.axes, &d.provenance, &t.cells()[..17]).is_err());
    assert!(TableView::new(&d.axes, &d.provenance, &[]).is_err());
}
