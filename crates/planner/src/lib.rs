//! The existence-aware motion planner of `planner.md` on clarabel: plans A, B, C and Z.
