#!/usr/bin/env python3
"""Subset egui's default fonts to the characters latentplan draws.

egui's `default_fonts` bundle 1.4 MB of fonts (0.78 MB gzipped) into the wasm, most of it
glyphs the app never shows. This writes crates/latentplan-app/assets/fonts/, which
`latentplan_app::fonts` embeds instead:

- Ubuntu-Light and Hack (the text fonts): printable ASCII, Latin-1, Latin Extended-A, Greek,
  general punctuation, arrows, mathematical operators, geometric shapes, and every character
  in a string literal of crates/*/src (messages from the core show in the app too);
- NotoEmoji-Regular and emoji-icon-font (the symbol fallbacks): only the non-ASCII characters
  of those literals;
- egui-icons (3 KB) as it is.

Glyph outlines, metrics and kerning of the kept characters are unchanged (fontTools'
pyftsubset), so the app's text renders as before; tests/tests/glyphs.rs checks that every
character in the app's strings still has a glyph.

    pip install fonttools && python3 scripts/subset-fonts.py
"""
import glob
import os
import re
import shutil
import sys

from fontTools import subset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates/latentplan-app/assets/fonts")
VERSION = "0.37.0"

TEXT_RANGES = [
    (0x20, 0x7E),      # ASCII
    (0xA0, 0x17F),     # Latin-1 Supplement, Latin Extended-A
    (0x370, 0x3FF),    # Greek
    (0x2010, 0x205E),  # General Punctuation
    (0x2070, 0x209F),  # super- and subscripts
    (0x2190, 0x21FF),  # Arrows
    (0x2200, 0x22FF),  # Mathematical Operators
    (0x25A0, 0x25FF),  # Geometric Shapes
]


def literal_chars():
    """Characters inside string literals of the Rust sources (comments skipped)."""
    chars = set()
    string = re.compile(r'"((?:[^"\\]|\\.)*)"')
    for path in glob.glob(os.path.join(ROOT, "crates/*/src/**/*.rs"), recursive=True):
        with open(path, encoding="utf-8") as f:
            for line in f:
                code = line.strip()
                if code.startswith("//"):
                    continue
                for m in string.finditer(code):
                    chars.update(m.group(1))
    return {c for c in chars if ord(c) > 0x7E}


def source_dir():
    home = os.path.expanduser("~/.cargo/registry/src")
    found = glob.glob(os.path.join(home, "*", f"epaint_default_fonts-{VERSION}", "fonts"))
    if not found:
        sys.exit(f"epaint_default_fonts {VERSION} not in {home}: run `cargo fetch` first")
    return found[0]


def run(src, name, codepoints):
    out = os.path.join(OUT, name)
    options = subset.Options()
    options.layout_features = ["*"]  # keep kerning and every other layout feature
    options.name_IDs = ["*"]
    options.notdef_outline = True
    options.glyph_names = False
    options.drop_tables = []  # keep every table pyftsubset can subset
    options.hinting = True  # egui hints glyphs (skrifa): keep the instructions
    font = subset.load_font(os.path.join(src, name), options)
    sub = subset.Subsetter(options)
    sub.populate(unicodes=sorted(codepoints))
    sub.subset(font)
    subset.save_font(font, out, options)
    print(f"{name}: {os.path.getsize(os.path.join(src, name)):,} -> {os.path.getsize(out):,} bytes")


def main():
    src = source_dir()
    os.makedirs(OUT, exist_ok=True)
    symbols = {ord(c) for c in literal_chars()}
    text = set(symbols)
    for lo, hi in TEXT_RANGES:
        text.update(range(lo, hi + 1))
    run(src, "Ubuntu-Light.ttf", text)
    run(src, "Hack-Regular.ttf", text)
    run(src, "NotoEmoji-Regular.ttf", symbols)
    run(src, "emoji-icon-font.ttf", symbols)
    shutil.copy(os.path.join(src, "egui-icons.ttf"), OUT)
    for lic in ["OFL.txt", "UFL.txt", "Hack-Regular.txt", "emoji-icon-font-mit-license.txt", "egui-icons.txt"]:
        shutil.copy(os.path.join(src, lic), OUT)
    print("non-ASCII characters in the sources:", "".join(sorted(chr(c) for c in symbols)))


if __name__ == "__main__":
    main()
