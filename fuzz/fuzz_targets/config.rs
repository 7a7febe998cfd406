//! The config parsers (platform, site, run) on arbitrary text: errors, never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;
use locomap::config::{PlatformConfig, RunConfig, SiteConfig};
mod common;

fuzz_target!(|data: &[u8]| {
    let p = common::input_file("platform.toml", data);
    let _ = PlatformConfig::load(&p);
    let s = common::input_file("site.toml", data);
    let _ = SiteConfig::load(&s);
    let r = common::input_file("run.toml", data);
    let _ = RunConfig::load(&r);
});
