//! Starts the latentplan app: a native window, or the canvas of `index.html` in the browser.
#![warn(missing_docs)]

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let native_options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("latentplan")
            .with_inner_size([1400.0, 820.0])
            .with_min_inner_size([360.0, 480.0]),
        ..Default::default()
    };
    eframe::run_native(
        "latentplan",
        native_options,
        Box::new(|cc| Ok(Box::new(latentplan_app::LatentPlanApp::new(cc)))),
    )
}

/// The background worker's entry ([`latentplan_app::background`]): the worker's script calls it
/// once this module is instantiated in the worker.
#[cfg(target_arch = "wasm32")]
#[wasm_bindgen::prelude::wasm_bindgen]
pub fn latentplan_worker() {
    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    latentplan_app::background::worker_main();
}

#[cfg(target_arch = "wasm32")]
fn main() {
    use wasm_bindgen::JsCast as _;

    // The same module runs the background worker, where there is no page: no app there.
    if web_sys::window().is_none() {
        return;
    }
    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    // The background worker starts first, while this thread is free (each step of a worker's
    // start waits for a turn of it, and eframe's first frames hold it for a while).
    let worker_started = latentplan_app::background::prestart(1_000);
    let web_options = eframe::WebOptions::default();
    wasm_bindgen_futures::spawn_local(async {
        let _ = wasm_bindgen_futures::JsFuture::from(worker_started).await;
        let Some(document) = web_sys::window().and_then(|w| w.document()) else {
            log::error!("no document: latentplan must run in a web page");
            return;
        };
        let loading = document.get_element_by_id("loading_text");
        let fail = |msg: &str| {
            log::error!("{msg}");
            if let Some(el) = &loading {
                el.set_inner_html(&format!(
                    "<p>latentplan could not start: {msg}</p><p>See the developer console for details.</p>"
                ));
            }
        };
        let Some(canvas) = document
            .get_element_by_id("the_canvas_id")
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            fail("the page has no canvas with id the_canvas_id");
            return;
        };
        let start = eframe::WebRunner::new()
            .start(
                canvas,
                web_options,
                Box::new(|cc| Ok(Box::new(latentplan_app::LatentPlanApp::new(cc)))),
            )
            .await;
        match start {
            Ok(()) => {
                if let Some(el) = &loading {
                    el.remove();
                }
            }
            Err(e) => fail(&format!("{e:?}")),
        }
    });
}
