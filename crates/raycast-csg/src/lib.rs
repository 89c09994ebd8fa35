//! `raycast-csg` will own constructive solid geometry: union, intersection and difference of
//! closed solids, nested to any depth, by merging the sorted boundary-crossing lists that
//! every closed [`raycast_core::Intersect`] shape reports (Roth 1982). It depends on
//! `raycast-core` only. Not built yet: see `ROADMAP.md` in the shared notes.
