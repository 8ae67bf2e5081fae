//! The few things that differ between the browser and a native window: the clock, the URL
//! fragment, saving a file and picking one.

/// Milliseconds on a monotonic clock (`performance.now()` in the browser).
pub fn now_ms() -> f64 {
    imp::now_ms()
}

/// The URL fragment without `#` (always empty natively).
pub fn fragment() -> String {
    imp::fragment()
}

/// The URL's query without `?` (always empty natively): `?bench=ratio` asks for the
/// inference yardstick in the console.
pub fn query() -> String {
    imp::query()
}

/// Replaces the URL fragment without adding a history entry (no-op natively).
pub fn set_fragment(fragment: &str) {
    imp::set_fragment(fragment);
}

/// The page's URL without the fragment (empty natively), for building a share link.
pub fn base_url() -> String {
    imp::base_url()
}

/// Offers `bytes` for download as `name` (browser) or writes it to the current directory
/// (native). Returns a message saying where it went.
pub fn save_file(name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
    imp::save_file(name, mime, bytes)
}

/// Files the user opened, as `(name, contents)`, delivered on a later frame.
pub type Inbox = std::rc::Rc<std::cell::RefCell<Vec<(String, Result<String, String>)>>>;

/// Opens the browser's file picker; the chosen file arrives in `inbox`. Returns `false` where
/// no picker exists (native: use drag-and-drop).
pub fn pick_file(inbox: &Inbox, ctx: &egui::Context) -> bool {
    imp::pick_file(inbox, ctx)
}

/// Reads a file dropped onto the app into `inbox` (at once natively, on a later frame in the
/// browser).
pub fn read_dropped(file: egui::DroppedFileHandle, inbox: &Inbox, ctx: &egui::Context) {
    imp::read_dropped(file, inbox, ctx);
}

fn utf8(bytes: Result<Vec<u8>, String>) -> Result<String, String> {
    String::from_utf8(bytes?).map_err(|_| "the file is not UTF-8 text".to_owned())
}

#[cfg(not(target_arch = "wasm32"))]
mod imp {
    use std::sync::OnceLock;
    use std::time::Instant;

    pub fn now_ms() -> f64 {
        static START: OnceLock<Instant> = OnceLock::new();
        START.get_or_init(Instant::now).elapsed().as_secs_f64() * 1e3
    }

    pub fn fragment() -> String {
        String::new()
    }

    pub fn query() -> String {
        String::new()
    }

    pub fn set_fragment(_fragment: &str) {}

    pub fn base_url() -> String {
        String::new()
    }

    pub fn save_file(name: &str, _mime: &str, bytes: &[u8]) -> Result<String, String> {
        let path = std::env::current_dir()
            .map_err(|e| e.to_string())?
            .join(name);
        std::fs::write(&path, bytes)
            .map_err(|e| format!("could not write {}: {e}", path.display()))?;
        Ok(format!("saved {}", path.display()))
    }

    pub fn pick_file(_inbox: &super::Inbox, _ctx: &egui::Context) -> bool {
        false
    }

    pub fn read_dropped(file: egui::DroppedFileHandle, inbox: &super::Inbox, _ctx: &egui::Context) {
        let name = file.path().display().to_string();
        inbox.borrow_mut().push((name, super::utf8(file.bytes())));
    }
}

#[cfg(target_arch = "wasm32")]
mod imp {
    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::*;

    /// `performance.now()` of the page or of the worker this runs in.
    pub fn now_ms() -> f64 {
        thread_local! {
            static PERFORMANCE: Option<web_sys::Performance> =
                js_sys::Reflect::get(&js_sys::global(), &JsValue::from_str("performance"))
                    .ok()
                    .and_then(|p| p.dyn_into().ok());
        }
        PERFORMANCE.with(|p| p.as_ref().map_or(0.0, web_sys::Performance::now))
    }

    pub fn fragment() -> String {
        web_sys::window()
            .and_then(|w| w.location().hash().ok())
            .map(|h| h.trim_start_matches('#').to_owned())
            .unwrap_or_default()
    }

    pub fn query() -> String {
        web_sys::window()
            .and_then(|w| w.location().search().ok())
            .map(|q| q.trim_start_matches('?').to_owned())
            .unwrap_or_default()
    }

    pub fn set_fragment(fragment: &str) {
        let Some(window) = web_sys::window() else {
            return;
        };
        if let Ok(history) = window.history() {
            let url = format!("#{fragment}");
            if history
                .replace_state_with_url(&JsValue::NULL, "", Some(&url))
                .is_err()
            {
                log::warn!("could not update the URL fragment");
            }
        }
    }

    pub fn base_url() -> String {
        let Some(window) = web_sys::window() else {
            return String::new();
        };
        let loc = window.location();
        let href = loc.href().unwrap_or_default();
        href.split('#').next().unwrap_or_default().to_owned()
    }

    pub fn save_file(name: &str, mime: &str, bytes: &[u8]) -> Result<String, String> {
        let fail = |e: JsValue| format!("download failed: {e:?}");
        let window = web_sys::window().ok_or("no window")?;
        let document = window.document().ok_or("no document")?;
        let array = js_sys::Uint8Array::from(bytes);
        let parts = js_sys::Array::of1(&array);
        let props = web_sys::BlobPropertyBag::new();
        props.set_type(mime);
        let blob =
            web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &props).map_err(fail)?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(fail)?;
        let a: web_sys::HtmlAnchorElement =
            document.create_element("a").map_err(fail)?.unchecked_into();
        a.set_href(&url);
        a.set_download(name);
        a.click();
        // Revoke later: an immediate revoke can cancel the download in some browsers.
        let revoke = Closure::once_into_js(move || {
            let _ = web_sys::Url::revoke_object_url(&url);
        });
        let _ = window
            .set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 10_000);
        Ok(format!("downloaded {name}"))
    }

    pub fn read_dropped(file: egui::DroppedFileHandle, inbox: &super::Inbox, ctx: &egui::Context) {
        let (inbox, ctx) = (inbox.clone(), ctx.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let name = file.path().display().to_string();
            let text = super::utf8(file.bytes_async().await);
            inbox.borrow_mut().push((name, text));
            ctx.request_repaint();
        });
    }

    pub fn pick_file(inbox: &super::Inbox, ctx: &egui::Context) -> bool {
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            return false;
        };
        let Ok(input) = document.create_element("input") else {
            return false;
        };
        let input: web_sys::HtmlInputElement = input.unchecked_into();
        input.set_type("file");
        input.set_accept(".json,application/json");
        let (inbox, ctx) = (inbox.clone(), ctx.clone());
        let picked = input.clone();
        let on_change = Closure::once_into_js(move || {
            let Some(file) = picked.files().and_then(|f| f.get(0)) else {
                return;
            };
            let name = file.name();
            wasm_bindgen_futures::spawn_local(async move {
                let text = wasm_bindgen_futures::JsFuture::from(file.text()).await;
                let text = match text {
                    Ok(v) => v
                        .as_string()
                        .ok_or_else(|| "the file is not text".to_owned()),
                    Err(e) => Err(format!("could not read the file: {e:?}")),
                };
                inbox.borrow_mut().push((name, text));
                ctx.request_repaint();
            });
        });
        input.set_onchange(Some(on_change.unchecked_ref()));
        input.click();
        true
    }
}
