//! Browser files: rfd's asynchronous picker to open, downloads to save and export.

use std::cell::RefCell;
use std::rc::Rc;

use eframe::wasm_bindgen::closure::Closure;
use eframe::wasm_bindgen::{JsCast as _, JsValue};
use hexfleet_core::export::{ExportFile, Format};

use super::{FileStatus, OpenKind, Opened};

/// The browser's picker (asynchronous: the file arrives in a later frame) and downloads.
#[derive(Default)]
pub struct Files {
    picked: Rc<RefCell<Option<Opened>>>,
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

/// Offers `files` (name, contents) as downloads.
fn download(files: Vec<(String, Vec<u8>)>) {
    for (name, contents) in files {
        download_bytes(&name, contents);
    }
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

    /// Offers `text` as the download `plan.json`.
    #[allow(clippy::unnecessary_wraps)] // the native back-end's signature
    pub fn save_plan(&mut self, text: &str) -> Option<Result<String, String>> {
        download(vec![("plan.json".into(), text.as_bytes().to_vec())]);
        Some(Ok("plan.json (a download)".into()))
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

    /// Offers the export files as downloads (a browser has no folders to write).
    #[allow(clippy::unnecessary_wraps)] // the native back-end's signature
    pub fn export(&mut self, format: Format, files: &[ExportFile]) -> Option<FileStatus> {
        let n = files.len();
        download(files.iter().map(|f| (f.name.clone(), f.contents.clone())).collect());
        Some(FileStatus::Done(format!("exported {n} {} file(s) as downloads", format.name())))
    }
}
