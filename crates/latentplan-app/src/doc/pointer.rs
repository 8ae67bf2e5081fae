//! The pointer, shared between the views: each view offers what is under the pointer this
//! frame (`set_…`), and every view draws what was offered the frame before, so that all three
//! show the same point, mesh cell and obstacle region.

use super::{Doc, Hover};

impl Doc {
    /// Starts a frame at `egui` time `time` (seconds): what the views offered last frame becomes
    /// what they draw.
    pub fn begin_frame(&mut self, time: f64) {
        self.time = time;
        self.hover = self.hover_next.take();
        self.region_hover = self.region_hover_next.take();
        self.manifold_hover = self.manifold_hover_next.take();
    }

    /// The point under the pointer, as offered last frame.
    pub fn hover(&self) -> Option<Hover> {
        self.hover
    }

    /// Offers a hover for the next frame.
    pub fn set_hover(&mut self, hover: Hover) {
        self.hover_next = Some(hover);
    }

    /// Whether a hover is drawn or offered (the next frame must be painted to follow it).
    pub fn hovering(&self) -> bool {
        self.hover.is_some() || self.hover_next.is_some()
    }

    /// The obstacle region under the pointer last frame (workspace or joint view).
    pub fn region_hover(&self) -> Option<usize> {
        self.region_hover
    }

    /// Offers the obstacle region under the pointer for the next frame.
    pub fn set_region_hover(&mut self, region: Option<usize>) {
        self.region_hover_next = region;
    }

    /// The mesh cell under the pointer last frame (any view).
    pub fn manifold_hover(&self) -> Option<usize> {
        self.manifold_hover
    }

    /// Offers the mesh cell under the pointer for the next frame.
    pub fn set_manifold_hover(&mut self, cell: Option<usize>) {
        self.manifold_hover_next = cell;
    }

    /// Whether anything is being dragged this frame.
    pub fn interacting(&self) -> bool {
        self.interacting
    }

    /// Says whether anything is being dragged (the app, at the end of each frame).
    pub fn set_interacting(&mut self, dragging: bool) {
        self.interacting = dragging;
    }
}
