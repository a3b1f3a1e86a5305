//! The script parser: any text parses or fails with a line and column inside the text, and
//! what parses prints back to a script that parses to the same items.
#![no_main]

use libfuzzer_sys::fuzz_target;
use trisect::input::{format_script, parse_script};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match parse_script(text) {
        Ok(items) => {
            let printed = format_script(&items);
            assert_eq!(parse_script(&printed).as_ref(), Ok(&items), "{printed:?}");
        }
        Err(e) => {
            assert!(e.line >= 1 && e.line <= text.lines().count().max(1), "{e:?}");
            assert!(e.column >= 1, "{e:?}");
            assert!(!e.message.contains('\n'), "{e:?}");
        }
    }
});
