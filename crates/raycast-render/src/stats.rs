//! Ray counters. Each render thread keeps its own [`RayStats`] and the loop merges them at the
//! end, so counting costs no synchronisation.

/// How many rays of each kind were cast.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayStats {
    /// Camera rays.
    pub primary: u64,
    /// Shadow (occlusion) rays toward lights.
    pub shadow: u64,
    /// Bounce rays after the first hit (reflection, refraction, path continuation).
    pub secondary: u64,
}

impl RayStats {
    /// Adds `other`'s counts to these.
    #[inline]
    pub const fn merge(&mut self, other: &Self) {
        self.primary += other.primary;
        self.shadow += other.shadow;
        self.secondary += other.secondary;
    }

    /// Every ray counted.
    #[inline]
    #[must_use]
    pub const fn total(&self) -> u64 {
        self.primary + self.shadow + self.secondary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_adds_each_kind() {
        let mut a = RayStats {
            primary: 1,
            shadow: 2,
            secondary: 3,
        };
        a.merge(&RayStats {
            primary: 10,
            shadow: 20,
            secondary: 30,
        });
        assert_eq!(
            (a.primary, a.shadow, a.secondary, a.total()),
            (11, 22, 33, 66)
        );
    }
}
