//! Where a latent map comes from ([`MapSource`]): a generator (the shipped one or a weights
//! file), or the identity map. The CLI and the app both choose their map here.

use crate::latent::{IdentityMap, LatentMap};
use crate::mask::Mask;

use super::{Generator, ModelError, SceneGenerator};

/// Where the latent map comes from.
pub enum MapSource {
    /// A trained generator, conditioned on each scene.
    Generator {
        /// The generator.
        generator: Box<Generator>,
        /// What it is, for output (`the shipped generator …`, `the generator of PATH`).
        name: String,
    },
    /// `θ = denormalize(z)`, which ignores the obstacles: for tests, and the fallback when no
    /// weights load.
    Identity,
}

impl std::fmt::Debug for MapSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("MapSource").field(&self.name()).finish()
    }
}

impl MapSource {
    /// The name of [`MapSource::shipped`].
    pub const SHIPPED_NAME: &'static str = "the shipped generator (trained/generator.bpk)";

    /// The shipped generator ([`super::shipped`]).
    ///
    /// # Errors
    /// When the embedded weights do not decode.
    pub fn shipped() -> Result<Self, ModelError> {
        Ok(Self::generator(super::shipped()?, Self::SHIPPED_NAME))
    }

    /// A generator, named for output.
    pub fn generator(generator: Generator, name: impl Into<String>) -> Self {
        MapSource::Generator {
            generator: Box::new(generator),
            name: name.into(),
        }
    }

    /// What the map is, for output.
    pub fn name(&self) -> &str {
        match self {
            MapSource::Generator { name, .. } => name,
            MapSource::Identity => "the identity map θ = z (no trained generator)",
        }
    }

    /// The generator, unless this is the identity.
    pub fn model(&self) -> Option<&Generator> {
        match self {
            MapSource::Generator { generator, .. } => Some(generator),
            MapSource::Identity => None,
        }
    }

    /// The generator conditioned on `mask`, unless this is the identity.
    pub fn scene(&self, mask: &Mask) -> Option<SceneGenerator> {
        self.model().map(|g| g.scene(mask))
    }

    /// The map conditioned on `mask`.
    pub fn for_scene(&self, mask: &Mask) -> Box<dyn LatentMap> {
        match self.scene(mask) {
            Some(g) => Box::new(g),
            None => Box::new(IdentityMap),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn the_identity_ignores_the_scene_and_the_shipped_one_does_not() {
        let disk = crate::Scene::from_json(
            r#"{"version": 1, "obstacles": [{"circle": {"center": [1.2, 0.4], "radius": 0.4}}]}"#,
        )
        .expect("valid scene")
        .mask();
        let z = [DVec2::new(0.3, 0.6)];
        let id = MapSource::Identity;
        assert!(id.model().is_none());
        assert_eq!(
            id.for_scene(&disk).map(&z),
            id.for_scene(&Mask::EMPTY).map(&z)
        );
        let shipped = MapSource::shipped().expect("the shipped weights decode");
        assert_eq!(shipped.name(), MapSource::SHIPPED_NAME);
        assert_ne!(
            shipped.for_scene(&disk).map(&z),
            shipped.for_scene(&Mask::EMPTY).map(&z)
        );
    }
}
