#pragma once
// Base64 (RFC 4648, standard alphabet), as VTK's XML files use it for binary data.
#include <cstddef>
#include <string>
#include <string_view>

namespace photic {

// Appends the encoding of bytes to out, padded with '=', without line breaks.
void base64Append(std::string_view bytes, std::string& out);

// Decodes text and appends the bytes to out. Whitespace is skipped. A padded group
// ("xx==" or "xxx=") may end one encoded segment with another following it: VTK
// encodes a compressed array's header and its blocks as separate segments. A last
// group left without its padding is accepted. Returns std::string_view::npos on
// success, else the offset in text of the first character that is not base64 (or of a
// group that is cut short).
size_t base64Decode(std::string_view text, std::string& out);

}  // namespace photic
