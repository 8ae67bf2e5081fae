//! Saving a PNG of the views.

use egui::Color32;

use crate::doc::Level;
use crate::platform::{self};

use super::LatentPlanApp;

impl LatentPlanApp {
    pub(super) fn take_screenshot(&mut self, ctx: &egui::Context) {
        let slot = self.screenshot.clone();
        let repaint = ctx.clone();
        ctx.request_screenshot(move |image| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(image);
            }
            repaint.request_repaint();
        });
    }

    pub(super) fn save_screenshot(&mut self, ctx: &egui::Context) {
        let Some(image) = self.screenshot.lock().ok().and_then(|mut s| s.take()) else {
            return;
        };
        let region = image.region(&self.views_rect, Some(ctx.pixels_per_point()));
        match encode_png(&region) {
            Ok(bytes) => match platform::save_file("latentplan-views.png", "image/png", &bytes) {
                Ok(msg) => self.doc.notify(Level::Info, msg),
                Err(e) => self.doc.notify(Level::Error, e),
            },
            Err(e) => self
                .doc
                .notify(Level::Error, format!("could not encode the PNG: {e}")),
        }
    }
}

/// RGBA image → PNG bytes.
pub(super) fn encode_png(image: &egui::ColorImage) -> Result<Vec<u8>, png::EncodingError> {
    let [w, h] = image.size;
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        let rgba: Vec<u8> = image
            .pixels
            .iter()
            .flat_map(|c: &Color32| c.to_srgba_unmultiplied())
            .collect();
        writer.write_image_data(&rgba)?;
    }
    Ok(out)
}
