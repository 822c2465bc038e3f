//! What the FMI 2 and FMI 3 glue share at the C edge: the panic boundary, the registry of
//! live instances, pointer and array checks, C strings. All `unsafe` of the crate is here and
//! in the glue modules, each block with its justification.

use crate::instance::{FmuModel, Instance, Snapshot, Status};
use std::collections::BTreeSet;
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Mutex, RwLock};

/// Gives an exported function its panic boundary: the body runs under `catch_unwind` and a
/// panic becomes `$fallback` (the function's error value), so no unwinding crosses into C.
///
/// ```ignore
/// ffi_fn! { fn fmi2Terminate(c: *mut c_void) -> c_int { fmi2::terminate::<M>(c) } ?= FMI2_ERROR }
/// ```
#[macro_export]
#[doc(hidden)]
macro_rules! ffi_fn {
    ($(#[$meta:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty $body:block ?= $fallback:expr) => {
        $(#[$meta])*
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
            match ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(|| $body)) {
                Ok(value) => value,
                Err(_) => $fallback,
            }
        }
    };
    ($(#[$meta:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$meta])*
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) {
            let _ = ::std::panic::catch_unwind(::std::panic::AssertUnwindSafe(|| $body));
        }
    };
}

/// An instance as the host sees it: a pointer to this, created by `Box::into_raw`.
pub struct Handle<M: FmuModel> {
    pub inner: Mutex<Slot<M>>,
}

/// The instance and the FMU states it has handed out (freed with it, so none can leak).
pub struct Slot<M: FmuModel> {
    pub instance: Instance<M>,
    /// Addresses of the boxed [`Snapshot`]s handed out by GetFMUState / DeserializeFMUState.
    pub states: BTreeSet<usize>,
    /// The strings of the last GetString call: FMI lets the host read them until the next call.
    pub strings: Vec<std::ffi::CString>,
}

impl<M: FmuModel> Slot<M> {
    /// Hands a snapshot to the host as an opaque pointer, remembered so that it can be checked
    /// when it comes back and freed with the instance.
    pub fn give_state(&mut self, snapshot: Snapshot<M>) -> *mut c_void {
        let ptr = Box::into_raw(Box::new(snapshot)) as *mut c_void;
        self.states.insert(ptr as usize);
        ptr
    }

    /// The snapshot behind a pointer this instance handed out, or an error naming the call.
    pub fn state(&self, call: &str, ptr: *mut c_void) -> Result<&Snapshot<M>, Status> {
        if !self.states.contains(&(ptr as usize)) {
            return Err(self.instance.fail(
                Status::Error,
                &format!(
                    "{call}: {ptr:?} is not an FMU state of this instance (NULL, freed or foreign)"
                ),
            ));
        }
        // SAFETY: the address is in `states`, so it came from `give_state` (Box::into_raw of a
        // Snapshot<M>) and has not been freed (freeing removes it first).
        Ok(unsafe { &*(ptr as *const Snapshot<M>) })
    }

    /// Frees a snapshot handed out by this instance.
    pub fn free_state(&mut self, call: &str, ptr: *mut c_void) -> Status {
        if ptr.is_null() {
            return Status::Ok; // freeing NULL is allowed and does nothing
        }
        if !self.states.remove(&(ptr as usize)) {
            return self.instance.fail(
                Status::Error,
                &format!("{call}: {ptr:?} is not an FMU state of this instance (already freed or foreign)"),
            );
        }
        // SAFETY: as in `state`; removed from `states` just now, so this is its only release.
        drop(unsafe { Box::from_raw(ptr as *mut Snapshot<M>) });
        Status::Ok
    }
}

/// Addresses of the live handles of this process. A call with any other pointer (NULL, freed,
/// foreign) is refused instead of dereferenced.
static LIVE: RwLock<BTreeSet<usize>> = RwLock::new(BTreeSet::new());

/// Boxes an instance and registers it; returns the pointer for the host.
pub fn register<M: FmuModel>(instance: Instance<M>) -> *mut c_void {
    let handle = Box::new(Handle::<M> {
        inner: Mutex::new(Slot {
            instance,
            states: BTreeSet::new(),
            strings: Vec::new(),
        }),
    });
    let ptr = Box::into_raw(handle) as *mut c_void;
    LIVE.write()
        .unwrap_or_else(|e| e.into_inner())
        .insert(ptr as usize);
    ptr
}

/// Unregisters and drops a handle with its FMU states. Returns false for a pointer that is not
/// a live handle (already freed, NULL or foreign): nothing is touched then.
pub fn unregister<M: FmuModel>(ptr: *mut c_void) -> bool {
    let mut live = LIVE.write().unwrap_or_else(|e| e.into_inner());
    if !live.remove(&(ptr as usize)) {
        return false;
    }
    // SAFETY: the pointer was registered by `register` from `Box::into_raw` of this exact type
    // and has just been removed from the registry under its write lock, so no other call can be
    // using it and this is its only release.
    let handle = unsafe { Box::from_raw(ptr as *mut Handle<M>) };
    let mut slot = handle.inner.into_inner().unwrap_or_else(|e| e.into_inner());
    let states: Vec<usize> = slot.states.iter().copied().collect();
    for state in states {
        slot.free_state("FreeInstance", state as *mut c_void);
    }
    true
}

/// Runs `f` on the live instance behind `ptr`; `refused` is returned for a pointer that is not
/// a live handle, or when another thread is inside a call on the same instance. A panic inside
/// `f` is logged through the host's logger, puts the instance in the error state and returns
/// `panicked`.
pub fn with_slot<M: FmuModel, R>(
    ptr: *mut c_void,
    call: &str,
    refused: R,
    panicked: R,
    f: impl FnOnce(&mut Slot<M>) -> R,
) -> R {
    let live = LIVE.read().unwrap_or_else(|e| e.into_inner());
    if ptr.is_null() || !live.contains(&(ptr as usize)) {
        eprintln!("{call}: {ptr:?} is not a live instance of this FMU (NULL, freed or foreign); call refused");
        return refused;
    }
    // SAFETY: registered pointers come from `register` (Box::into_raw of this type) and stay
    // valid while registered; the registry's read lock, held until the end of this function,
    // keeps `unregister` from freeing it meanwhile.
    let handle = unsafe { &*(ptr as *const Handle<M>) };
    let mut slot = match handle.inner.try_lock() {
        Ok(slot) => slot,
        Err(std::sync::TryLockError::Poisoned(poisoned)) => {
            handle.inner.clear_poison();
            poisoned.into_inner()
        }
        Err(std::sync::TryLockError::WouldBlock) => {
            eprintln!("{call}: another thread is inside a call on this instance; call refused");
            return refused;
        }
    };
    match catch_unwind(AssertUnwindSafe(|| f(&mut slot))) {
        Ok(value) => value,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            slot.instance.mark_failed(&format!(
                "{call}: internal error ({what}); the instance must be reset"
            ));
            panicked
        }
    }
}

/// Views a C array of `n` elements; `n = 0` needs no pointer. A NULL pointer with n > 0 is
/// refused with a logged error naming the argument.
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` valid, initialised elements that outlive the call.
pub unsafe fn array<'a, T, M: FmuModel>(
    instance: &Instance<M>,
    call: &str,
    what: &str,
    ptr: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(instance.fail(
            Status::Error,
            &format!("{call}: {what} is NULL but {n} elements were announced"),
        ));
    }
    if !ptr.is_aligned() {
        return Err(instance.fail(Status::Error, &format!("{call}: {what} is not aligned")));
    }
    // SAFETY: non-NULL and aligned (checked above); the caller guarantees n valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// Mutable counterpart of [`array`].
///
/// # Safety
/// If non-NULL, `ptr` must point to `n` writable elements that outlive the call.
pub unsafe fn array_mut<'a, T, M: FmuModel>(
    instance: &Instance<M>,
    call: &str,
    what: &str,
    ptr: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(instance.fail(
            Status::Error,
            &format!("{call}: {what} is NULL but {n} elements were announced"),
        ));
    }
    if !ptr.is_aligned() {
        return Err(instance.fail(Status::Error, &format!("{call}: {what} is not aligned")));
    }
    // SAFETY: non-NULL and aligned (checked above); the caller guarantees n writable elements.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// Reads a C string; NULL gives `None`, invalid UTF-8 is replaced.
///
/// # Safety
/// If non-NULL, `ptr` must point to a NUL-terminated string.
pub unsafe fn string(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's guarantee.
    Some(
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned(),
    )
}

/// Logger text for hosts that treat the message as a printf format (FMI 2 loggers are
/// variadic): `%` is written as `%%`... which non-formatting hosts would show doubled, so it is
/// spelt out instead.
pub fn log_text(s: &str) -> std::ffi::CString {
    let cleaned = s.replace('%', " percent").replace('\0', " ");
    std::ffi::CString::new(cleaned).expect("NULs removed")
}

/// The directory an FMI resource location names (a `file:` URI in FMI 2, a path in FMI 3).
/// `Ok(None)` when none was given; an error, for a warning, when it is not a readable directory.
pub fn resource_dir(location: Option<&str>) -> Result<Option<std::path::PathBuf>, String> {
    let Some(location) = location else {
        return Ok(None);
    };
    let path = location
        .strip_prefix("file://")
        .map(|rest| rest.strip_prefix("localhost").unwrap_or(rest))
        .or_else(|| location.strip_prefix("file:"))
        .unwrap_or(location);
    let path = std::path::PathBuf::from(percent_decode(path));
    if std::fs::read_dir(&path).is_ok() {
        Ok(Some(path))
    } else {
        Err(format!(
            "resource location {location:?} is not a readable directory; the model continues \
             without resources"
        ))
    }
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = |b: u8| (b as char).to_digit(16);
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// A raw pointer that the host guarantees to be usable from the instance's threads (its
/// logger's environment), so that the logger closure can be `Send`.
#[derive(Clone, Copy)]
pub struct HostPtr(pub *mut c_void);
// SAFETY: FMI lets an instance be called from any one thread at a time, and the host's
// environment pointer is only handed back to the host's own logger.
unsafe impl Send for HostPtr {}
