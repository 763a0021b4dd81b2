//! The planner inside the page's dedicated Web Worker (`web/worker.js`
//! starts a second instance of the bundle there, and `main` calls [`serve`]).
//!
//! Commands arrive as message events and go into a [`Mailbox`]; the
//! [`Engine`] works in slices of [`SLICE`], each its own task (posted
//! through a `MessageChannel`, which unlike `setTimeout(0)` is not clamped),
//! so the commands that came during a slice are taken before the next one:
//! a newer edit supersedes the run within a step, as on the desktop's thread.
//! Updates go back as `MessagePack` bytes in a transferred buffer.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast as _;
use wasm_bindgen::JsValue;
use wasm_bindgen::closure::Closure;
use web_sys::{DedicatedWorkerGlobalScope, MessageChannel, MessageEvent};
use web_time::Duration;

use super::engine::Engine;
use super::mailbox::Mailbox;
use super::wire::{self, Message};
use super::{Command, Update};

/// Longest slice of work between two looks at the commands.
const SLICE: Duration = Duration::from_millis(8);

/// The worker's state, shared by its event handlers.
struct Scope {
    global: DedicatedWorkerGlobalScope,
    engine: Engine,
    mailbox: Mailbox,
    /// Whether a slice is posted and not run yet.
    scheduled: bool,
    /// The timer that posts the next slice of a paced run, while it waits.
    timer: Option<i32>,
    channel: MessageChannel,
}

/// Whether this code runs in a dedicated worker (not in the page).
pub fn in_worker() -> bool {
    js_sys::global().dyn_ref::<DedicatedWorkerGlobalScope>().is_some()
}

/// Sends `message` to the page, its bytes' buffer transferred.
fn post(global: &DedicatedWorkerGlobalScope, message: &Message) {
    let bytes = wire::encode(message).or_else(|error| {
        // A plan that cannot be encoded is reported rather than lost.
        let generation = match message {
            Message::Update(update) => update.generation(),
            Message::Ready | Message::Started { .. } => 0,
        };
        wire::encode(&Message::Update(Update::Failed { generation, error }))
    });
    let Ok(bytes) = bytes else { return };
    let array = js_sys::Uint8Array::from(bytes.as_slice());
    let transfer = js_sys::Array::of1(&array.buffer());
    if let Err(err) = global.post_message_with_transfer(&array, &transfer) {
        log::error!("the planning worker could not post a message: {err:?}");
    }
}

impl Scope {
    /// Posts the next slice, unless one is posted already (a waiting timer
    /// is cleared: the slice comes now).
    fn schedule(&mut self) {
        if let Some(timer) = self.timer.take() {
            self.global.clear_timeout_with_handle(timer);
        }
        if !self.scheduled {
            self.scheduled = true;
            if let Err(err) = self.channel.port2().post_message(&JsValue::NULL) {
                log::error!("the planning worker could not schedule its work: {err:?}");
            }
        }
    }

    /// One slice: the pending commands, then up to [`SLICE`] of work.
    /// Returns how long to wait before the next (none when idle).
    fn slice(&mut self) -> Option<Duration> {
        self.scheduled = false;
        let global = self.global.clone();
        let mut emit = |update: Update| post(&global, &Message::from(update));
        self.mailbox.take().apply_to(&mut self.engine, &mut emit);
        if !self.engine.can_advance() {
            return None;
        }
        self.engine.advance(SLICE, &mut emit);
        self.engine.can_advance().then(|| self.engine.next_wake().unwrap_or(Duration::ZERO))
    }
}

/// Runs `scope`'s next slice and posts or times the one after it.
fn run_slice(scope: &Rc<RefCell<Scope>>) {
    let wait = scope.borrow_mut().slice();
    match wait {
        None => {}
        Some(wait) if wait.is_zero() || scope.borrow().mailbox.is_pending() => scope.borrow_mut().schedule(),
        Some(wait) => {
            // An animation between two steps: come back when the next is due
            // (one timer at a time; a command that comes first clears it).
            if scope.borrow().timer.is_some() || scope.borrow().scheduled {
                return;
            }
            let again = Rc::clone(scope);
            let timer = Closure::once_into_js(move || {
                let mut scope = again.borrow_mut();
                scope.timer = None;
                scope.schedule();
            });
            let global = scope.borrow().global.clone();
            let ms = wait.as_millis().min(1_000) as i32;
            match global.set_timeout_with_callback_and_timeout_and_arguments_0(timer.unchecked_ref(), ms) {
                Ok(id) => scope.borrow_mut().timer = Some(id),
                Err(_) => scope.borrow_mut().schedule(),
            }
        }
    }
}

/// Serves the page: takes its commands, plans, posts the updates. Returns
/// at once; the event handlers live as long as the worker.
pub fn serve() {
    let Ok(global) = js_sys::global().dyn_into::<DedicatedWorkerGlobalScope>() else { return };
    let channel = match MessageChannel::new() {
        Ok(channel) => channel,
        Err(err) => {
            log::error!("the planning worker has no message channel: {err:?}");
            return;
        }
    };
    let scope = Rc::new(RefCell::new(Scope {
        global: global.clone(),
        engine: Engine::default(),
        mailbox: Mailbox::default(),
        scheduled: false,
        timer: None,
        channel: channel.clone(),
    }));
    let on_slice = {
        let scope = Rc::clone(&scope);
        Closure::<dyn FnMut(MessageEvent)>::new(move |_: MessageEvent| run_slice(&scope))
    };
    channel.port1().set_onmessage(Some(on_slice.as_ref().unchecked_ref()));
    on_slice.forget();
    let on_command = {
        let scope = Rc::clone(&scope);
        Closure::<dyn FnMut(MessageEvent)>::new(move |event: MessageEvent| {
            let bytes = js_sys::Uint8Array::new(&event.data()).to_vec();
            match wire::decode::<Command>(&bytes) {
                Ok(command) => {
                    let mut scope = scope.borrow_mut();
                    scope.mailbox.post(command);
                    scope.schedule();
                }
                Err(error) => log::error!("{error}"),
            }
        })
    };
    global.set_onmessage(Some(on_command.as_ref().unchecked_ref()));
    on_command.forget();
    post(&global, &Message::Ready);
}
