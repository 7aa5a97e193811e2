#pragma once
// A strict JSON parser (RFC 8259, plus `//` line comments) that builds an nlohmann::json
// value and remembers the source line of every value, so that checks made later on the
// value can still name file:line. nlohmann's own parser does not keep positions.
//
// Locations are keyed by JSON pointer (RFC 6901): "" is the root, "/camera/fov" the member
// fov of camera, "/isosurfaces/0" the first element. For an object member the line is that
// of its key.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace photic {

struct JsonSource {
  nlohmann::json value;
  std::unordered_map<std::string, uint64_t> lines;  // JSON pointer -> 1-based line

  // Line of pointer, or of its nearest recorded ancestor; 0 when none is recorded.
  uint64_t line(const std::string& pointer) const;
};

// Parses text. Syntax errors are InputError "name:line:column: expected ..., found ...".
// Also refused: duplicate keys, block comments, NaN/Infinity, numbers out of the double
// range, invalid UTF-8, nesting deeper than 256 levels.
JsonSource parseJsonWithLines(std::string_view text, const std::string& name);

// JSON pointer helpers: appending one reference token (escapes '~' and '/'), and the
// tokens of a pointer (unescaped).
std::string jsonPointerChild(const std::string& pointer, std::string_view token);
std::vector<std::string> jsonPointerTokens(const std::string& pointer);

bool isValidUtf8(std::string_view text);

// Optimal-string-alignment edit distance (a swap of two neighbours counts 1).
size_t editDistance(std::string_view a, std::string_view b);
// The candidate closest to word (case-insensitive) when it is close enough to be a likely
// typo (or, failing that, the first candidate that word of 3 or more letters abbreviates),
// else "". Ties go to the earlier candidate.
std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace photic
