//! Every character the app writes on screen exists in its fonts: egui 0.37 bundles no emoji or
//! symbol font by default, and a missing glyph is drawn as an empty box in the browser.

use std::path::Path;

/// The contents of the string literals on the code lines of `source` (comments skipped).
fn literals(source: &str) -> String {
    let mut out = String::new();
    for line in source.lines() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let mut inside = false;
        let mut escaped = false;
        let mut chars = code.chars().peekable();
        while let Some(c) = chars.next() {
            if !inside && c == '/' && chars.peek() == Some(&'/') {
                break; // a comment after the code
            }
            match (inside, escaped, c) {
                (true, false, '\\') => escaped = true,
                (true, true, c) => {
                    out.push(c);
                    escaped = false;
                }
                (_, false, '"') => inside = !inside,
                (true, false, c) => out.push(c),
                _ => {}
            }
        }
    }
    out
}

fn sources(dir: &Path, out: &mut Vec<(String, String)>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            out.push((path.display().to_string(), text));
        }
    }
}

#[test]
fn every_character_in_the_apps_strings_has_a_glyph() {
    let ctx = egui::Context::default();
    latentplan_app::fonts::install(&ctx);
    let mut frame = ctx.run_ui(Default::default(), |_ui| {});
    frame.textures_delta.clear();
    let mut files = Vec::new();
    // The core's messages (scene and share-link errors) show in the app too.
    for dir in [
        "../crates/latentplan-app/src",
        "../crates/latentplan-core/src",
    ] {
        sources(&Path::new(env!("CARGO_MANIFEST_DIR")).join(dir), &mut files);
    }
    assert!(files.len() > 5, "the app's sources were not found");
    let mut missing = Vec::new();
    ctx.fonts_mut(|fonts| {
        for (file, text) in &files {
            for c in literals(text).chars().filter(|c| !c.is_ascii()) {
                for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
                    let id = egui::FontId::new(14.0, family.clone());
                    if !fonts.has_glyph(&id, c) {
                        missing.push(format!("{c} (U+{:04X}, {family:?}) in {file}", c as u32));
                    }
                }
            }
        }
    });
    missing.dedup();
    assert!(missing.is_empty(), "no glyph for:\n{}", missing.join("\n"));
}

#[test]
fn the_literal_scanner_reads_strings_and_skips_comments() {
    assert_eq!(
        literals("let a = \"x→\"; // \"no\"\n// \"skip\"\nf(\"a\\\"b\")"),
        "x→a\"b"
    );
}
