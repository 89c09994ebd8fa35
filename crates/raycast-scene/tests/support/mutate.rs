//! Random edits of a scene file's bytes, for the tests that random mutations of valid
//! scenes never panic the loader: delete a short run, insert one of the format's pieces,
//! or replace a byte.

use proptest::prelude::*;

/// One edit: at a byte position (taken modulo the text's length when applied).
#[derive(Clone, Debug)]
pub enum Edit {
    /// Delete up to 15 bytes.
    Delete(usize, usize),
    /// Insert one of the pieces.
    Insert(usize, usize),
    /// Replace one byte.
    Replace(usize, u8),
}

/// `text` with `edits` applied in order, inserting from `pieces`.
pub fn apply(text: &str, edits: &[Edit], pieces: &[&str]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let n = b.len().max(1);
        match *e {
            Edit::Delete(at, len) => {
                let at = (at % n).min(b.len());
                let end = (at + len % 16).min(b.len());
                b.drain(at..end);
            }
            Edit::Insert(at, piece) => {
                let at = (at % n).min(b.len());
                b.splice(at..at, pieces[piece % pieces.len()].bytes());
            }
            Edit::Replace(at, byte) => {
                if !b.is_empty() {
                    let at = at % b.len();
                    b[at] = byte;
                }
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Any edit.
pub fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(a, l)| Edit::Delete(a, l)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, p)| Edit::Insert(a, p)),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Replace(a, b)),
    ]
}
