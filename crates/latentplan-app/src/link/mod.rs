//! The link in the URL fragment: read once into its `key=value` pieces, each half taking its
//! own keys — the share link's ([`share`]: scene, start, goal, planner, replay) and the lesson's
//! ([`lesson`]: hidden panels, tour, seed, arena, view options) — and written by one encoder.
//!
//! ```text
//! #v=1&o=c1.5,0.2,0.3&s=-60,60&g=60,60&p=astar&c=joint&hide=tools,metrics&tour=predict&seed=3
//! ```
//!
//! The lesson's keys ([`lesson::KEYS`]) go to the lesson, every other key to the share link,
//! which calls a key it does not know an error. A link that cannot be read as a share link
//! still opens its lesson, and a lesson key that cannot be read is a warning, never an error.

pub mod lesson;
pub mod share;

use lesson::{Lesson, LessonWarning};
use share::{ShareError, Shared};

/// What a link asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The scene, start, goal and planner; `Ok(None)` for an empty fragment.
    pub shared: Result<Option<Shared>, ShareError>,
    /// The lesson keys (each that cannot be read at its default).
    pub lesson: Lesson,
    /// The lesson keys that could not be read, in link order.
    pub warnings: Vec<LessonWarning>,
}

/// Reads a fragment (a leading `#` and `%XX` escapes accepted).
pub fn decode(fragment: &str) -> Link {
    let fragment = Fragment::parse(fragment);
    let (for_lesson, for_share) = fragment.split_off(&lesson::KEYS);
    let (lesson, warnings) = lesson::read(&for_lesson);
    Link {
        shared: share::read(&for_share),
        lesson,
        warnings,
    }
}

/// Writes the fragment (without the leading `#`): the share link's keys, then the lesson's.
pub fn encode(shared: &Shared, lesson: &Lesson) -> String {
    let share = share::keys(shared);
    let lesson = lesson::keys(lesson);
    if lesson.is_empty() {
        share
    } else {
        format!("{share}&{lesson}")
    }
}

/// One `&`-separated piece of a fragment.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    /// `key=value` (split at the first `=`), escapes undone.
    Pair(String, String),
    /// Text without `=` (empty between two `&`), escapes undone.
    Bare(String),
    /// A piece whose escapes cannot be undone, as written, and why.
    Undecodable(String, String),
}

impl Piece {
    /// The key the piece is routed by: a pair's, or what an undecodable piece has before its
    /// first `=`.
    fn key(&self) -> Option<&str> {
        match self {
            Piece::Pair(key, _) => Some(key),
            Piece::Bare(_) => None,
            Piece::Undecodable(raw, _) => raw.split_once('=').map(|(key, _)| key),
        }
    }
}

/// A fragment read into pieces, in order.
#[derive(Debug, Clone, Default, PartialEq)]
struct Fragment {
    pieces: Vec<Piece>,
    /// Whether the whole fragment, escapes undone, is empty or white space: nothing is shared.
    blank: bool,
}

impl Fragment {
    /// Splits a fragment at its `&`s and undoes each piece's escapes (an escaped `&` splits the
    /// piece again, as it would have in the whole text).
    fn parse(fragment: &str) -> Fragment {
        let text = fragment.trim().trim_start_matches('#');
        let mut pieces = Vec::new();
        let mut decoded = Some(Vec::new());
        for raw in text.split('&') {
            match percent_decode(raw) {
                Ok(piece) => {
                    if let Some(d) = &mut decoded {
                        d.push(piece.clone());
                    }
                    for part in piece.split('&') {
                        pieces.push(match part.split_once('=') {
                            Some((key, value)) => Piece::Pair(key.to_owned(), value.to_owned()),
                            None => Piece::Bare(part.to_owned()),
                        });
                    }
                }
                Err(why) => {
                    decoded = None;
                    pieces.push(Piece::Undecodable(raw.to_owned(), why));
                }
            }
        }
        let blank = decoded.is_some_and(|d| d.join("&").trim().is_empty());
        Fragment { pieces, blank }
    }

    /// The pieces whose key is one of `keys`, and the rest. An undecodable piece stays with the
    /// rest too, so that both halves see that the link was damaged.
    fn split_off(self, keys: &[&str]) -> (Fragment, Fragment) {
        let mut taken = Fragment {
            pieces: Vec::new(),
            blank: self.blank,
        };
        let mut rest = Fragment {
            pieces: Vec::new(),
            blank: self.blank,
        };
        for piece in self.pieces {
            let own = piece.key().is_some_and(|k| keys.contains(&k));
            match (own, &piece) {
                (true, Piece::Undecodable(..)) => {
                    taken.pieces.push(piece.clone());
                    rest.pieces.push(piece);
                }
                (true, _) => taken.pieces.push(piece),
                (false, _) => rest.pieces.push(piece),
            }
        }
        (taken, rest)
    }
}

/// Undoes `%XX` escapes (a browser or a chat client may add them).
///
/// # Errors
/// A `%` not followed by two hex digits, or escapes that are not UTF-8, said in words.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .ok_or_else(|| "truncated %-escape".to_owned())?;
            let b = u8::from_str_radix(hex, 16).map_err(|_| format!("bad %-escape %{hex}"))?;
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "not UTF-8".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_parse_routes_each_key_to_its_half() {
        let link = decode("#v=1&p=astar&hide=metrics&c=joint&tour=plan&r=1");
        let shared = link.shared.expect("a share link").expect("not empty");
        assert!(shared.replay);
        assert_eq!(link.lesson.tour, Some(lesson::TourStep::Plan));
        assert!(link.lesson.hides(lesson::Panel::Metrics));
        assert!(link.warnings.is_empty());
        // The one encoder writes the share keys first, then the lesson's, and reads back.
        let text = encode(&shared, &link.lesson);
        assert!(
            text.ends_with("&p=astar&c=joint&r=1&hide=metrics&tour=plan"),
            "{text}"
        );
        assert_eq!(decode(&text).lesson, link.lesson);
        assert_eq!(encode(&shared, &Lesson::default()), share::keys(&shared));
    }

    #[test]
    fn a_broken_share_link_still_opens_its_lesson() {
        let link = decode("v=1&zz=1&o=c%ZZ&tour=cspace&seed=%ZZ");
        let e = link.shared.expect_err("bad escapes");
        assert!(e.to_string().contains("bad %-escape %ZZ"), "{e}");
        assert_eq!(link.lesson.tour, Some(lesson::TourStep::CSpace));
        assert_eq!(link.warnings.len(), 1, "{:?}", link.warnings);
        assert!(matches!(link.warnings[0], LessonWarning::BadSeed(_)));
        assert_eq!(decode("  ").shared, Ok(None));
        assert_eq!(decode("%20").shared, Ok(None));
        assert!(decode("&").shared.is_err(), "not blank: missing v=1");
    }
}
