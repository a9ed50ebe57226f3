// The one CSV reader, for the logs the engine writes and reads back (collect's task logs, a run's
// progress.csv): RFC 4180 fields separated by commas, a field optionally in double quotes (then it
// may hold commas, line breaks and "" for one quote), lines ending in LF or CRLF.
//
//   const CsvTable t = parse_csv(text, "run/progress.csv");
//   const std::size_t steps = t.column("Number of train steps total");  // npos if absent
//   for (const CsvRow& r : t.rows) use(r.fields[steps]);               // r.line for errors
//
// The first non-blank line is the header; blank lines are skipped. A row with another number of
// fields than the header, an unterminated quote or a stray one is a csro::Error naming the file,
// the line and (for quotes) the column. What a field means is the caller's to check.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace csro {

struct CsvRow {
  int line = 0;  // 1-based line the row starts on
  std::vector<std::string> fields;
};

struct CsvTable {
  int header_line = 0;              // 0 when the text has no non-blank line
  std::vector<std::string> header;  // empty when the text has no non-blank line
  std::vector<CsvRow> rows;

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  // The index of the header's column `name` (the first, if repeated), or npos.
  std::size_t column(std::string_view name) const noexcept;
};

CsvTable parse_csv(std::string_view text, const std::string& file);

// The fields joined by commas, unquoted: the line a writer of plain fields would have written.
std::string join_csv_fields(const std::vector<std::string>& fields);

}  // namespace csro
