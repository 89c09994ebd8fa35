//! raycast-render (being written).
