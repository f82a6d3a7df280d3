#pragma once
// A cursor over a text file for the ASCII readers: whitespace and '#' comments, tokens, numbers,
// and the line number for error messages. Internal to planner/io.

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "planner/errors.h"

namespace flexcast::io {

/// Reads tokens from text, tracking the line for messages like "spot.obj:12: ...".
class TextScanner {
 public:
  /// Scans `text`; `source` is the file name used in errors.
  TextScanner(std::string_view text, std::string_view source) : text_(text), source_(source) {}

  /// True once only whitespace remains.
  bool at_end() {
    skip_blanks_and_newlines();
    return pos_ >= text_.size();
  }
  /// Current 1-based line number.
  std::size_t line() const { return line_; }
  /// Byte offset of the cursor.
  std::size_t offset() const { return pos_; }

  /// Skips spaces and tabs (not newlines).
  void skip_blanks() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r'))
      ++pos_;
  }
  /// Skips whitespace including newlines, and comments from `comment_char` to the end of line.
  void skip_blanks_and_newlines(char comment_char = '#') {
    while (pos_ < text_.size()) {
      char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == comment_char) {
        skip_line();
      } else {
        break;
      }
    }
  }
  /// Moves past the next newline.
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    if (pos_ < text_.size()) {
      ++pos_;
      ++line_;
    }
  }
  /// True if the rest of the current line is blank.
  bool at_line_end() {
    skip_blanks();
    return pos_ >= text_.size() || text_[pos_] == '\n' || text_[pos_] == '#';
  }
  /// Next whitespace-delimited token on the current line ("" at line end).
  std::string_view token() {
    skip_blanks();
    std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  /// Next token parsed as a real number; InvalidMesh naming `what` if it is not one.
  double real(std::string_view what) {
    std::string_view t = token();
    double value = 0;
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
      fail("expected " + std::string(what), t);
    return value;
  }
  /// Next token parsed as a signed integer; InvalidMesh naming `what` if it is not one.
  std::int64_t integer(std::string_view what) {
    std::string_view t = token();
    std::int64_t value = 0;
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size())
      fail("expected " + std::string(what), t);
    return value;
  }
  /// Throws InvalidMesh "source:line: message (found 'token')".
  [[noreturn]] void fail(const std::string& message, std::string_view found = {}) const {
    std::string text = std::string(source_) + ":" + std::to_string(line_) + ": " + message;
    if (!found.empty())
      text += " (found '" + printable(found) + "')";
    else
      text += " (found end of line or file)";
    throw InvalidMesh(text);
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  static std::string printable(std::string_view s) {
    std::string out;
    for (char c : s.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
    return out;
  }

  std::string_view text_;
  std::string_view source_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

}  // namespace flexcast::io
