//! The app's fonts: egui's default set (Ubuntu Light, Hack, egui's icons, Noto Emoji and
//! emoji-icon-font, with egui's own scale tweaks and fallback order, and Hack as the last
//! fallback of the proportional text), subset to the characters latentplan draws by
//! `scripts/subset-fonts.py`. The full set is 1.4 MB (0.78 MB gzipped) of
//! the page; the subset is 0.33 MB (0.16 MB gzipped).

use std::collections::BTreeMap;
use std::sync::Arc;

use egui::{FontData, FontDefinitions, FontFamily, FontTweak};

const UBUNTU_LIGHT: &[u8] = include_bytes!("../assets/fonts/Ubuntu-Light.ttf");
const HACK: &[u8] = include_bytes!("../assets/fonts/Hack-Regular.ttf");
const EGUI_ICONS: &[u8] = include_bytes!("../assets/fonts/egui-icons.ttf");
const NOTO_EMOJI: &[u8] = include_bytes!("../assets/fonts/NotoEmoji-Regular.ttf");
const EMOJI_ICON: &[u8] = include_bytes!("../assets/fonts/emoji-icon-font.ttf");

/// The font definitions, laid out as egui's defaults with `monochrome_emoji_fonts`.
pub fn definitions() -> FontDefinitions {
    let scaled = |bytes: &'static [u8], scale: f32| {
        Arc::new(FontData::from_static(bytes).tweak(FontTweak {
            scale,
            ..Default::default()
        }))
    };
    let font_data = BTreeMap::from([
        ("Hack".to_owned(), Arc::new(FontData::from_static(HACK))),
        (
            "Ubuntu-Light".to_owned(),
            Arc::new(FontData::from_static(UBUNTU_LIGHT)),
        ),
        ("egui-icons".to_owned(), scaled(EGUI_ICONS, 0.90)),
        ("NotoEmoji-Regular".to_owned(), scaled(NOTO_EMOJI, 0.81)),
        ("emoji-icon-font".to_owned(), scaled(EMOJI_ICON, 0.90)),
    ]);
    let family = |fonts: &[&str]| -> Vec<String> {
        fonts
            .iter()
            .chain(&["egui-icons", "NotoEmoji-Regular", "emoji-icon-font"])
            .map(|name| (*name).to_owned())
            .collect()
    };
    let families = BTreeMap::from([
        (FontFamily::Monospace, family(&["Hack", "Ubuntu-Light"])),
        (FontFamily::Proportional, {
            // Last of all Hack, for the few symbols of the core's messages that Ubuntu Light
            // and the emoji fonts lack (→ and ∈, as in "θ1 ∈ [-90, 90]").
            let mut fonts = family(&["Ubuntu-Light"]);
            fonts.push("Hack".to_owned());
            fonts
        }),
    ]);
    let mut defs = FontDefinitions::empty();
    defs.font_data = font_data;
    defs.families = families;
    defs
}

/// Installs the fonts (they take effect from the next pass).
pub fn install(ctx: &egui::Context) {
    ctx.set_fonts(definitions());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_font_is_a_font_and_every_family_names_known_ones() {
        for (name, bytes) in [
            ("Ubuntu-Light", UBUNTU_LIGHT),
            ("Hack", HACK),
            ("egui-icons", EGUI_ICONS),
            ("NotoEmoji-Regular", NOTO_EMOJI),
            ("emoji-icon-font", EMOJI_ICON),
        ] {
            assert!(
                bytes.len() > 1000 && bytes[..4] == [0, 1, 0, 0],
                "{name} is not a TrueType font"
            );
        }
        let defs = definitions();
        assert_eq!(defs.font_data.len(), 5);
        for fonts in defs.families.values() {
            assert!(fonts.iter().all(|f| defs.font_data.contains_key(f)));
        }
    }
}
