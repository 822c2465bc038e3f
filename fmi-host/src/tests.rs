//! The loaders' errors: a library that does not open is named, and so are a library that opens
//! and the first function of the API it lacks. (The C-ABI tests of `fmu/` load the FMU's own
//! binary through both loaders, every function of both APIs.)

use crate::{Fmi2, Fmi3};
use std::path::Path;

#[test]
fn a_missing_library_is_named() {
    let path = Path::new("/nonexistent/dir/libno_such_fmu.so");
    // SAFETY: the path does not exist: nothing is loaded, nothing is called.
    let fmi2 = unsafe { Fmi2::load(path) }.err().expect("no library there");
    // SAFETY: as above.
    let fmi3 = unsafe { Fmi3::load(path) }.err().expect("no library there");
    for (error, api) in [(fmi2, "FMI 2"), (fmi3, "FMI 3")] {
        assert_eq!(
            (error.path.as_path(), error.api, error.symbol),
            (path, api, None)
        );
        let text = error.to_string();
        assert!(
            text.starts_with("cannot load /nonexistent/dir/libno_such_fmu.so: "),
            "{text}"
        );
    }
}

/// The C library opens but exports no FMI function: the error names it and the first symbol
/// of each list (fmi2GetTypesPlatform, fmi3GetVersion).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn a_library_without_the_api_names_the_first_missing_function() {
    let path = Path::new("libc.so.6");
    // SAFETY: glibc, loaded already into this process (its initialisers have run); no
    // symbol of either API exists in it, so nothing is resolved or called.
    let fmi2 = unsafe { Fmi2::load(path) }
        .err()
        .expect("libc has no FMI 2");
    // SAFETY: as above.
    let fmi3 = unsafe { Fmi3::load(path) }
        .err()
        .expect("libc has no FMI 3");
    for (error, api, symbol) in [
        (fmi2, "FMI 2", "fmi2GetTypesPlatform"),
        (fmi3, "FMI 3", "fmi3GetVersion"),
    ] {
        assert_eq!((error.api, error.symbol), (api, Some(symbol)));
        let text = error.to_string();
        assert!(
            text.starts_with(&format!("libc.so.6 has no {api} function {symbol}: ")),
            "{text}"
        );
    }
}
