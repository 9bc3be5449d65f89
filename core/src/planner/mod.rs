//! Onboard hop planner.
