//! Zip archives of an export: the browser's one download per export (and the
//! desktop's *Export as .zip*), and DJI's `.kmz` missions. Every entry is
//! deflated and dated 1980-01-01 with mode 0644, so the same files give the
//! same bytes.

use std::io::Write as _;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use super::{ExportError, ExportFile, Format};

/// A zip archive of `entries` (name, contents), in their order.
pub(crate) fn zip_entries<'a>(
    entries: impl IntoIterator<Item = (&'a str, &'a [u8])>,
) -> zip::result::ZipResult<Vec<u8>> {
    let mut zip = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name, options)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish()?.into_inner())
}

/// The export `files` of `format` as one zip archive: the files of the
/// export folder, with the same names and bytes, at the archive's top level.
pub fn archive(format: Format, files: &[ExportFile]) -> Result<Vec<u8>, ExportError> {
    zip_entries(files.iter().map(|f| (f.name.as_str(), f.contents.as_slice())))
        .map_err(|e| ExportError::Write { format: format.label(), reason: e.to_string() })
}

/// The default name of `format`'s export folder (`hexfleet-qgc`, ...).
pub fn folder_name(format: Format) -> String {
    format!("hexfleet-{}", format.name())
}

/// The default name of `format`'s export archive (`hexfleet-qgc.zip`, ...).
pub fn archive_name(format: Format) -> String {
    format!("{}.zip", folder_name(format))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn an_archive_holds_the_files_and_the_same_files_give_the_same_bytes() {
        let files = vec![
            ExportFile { name: "uav-00.plan".into(), contents: b"{\"a\": 1}".repeat(100) },
            ExportFile { name: "uav-01.plan".into(), contents: b"{}".to_vec() },
        ];
        let bytes = archive(Format::ALL[0], &files).unwrap();
        assert_eq!(bytes, archive(Format::ALL[0], &files).unwrap());
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        assert_eq!(zip.len(), 2);
        for file in &files {
            let mut entry = zip.by_name(&file.name).unwrap();
            assert_eq!(entry.compression(), CompressionMethod::Deflated);
            let mut read = Vec::new();
            std::io::Read::read_to_end(&mut entry, &mut read).unwrap();
            assert_eq!(read, file.contents);
        }
        assert_eq!(archive_name(Format::ALL[0]), format!("hexfleet-{}.zip", Format::ALL[0].name()));
    }
}
