//! What a shape kind is to the compiler: a struct of its own keys (serde, unknown keys
//! rejected) that implements [`ShapeSpec`], registered by one [`Kind::of`] line in
//! `crate::desc::SHAPES`. The struct is decoded from the object's table without the keys
//! every object takes (`shape`, `material`, `transform`, `accuracy`), so a mistake lists
//! the kind's own keys; the same decoded value then builds the object and the materials its
//! file gives its parts (what light sampling aims at when it emits is the built object's:
//! see [`crate::WorldBuilder`]).

use crate::SceneError;
use crate::ctx::{Ctx, Parts};
use crate::geometry::Object;
use crate::tree::{At, DeError, Node};
use raycast_core::{Accuracy, Transform};
use raycast_shapes::ShapeError;
use std::ops::Range;

/// The keys every object takes besides its kind's (`instance` objects and CSG nodes have
/// their own sets).
pub(crate) const COMMON: &[&str] = &["shape", "material", "transform", "accuracy"];

/// Where a shape's keys were read: its key path and table (for the bytes of each key).
pub(crate) struct Site<'s> {
    /// `object[2]`, `group[0].objects[1]`, `object[0].left`.
    pub at: &'s str,
    /// The object's table.
    pub node: &'s Node<'s>,
}

impl Site<'_> {
    /// The key path of key `name`.
    pub fn key(&self, name: &str) -> String {
        format!("{}.{name}", self.at)
    }

    /// The bytes of the object's table.
    pub fn span(&self) -> Range<usize> {
        self.node.span.clone()
    }

    /// The bytes of the `shape` value.
    pub fn shape_span(&self) -> Range<usize> {
        self.node
            .get("shape")
            .map_or(self.span(), |n| n.span.clone())
    }

    /// The bytes of key `name`'s value, when the object has it.
    pub fn value_span(&self, name: &str) -> Option<Range<usize>> {
        self.node.get(name).map(|n| n.span.clone())
    }

    /// A constructor's error, pointed at the key it names (`` `radius` must be > 0 ``), or
    /// for an expression at the key holding that expression, else at `shape`.
    pub fn shape_error(&self, cx: &Ctx<'_>, e: &ShapeError) -> SceneError {
        if let Some(name) = e.parameter()
            && let Some(span) = self.value_span(name)
        {
            return cx.err(span, self.key(name), e.problem());
        }
        if let ShapeError::Expression { expr, .. } = e {
            let holder = (self.node.table().unwrap_or(&[]).iter())
                .filter(|entry| !COMMON.contains(&entry.key.as_ref()))
                .find(|entry| entry.value.as_str() == Some(expr.as_str()));
            if let Some(entry) = holder {
                return cx.err(
                    entry.value.span.clone(),
                    self.key(&entry.key),
                    e.to_string(),
                );
            }
        }
        cx.err(self.shape_span(), self.key("shape"), e.to_string())
    }
}

/// One shape kind's keys, decoded: builds the object.
pub(crate) trait ShapeSpec {
    /// Builds the object at `site` with preset `acc`, placed by `xf`, and the materials
    /// its file gives its parts (empty for all but meshes).
    fn build(
        &self,
        cx: &mut Ctx<'_>,
        site: &Site<'_>,
        acc: Accuracy,
        xf: Option<Transform>,
    ) -> Result<(Object, Parts), SceneError>;

    /// The crate feature objects of this kind need (`raycast info`, `Scene::features`).
    fn feature(&self) -> &'static str {
        "shapes"
    }

    /// An `accuracy` name of this kind's own besides the presets (a mesh's
    /// `"watertight"`).
    fn accuracy_alias(&self, _name: &str) -> Option<Accuracy> {
        None
    }
}

/// Decodes one kind's struct from an object's table (at `at`).
pub(crate) type Decode = fn(&Node<'_>, &At<'_>) -> Result<Box<dyn ShapeSpec>, DeError>;

/// A registered shape kind: its `shape` name, its decoder, its keys.
pub(crate) struct Kind {
    pub name: &'static str,
    pub decode: Decode,
    pub keys: fn() -> &'static [&'static str],
}

impl Kind {
    /// The kind named `name` whose keys are `T`'s fields.
    pub const fn of<T>(name: &'static str) -> Self
    where
        T: ShapeSpec + serde::de::DeserializeOwned + 'static,
    {
        Self {
            name,
            decode: decode::<T>,
            keys: crate::tree::fields_of::<T>,
        }
    }
}

fn decode<T>(node: &Node<'_>, at: &At<'_>) -> Result<Box<dyn ShapeSpec>, DeError>
where
    T: ShapeSpec + serde::de::DeserializeOwned + 'static,
{
    Ok(Box::new(crate::tree::decode_without::<T>(
        node, at, COMMON,
    )?))
}
