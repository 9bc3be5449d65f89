//! Fuzzes the saved-bed loader (`hop_core::bed::load`): any byte string must load or fail
//! with a typed error, never panic, in a world too small for most inputs (capacity errors)
//! and in f32 from f64 bytes (the firmware's conversion). A bed that loads must save back
//! to bytes that load to the same world digest.
#![no_main]

use hop_core::World;
use hop_core::bed::{load, load_converted, save};
use libfuzzer_sys::fuzz_target;

type Small = World<f64, 64, 4, 256>;
type SmallF32 = World<f32, 64, 4, 256>;

fuzz_target!(|data: &[u8]| {
    let mut w: Box<Small> = Box::new(Small::new());
    if let Ok(cfg) = load(&mut *w, data) {
        let mut buf = vec![0u8; data.len() + 4096];
        let n = save(&*w, &cfg, &mut buf).expect("a loaded bed saves");
        let mut v: Box<Small> = Box::new(Small::new());
        load(&mut *v, &buf[..n]).expect("a saved bed loads");
        assert_eq!(v.digest(), w.digest(), "save → load must give the same world");
    }
    let mut f: Box<SmallF32> = Box::new(SmallF32::new());
    let _ = load_converted::<f64, f32, 64, 4, 256, 64>(&mut *f, data);
});
