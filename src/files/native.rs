//! Native files: rfd dialogs, reads, and atomic writes through the core's
//! [`hexfleet_core::io`] (a plan file by temporary file and rename; an export
//! as a whole folder by temporary folder and rename).

use std::path::Path;

use hexfleet_core::export::archive::{archive, archive_name, folder_name};
use hexfleet_core::export::{ExportFile, Format, is_export_file_name};
use hexfleet_core::io::{write_atomic, write_dir_atomic};

use super::{FileStatus, MAX_FILE_BYTES, OpenKind, Opened, SavePoint, Saved};

/// Native file dialogs; the picked file is read at once.
#[derive(Debug, Default)]
pub struct Files {
    opened: Option<Opened>,
}

/// Reads the file at `path` (a plan, an area file or a model for `kind`), refusing
/// files over [`MAX_FILE_BYTES`].
pub fn read(path: &Path, kind: OpenKind) -> Opened {
    let data = match std::fs::metadata(path) {
        Ok(meta) if meta.len() > MAX_FILE_BYTES as u64 => {
            Err(format!("{} bytes, more than the limit of {MAX_FILE_BYTES} bytes", meta.len()))
        }
        _ => std::fs::read(path).map_err(|e| e.to_string()),
    };
    Opened::new(kind, path.display().to_string(), data)
}

/// Writes the plan `text` to `path` atomically: the path, or why not.
pub fn save_to(path: &Path, text: &str) -> Result<Saved, String> {
    let name = path.display().to_string();
    match write_atomic(path, text.as_bytes()) {
        Ok(()) => Ok(Saved { name, confirmed: true }),
        Err(err) => Err(format!("cannot save {name}: {err}")),
    }
}

/// Writes `files` as the export folder `folder`, whole or not at all.
pub fn export_into(folder: &Path, format: Format, files: &[ExportFile]) -> FileStatus {
    let entries: Vec<(&str, &[u8])> = files.iter().map(|f| (f.name.as_str(), f.contents.as_slice())).collect();
    match write_dir_atomic(folder, &entries, &is_export_file_name) {
        Ok(()) => {
            FileStatus::Done(format!("exported {} {} file(s) to {}", files.len(), format.name(), folder.display()))
        }
        Err(err) => FileStatus::Failed(format!("export to {} failed: {err}", folder.display())),
    }
}

/// Writes `files` as the zip archive `path` (atomically: whole or not at all).
pub fn export_zip_into(path: &Path, format: Format, files: &[ExportFile]) -> FileStatus {
    let written = archive(format, files)
        .map_err(|e| e.to_string())
        .and_then(|bytes| write_atomic(path, &bytes).map_err(|e| e.to_string()));
    match written {
        Ok(()) => FileStatus::Done(format!("exported {} {} file(s) as {}", files.len(), format.name(), path.display())),
        Err(err) => FileStatus::Failed(format!("export to {} failed: {err}", path.display())),
    }
}

impl Files {
    /// Asks for a file of `kind` to open; [`Files::take_opened`] then has it
    /// (the dialog blocks, so `ctx` has nothing to wait for).
    pub fn open_dialog(&mut self, kind: OpenKind, _ctx: &egui::Context) {
        let (name, extensions) = kind.filter();
        if let Some(path) = rfd::FileDialog::new().add_filter(name, extensions).pick_file() {
            self.opened = Some(read(&path, kind));
        }
    }

    /// Nothing to do natively: the window title is a viewport command, and
    /// the app asks before closing itself.
    pub fn document_changed(&mut self, _title: &str, _unsaved: bool) {}

    /// The file picked since the last call, if any.
    pub fn take_opened(&mut self) -> Option<Opened> {
        self.opened.take()
    }

    /// Writes `text` atomically to `target`, or, without one, to the file
    /// the user picks: where it went (with `point`, what it wrote), or why
    /// not; `None` if the user cancelled. (Natively the write is done when
    /// this returns.)
    pub fn save_plan(
        &mut self,
        text: &str,
        target: Option<&Path>,
        _ctx: &egui::Context,
        point: SavePoint,
    ) -> Option<(Result<Saved, String>, SavePoint)> {
        let path = match target {
            Some(path) => path.to_path_buf(),
            None => {
                rfd::FileDialog::new().add_filter("hexfleet plan", &["json"]).set_file_name("plan.json").save_file()?
            }
        };
        Some((save_to(&path, text), point))
    }

    /// A save that finished after [`Files::save_plan`] returned (never natively).
    pub fn take_saved(&mut self) -> Option<(Result<Saved, String>, SavePoint)> {
        None
    }

    /// Nothing to forget natively: Save writes to the document's own path.
    pub fn forget_saved_file(&mut self) {}

    /// Asks for the export folder to create and writes `files` into it; `None` if cancelled.
    pub fn export(&mut self, format: Format, files: &[ExportFile]) -> Option<FileStatus> {
        let folder = rfd::FileDialog::new()
            .set_title("Export into a new folder")
            .set_file_name(folder_name(format))
            .save_file()?;
        Some(export_into(&folder, format, files))
    }

    /// Asks for the zip archive to write and writes `files` into it; `None` if cancelled.
    pub fn export_zip(&mut self, format: Format, files: &[ExportFile]) -> Option<FileStatus> {
        let path = rfd::FileDialog::new()
            .set_title("Export as a .zip archive")
            .add_filter("Zip archive", &["zip"])
            .set_file_name(archive_name(format))
            .save_file()?;
        Some(export_zip_into(&path, format, files))
    }
}
