// SPDX-License-Identifier: BSD-3-Clause
// Internal helpers of the VTK XML reader, exposed for its tests: a small tag scanner for the XML part of a
// VTK XML file. A general XML parser would choke on the raw binary bytes of <AppendedData encoding="raw">,
// so the scanner stops at the '_' that starts them and records where they are.
#pragma once

#include "io/file_buffer.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace slabcast {

struct XmlAttribute {
    std::string_view name;
    std::string value;      ///< entities (&amp; &lt; &#38; ...) decoded
    std::size_t offset = 0; ///< absolute byte offset of the attribute's name
};

struct XmlElement {
    std::string_view name;
    std::size_t offset = 0;       ///< absolute byte offset of the '<' of the start tag
    std::size_t contentBegin = 0; ///< first byte after the start tag
    std::size_t contentEnd = 0;   ///< the '<' of the end tag (== contentBegin for <x/>)
    std::vector<XmlAttribute> attributes;
    std::vector<std::size_t> children; ///< indices into XmlDocument::elements, in file order

    /// The attribute's value, or nullptr.
    const XmlAttribute* attribute(std::string_view attributeName) const;
};

struct XmlDocument {
    std::vector<XmlElement> elements; ///< [0] is the root element
    /// Absolute offset of the first byte after the '_' that starts <AppendedData>'s content, if any.
    std::optional<std::size_t> appendedBegin;
    /// End of the appended data: the '<' of "</AppendedData>" when it can be found, else the file's end.
    std::size_t appendedEnd = 0;
    /// The index of the <AppendedData> element, when there is one.
    std::optional<std::size_t> appendedElement;

    const XmlElement& root() const { return elements.front(); }
    /// The children of `parent` named `name`, in file order.
    std::vector<const XmlElement*> children(const XmlElement& parent, std::string_view name) const;
    /// The first child of `parent` named `name`, or nullptr.
    const XmlElement* child(const XmlElement& parent, std::string_view name) const;
};

/// Scans the tags of the XML part of a VTK XML file: elements, attributes and content ranges; comments,
/// processing instructions and DOCTYPE are skipped. Stops at the '_' of <AppendedData>. Throws IoError
/// naming the file and the byte offset of a malformed or unterminated tag, a mismatched end tag, an
/// element left open, text outside the root element, or a file without any element.
XmlDocument scanXmlTags(const FileBuffer& file);

} // namespace slabcast
