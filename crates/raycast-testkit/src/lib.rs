//! raycast-testkit (being written).
