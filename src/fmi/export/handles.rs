//! The live instances and FMU states behind the C handles.
//!
//! An `fmi2Component` or `fmi2FMUstate` handed to the environment is an opaque number, a key of
//! a registry, and is never dereferenced: a freed, foreign or bogus pointer is simply not found,
//! and is reported as such. Each entry is shared (`Arc`), so that `fmi2FreeInstance` while another
//! thread is inside a call on the same instance only unregisters it; the memory goes when the
//! last call returns. Keys are never reused, so a stale handle stays stale.

use std::collections::HashMap;
use std::ffi::c_void;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, LazyLock, Mutex, MutexGuard, TryLockError};

/// The next key, shared by every registry so that an instance handle is never a state handle.
static NEXT_KEY: AtomicUsize = AtomicUsize::new(1);

/// One registered value: the key of the handle owning it (0 for none) and the shared value.
type Entry<T> = (usize, Arc<Mutex<T>>);

/// A registry of live values of type `T` behind opaque handles; each entry records the key of
/// the handle it belongs to (the instance owning an FMU state).
pub struct Registry<T> {
    entries: LazyLock<Mutex<HashMap<usize, Entry<T>>>>,
}

impl<T> Default for Registry<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Handles are multiples of 16 so that they look like the aligned pointers hosts expect.
fn handle(key: usize) -> *mut c_void {
    std::ptr::without_provenance_mut(key << 4)
}

fn key(handle: *const c_void) -> usize {
    handle.addr() >> 4
}

/// Lock `m`, ignoring poisoning: every call catches panics before they unwind through a lock.
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Lock `m` unless another call holds it (calls on one instance must not overlap).
pub fn try_lock<T>(m: &Mutex<T>) -> Option<MutexGuard<'_, T>> {
    match m.try_lock() {
        Ok(guard) => Some(guard),
        Err(TryLockError::Poisoned(p)) => Some(p.into_inner()),
        Err(TryLockError::WouldBlock) => None,
    }
}

impl<T> Registry<T> {
    /// An empty registry (for a `static`).
    pub const fn new() -> Self {
        Registry {
            entries: LazyLock::new(|| Mutex::new(HashMap::new())),
        }
    }

    /// Register `value`, owned by the handle `owner` (null for none); returns its handle.
    pub fn insert(&self, value: T, owner: *const c_void) -> *mut c_void {
        let k = NEXT_KEY.fetch_add(1, Ordering::Relaxed);
        lock(&self.entries).insert(k, (key(owner), Arc::new(Mutex::new(value))));
        handle(k)
    }

    /// The live value behind `handle`, if it is one of this registry's.
    pub fn get(&self, handle: *const c_void) -> Option<Arc<Mutex<T>>> {
        lock(&self.entries)
            .get(&key(handle))
            .map(|(_, v)| Arc::clone(v))
    }

    /// Unregister `handle`; `true` if it was live.
    pub fn remove(&self, handle: *const c_void) -> bool {
        // The value is dropped after the registry's lock is released.
        let removed = lock(&self.entries).remove(&key(handle));
        removed.is_some()
    }

    /// Unregister every value owned by `owner`.
    pub fn remove_owned_by(&self, owner: *const c_void) {
        let owner = key(owner);
        let removed: Vec<_> = {
            let mut entries = lock(&self.entries);
            let keys: Vec<usize> = entries
                .iter()
                .filter(|(_, (o, _))| *o == owner)
                .map(|(k, _)| *k)
                .collect();
            keys.iter().filter_map(|k| entries.remove(k)).collect()
        };
        drop(removed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_found_until_removed_and_never_reused() {
        static R: Registry<u32> = Registry::new();
        let a = R.insert(7, std::ptr::null());
        let b = R.insert(8, a);
        assert_ne!(a, b);
        assert_eq!(*lock(&R.get(a).unwrap()), 7);
        assert!(R.get(std::ptr::without_provenance(0xdead_beef)).is_none());
        let held = R.get(b).unwrap();
        R.remove_owned_by(a);
        assert!(R.get(b).is_none());
        assert_eq!(*lock(&held), 8, "a value in use outlives its removal");
        assert!(R.remove(a));
        assert!(!R.remove(a));
        let c = R.insert(9, std::ptr::null());
        assert!(c != a && c != b);
    }
}
