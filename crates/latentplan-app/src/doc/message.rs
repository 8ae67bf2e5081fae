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
