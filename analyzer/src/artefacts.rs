//! What folds leave besides rows ([`crate::fold::Findings::artefacts`], carried by the report):
//! one value per type, shared by the report's clones. The replay's [`crate::trace::Trace`] is
//! one; a user's fold may leave its own.

use std::any::{Any, TypeId};
use std::collections::BTreeMap;
use std::sync::Arc;

/// What folds left besides rows: one value per type.
#[derive(Clone, Default)]
pub struct Artefacts(BTreeMap<TypeId, Arc<dyn Any + Send + Sync>>);

impl Artefacts {
    /// Keeps `value`, replacing one of its type.
    pub fn insert<T: Any + Send + Sync>(&mut self, value: T) {
        self.0.insert(TypeId::of::<T>(), Arc::new(value));
    }

    /// The value of type `T`, if a fold left one.
    pub fn get<T: Any + Send + Sync>(&self) -> Option<&T> {
        self.0.get(&TypeId::of::<T>())?.downcast_ref()
    }
}

impl std::fmt::Debug for Artefacts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Artefacts({} kept)", self.0.len())
    }
}
