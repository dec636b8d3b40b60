//! The FMU states one instance has handed out and not yet freed.
//!
//! An `fmi2FMUstate` from the importer is only ever used as a key into this
//! set, never dereferenced: a pointer this instance did not hand out (made
//! by another instance, already freed, or any other value) is not found and
//! is refused without its memory being read.

use ::fmi::fmi2::binding::fmi2FMUstate;
use std::collections::HashMap;

/// The live states of one instance, by the address handed to the importer.
/// Dropping the set (in `fmi2FreeInstance`) frees the states still in it.
#[derive(Debug)]
pub struct SavedStates<T> {
    live: HashMap<usize, Box<T>>,
}

impl<T> Default for SavedStates<T> {
    fn default() -> Self {
        Self {
            live: HashMap::new(),
        }
    }
}

impl<T> SavedStates<T> {
    /// Keeps `state`; the address of its box is the importer's handle, so
    /// that no two live states share one.
    pub fn insert(&mut self, state: T) -> fmi2FMUstate {
        let mut boxed = Box::new(state);
        let handle: fmi2FMUstate = std::ptr::from_mut(&mut *boxed).cast();
        self.live.insert(handle.addr(), boxed);
        handle
    }

    pub fn get(&self, handle: fmi2FMUstate) -> Result<&T, String> {
        self.live
            .get(&handle.addr())
            .map(Box::as_ref)
            .ok_or_else(|| not_live(handle))
    }

    pub fn get_mut(&mut self, handle: fmi2FMUstate) -> Result<&mut T, String> {
        self.live
            .get_mut(&handle.addr())
            .map(Box::as_mut)
            .ok_or_else(|| not_live(handle))
    }

    /// Frees the state behind `handle`.
    pub fn remove(&mut self, handle: fmi2FMUstate) -> Result<(), String> {
        self.live
            .remove(&handle.addr())
            .map(drop)
            .ok_or_else(|| not_live(handle))
    }

    /// How many states are live.
    pub fn len(&self) -> usize {
        self.live.len()
    }

    pub fn is_empty(&self) -> bool {
        self.live.is_empty()
    }
}

fn not_live(handle: fmi2FMUstate) -> String {
    if handle.is_null() {
        "FMUstate is NULL".to_owned()
    } else {
        format!(
            "FMUstate {handle:p} is not a live FMU state of this instance (made by another \
             instance, already freed, or not an FMU state); it was not used"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_handed_out_live_handles_are_found() {
        let mut states = SavedStates::default();
        let a = states.insert(1);
        let b = states.insert(2);
        assert_ne!(a, b);
        assert_eq!(states.get(a), Ok(&1));
        *states.get_mut(b).unwrap() = 3;
        assert_eq!(states.get(b), Ok(&3));
        assert!(states.get(std::ptr::null_mut()).is_err());
        let stranger: fmi2FMUstate = std::ptr::without_provenance_mut(0x1234);
        assert!(states.get(stranger).unwrap_err().contains("0x1234"));
        assert_eq!(states.remove(a), Ok(()));
        assert!(states.remove(a).is_err());
        assert!(states.get(a).is_err());
        assert_eq!(states.len(), 1);
    }
}
