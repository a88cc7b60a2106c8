// Quoting input in error messages: file contents and names may hold any bytes, and a message
// must stay printable ASCII / valid UTF-8 (Python decodes it as UTF-8) and short.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "clumpdem/error.hpp"

namespace clumpdem {

// Bytes quoted from a file: printable ASCII kept, every other byte as \xNN; at most `max_bytes`
// of the input, then "... (N bytes)".
inline std::string quote_bytes(std::string_view s, std::size_t max_bytes = 40) {
  std::string out;
  const std::size_t n = s.size() < max_bytes ? s.size() : max_bytes;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out.push_back(static_cast<char>(c));
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (n < s.size()) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

// A name (a path): valid UTF-8 kept as it is, control characters, backslashes and bytes that
// are not part of a valid UTF-8 sequence as \xNN.
inline std::string printable_name(std::string_view s) {
  std::string out;
  std::size_t i = 0;
  auto escape = [&](unsigned char c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", c);
    out += buf;
  };
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f)
        escape(c);
      else
        out.push_back(static_cast<char>(c));
      ++i;
      continue;
    }
    // Length and smallest value of the sequence a lead byte announces (no overlongs, no
    // surrogates, nothing above U+10FFFF).
    std::size_t len = 0;
    unsigned long cp = 0, min = 0;
    if ((c & 0xe0) == 0xc0)
      len = 2, cp = c & 0x1f, min = 0x80;
    else if ((c & 0xf0) == 0xe0)
      len = 3, cp = c & 0x0f, min = 0x800;
    else if ((c & 0xf8) == 0xf0)
      len = 4, cp = c & 0x07, min = 0x10000;
    bool ok = len > 0 && i + len <= s.size();
    for (std::size_t k = 1; ok && k < len; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      ok = (d & 0xc0) == 0x80;
      cp = (cp << 6) | (d & 0x3f);
    }
    ok = ok && cp >= min && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff);
    if (ok) {
      out.append(s.substr(i, len));
      i += len;
    } else {
      escape(c);
      ++i;
    }
  }
  return out;
}

// std::invalid_argument when `s` (a path or a name, described by `what`) holds a NUL byte,
// which the C library would take as its end.
inline void check_no_nul(std::string_view s, const char* what) {
  const std::size_t at = s.find('\0');
  if (at != std::string_view::npos) fail(what, " '", printable_name(s), "' contains a NUL byte (at position ", at, ")");
}

}  // namespace clumpdem
