//! Browser files: rfd's asynchronous picker to open, downloads to save and export.

use std::cell::RefCell;
use std::rc::Rc;

use hexfleet_core::export::{ExportFile, Format};

use super::{FileStatus, Opened};

/// The browser's picker (asynchronous: the file arrives in a later frame) and downloads.
#[derive(Debug, Default)]
pub struct Files {
    picked: Rc<RefCell<Option<Opened>>>,
}

/// Offers `files` (name, contents) as downloads.
fn download(files: Vec<(String, String)>) {
    for (name, contents) in files {
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(handle) = rfd::AsyncFileDialog::new().set_file_name(&name).save_file().await
                && let Err(err) = handle.write(contents.as_bytes()).await
            {
                log::error!("download of {name} failed: {err}");
            }
        });
    }
}

impl Files {
    /// Opens the browser's file picker; the file arrives in [`Files::take_opened`].
    pub fn open_dialog(&mut self) {
        let slot = Rc::clone(&self.picked);
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(file) = rfd::AsyncFileDialog::new().add_filter("hexfleet plan", &["json"]).pick_file().await {
                let bytes = file.read().await;
                let text = String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_owned());
                *slot.borrow_mut() = Some(Opened { name: file.file_name(), text });
            }
        });
    }

    /// The file the picker delivered since the last call, if any.
    pub fn take_opened(&mut self) -> Option<Opened> {
        self.picked.borrow_mut().take()
    }

    /// Offers `text` as the download `plan.json`.
    #[allow(clippy::unnecessary_wraps)] // the native back-end's signature
    pub fn save_plan(&mut self, text: &str) -> Option<FileStatus> {
        download(vec![("plan.json".into(), text.to_owned())]);
        Some(FileStatus::Done("plan offered as a download".into()))
    }

    /// Offers the export files as downloads (a browser has no folders to write).
    #[allow(clippy::unnecessary_wraps)] // the native back-end's signature
    pub fn export(&mut self, format: Format, files: &[ExportFile]) -> Option<FileStatus> {
        let n = files.len();
        download(files.iter().map(|f| (f.name.clone(), f.contents.clone())).collect());
        Some(FileStatus::Done(format!("exported {n} {} file(s) as downloads", format.name())))
    }
}
