// Line and token scanning over a whole text file held in memory, shared by the motion-capture
// readers (BVH, ASF, AMC). Tracks the line number for "file:line: problem" errors, accepts LF,
// CRLF and lone CR line ends, tabs or spaces, and parses numbers strictly (finite, whole token).
#pragma once

#include <string>
#include <string_view>

namespace synergy::io {

class TextScanner {
 public:
  TextScanner(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  const std::string& source() const { return source_; }
  /// Line of the last token or line returned (1-based; 0 before the first).
  long line() const { return line_; }
  bool at_end() const { return pos_ >= text_.size(); }
  /// Bytes not yet consumed (used to cap counts declared in headers).
  std::size_t remaining() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

  /// Next whitespace-separated token, crossing line ends; false at the end of the text.
  bool next_token(std::string_view& token);
  /// Next token, or throws "unexpected end of file, expected <what>".
  std::string_view expect_token(std::string_view what);
  /// Rest of the current line after the last token, trimmed (may be empty); moves past the line end.
  std::string_view rest_of_line();
  /// Next physical line without its line end; false at the end of the text.
  bool next_line(std::string_view& line);

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at(long line, const std::string& message) const;

  /// Whole token as a finite double, else throws naming `what` and the token.
  double to_double(std::string_view token, std::string_view what) const;
  /// Whole token as an integer in [lo, hi], else throws.
  long long to_integer(std::string_view token, std::string_view what, long long lo, long long hi) const;

 private:
  void skip_blanks();  // spaces, tabs, and line ends (counting lines)
  std::string_view text_;
  std::string source_;
  std::size_t pos_ = 0;
  long line_ = 0;
  long pending_line_ = 1;  // line number at pos_
};

/// Splits on spaces, tabs and CR (no line ends expected); empty fields are dropped.
void split_words(std::string_view line, std::string_view* out, int max_words, int& count);

/// Printable form of a token for messages: at most 40 characters, control and non-ASCII bytes as \xNN.
std::string quoted(std::string_view token);

}  // namespace synergy::io
