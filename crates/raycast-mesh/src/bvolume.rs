//! Bounding volumes other than boxes (being written).
