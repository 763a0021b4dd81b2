//! The web back-end, the page's side: the [`Engine`](super::engine::Engine)
//! runs in a dedicated Web Worker, a second instance of this same bundle
//! (`web/worker.js`; [`super::scope`] inside it), so the page keeps drawing
//! at the display's rate while it plans. Commands go to it and updates come
//! back as [`wire`] messages; until the worker says it is up, commands wait
//! in a [`Mailbox`], coalesced.
//!
//! Why a second instance rather than wasm threads: threads need a shared
//! memory, which a page gets only when cross-origin isolated (COOP and
//! COEP headers that a static host or a local file cannot promise) and
//! a nightly toolchain's rebuilt standard library. A second instance needs
//! neither, and the plan is small next to the planning.
//!
//! Where the page cannot start a worker (no module workers, a blocking
//! policy, or `?worker=off`), the in-frame time slices of [`in_frame`] take
//! over, and [`Worker::planner`] says so.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

use hexfleet_core::Scenario;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::closure::Closure;
use web_sys::{ErrorEvent, MessageEvent, WorkerOptions, WorkerType};
use web_time::Duration;

use super::in_frame;
use super::mailbox::Mailbox;
use super::wire::{self, Message};
use super::{Command, Update, WorkerGone};

/// The worker's script, beside the page.
const WORKER_SCRIPT: &str = "./worker.js";

/// What the worker's event handlers saw.
#[derive(Default)]
struct Inbox {
    messages: VecDeque<Vec<u8>>,
    /// The worker's error, once it had one.
    error: Option<String>,
}

/// The page's handle on its Web Worker.
struct Dedicated {
    worker: web_sys::Worker,
    inbox: Rc<RefCell<Inbox>>,
    /// Whether the worker said it is up.
    ready: bool,
    /// Commands sent before it was.
    waiting: Mailbox,
    /// The latest plan asked for (its opening state is rebuilt here).
    latest: Option<(u64, Scenario)>,
    _on_message: Closure<dyn FnMut(MessageEvent)>,
    _on_error: Closure<dyn FnMut(ErrorEvent)>,
}

enum Backend {
    Dedicated(Box<Dedicated>),
    InFrame(Box<in_frame::Worker>),
}

/// The planner of the page: a Web Worker, or time slices in each frame.
pub struct Worker {
    backend: Backend,
    repaint: Rc<dyn Fn()>,
    /// Why the page plans in frames, when it does.
    fallback: Option<String>,
}

/// Whether the page's address asks for the in-frame planner (`worker=off`).
fn worker_turned_off() -> bool {
    web_sys::window()
        .and_then(|w| w.location().search().ok())
        .is_some_and(|search| search.trim_start_matches('?').split('&').any(|pair| pair == "worker=off"))
}

impl Dedicated {
    /// Starts the worker script; why not, if it cannot start.
    fn start(repaint: &Rc<dyn Fn()>) -> Result<Dedicated, String> {
        let options = WorkerOptions::new();
        options.set_type(WorkerType::Module);
        let worker = web_sys::Worker::new_with_options(WORKER_SCRIPT, &options)
            .map_err(|err| format!("no Web Worker: {}", err.as_string().unwrap_or_else(|| format!("{err:?}"))))?;
        let inbox = Rc::new(RefCell::new(Inbox::default()));
        let on_message = {
            let (inbox, repaint) = (Rc::clone(&inbox), Rc::clone(repaint));
            Closure::<dyn FnMut(MessageEvent)>::new(move |event: MessageEvent| {
                let bytes = js_sys::Uint8Array::new(&event.data()).to_vec();
                inbox.borrow_mut().messages.push_back(bytes);
                repaint();
            })
        };
        let on_error = {
            let (inbox, repaint) = (Rc::clone(&inbox), Rc::clone(repaint));
            Closure::<dyn FnMut(ErrorEvent)>::new(move |event: ErrorEvent| {
                event.prevent_default();
                let message = event.message();
                let what = if message.is_empty() { "it could not load".to_owned() } else { message };
                inbox.borrow_mut().error.get_or_insert(format!("the planning worker stopped: {what}"));
                repaint();
            })
        };
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        Ok(Dedicated {
            worker,
            inbox,
            ready: false,
            waiting: Mailbox::default(),
            latest: None,
            _on_message: on_message,
            _on_error: on_error,
        })
    }

    fn post(&self, command: &Command) {
        match wire::encode(command) {
            Ok(bytes) => {
                let array = js_sys::Uint8Array::from(bytes.as_slice());
                let transfer = js_sys::Array::of1(&array.buffer());
                if let Err(err) = self.worker.post_message_with_transfer(&array, &transfer) {
                    self.inbox
                        .borrow_mut()
                        .error
                        .get_or_insert(format!("the planning worker took no command: {err:?}"));
                }
            }
            Err(error) => log::error!("{error}"),
        }
    }

    fn send(&mut self, command: Command) {
        if let Command::Plan { generation, scenario } = &command {
            self.latest = Some((*generation, scenario.clone()));
        }
        if self.ready {
            self.post(&command);
        } else {
            self.waiting.post(command);
        }
    }

    /// The next update; `Err` with the worker's error once it has one.
    fn try_recv(&mut self) -> Result<Option<Update>, String> {
        loop {
            let next = {
                let mut inbox = self.inbox.borrow_mut();
                // What came before an error is taken first (a finished plan, say).
                match inbox.messages.pop_front() {
                    Some(bytes) => Some(bytes),
                    None => match &inbox.error {
                        Some(error) => return Err(error.clone()),
                        None => None,
                    },
                }
            };
            let Some(bytes) = next else { return Ok(None) };
            let message = wire::decode::<Message>(&bytes)?;
            if matches!(message, Message::Ready) {
                self.ready = true;
                for command in self.waiting.take().into_commands() {
                    self.post(&command);
                }
                continue;
            }
            let latest = self.latest.as_ref().map(|(g, s)| (*g, s));
            if let Some(update) = message.into_update(latest) {
                return Ok(Some(update));
            }
        }
    }
}

impl Drop for Dedicated {
    fn drop(&mut self) {
        // No event may reach the handlers once they are freed.
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
        self.worker.terminate();
    }
}

impl Worker {
    /// Starts the planner; `repaint` is called whenever there is news.
    pub fn new(repaint: impl Fn() + Send + 'static) -> Worker {
        let repaint: Rc<dyn Fn()> = Rc::new(repaint);
        let started = if worker_turned_off() {
            Err("the page's address says worker=off".to_owned())
        } else {
            Dedicated::start(&repaint)
        };
        match started {
            Ok(dedicated) => Worker { backend: Backend::Dedicated(Box::new(dedicated)), repaint, fallback: None },
            Err(reason) => Worker::in_frame(repaint, reason),
        }
    }

    fn in_frame(repaint: Rc<dyn Fn()>, reason: String) -> Worker {
        log::warn!("planning in time slices of each frame: {reason}");
        let again = Rc::clone(&repaint);
        Worker {
            backend: Backend::InFrame(Box::new(in_frame::Worker::new(move || again()))),
            repaint,
            fallback: Some(reason),
        }
    }

    /// Takes a command; never blocks on the planning.
    pub fn send(&mut self, command: Command) {
        match &mut self.backend {
            Backend::Dedicated(dedicated) => dedicated.send(command),
            Backend::InFrame(worker) => worker.send(command),
        }
    }

    /// The next update, if one is waiting; an error once the worker is
    /// gone. A worker that failed before it was ever up (its script or
    /// module could not load) is replaced by the in-frame planner, with
    /// the commands it was sent.
    pub fn try_recv(&mut self) -> Result<Option<Update>, WorkerGone> {
        let (reason, waiting) = match &mut self.backend {
            Backend::InFrame(worker) => return worker.try_recv(),
            Backend::Dedicated(dedicated) => match dedicated.try_recv() {
                Ok(update) => return Ok(update),
                Err(reason) if dedicated.ready => return Err(WorkerGone { reason }),
                Err(reason) => (reason, dedicated.waiting.take()),
            },
        };
        *self = Worker::in_frame(Rc::clone(&self.repaint), reason);
        for command in waiting.into_commands() {
            self.send(command);
        }
        Ok(None)
    }

    /// The in-frame planner's slice of this frame (nothing for a worker).
    pub fn tick(&self, budget: Duration) {
        if let Backend::InFrame(worker) = &self.backend {
            worker.tick(budget);
        }
    }

    /// Whether a run needs frames to go on (the in-frame planner).
    pub fn works_in_frames(&self) -> bool {
        matches!(self.backend, Backend::InFrame(_))
    }

    /// How this page plans, in a few words.
    pub fn planner(&self) -> String {
        match &self.fallback {
            None => "a Web Worker".to_owned(),
            Some(reason) => format!("time slices of each frame ({reason})"),
        }
    }
}
