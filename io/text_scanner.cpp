#include <synergy/io/text_scanner.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>

#include <synergy/io/text_file.hpp>

namespace synergy::io {

void TextScanner::skip_blanks() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == ' ' || c == '\t' || c == '\f' || c == '\v') {
      ++pos_;
    } else if (c == '\n') {
      ++pos_;
      ++pending_line_;
    } else if (c == '\r') {
      ++pos_;
      if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
      ++pending_line_;
    } else {
      break;
    }
  }
}

bool TextScanner::next_token(std::string_view& token) {
  skip_blanks();
  if (pos_ >= text_.size()) {
    line_ = pending_line_;
    return false;
  }
  const std::size_t start = pos_;
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') break;
    ++pos_;
  }
  line_ = pending_line_;
  token = text_.substr(start, pos_ - start);
  return true;
}

std::string_view TextScanner::expect_token(std::string_view what) {
  std::string_view t;
  if (!next_token(t)) fail("unexpected end of file, expected " + std::string(what));
  return t;
}

std::string_view TextScanner::rest_of_line() {
  std::size_t start = pos_;
  while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
  std::size_t end = pos_;
  if (pos_ < text_.size()) {
    if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
    ++pos_;
    ++pending_line_;
  }
  while (start < end && (text_[start] == ' ' || text_[start] == '\t')) ++start;
  while (end > start && (text_[end - 1] == ' ' || text_[end - 1] == '\t')) --end;
  return text_.substr(start, end - start);
}

bool TextScanner::next_line(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t start = pos_;
  while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
  line = text_.substr(start, pos_ - start);
  line_ = pending_line_;
  if (pos_ < text_.size()) {
    if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
    ++pos_;
    ++pending_line_;
  }
  return true;
}

void TextScanner::fail(const std::string& message) const { fail_at(line_, message); }

void TextScanner::fail_at(long line, const std::string& message) const {
  throw IoError(where(source_, line, message));
}

double TextScanner::to_double(std::string_view token, std::string_view what) const {
  std::string_view t = token;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size())
    fail("expected a number for " + std::string(what) + ", got " + quoted(token));
  if (!std::isfinite(value)) fail("non-finite " + std::string(what) + ": " + quoted(token));
  return value;
}

long long TextScanner::to_integer(std::string_view token, std::string_view what, long long lo, long long hi) const {
  std::string_view t = token;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  if (t.empty() || ec == std::errc::result_out_of_range)
    fail(std::string(what) + " " + quoted(token) + " is out of range " + std::to_string(lo) + ".." + std::to_string(hi));
  if (ec != std::errc() || ptr != t.data() + t.size())
    fail("expected an integer for " + std::string(what) + ", got " + quoted(token));
  if (value < lo || value > hi)
    fail(std::string(what) + " " + std::to_string(value) + " is out of range " + std::to_string(lo) + ".." +
         std::to_string(hi));
  return value;
}

void split_words(std::string_view line, std::string_view* out, int max_words, int& count) {
  count = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (count < max_words) out[count] = line.substr(start, i - start);
    ++count;  // counts beyond max_words so callers can report "too many values"
  }
}

std::string quoted(std::string_view token) {
  std::string out = "'";
  std::size_t n = 0;
  for (const char c : token) {
    if (++n > 40) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace synergy::io
