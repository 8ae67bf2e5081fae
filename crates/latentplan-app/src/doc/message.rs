//! Messages in the bottom strip: [`Level`], [`Message`] and [`Doc::notify`].

use super::Doc;

/// How serious a message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Something done (an export).
    Info,
    /// Something replaced by a default.
    Warning,
    /// Something failed.
    Error,
}

/// A message in the bottom strip.
#[derive(Debug, Clone)]
pub struct Message {
    /// Its level.
    pub level: Level,
    /// The text.
    pub text: String,
    /// When it was posted (`egui` time, seconds), for fading out info messages.
    pub time: f64,
    /// Text the message offers to copy (a share link that could not be read, say), so that
    /// nothing the visitor was sent is lost.
    pub copy: Option<String>,
}

impl Doc {
    /// The messages shown, oldest first.
    pub fn messages(&self) -> &[Message] {
        &self.messages
    }

    /// Drops the info messages older than `seconds` (warnings and errors stay until dismissed).
    pub fn expire_info(&mut self, seconds: f64) {
        let now = self.time;
        self.messages
            .retain(|m| m.level != Level::Info || now - m.time < seconds);
    }

    /// Dismisses the message at `index` (in [`Doc::messages`]).
    pub fn dismiss(&mut self, index: usize) {
        if index < self.messages.len() {
            self.messages.remove(index);
        }
    }

    /// Posts a message.
    pub fn notify(&mut self, level: Level, text: impl Into<String>) {
        self.notify_with_copy(level, text, None);
    }

    /// Posts a message with text to offer for copying.
    pub fn notify_with_copy(
        &mut self,
        level: Level,
        text: impl Into<String>,
        copy: Option<String>,
    ) {
        let text = text.into();
        match level {
            Level::Info => log::info!("{text}"),
            Level::Warning => log::warn!("{text}"),
            Level::Error => log::error!("{text}"),
        }
        self.messages.push(Message {
            level,
            text,
            time: self.time,
            copy,
        });
    }
}
