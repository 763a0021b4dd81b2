//! Browser files: rfd's asynchronous picker to open; saves through the File
//! System Access API where the browser has it (the user picks a file once,
//! Save writes to it again), else downloads; exports as one zip download.

use std::cell::RefCell;
use std::rc::Rc;

use eframe::wasm_bindgen::closure::Closure;
use eframe::wasm_bindgen::{JsCast as _, JsValue};
use hexfleet_core::export::archive::{archive, archive_name};
use hexfleet_core::export::{ExportFile, Format};

use super::file_system;
use super::{FileStatus, OpenKind, Opened, SavePoint, Saved};

/// Saves' outcomes, each with what it wrote, delivered by their
/// asynchronous writes in the order they finish.
type SaveSlot = Rc<RefCell<std::collections::VecDeque<(Result<Saved, String>, SavePoint)>>>;

/// The browser's picker (asynchronous: the file arrives in a later frame) and downloads.
#[derive(Default)]
pub struct Files {
    picked: Rc<RefCell<Option<Opened>>>,
    /// The file the plan was last saved to (a `FileSystemFileHandle`).
    handle: Rc<RefCell<Option<JsValue>>>,
    /// The outcome of the latest save through the file system.
    saved: SaveSlot,
    /// Whether the page has unsaved edits (read by the before-unload hook).
    unsaved: Rc<std::cell::Cell<bool>>,
    /// The before-unload hook, kept alive while the app runs.
    unload_hook: Option<
        eframe::wasm_bindgen::closure::Closure<dyn FnMut(eframe::web_sys::Event) -> eframe::wasm_bindgen::JsValue>,
    >,
}

/// Offers `bytes` as the download `name`.
pub fn download_bytes(name: &str, bytes: Vec<u8>) {
    let name = name.to_owned();
    wasm_bindgen_futures::spawn_local(async move {
        if let Some(handle) = rfd::AsyncFileDialog::new().set_file_name(&name).save_file().await
            && let Err(err) = handle.write(&bytes).await
        {
            log::error!("download of {name} failed: {err}");
        }
    });
}

impl Files {
    /// Opens the browser's file picker for a file of `kind`; the file
    /// arrives in [`Files::take_opened`] (a repaint of `ctx` is requested
    /// then, so an idle page takes it at once).
    pub fn open_dialog(&mut self, kind: OpenKind, ctx: &egui::Context) {
        let slot = Rc::clone(&self.picked);
        let ctx = ctx.clone();
        let (name, extensions) = kind.filter();
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(file) = rfd::AsyncFileDialog::new().add_filter(name, extensions).pick_file().await {
                let bytes = file.read().await;
                *slot.borrow_mut() = Some(Opened::new(kind, file.file_name(), Ok(bytes)));
                ctx.request_repaint();
            }
        });
    }

    /// The file the picker delivered since the last call, if any.
    pub fn take_opened(&mut self) -> Option<Opened> {
        self.picked.borrow_mut().take()
    }

    /// Saves `text`: where the browser has the File System Access API,
    /// into the file the plan was saved to last (`again`, once there is
    /// one) or one the user picks, and the outcome arrives in
    /// [`Files::take_saved`] (`None` now); elsewhere as the download
    /// `plan.json`, which cannot be confirmed.
    pub fn save_plan(
        &mut self,
        text: &str,
        again: bool,
        ctx: &egui::Context,
        point: SavePoint,
    ) -> Option<(Result<Saved, String>, SavePoint)> {
        let Some(picker) = file_system::save_picker() else {
            download_bytes("plan.json", text.as_bytes().to_vec());
            return Some((Ok(Saved { name: "plan.json (a download)".into(), confirmed: false }), point));
        };
        let known = if again { self.handle.borrow().clone() } else { None };
        let (handle_slot, saved, ctx, text) =
            (Rc::clone(&self.handle), Rc::clone(&self.saved), ctx.clone(), text.to_owned());
        wasm_bindgen_futures::spawn_local(async move {
            let handle = match known {
                Some(handle) => handle,
                None => match file_system::pick(&picker, "plan.json").await {
                    Ok(Some(handle)) => handle,
                    Ok(None) => return, // cancelled: nothing written, nothing marked
                    Err(err) => {
                        saved.borrow_mut().push_back((Err(format!("cannot save: {err}")), point));
                        ctx.request_repaint();
                        return;
                    }
                },
            };
            let written = file_system::write(&handle, &text).await;
            let outcome = match written {
                Ok(name) => {
                    *handle_slot.borrow_mut() = Some(handle);
                    Ok(Saved { name, confirmed: true })
                }
                Err(err) => Err(format!("cannot save: {err}")),
            };
            saved.borrow_mut().push_back((outcome, point));
            ctx.request_repaint();
        });
        None
    }

    /// The outcome of a save through the file system, once it is written,
    /// with what it wrote.
    pub fn take_saved(&mut self) -> Option<(Result<Saved, String>, SavePoint)> {
        self.saved.borrow_mut().pop_front()
    }

    /// Forgets the file the plan was saved to (another document was
    /// opened): the next Save asks for a file.
    pub fn forget_saved_file(&mut self) {
        self.handle.borrow_mut().take();
    }

    /// Shows `title` as the page's title, and makes the browser ask before
    /// leaving the page while `unsaved`.
    pub fn document_changed(&mut self, title: &str, unsaved: bool) {
        if let Some(document) = eframe::web_sys::window().and_then(|w| w.document()) {
            document.set_title(title);
        }
        self.unsaved.set(unsaved);
        if self.unload_hook.is_none() {
            let flag = Rc::clone(&self.unsaved);
            let hook =
                Closure::<dyn FnMut(eframe::web_sys::Event) -> JsValue>::new(move |event: eframe::web_sys::Event| {
                    if flag.get() {
                        // The browser shows its own "leave the page?" prompt (the
                        // returned text is the older browsers' way of asking).
                        event.prevent_default();
                        JsValue::from_str("There are unsaved edits.")
                    } else {
                        JsValue::UNDEFINED
                    }
                });
            if let Some(window) = eframe::web_sys::window() {
                window.set_onbeforeunload(Some(hook.as_ref().unchecked_ref()));
            }
            self.unload_hook = Some(hook);
        }
    }

    /// Offers the export files as one download, a zip archive of the
    /// export folder (a browser has no folders to write).
    #[allow(clippy::unnecessary_wraps)] // the native back-end's signature
    pub fn export(&mut self, format: Format, files: &[ExportFile]) -> Option<FileStatus> {
        let name = archive_name(format);
        Some(match archive(format, files) {
            Ok(bytes) => {
                download_bytes(&name, bytes);
                FileStatus::Done(format!("exported {} {} file(s) as {name} (a download)", files.len(), format.name()))
            }
            Err(err) => FileStatus::Failed(format!("export failed: {err}")),
        })
    }
}
