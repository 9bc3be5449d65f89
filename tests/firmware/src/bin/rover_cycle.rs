//! Example of hop-core in rover flight software: the table in flash (`include_bytes!`),
//! table, planner cycle and patch world in statics (no allocator), and the hop cycle
//! (`hop_firmware::cycle`) on the reduced patch.
//!
//! The torquer and the observation are `hop_core::onboard::PatchRover`: commanding ω runs
//! the reduced DEM patch on a settled bed whose sand μ (0.6, `scenario::PATCH_TRUE_MU`)
//! the planner does not know; it starts from μ = 0.3 ± 0.2, with the table built on the
//! same reduced patch (`scenario::PATCH_TABLE`).
#![no_std]
#![no_main]

use hop_firmware::scenario;

hop_firmware::cycle_firmware!(
    "rover_cycle",
    hop_core::onboard::PatchWorld,
    scenario::PATCH_TABLE,
    scenario::PATCH_BED
);
