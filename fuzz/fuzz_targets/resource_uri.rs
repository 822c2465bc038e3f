#![no_main]
//! Fuzz target: see [`harness::resource_uri`].

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::resource_uri(data));
