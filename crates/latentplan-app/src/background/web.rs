//! The background in the browser: a module Web Worker running a second instance of the page's
//! own wasm module. The page's glue script (found by `import.meta.url`) is imported by a small
//! worker script made as a blob, and the compiled module is sent as the worker's first message,
//! so nothing is fetched or compiled twice and the site stays one static page (no shared
//! memory, so no cross-origin isolation). Jobs and results travel as arrays: a tag, the ticket,
//! and typed arrays for the bulk.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use glam::DVec2;
use std::sync::Arc;

use js_sys::{Array, Float64Array, Uint8Array, Uint32Array};
use latentplan_core::arena;
use latentplan_core::chart::{Chart, ChartParts, ChartStats};
use latentplan_core::geometry::ROWS;
use latentplan_core::mask::Mask;
use latentplan_core::model::SceneGenerator;
use latentplan_core::planner::{Counts, PlannerId, Step, Trace, TracePoint};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::*;

use super::{
    Adaptation, AdaptedMap, ArenaPart, ChartMapped, Finished, Job, JobKind, MappedGrid, Outcome,
    SceneMap, Waker, run,
};

#[wasm_bindgen]
extern "C" {
    type ImportMeta;
    #[wasm_bindgen(method, getter)]
    fn url(this: &ImportMeta) -> String;
    /// The glue script's own `import.meta` (wasm-bindgen puts this expression in it).
    #[wasm_bindgen(thread_local_v2, js_namespace = import, js_name = meta)]
    static IMPORT_META: ImportMeta;
}

/// The worker's script: imports the page's glue, says `hello`, fetches and instantiates the
/// page's wasm itself (from the browser's cache: the page fetched it), and hands over to
/// [`worker_main`] (exported by the app's binary as `latentplan_worker`), replaying to it the
/// jobs that came meanwhile. Where that fails (or `wasm_url` is not known) it asks the page for
/// its compiled module (`need_module`) and instantiates that. So the worker starts with no
/// round trip through the page's thread, which eframe's first frames hold for a second or more
/// on a slow machine, and the page can send jobs as soon as it hears `hello`.
fn worker_script(glue_url: &str, wasm_url: Option<&str>) -> String {
    let quote = |s: &str| serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into());
    let glue = quote(glue_url);
    let wasm = wasm_url.map_or_else(|| "null".to_owned(), quote);
    format!(
        "import init, {{ latentplan_worker }} from {glue};\n\
         const now = () => performance.timeOrigin + performance.now();\n\
         const loaded = now();\n\
         const early = [];\n\
         let waiting = false;\n\
         self.onmessage = (event) => {{\n\
           if (event.data instanceof WebAssembly.Module) {{\n\
             if (waiting) {{ waiting = false; start(event.data, now()); }}\n\
             return;\n\
           }}\n\
           early.push(event.data);\n\
         }};\n\
         const ask = (why) => {{ waiting = true; self.postMessage([\"need_module\", why]); }};\n\
         async function start(source, received) {{\n\
           try {{ await init({{ module_or_path: source }}); }}\n\
           catch (e) {{\n\
             if (typeof source === \"string\") ask(String(e));\n\
             else self.postMessage([\"failed\", String(e)]);\n\
             return;\n\
           }}\n\
           self.postMessage([\"boot\", loaded, received, now()]);\n\
           latentplan_worker();\n\
           for (const data of early) self.onmessage(new MessageEvent(\"message\", {{ data }}));\n\
         }}\n\
         self.postMessage([\"hello\"]);\n\
         const wasm = {wasm};\n\
         if (wasm) start(wasm, loaded); else ask(\"the page did not say where its wasm is\");\n"
    )
}

/// The page's wasm, as Trunk's page preloads it (else named after the glue script, as Trunk
/// and wasm-bindgen name them: `x.js` beside `x_bg.wasm`).
fn wasm_url(glue_url: &str) -> Option<String> {
    let preloaded = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| {
            d.query_selector("link[rel=preload][type='application/wasm']")
                .ok()
                .flatten()
        })
        .and_then(|e| e.get_attribute("href"))
        // Absolute: the worker's script is a blob, against which nothing resolves.
        .and_then(|h| web_sys::Url::new_with_base(&h, glue_url).ok())
        .map(|u| u.href());
    preloaded.or_else(|| {
        glue_url
            .strip_suffix(".js")
            .map(|stem| format!("{stem}_bg.wasm"))
    })
}

/// What the worker's messages and errors left for the UI thread.
#[derive(Default)]
struct Shared {
    /// The worker's script runs (it said `hello`): jobs are sent, and it keeps them until its
    /// module is instantiated.
    accepting: bool,
    /// Jobs sent before the worker said it is ready: run here if it then fails to start.
    unconfirmed: Vec<(u64, Job)>,
    /// Called once with `hello` (or a failure), for [`prestart`]'s promise.
    on_hello: Option<js_sys::Function>,
    /// When the worker said `hello` (ms).
    hello: Option<f64>,
    /// The worker said it is ready for jobs (its module is instantiated).
    ready: bool,
    /// The worker could not start (its script or module failed to load): `why`.
    failed: Option<String>,
    /// The worker died mid-job (a panic in a job): `why`.
    died: Option<String>,
    /// Finished jobs not yet taken.
    done: Vec<Finished>,
    /// Tickets sent and not back, with their kinds.
    pending: VecDeque<(u64, JobKind)>,
    /// Jobs waiting for the worker to be ready.
    queued: Vec<(u64, Job)>,
    /// When the worker was started (ms).
    started: f64,
    /// The worker asked for the page's module (it could not load the wasm itself).
    asked_for_module: bool,
    /// When, by the page's clock (ms), the worker's script had run, it began to instantiate
    /// the wasm (it had the page's module, where it asked for it), and the module was
    /// instantiated (the worker's `boot` message).
    boot: [Option<f64>; 3],
    /// Told after each message or error.
    waker: Option<Waker>,
}

/// A live worker and its handlers (kept alive as long as it is).
struct Live {
    worker: web_sys::Worker,
    shared: Rc<RefCell<Shared>>,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl Drop for Live {
    fn drop(&mut self) {
        self.worker.terminate();
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
    }
}

impl Live {
    fn start() -> Result<Live, String> {
        let fail = |e: JsValue| format!("{e:?}");
        let glue = IMPORT_META.with(ImportMeta::url);
        let script = worker_script(&glue, wasm_url(&glue).as_deref());
        let props = web_sys::BlobPropertyBag::new();
        props.set_type("text/javascript");
        let blob = web_sys::Blob::new_with_str_sequence_and_options(
            &Array::of1(&JsValue::from_str(&script)),
            &props,
        )
        .map_err(fail)?;
        let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(fail)?;
        let options = web_sys::WorkerOptions::new();
        options.set_type(web_sys::WorkerType::Module);
        options.set_name("latentplan-background");
        let worker = web_sys::Worker::new_with_options(&url, &options).map_err(fail);
        // The worker has read its script once it runs; the blob's URL is not needed after.
        let _ = web_sys::Url::revoke_object_url(&url);
        let worker = worker?;
        let shared = Rc::new(RefCell::new(Shared {
            started: crate::platform::now_ms(),
            ..Shared::default()
        }));
        let on_message = {
            let (shared, worker) = (shared.clone(), worker.clone());
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                let waker = {
                    let mut s = shared.borrow_mut();
                    // Only results (and failures) ask for a frame: a frame drawn for the
                    // worker's own start costs this page's thread and the GPU for nothing.
                    on_message(&worker, &mut s, &e.data())
                        .then(|| s.waker.clone())
                        .flatten()
                };
                if let Some(wake) = waker {
                    wake();
                }
            })
        };
        let on_error = {
            let shared = shared.clone();
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |e: web_sys::ErrorEvent| {
                e.prevent_default();
                let waker = {
                    let mut s = shared.borrow_mut();
                    let why = e.message();
                    if s.ready {
                        s.died = Some(why);
                    } else {
                        s.failed = Some(why);
                    }
                    s.waker.clone()
                };
                if let Some(wake) = waker {
                    wake();
                }
            })
        };
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        // The worker fetches the wasm itself; the page's module goes only where it asks
        // (`need_module`, in `on_message`): posting a compiled module to a worker waits for
        // turns of this thread, which eframe's first frames hold for a second or more.
        Ok(Live {
            worker,
            shared,
            _on_message: on_message,
            _on_error: on_error,
        })
    }
}

/// Takes one message of the worker; returns whether it brought something for
/// [`Worker::take`] (a result or a failure).
fn on_message(worker: &web_sys::Worker, s: &mut Shared, data: &JsValue) -> bool {
    let msg = Array::from(data);
    match msg.get(0).as_string().as_deref() {
        Some("boot") => {
            // Epoch milliseconds in the worker, as the page's clock.
            let origin = js_sys::Date::now() - crate::platform::now_ms();
            let at = |i| msg.get(i).as_f64().map(|t| t - origin);
            s.boot = [at(1), at(2), at(3)];
        }
        Some("hello") => {
            s.accepting = true;
            s.hello = Some(crate::platform::now_ms());
            s.release_prestart();
            for (ticket, job) in std::mem::take(&mut s.queued) {
                dispatch(worker, s, ticket, job);
            }
        }
        Some("need_module") => {
            log::info!(
                "the background worker could not load the wasm itself ({}); sending it the module",
                msg.get(1).as_string().unwrap_or_default()
            );
            s.asked_for_module = true;
            if let Err(e) = worker.post_message(&wasm_bindgen::module()) {
                s.failed = Some(format!("could not send the module to the worker: {e:?}"));
                return true;
            }
        }
        Some("ready") => {
            s.ready = true;
            s.unconfirmed.clear();
            let [script, module, instantiated] = s.boot;
            crate::console::emit(
                "LP_WORKER",
                serde_json::json!({
                    "off_thread": true,
                    "started": s.started,
                    "hello": s.hello,
                    "script": script,
                    "module": module,
                    "instantiated": instantiated,
                    "ready": crate::platform::now_ms(),
                    "module_sent": s.asked_for_module,
                }),
            );
        }
        Some("failed") => {
            s.failed = Some(msg.get(1).as_string().unwrap_or_default());
            s.release_prestart();
            return true;
        }
        Some("skip") => {}
        Some(_) => match decode_finished(&msg) {
            Ok(f) => {
                if f.last {
                    s.pending.retain(|(t, _)| *t != f.ticket);
                }
                s.done.push(f);
                return true;
            }
            Err(why) => log::error!("a message from the background worker was not read: {why}"),
        },
        None => log::error!("a message from the background worker had no tag"),
    }
    false
}

impl Shared {
    /// Resolves [`prestart`]'s promise, if it waits.
    fn release_prestart(&mut self) {
        if let Some(resolve) = self.on_hello.take() {
            let _ = resolve.call0(&JsValue::NULL);
        }
    }
}

/// Sends `job` once the worker's script runs (kept to rerun here until the worker is ready,
/// in case it then fails), else queues it for its `hello`.
fn dispatch(worker: &web_sys::Worker, s: &mut Shared, ticket: u64, job: Job) {
    if !s.accepting {
        s.queued.push((ticket, job));
        return;
    }
    send(worker, s, ticket, &job);
    if !s.ready {
        s.unconfirmed.push((ticket, job));
    }
}

fn send(worker: &web_sys::Worker, s: &mut Shared, ticket: u64, job: &Job) {
    let sent = encode_job(ticket, job).and_then(|msg| {
        worker
            .post_message(&msg)
            .map_err(|e| format!("could not reach the background worker: {e:?}"))
    });
    match sent {
        Ok(()) => s.pending.push_back((ticket, job.kind())),
        Err(why) => s.done.push(Finished {
            ticket,
            outcome: job.kind().failed(why),
            ms: 0.0,
            off_thread: true,
            last: true,
        }),
    }
}

thread_local! {
    /// The worker [`prestart`] started, for the app's first [`Worker::warm_up`] to take.
    static EARLY: RefCell<Option<Result<Live, String>>> = const { RefCell::new(None) };
}

/// Starts the background's worker before the app exists (the page's `main` calls this first);
/// the app's background takes it over.
///
/// The promise resolves once the worker's script runs and is sent the module (or it failed, or
/// after `timeout_ms`): the page waits for it before it starts eframe, whose first frames hold
/// its thread for most of a second in headless Chromium, and each step of a worker's start (its
/// script, the module sent to it, its replies) waits for a turn of that thread. (Waiting for
/// the module to be instantiated as well was tried: the landing chart was then built beside
/// eframe's first frames, and on this project's 2-core machine both took longer, ready
/// 2.5–2.8 s against 1.9–2.1 s.)
pub fn prestart(timeout_ms: i32) -> js_sys::Promise {
    EARLY.with_borrow_mut(|early| {
        if early.is_none() {
            *early = Some(Live::start());
        }
        let shared = match early {
            Some(Ok(live)) => Some(live.shared.clone()),
            _ => None,
        };
        js_sys::Promise::new(&mut |resolve, _reject| {
            match &shared {
                Some(shared) if !shared.borrow().accepting => {
                    shared.borrow_mut().on_hello = Some(resolve.clone());
                }
                _ => {
                    let _ = resolve.call0(&JsValue::NULL);
                    return;
                }
            }
            if let Some(window) = web_sys::window() {
                let _ = window
                    .set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, timeout_ms);
            }
        })
    })
}

/// The worker, started with the first job; jobs run on the UI thread once it cannot start.
pub(super) struct Worker {
    live: Option<Live>,
    /// The worker could not start: `why`, and jobs run at submission.
    unavailable: Option<String>,
    /// What finished on the UI thread.
    inline: Vec<Finished>,
    /// Told whenever the worker sends something.
    waker: Option<Waker>,
}

impl Worker {
    pub(super) fn new() -> Self {
        Worker {
            live: None,
            unavailable: None,
            inline: Vec::new(),
            waker: None,
        }
    }

    pub(super) fn set_waker(&mut self, waker: Waker) {
        if let Some(live) = &self.live {
            live.shared.borrow_mut().waker = Some(waker.clone());
        }
        self.waker = Some(waker);
    }

    pub(super) fn warm_up(&mut self) {
        if self.unavailable.is_none() && self.live.is_none() {
            match EARLY
                .with_borrow_mut(Option::take)
                .unwrap_or_else(Live::start)
            {
                Ok(live) => {
                    live.shared.borrow_mut().waker = self.waker.clone();
                    self.live = Some(live);
                }
                Err(why) => self.give_up(why),
            }
        }
    }

    pub(super) fn submit(&mut self, ticket: u64, job: Job) {
        self.warm_up();
        if self.unavailable.is_some() {
            self.run_here(ticket, job);
            return;
        }
        if let Some(live) = &self.live {
            dispatch(&live.worker, &mut live.shared.borrow_mut(), ticket, job);
        }
    }

    fn run_here(&mut self, ticket: u64, job: Job) {
        let inline = &mut self.inline;
        let end = run(ticket, job, false, &mut |f| inline.push(f));
        self.inline.push(end);
    }

    fn give_up(&mut self, why: String) {
        log::warn!("no background worker ({why}): the chart is built on the UI thread");
        crate::console::emit(
            "LP_WORKER",
            serde_json::json!({"off_thread": false, "why": why}),
        );
        self.unavailable = Some(why);
    }

    pub(super) fn take(&mut self) -> Vec<Finished> {
        let mut done = std::mem::take(&mut self.inline);
        let Some(live) = &self.live else { return done };
        let (failed, died, queued) = {
            let mut s = live.shared.borrow_mut();
            done.append(&mut s.done);
            let queued = if s.failed.is_some() {
                let mut jobs = std::mem::take(&mut s.unconfirmed);
                jobs.append(&mut s.queued);
                s.pending.clear();
                jobs
            } else {
                Vec::new()
            };
            (s.failed.take(), s.died.take(), queued)
        };
        if let Some(why) = died {
            // A job panicked: what the worker held fails, said so; the next job starts anew.
            let pending = std::mem::take(&mut live.shared.borrow_mut().pending);
            for (ticket, kind) in pending {
                done.push(Finished {
                    ticket,
                    outcome: kind.failed(format!("the background worker stopped: {why}")),
                    ms: 0.0,
                    off_thread: true,
                    last: true,
                });
            }
            self.live = None;
        } else if let Some(why) = failed {
            // It never started: its jobs run here, and every later one.
            self.live = None;
            self.give_up(why);
            for (ticket, job) in queued {
                self.run_here(ticket, job);
            }
            done.append(&mut self.inline);
        }
        done
    }

    pub(super) fn cancel(&mut self) {
        // Dropping the worker terminates it, mid-job if it must; its results never arrive.
        self.live = None;
        self.inline.clear();
    }

    pub(super) fn wait(&mut self, _timeout_ms: f64) {}

    pub(super) fn off_thread(&self) -> bool {
        self.unavailable.is_none()
    }
}

const CHART: &str = "chart";
const ADAPT: &str = "adapt";
const ADAPT_PROGRESS: &str = "adapt_progress";
const ADAPTED: &str = "adapted";
const RECORD: &str = "record";
const ARENA: &str = "arena";
const ARENA_PROGRESS: &str = "arena_progress";

fn head(tag: &str, ticket: u64, ms: f64) -> Array {
    [
        JsValue::from_str(tag),
        JsValue::from_f64(ticket as f64),
        JsValue::from_f64(ms),
    ]
    .iter()
    .collect()
}

fn encode_job(ticket: u64, job: &Job) -> Result<Array, String> {
    let rows = |mask: &Mask| Uint32Array::from(&mask.rows()[..]);
    let points = |points: &[usize]| {
        let points: Vec<u32> = points.iter().map(|&p| p as u32).collect();
        Uint32Array::from(&points[..])
    };
    Ok(match job {
        Job::Chart {
            mask,
            points: p,
            holds_query,
        } => {
            let msg = head(CHART, ticket, 0.0);
            msg.push(&rows(mask));
            msg.push(&points(p));
            msg.push(&JsValue::from_bool(*holds_query));
            msg
        }
        Job::Adapt {
            shipped,
            mask,
            points: p,
            holds_query,
            steps,
        } => {
            let bytes = shipped.to_bytes().map_err(|e| e.to_string())?;
            let msg = head(ADAPT, ticket, 0.0);
            msg.push(&rows(mask));
            msg.push(&points(p));
            msg.push(&JsValue::from_bool(*holds_query));
            msg.push(&JsValue::from_f64(*steps as f64));
            msg.push(&Uint8Array::from(&bytes[..]));
            msg
        }
        Job::Arena {
            mask,
            maps,
            queries,
            seed,
        } => {
            let msg = head(ARENA, ticket, 0.0);
            msg.push(&rows(mask));
            let encoded = Array::new();
            for (name, map) in maps {
                let map = encode_map(name, map)?;
                encoded.push(&map);
            }
            msg.push(&encoded);
            msg.push(&JsValue::from_f64(*queries as f64));
            msg.push(&seed_value(*seed));
            msg
        }
        Job::Record {
            mask,
            map,
            grid,
            start,
            goal,
            planner,
            seed,
        } => {
            let msg = head(RECORD, ticket, 0.0);
            let map = encode_map("", map)?;
            msg.push(&rows(mask));
            msg.push(&map);
            msg.push(
                &grid
                    .as_ref()
                    .map_or(JsValue::NULL, |g| grid_array(g).into()),
            );
            msg.push(&joints_array(&[*start, *goal]));
            msg.push(&JsValue::from_str(planner.name()));
            msg.push(&seed_value(*seed));
            msg
        }
    })
}

/// A seed as sent: any u64, as a string (a float would round it).
fn seed_value(seed: u64) -> JsValue {
    JsValue::from_str(&seed.to_string())
}

fn seed_of(v: &JsValue) -> Result<u64, String> {
    v.as_string()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| "no seed".into())
}

/// A map of an arena job: `[name, "identity"]`, `[name, "generator", weights]` or
/// `[name, "chart", parts]`.
fn encode_map(name: &str, map: &SceneMap) -> Result<Array, String> {
    let msg = Array::of1(&JsValue::from_str(name));
    match map {
        SceneMap::Identity => {
            msg.push(&JsValue::from_str("identity"));
        }
        SceneMap::Generator(g) => {
            let bytes = g.to_bytes().map_err(|e| e.to_string())?;
            msg.push(&JsValue::from_str("generator"));
            msg.push(&Uint8Array::from(&bytes[..]));
        }
        SceneMap::Chart(c) => {
            msg.push(&JsValue::from_str("chart"));
            msg.push(&encode_chart(&c.to_parts()));
        }
    }
    Ok(msg)
}

fn decode_map(msg: &JsValue) -> Result<(String, SceneMap), String> {
    let msg = msg.dyn_ref::<Array>().ok_or("a map that is not an array")?;
    let name = msg.get(0).as_string().ok_or("a map without a name")?;
    let map = match msg.get(1).as_string().as_deref() {
        Some("identity") => SceneMap::Identity,
        Some("generator") => SceneMap::Generator(Arc::new(generator_of(&typed_u8(&msg.get(2))?)?)),
        Some("chart") => SceneMap::Chart(Arc::new(decode_chart_parts(&msg.get(2))?)),
        other => return Err(format!("a map of an unknown kind {other:?}")),
    };
    Ok((name, map))
}

/// The generator of these weights (the worker's [`TEMPLATE`]'s architecture).
fn generator_of(bytes: &[u8]) -> Result<SceneGenerator, String> {
    TEMPLATE
        .with(|t| t.as_ref().map(|t| t.with_bytes(bytes)))
        .ok_or("the worker has no generator")?
        .map_err(|e| e.to_string())
}

thread_local! {
    /// The worker's template for the generator's weights: the shipped generator folded on the
    /// empty scene (every scene's folded network has its architecture).
    static TEMPLATE: Option<SceneGenerator> = crate::mapping_source().0.scene(&Mask::EMPTY);
}

fn decode_job(msg: &Array) -> Result<(u64, Job), String> {
    let ticket = msg.get(1).as_f64().ok_or("no ticket")? as u64;
    let rows: [u32; ROWS] = typed_u32(&msg.get(3))?
        .try_into()
        .map_err(|_| "a mask of the wrong size")?;
    let mask = Mask::from_rows(rows);
    let points = || -> Result<Vec<usize>, String> {
        Ok(typed_u32(&msg.get(4))?
            .into_iter()
            .map(|p| p as usize)
            .collect())
    };
    let holds_query = msg.get(5).as_bool().unwrap_or(false);
    let job = match msg.get(0).as_string().as_deref() {
        Some(CHART) => Job::Chart {
            mask,
            points: points()?,
            holds_query,
        },
        Some(ADAPT) => Job::Adapt {
            steps: msg.get(6).as_f64().ok_or("no steps")? as usize,
            shipped: Box::new(generator_of(&typed_u8(&msg.get(7))?)?),
            mask,
            points: points()?,
            holds_query,
        },
        Some(ARENA) => Job::Arena {
            mask,
            maps: Array::from(&msg.get(4))
                .iter()
                .map(|m| decode_map(&m))
                .collect::<Result<_, _>>()?,
            queries: msg.get(5).as_f64().ok_or("no query count")? as usize,
            seed: seed_of(&msg.get(6))?,
        },
        Some(RECORD) => {
            let ends = joints_of(&msg.get(6))?;
            let [start, goal] = ends[..] else {
                return Err("a recording without its two ends".into());
            };
            let grid = msg.get(5);
            Job::Record {
                mask,
                map: decode_map(&msg.get(4))?.1,
                grid: if grid.is_null() {
                    None
                } else {
                    Some(grid_of(&grid)?)
                },
                start,
                goal,
                planner: msg
                    .get(7)
                    .as_string()
                    .ok_or("no planner")?
                    .parse::<PlannerId>()
                    .map_err(|e| e.to_string())?,
                seed: seed_of(&msg.get(8))?,
            }
        }
        other => return Err(format!("an unknown job {other:?}")),
    };
    Ok((ticket, job))
}

fn map_bytes(map: &AdaptedMap) -> Result<Vec<u8>, String> {
    match map {
        AdaptedMap::Map(g) => g.to_bytes().map_err(|e| e.to_string()),
        AdaptedMap::Bytes(b) => Ok(b.clone()),
    }
}

fn encode_finished(f: Finished) -> Array {
    match f.outcome {
        Outcome::Chart(chart) => {
            let msg = head(CHART, f.ticket, f.ms);
            push_result(&msg, chart, |msg, c| {
                msg.push(&encode_chart(&c.chart.into_parts()));
                msg.push(&grid_array(&c.grid));
                msg.push(&joints_array(&c.samples));
            });
            msg
        }
        Outcome::AdaptProgress { steps, map, grid } => match map_bytes(&map) {
            Ok(bytes) => {
                let msg = head(ADAPT_PROGRESS, f.ticket, f.ms);
                msg.push(&JsValue::from_f64(steps as f64));
                msg.push(&Uint8Array::from(&bytes[..]));
                msg.push(&grid_array(&grid));
                msg
            }
            // Progress that cannot be sent is skipped; the end says what went wrong.
            Err(why) => {
                log::error!("adaptation progress not sent: {why}");
                Array::of1(&JsValue::from_str("skip"))
            }
        },
        Outcome::Adapted(end) => {
            let msg = head(ADAPTED, f.ticket, f.ms);
            // The weights first: where they cannot be read, the end says so.
            let end = end.and_then(|a| Ok((map_bytes(&a.map)?, a)));
            push_result(&msg, end, |msg, (bytes, a)| {
                msg.push(&Uint8Array::from(&bytes[..]));
                msg.push(&JsValue::from_f64(a.steps as f64));
                msg.push(&JsValue::from_f64(a.refine_ms));
                msg.push(&JsValue::from_f64(a.choose_ms));
                msg.push(&JsValue::from_str(
                    &serde_json::to_string(&a.choice).unwrap_or_default(),
                ));
                msg.push(&grid_array(&a.grid));
                msg.push(&joints_array(&a.samples));
                msg.push(&JsValue::from_bool(a.toward_chart));
            });
            msg
        }
        Outcome::Recorded(trace) => {
            let msg = head(RECORD, f.ticket, f.ms);
            push_result(&msg, trace, |msg, trace| encode_trace(msg, &trace));
            msg
        }
        Outcome::Arena(part) => {
            let tag = if f.last { ARENA } else { ARENA_PROGRESS };
            let msg = head(tag, f.ticket, f.ms);
            push_result(&msg, part, |msg, part| encode_arena_part(msg, &part));
            msg
        }
    }
}

/// A result after the head: `true` and what `ok` pushes of its value, or `false` and why.
fn push_result<T>(msg: &Array, result: Result<T, String>, ok: impl FnOnce(&Array, T)) {
    match result {
        Ok(value) => {
            msg.push(&JsValue::TRUE);
            ok(msg, value);
        }
        Err(why) => {
            msg.push(&JsValue::FALSE);
            msg.push(&JsValue::from_str(&why));
        }
    }
}

/// A recorded search after the head: its points (θ1, θ2, z1, z2 each, the latent NaN where
/// it has none), its steps (kind and three fields each) and its counts.
fn encode_trace(msg: &Array, trace: &Trace) {
    let points: Vec<f64> = trace
        .points()
        .iter()
        .flat_map(|p| {
            let z = p.z.unwrap_or(DVec2::NAN);
            [p.theta.x, p.theta.y, z.x, z.y]
        })
        .collect();
    let steps: Vec<u32> = trace
        .steps()
        .iter()
        .flat_map(|s| match *s {
            Step::Expand(p) => [0, p, 0, 0],
            Step::Reach { from, to } => [1, from, to, 0],
            Step::Grow { tree, from, to } => [2, from, to, u32::from(tree)],
            Step::Reject { from, to } => [3, from, to, 0],
            Step::Check(n) => [4, n, 0, 0],
        })
        .collect();
    let c = trace.counts();
    let counts = [c.expanded, c.reached, c.grown, c.checks, c.prepared_checks].map(|n| n as f64);
    msg.push(&Float64Array::from(&points[..]));
    msg.push(&Uint32Array::from(&steps[..]));
    msg.push(&Float64Array::from(&counts[..]));
}

fn decode_trace(msg: &Array) -> Result<Trace, String> {
    let points = typed_f64(&msg.get(4))?
        .chunks_exact(4)
        .map(|p| TracePoint {
            theta: DVec2::new(p[0], p[1]),
            z: (!p[2].is_nan()).then(|| DVec2::new(p[2], p[3])),
        })
        .collect();
    let steps = typed_u32(&msg.get(5))?
        .chunks_exact(4)
        .map(|s| match s[0] {
            0 => Ok(Step::Expand(s[1])),
            1 => Ok(Step::Reach {
                from: s[1],
                to: s[2],
            }),
            2 => Ok(Step::Grow {
                tree: u8::try_from(s[3]).map_err(|_| "a tree past 255")?,
                from: s[1],
                to: s[2],
            }),
            3 => Ok(Step::Reject {
                from: s[1],
                to: s[2],
            }),
            4 => Ok(Step::Check(s[1])),
            _ => Err("a step of an unknown kind"),
        })
        .collect::<Result<_, _>>()?;
    let c = typed_f64(&msg.get(6))?;
    let [expanded, reached, grown, checks, prepared_checks] = c[..] else {
        return Err("a search's counts of the wrong length".into());
    };
    let counts = Counts {
        expanded: expanded as usize,
        reached: reached as usize,
        grown: grown as usize,
        checks: checks as usize,
        prepared_checks: prepared_checks as usize,
    };
    Trace::from_parts(points, steps, counts).ok_or_else(|| "a step past the search's points".into())
}

/// An arena's part after the head: queries (start and goal of each), then each outcome's
/// query, map, planner, validity, joint length and time, column by column.
fn encode_arena_part(msg: &Array, part: &ArenaPart) {
    let ends: Vec<DVec2> = part.queries.iter().flat_map(|&(a, b)| [a, b]).collect();
    msg.push(&joints_array(&ends));
    let o = &part.outcomes;
    let column_u32 = |f: &dyn Fn(&arena::Outcome) -> u32| -> Uint32Array {
        Uint32Array::from(&o.iter().map(f).collect::<Vec<_>>()[..])
    };
    let column_f64 = |f: &dyn Fn(&arena::Outcome) -> f64| -> Float64Array {
        Float64Array::from(&o.iter().map(f).collect::<Vec<_>>()[..])
    };
    msg.push(&column_u32(&|o| o.query as u32));
    msg.push(&column_u32(&|o| o.map as u32));
    msg.push(
        &o.iter()
            .map(|o| JsValue::from_str(o.planner.name()))
            .collect::<Array>(),
    );
    msg.push(&column_u32(&|o| u32::from(o.valid)));
    msg.push(&column_f64(&|o| o.joint_deg));
    msg.push(&column_f64(&|o| o.ms));
}

fn decode_arena_part(msg: &Array) -> Result<ArenaPart, String> {
    let queries = joints_of(&msg.get(4))?
        .chunks_exact(2)
        .map(|q| (q[0], q[1]))
        .collect();
    let query = typed_u32(&msg.get(5))?;
    let map = typed_u32(&msg.get(6))?;
    let planner = Array::from(&msg.get(7));
    let valid = typed_u32(&msg.get(8))?;
    let joint_deg = typed_f64(&msg.get(9))?;
    let ms = typed_f64(&msg.get(10))?;
    let n = query.len();
    if [
        map.len(),
        planner.length() as usize,
        valid.len(),
        joint_deg.len(),
        ms.len(),
    ]
    .iter()
    .any(|&l| l != n)
    {
        return Err("arena outcomes of uneven columns".into());
    }
    let outcomes = (0..n)
        .map(|i| {
            let name = planner.get(i as u32).as_string().unwrap_or_default();
            Ok(arena::Outcome {
                query: query[i] as usize,
                map: map[i] as usize,
                planner: name.parse::<PlannerId>().map_err(|e| e.to_string())?,
                valid: valid[i] != 0,
                joint_deg: joint_deg[i],
                ms: ms[i],
            })
        })
        .collect::<Result<_, String>>()?;
    Ok(ArenaPart { queries, outcomes })
}

/// A chart's parts as an array: vertices (latent and joints of each), triangles, boundary,
/// stats, the warps' count and their nodes.
fn encode_chart(parts: &ChartParts) -> Array {
    let vertices: Vec<f64> = parts
        .harmonic
        .iter()
        .zip(&parts.joints)
        .flat_map(|(z, q)| [z.x, z.y, q.x, q.y])
        .collect();
    let triangles: Vec<u32> = parts.triangles.iter().flatten().copied().collect();
    let warps: Vec<f64> = parts
        .warps
        .iter()
        .flatten()
        .flat_map(|p| [p.x, p.y])
        .collect();
    [
        Float64Array::from(&vertices[..]).into(),
        Uint32Array::from(&triangles[..]).into(),
        Uint32Array::from(&parts.boundary[..]).into(),
        JsValue::from_str(&serde_json::to_string(&parts.stats).unwrap_or_default()),
        JsValue::from_f64(parts.warps.len() as f64),
        Float64Array::from(&warps[..]).into(),
    ]
    .iter()
    .collect()
}

fn decode_chart(msg: &Array) -> Result<ChartMapped, String> {
    Ok(ChartMapped {
        chart: Box::new(decode_chart_parts(&msg.get(4))?),
        grid: grid_of(&msg.get(5))?,
        samples: joints_of(&msg.get(6))?,
    })
}

fn decode_chart_parts(msg: &JsValue) -> Result<Chart, String> {
    let msg = msg
        .dyn_ref::<Array>()
        .ok_or("chart parts that are not an array")?;
    let vertices = typed_f64(&msg.get(0)).map_err(|_| "no vertices")?;
    let flat = typed_u32(&msg.get(1))?;
    let boundary = typed_u32(&msg.get(2))?;
    let stats: ChartStats = serde_json::from_str(&msg.get(3).as_string().unwrap_or_default())
        .map_err(|e| e.to_string())?;
    let triangles = flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    let count = msg.get(4).as_f64().ok_or("no warp count")? as usize;
    let nodes = typed_f64(&msg.get(5)).map_err(|_| "no warps")?;
    let per = nodes.len().checked_div(count).unwrap_or(0);
    let warps = if count == 0 {
        Vec::new()
    } else if per % 2 == 0 && per * count == nodes.len() {
        nodes
            .chunks_exact(per)
            .map(|w| w.chunks_exact(2).map(|p| DVec2::new(p[0], p[1])).collect())
            .collect()
    } else {
        return Err("warps of uneven size".into());
    };
    let (harmonic, joints) = vertices
        .chunks_exact(4)
        .map(|v| (DVec2::new(v[0], v[1]), DVec2::new(v[2], v[3])))
        .unzip();
    Chart::from_parts(ChartParts {
        harmonic,
        joints,
        triangles,
        boundary,
        warps,
        stats,
    })
    .map_err(|e| e.to_string())
}

fn decode_adapted(msg: &Array) -> Result<Adaptation, String> {
    Ok(Adaptation {
        map: AdaptedMap::Bytes(typed_u8(&msg.get(4))?),
        steps: msg.get(5).as_f64().ok_or("no steps")? as usize,
        refine_ms: msg.get(6).as_f64().unwrap_or(0.0),
        choose_ms: msg.get(7).as_f64().unwrap_or(0.0),
        choice: serde_json::from_str(&msg.get(8).as_string().unwrap_or_default())
            .map_err(|e| e.to_string())?,
        grid: grid_of(&msg.get(9))?,
        samples: joints_of(&msg.get(10))?,
        toward_chart: msg.get(11).as_bool() == Some(true),
    })
}

fn decode_finished(msg: &Array) -> Result<Finished, String> {
    let tag = msg.get(0).as_string();
    let ticket = msg.get(1).as_f64().ok_or("no ticket")? as u64;
    let ms = msg.get(2).as_f64().unwrap_or(0.0);
    let ok = msg.get(3).as_bool() == Some(true);
    let why = || msg.get(4).as_string().unwrap_or_default();
    let (outcome, last) = match tag.as_deref() {
        Some(CHART) => (
            Outcome::Chart(if ok { decode_chart(msg) } else { Err(why()) }),
            true,
        ),
        Some(ADAPTED) => (
            Outcome::Adapted(if ok { decode_adapted(msg) } else { Err(why()) }),
            true,
        ),
        Some(RECORD) => (
            Outcome::Recorded(if ok { decode_trace(msg) } else { Err(why()) }),
            true,
        ),
        Some(tag @ (ARENA | ARENA_PROGRESS)) => (
            Outcome::Arena(if ok {
                decode_arena_part(msg)
            } else {
                Err(why())
            }),
            tag == ARENA,
        ),
        Some(ADAPT_PROGRESS) => (
            Outcome::AdaptProgress {
                steps: msg.get(3).as_f64().ok_or("no steps")? as usize,
                map: AdaptedMap::Bytes(typed_u8(&msg.get(4))?),
                grid: grid_of(&msg.get(5))?,
            },
            false,
        ),
        other => return Err(format!("an unknown result {other:?}")),
    };
    Ok(Finished {
        ticket,
        outcome,
        ms,
        off_thread: true,
        last,
    })
}

/// A mapped grid as `[configurations, collides]` (a Float64Array and a Uint8Array).
fn grid_array(grid: &MappedGrid) -> Array {
    let collides: Vec<u8> = grid.collides.iter().map(|&c| u8::from(c)).collect();
    Array::of2(
        &joints_array(&grid.thetas),
        &Uint8Array::from(&collides[..]),
    )
}

fn grid_of(v: &JsValue) -> Result<MappedGrid, String> {
    let a = v.dyn_ref::<Array>().ok_or("a grid that is not an array")?;
    let thetas = joints_of(&a.get(0))?;
    let collides: Vec<bool> = typed_u8(&a.get(1))?.into_iter().map(|c| c != 0).collect();
    if collides.len() != thetas.len() {
        return Err("a grid's checks and nodes differ in count".into());
    }
    Ok(MappedGrid { thetas, collides })
}

/// Configurations as one Float64Array, θ1 and θ2 of each in turn.
fn joints_array(q: &[DVec2]) -> Float64Array {
    let flat: Vec<f64> = q.iter().flat_map(|q| [q.x, q.y]).collect();
    Float64Array::from(&flat[..])
}

fn joints_of(v: &JsValue) -> Result<Vec<DVec2>, String> {
    let flat = v
        .dyn_ref::<Float64Array>()
        .map(Float64Array::to_vec)
        .ok_or("not a Float64Array")?;
    Ok(flat
        .chunks_exact(2)
        .map(|q| DVec2::new(q[0], q[1]))
        .collect())
}

fn typed_u8(v: &JsValue) -> Result<Vec<u8>, String> {
    v.dyn_ref::<Uint8Array>()
        .map(Uint8Array::to_vec)
        .ok_or_else(|| "not a Uint8Array".into())
}

fn typed_f64(v: &JsValue) -> Result<Vec<f64>, String> {
    v.dyn_ref::<Float64Array>()
        .map(Float64Array::to_vec)
        .ok_or_else(|| "not a Float64Array".into())
}

fn typed_u32(v: &JsValue) -> Result<Vec<u32>, String> {
    v.dyn_ref::<Uint32Array>()
        .map(Uint32Array::to_vec)
        .ok_or_else(|| "not a Uint32Array".into())
}

/// The worker's side, called by the worker script once the module is instantiated: answers
/// each job message with its result, in order, after saying it is ready.
pub fn worker_main() {
    let scope: web_sys::DedicatedWorkerGlobalScope = js_sys::global().unchecked_into();
    let reply_to = scope.clone();
    let on_message =
        Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
            let post = |f: Finished| {
                if let Err(e) = reply_to.post_message(&encode_finished(f)) {
                    log::error!("the background worker could not reply: {e:?}");
                }
            };
            let msg = Array::from(&e.data());
            match decode_job(&msg) {
                Ok((ticket, job)) => {
                    let end = run(ticket, job, true, &mut |f| post(f));
                    post(end);
                }
                // Only a bug sends such a job; its ticket fails, said so.
                Err(why) => {
                    let kind = match msg.get(0).as_string().as_deref() {
                        Some(ADAPT) => JobKind::Adapt,
                        Some(ARENA) => JobKind::Arena,
                        Some(RECORD) => JobKind::Record,
                        _ => JobKind::Chart,
                    };
                    post(Finished {
                        ticket: msg.get(1).as_f64().unwrap_or(0.0) as u64,
                        outcome: kind.failed(format!("the job was not read: {why}")),
                        ms: 0.0,
                        off_thread: true,
                        last: true,
                    });
                }
            }
        });
    scope.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    // The handler lives as long as the worker.
    on_message.forget();
    if let Err(e) = scope.post_message(&Array::of1(&JsValue::from_str("ready"))) {
        log::error!("the background worker could not say it is ready: {e:?}");
    }
}
