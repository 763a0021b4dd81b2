//! A small XML writer over quick-xml for the DJI files: elements, text
//! leaves (escaped by quick-xml), two-space indentation.

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};

/// An XML document being written.
pub(crate) struct Xml {
    writer: Writer<Vec<u8>>,
}

impl Xml {
    /// A document with its `<?xml … UTF-8?>` declaration.
    pub fn new() -> std::io::Result<Xml> {
        let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
        writer.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        Ok(Xml { writer })
    }

    /// Opens `tag` with `attributes`.
    pub fn open(&mut self, tag: &str, attributes: &[(&str, &str)]) -> std::io::Result<()> {
        let start = BytesStart::new(tag).with_attributes(attributes.iter().copied());
        self.writer.write_event(Event::Start(start))
    }

    /// Closes `tag`.
    pub fn close(&mut self, tag: &str) -> std::io::Result<()> {
        self.writer.write_event(Event::End(BytesEnd::new(tag)))
    }

    /// `<tag>text</tag>`.
    pub fn leaf(&mut self, tag: &str, text: impl std::fmt::Display) -> std::io::Result<()> {
        self.open(tag, &[])?;
        self.writer.write_event(Event::Text(BytesText::new(&text.to_string())))?;
        self.close(tag)
    }

    /// The document's bytes, with a final newline.
    pub fn finish(self) -> Vec<u8> {
        let mut bytes = self.writer.into_inner();
        bytes.push(b'\n');
        bytes
    }
}
