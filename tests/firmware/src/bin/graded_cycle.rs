//! The hop cycle (`hop_firmware::cycle`) on the graded patch, planned from the table of
//! the full 16 081-sphere bed (`tables/paper_quick_4seeds`, `scenario::FULL_BED_TABLE`):
//! the onboard learner as a rover would fly it. The ground is the graded bed fixture
//! (sand μ 0.5, `scenario::GRADED_MU`, unknown to the planner, which starts from
//! μ = 0.3 ± 0.2). Four graded hops are 2.5·10¹¹ instructions: a benchmark, not part of
//! the test suite (`qemu_graded_cycle_matches_host`, ignored).
#![no_std]
#![no_main]

use hop_firmware::scenario;

hop_firmware::cycle_firmware!(
    "graded_cycle",
    hop_core::onboard::GradedPatchWorld,
    scenario::FULL_BED_TABLE,
    scenario::GRADED_BED
);
