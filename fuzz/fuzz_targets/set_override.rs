//! A `--set KEY=VALUE` override of a built-in configuration, then the edited configuration's
//! validation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use scenarios::config_edit::{Edit, edited_config};

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let Some((key, value)) = text.split_once('=') else {
        return;
    };
    let name = ["appA-smoke", "ch2", "ch3", "ch4"][usize::from(which % 4)];
    let Ok((edited, shown)) = edited_config(name, None, &[Edit::Set(key.into(), value.into())]) else {
        return;
    };
    use scenarios::experiments::{AppASmoke, Ch2, Ch3, Ch4};
    match which % 4 {
        0 => drop(AppASmoke::from_toml(&edited, &shown)),
        1 => drop(Ch2::from_toml(&edited, &shown)),
        2 => drop(Ch3::from_toml(&edited, &shown)),
        _ => drop(Ch4::from_toml(&edited, &shown)),
    }
});
