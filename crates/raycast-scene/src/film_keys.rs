//! The reconstruction keys of `[render]`: `filter = "box" | "gaussian"`, mapped to
//! [`raycast_render::Filter`].

use raycast_render::Filter;
use serde::Deserialize;

/// `[render] filter`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterName {
    /// Box filter (the default).
    #[default]
    Box,
    /// Truncated Gaussian.
    Gaussian,
}

impl From<FilterName> for Filter {
    fn from(f: FilterName) -> Self {
        match f {
            FilterName::Box => Self::Box,
            FilterName::Gaussian => Self::Gaussian,
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::Scene;
    use raycast_render::Filter;
    use std::path::Path;

    const CAMERA: &str = "[camera]\neye = [0, 1, 5]\nlook_at = [0, 0, 0]\n";

    #[test]
    fn the_filter_key_reaches_the_render_settings() {
        let parse =
            |extra: &str| Scene::parse(&format!("{CAMERA}{extra}"), "f.toml", Path::new("."));
        let default = parse("").unwrap();
        assert_eq!(default.render_settings().filter, Filter::Box);
        let g = parse("[render]\nfilter = \"gaussian\"\n").unwrap();
        assert_eq!(g.film.filter, Filter::Gaussian);
        assert_eq!(g.render_settings().filter, Filter::Gaussian);
        let b = parse("[render]\nfilter = \"box\"\n").unwrap();
        assert_eq!(b.render_settings().filter, Filter::Box);
        let e = parse("[render]\nfilter = \"mitchell\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("f.toml:5:10: key `render.filter`") && e.contains("`gaussian`"),
            "{e}"
        );
    }
}
