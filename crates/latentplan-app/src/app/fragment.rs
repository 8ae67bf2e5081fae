//! The share link in the URL fragment: following it when the visitor edits the address, and
//! writing it after each edit.

use crate::doc::Level;
use crate::link;
use crate::platform::{self};

use super::LatentPlanApp;

impl LatentPlanApp {
    /// Loads a share link typed into the address bar after start-up.
    pub(super) fn follow_fragment(&mut self) {
        let fragment = platform::fragment();
        if fragment == self.fragment_written {
            return;
        }
        self.fragment_written = fragment.clone();
        let link = link::decode(&fragment);
        let tour = self.apply_lesson(link.lesson, link.warnings);
        match link.shared {
            Ok(Some(shared)) => {
                self.doc.load_shared(shared);
                self.fragment_rev = self.doc.revision();
                if let Some(step) = tour {
                    self.enter_step(step);
                }
            }
            Ok(None) => {}
            Err(e) => self.doc.notify_with_copy(
                Level::Error,
                format!("{e} — the scene is unchanged"),
                Some(full_link(&fragment)),
            ),
        }
    }

    pub(super) fn write_fragment(&mut self) {
        if self.doc.revision() == self.fragment_rev || self.doc.interacting() {
            return;
        }
        self.fragment_rev = self.doc.revision();
        let fragment = link::encode(&self.doc.shared(), &self.lesson);
        if fragment != self.fragment_written {
            platform::set_fragment(&fragment);
            self.fragment_written = fragment;
        }
    }
}

/// The full link of a fragment, as the visitor was sent it.
pub(super) fn full_link(fragment: &str) -> String {
    format!(
        "{}#{}",
        platform::base_url(),
        fragment.trim_start_matches('#')
    )
}
