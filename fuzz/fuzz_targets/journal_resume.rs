//! The library's parsers of a map journal's and a map command's text: never
//! panic.
//!
//! The journal reader itself (`crates/mrlc/src/map/journal.rs`, `table.rs`)
//! lives in the binary crate, which a fuzz target cannot import. What it
//! builds on is in the library: the axis specs and shard of the manifest
//! (`Axis::parse`, `Shard::parse`), the preset keys and `KEY=VALUE`
//! settings (`Key`, `Setting`) and the class column (`PointClass::parse`).
//! Each input line is split on commas like a journal row and every field is
//! fed to every parser; whatever parses must print back to something that
//! parses to the same value.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mrlc_core::preset::{Key, Setting};
use mrlc_core::sweep::{Axis, PointClass, Shard};

fn check(field: &str) {
    if let Ok(axis) = Axis::parse(field) {
        let again = Axis::parse(&axis.spec()).expect("an axis's spec parses");
        assert_eq!(
            again, axis,
            "{field:?} does not round-trip through its spec"
        );
        // COUNT is capped by `Grid::new` (`MAX_POINTS`), not by the parser:
        // list the values of small axes only, the ends of any.
        if axis.count <= 100_000 {
            let _ = axis.values();
        }
        let _ = (axis.value(0), axis.value(axis.count - 1), axis.step());
    }
    if let Ok(shard) = Shard::parse(field) {
        assert_eq!(Shard::parse(&shard.to_string()), Ok(shard));
        assert!(shard.index < shard.count);
        let _ = shard.contains(usize::MAX);
    }
    if let Ok(key) = field.parse::<Key>() {
        assert_eq!(key.name().parse::<Key>().ok(), Some(key));
    }
    if let Ok(setting) = field.parse::<Setting>() {
        let again: Setting = setting
            .to_string()
            .parse()
            .expect("a setting prints parseably");
        assert_eq!(again.key, setting.key);
        let _ = mrlc_core::Preset::paper().with_settings(&[setting]);
    }
    if let Some(class) = PointClass::parse(field) {
        assert_eq!(class.as_str(), field);
    }
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for line in text.lines() {
        check(line);
        for field in line.split(',') {
            check(field);
        }
    }
});
