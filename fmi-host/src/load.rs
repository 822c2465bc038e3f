//! What the two APIs' loaders share: opening the library, resolving one symbol, the error that
//! names the library and the symbol, and the macro that makes a struct of functions and its
//! loader from one list of (field, type, symbol).

use libloading::Library;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Why a library could not be loaded: the path, the API ("FMI 2", "FMI 3"), and the symbol
/// that is missing if the library itself opened.
#[derive(Debug)]
pub struct LoadError {
    pub path: PathBuf,
    pub api: &'static str,
    pub symbol: Option<&'static str>,
    pub cause: libloading::Error,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.symbol {
            Some(symbol) => write!(
                f,
                "{} has no {} function {symbol}: {}",
                self.path.display(),
                self.api,
                self.cause
            ),
            None => write!(f, "cannot load {}: {}", self.path.display(), self.cause),
        }
    }
}

impl std::error::Error for LoadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.cause)
    }
}

/// Opens the shared library at `path`.
///
/// # Safety
/// Loading runs the library's initialisers (see the loaders' contracts).
pub(crate) unsafe fn open(path: &Path, api: &'static str) -> Result<Arc<Library>, LoadError> {
    // SAFETY: the caller's contract.
    unsafe { Library::new(path) }
        .map(Arc::new)
        .map_err(|cause| LoadError {
            path: path.to_owned(),
            api,
            symbol: None,
            cause,
        })
}

/// The function of `symbol` in `library` (loaded from `path`), as a `T`.
///
/// # Safety
/// `T` must be the C signature of that function.
pub(crate) unsafe fn resolve<T: Copy>(
    library: &Library,
    path: &Path,
    api: &'static str,
    symbol: &'static str,
) -> Result<T, LoadError> {
    let name = format!("{symbol}\0");
    // SAFETY: the caller's contract: `T` is the function's signature.
    unsafe { library.get::<T>(name.as_bytes()) }
        .map(|f| *f)
        .map_err(|cause| LoadError {
            path: path.to_owned(),
            api,
            symbol: Some(symbol),
            cause,
        })
}

/// The struct of one API's functions and its loaders, from one list of (field, type, symbol):
/// `load(path)` opens the library, `from_library` resolves from one already open (the C-ABI
/// tests take both APIs from one binary), `library()` hands it on. The struct holds the
/// library, so that the pointers stay valid as long as it lives.
macro_rules! functions {
    (
        $(#[$meta:meta])*
        $name:ident, $api:literal, $header:literal,
        { $($field:ident: $type:ty = $symbol:literal,)* }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(#[doc = concat!("`", $symbol, "`")] pub $field: $type,)*
            library: std::sync::Arc<libloading::Library>,
        }

        impl $name {
            #[doc = concat!(
                "Loads the shared library at `path` and resolves every ", $api, " function; ",
                "the error names the library and the first missing symbol.\n\n# Safety\n",
                "Loading runs the library's initialisers, and the functions are called through ",
                "the signatures of this module (", $header, "): `path` must be an ", $api,
                " FMU's binary (the project's own cdylib, whose initialisers are Rust statics only)."
            )]
            pub unsafe fn load(path: &std::path::Path) -> Result<$name, $crate::LoadError> {
                // SAFETY: the caller's contract.
                let library = unsafe { $crate::load::open(path, $api) }?;
                // SAFETY: the caller's contract.
                unsafe { $name::from_library(library, path) }
            }

            #[doc = concat!(
                "Resolves every ", $api, " function from `library`, already loaded from `path` ",
                "(which the error names); the value keeps the library loaded.\n\n# Safety\n",
                "The functions are called through the signatures of this module (", $header,
                "): `library` must be an ", $api, " FMU's binary."
            )]
            pub unsafe fn from_library(
                library: std::sync::Arc<libloading::Library>,
                path: &std::path::Path,
            ) -> Result<$name, $crate::LoadError> {
                Ok($name {
                    // SAFETY: each field's type is the C signature of its symbol (the header
                    // named above).
                    $($field: unsafe { $crate::load::resolve(&library, path, $api, $symbol)? },)*
                    library,
                })
            }

            /// The loaded library, for a host that resolves more from it (the other API of
            /// the same binary: `from_library(x.library().clone(), path)`).
            pub fn library(&self) -> &std::sync::Arc<libloading::Library> {
                &self.library
            }
        }
    };
}
pub(crate) use functions;
