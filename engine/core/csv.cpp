#include "engine/core/csv.hpp"

#include <utility>

#include <fmt/format.h>

#include "engine/core/error.hpp"

namespace csro {

namespace {

// Reads records one at a time, keeping the line and column of the next character for errors.
class CsvParser {
 public:
  CsvParser(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  bool done() const noexcept { return pos_ >= text_.size(); }
  int line() const noexcept { return line_; }

  // The fields of the record starting here; consumes its line end.
  std::vector<std::string> record() {
    std::vector<std::string> fields;
    for (;;) {
      fields.push_back(peek() == '"' ? quoted_field() : plain_field());
      if (peek() != ',') break;
      ++pos_;
    }
    end_of_line();
    return fields;
  }

 private:
  static constexpr int kEnd = -1;
  int peek() const noexcept { return done() ? kEnd : static_cast<unsigned char>(text_[pos_]); }
  int column() const noexcept { return static_cast<int>(pos_ - line_start_) + 1; }
  bool at_line_end() const noexcept {
    return peek() == kEnd || peek() == '\n' ||
           (peek() == '\r' && (pos_ + 1 == text_.size() || text_[pos_ + 1] == '\n'));
  }
  void end_of_line() {
    if (peek() == '\r') ++pos_;
    if (peek() == '\n') new_line();
  }
  void new_line() {
    ++pos_;
    ++line_;
    line_start_ = pos_;
  }

  [[noreturn]] void fail(int line, int column, std::string expected, std::string found) const {
    throw Error({.file = file_,
                 .line = line,
                 .column = column,
                 .expected = std::move(expected),
                 .found = std::move(found)});
  }

  std::string plain_field() {
    const std::size_t start = pos_;
    while (!at_line_end() && peek() != ',') {
      if (peek() == '"')
        fail(line_, column(), "a field in quotes from its first character, or no quote",
             "a quote inside an unquoted field");
      ++pos_;
    }
    return std::string(text_.substr(start, pos_ - start));
  }

  std::string quoted_field() {
    const int open_line = line_, open_column = column();
    ++pos_;  // the opening quote
    std::string field;
    for (;;) {
      if (done())
        fail(open_line, open_column, "a closing quote for the quote opened here",
             "the end of the file");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        if (peek() != '"') break;  // the closing quote
        field += '"';              // "" is one quote
        ++pos_;
      } else if (c == '\n') {
        field += c;
        new_line();
      } else {
        field += c;
        ++pos_;
      }
    }
    if (!at_line_end() && peek() != ',')
      fail(line_, column(), "a comma or the line's end after a closing quote",
           fmt::format("'{}'", text_[pos_]));
    return field;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0, line_start_ = 0;
  int line_ = 1;
};

bool blank(const std::vector<std::string>& fields) {
  return fields.size() == 1 && fields[0].empty();
}

}  // namespace

std::size_t CsvTable::column(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  return npos;
}

CsvTable parse_csv(std::string_view text, const std::string& file) {
  CsvParser p(text, file);
  CsvTable t;
  while (!p.done()) {
    const int line = p.line();
    std::vector<std::string> fields = p.record();
    if (blank(fields)) continue;
    if (t.header.empty()) {
      t.header_line = line;
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size())
      throw Error({.file = file,
                   .line = line,
                   .expected = fmt::format("{} comma-separated cells, as in the header (line {})",
                                           t.header.size(), t.header_line),
                   .found = fmt::format("{}", fields.size())});
    t.rows.push_back({line, std::move(fields)});
  }
  return t;
}

std::string join_csv_fields(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += fields[i];
  }
  return out;
}

}  // namespace csro
