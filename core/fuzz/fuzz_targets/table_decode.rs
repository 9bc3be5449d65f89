//! Fuzzes the table decoder: any byte string must decode or fail with a typed error,
//! never panic. Inputs whose framing is repaired (magic, version, length, CRC) reach the
//! postcard header and cell stages too. Accepted tables must re-encode to the same bytes,
//! and the decoder into lent cells must agree with the inline table's.
#![no_main]

use hop_core::table::{CRC, Cell, FORMAT_VERSION, MAGIC, Table, decode, encode};
use libfuzzer_sys::fuzz_target;

fn check(bytes: &[u8]) {
    let _ = Table::<64>::decode_header(bytes);
    let _ = Table::<4>::decode(bytes);
    let mut lent = [Cell::NOT_COMPUTED; 64];
    let from_lent = decode(bytes, &mut lent);
    match Table::<64>::decode(bytes) {
        Ok(t) => {
            let mut buf = [0u8; 8192];
            let n = t.encode(&mut buf).expect("a decoded table encodes");
            assert_eq!(&buf[..n], bytes, "decode → encode must give the same bytes");
            let d = from_lent.expect("the lent decoder accepts what the table accepts");
            // Cells may hold NaN spreads: compare their encoding, not `==`.
            let mut again = [0u8; 8192];
            let m = encode(&d.axes, &d.provenance, &lent[..d.cells], &mut again)
                .expect("lent cells encode");
            assert_eq!(&again[..m], bytes, "the lent decoder gives the same table");
        }
        Err(e) => assert_eq!(from_lent.err(), Some(e), "both decoders give the same error"),
    }
}

fuzz_target!(|data: &[u8]| {
    check(data);
    // Repair the framing so that the fuzzer explores the postcard stages.
    if data.len() <= 4096 {
        let mut b = Vec::with_capacity(data.len() + 14);
        b.extend_from_slice(&MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&(data.len() as u32).to_le_bytes());
        b.extend_from_slice(data);
        let crc = CRC.checksum(&b[4..]);
        b.extend_from_slice(&crc.to_le_bytes());
        check(&b);
    }
});
