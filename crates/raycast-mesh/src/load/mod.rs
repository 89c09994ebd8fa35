//! Mesh file loaders (being written).
