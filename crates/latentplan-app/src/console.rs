//! The app's console lines for the browser scripts, in one format: `TAG {json}`, a tag
//! `LP_…` and one JSON object (times in milliseconds, every fractional number rounded to
//! 0.01). [`emit`] writes every such line; `scripts/browser-lib.mjs`'s `lpLine` reads them.
//!
//! ```text
//! LP_TIMING {"mask_update":25.9,"cspace":6.3,"latents":16384,"dragging":true,"frame":31.2}
//! ```

use serde::Serialize;
use serde_json::{Map, Value};

/// Logs `tag` and `body` as one console line (see the module's doc).
pub fn emit(tag: &str, body: impl Serialize) {
    log::info!("{}", line(tag, body));
}

/// The line [`emit`] logs: `tag`, a space and `body` as one JSON object. A body that is not
/// an object goes under the key `value`; one that does not serialise says why under `error`.
pub fn line(tag: &str, body: impl Serialize) -> String {
    debug_assert!(
        tag.strip_prefix("LP_")
            .is_some_and(|rest| !rest.is_empty()
                && rest.bytes().all(|b| b.is_ascii_uppercase() || b == b'_')),
        "a console tag is LP_ and capitals: {tag}"
    );
    let mut body = match serde_json::to_value(body) {
        Ok(Value::Object(map)) => Value::Object(map),
        Ok(other) => Value::Object(Map::from_iter([("value".to_owned(), other)])),
        Err(e) => Value::Object(Map::from_iter([(
            "error".to_owned(),
            Value::String(e.to_string()),
        )])),
    };
    round(&mut body);
    format!("{tag} {body}")
}

/// Rounds every fractional number in `v` to 0.01, in place (integers stay as they are).
fn round(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(r) = n
                .as_f64()
                .and_then(|x| serde_json::Number::from_f64((x * 100.0).round() / 100.0))
            {
                *n = r;
            }
        }
        Value::Array(items) => items.iter_mut().for_each(round),
        Value::Object(map) => map.values_mut().for_each(round),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_line_is_its_tag_and_one_json_object_with_numbers_to_two_decimals() {
        let l = line(
            "LP_TIMING",
            json!({"mask_update": 25.904_9, "latents": 16_384, "dragging": true, "rect": [1.0, 2.345, -0.004]}),
        );
        let (tag, body) = l.split_once(' ').expect("a space after the tag");
        assert_eq!(tag, "LP_TIMING");
        let body: Value = serde_json::from_str(body).expect("the body is JSON");
        assert_eq!(
            body,
            json!({"mask_update": 25.9, "latents": 16_384, "dragging": true, "rect": [1.0, 2.35, -0.0]})
        );
        // One line: nothing after the object, no newline inside it.
        assert!(!l.contains('\n') && l.ends_with('}'), "{l}");
    }

    #[test]
    fn a_body_that_is_not_an_object_is_put_under_value_and_nan_becomes_null() {
        assert_eq!(line("LP_X", 3), r#"LP_X {"value":3}"#);
        assert_eq!(line("LP_X", json!({"at": f64::NAN})), r#"LP_X {"at":null}"#);
    }

    #[test]
    fn a_struct_keeps_its_field_names() {
        #[derive(Serialize)]
        struct Ready {
            at: f64,
            obstacles: usize,
        }
        assert_eq!(
            line(
                "LP_READY",
                Ready {
                    at: 1234.567,
                    obstacles: 2
                }
            ),
            r#"LP_READY {"at":1234.57,"obstacles":2}"#
        );
    }
}
