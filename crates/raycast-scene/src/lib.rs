//! raycast-scene (being written).
