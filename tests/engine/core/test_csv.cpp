// core/csv: the one CSV reader (collect's task logs, a run's progress.csv).
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "engine/core/csv.hpp"
#include "engine/core/error.hpp"
#include "tests/support/error_text.hpp"

using csro::CsvTable;
using csro::parse_csv;
using csro::test::catch_error;
using Fields = std::vector<std::string>;

TEST_SUITE("unit") {
  TEST_CASE("csv: header and rows with LF or CRLF ends, blank lines skipped, line numbers kept") {
    const CsvTable t = parse_csv("a,b,c\r\n1,2,3\n\n4,,6\r\n\r\n,,", "t.csv");
    CHECK(t.header_line == 1);
    CHECK(t.header == Fields{"a", "b", "c"});
    REQUIRE(t.rows.size() == 3);
    CHECK(t.rows[0].fields == Fields{"1", "2", "3"});
    CHECK(t.rows[0].line == 2);
    CHECK(t.rows[1].fields == Fields{"4", "", "6"});  // an empty cell is a field
    CHECK(t.rows[1].line == 4);
    CHECK(t.rows[2].fields == Fields{"", "", ""});  // no line end at the end of the text
    CHECK(t.rows[2].line == 6);
    CHECK(t.column("b") == 1);
    CHECK(t.column("B") == CsvTable::npos);
  }

  TEST_CASE("csv: quoted fields hold commas, doubled quotes and line breaks") {
    const CsvTable t =
        parse_csv("name,\"value, in units\"\n\"say \"\"hi\"\"\",\"two\nlines\"\n\"\",x\n", "q.csv");
    CHECK(t.header == Fields{"name", "value, in units"});
    REQUIRE(t.rows.size() == 2);
    CHECK(t.rows[0].fields == Fields{"say \"hi\"", "two\nlines"});
    CHECK(t.rows[0].line == 2);
    CHECK(t.rows[1].fields == Fields{"", "x"});  // a quoted empty field
    CHECK(t.rows[1].line == 4);                  // the line break inside quotes counted
    CHECK(csro::join_csv_fields(t.header) == "name,value, in units");
  }

  TEST_CASE("csv: no lines at all is an empty table, not an error") {
    for (const char* text : {"", "\n", "\r\n\n"}) {
      const CsvTable t = parse_csv(text, "e.csv");
      CHECK(t.header.empty());
      CHECK(t.header_line == 0);
      CHECK(t.rows.empty());
    }
  }

  TEST_CASE("csv: a row of another width names the file, its line and both widths") {
    auto e = catch_error([] { parse_csv("a,b,c\n1,2,3\n\n1,2\n", "w.csv"); });
    CAPTURE(e.text);
    REQUIRE(e.thrown);
    CHECK(e.exit_code == 2);
    CHECK(e.has("w.csv:4:"));
    CHECK(e.has("3 comma-separated cells, as in the header (line 1)"));
    CHECK(e.has("found 2"));
    // a comma inside quotes does not count; one outside does
    CHECK_FALSE(catch_error([] { parse_csv("a,b\n\"1,5\",2\n", "w.csv"); }).thrown);
    e = catch_error([] { parse_csv("a,b\n1,5,2\n", "w.csv"); });
    CHECK(e.has("w.csv:2:"));
    CHECK(e.has("found 3"));
  }

  TEST_CASE("csv: bad quotes name the file, the line and the column") {
    // unterminated: the opening quote's place, though the text runs on for lines
    auto e = catch_error([] { parse_csv("a,b\n1,\"open\n2,3\n", "u.csv"); });
    CAPTURE(e.text);
    CHECK(e.has("u.csv:2:3:"));
    CHECK(e.has("closing quote"));
    // text after the closing quote
    e = catch_error([] { parse_csv("a,b\n\"x\"y,2\n", "u.csv"); });
    CHECK(e.has("u.csv:2:4:"));
    CHECK(e.has("'y'"));
    // a quote in the middle of an unquoted field
    e = catch_error([] { parse_csv("a,b\n1,2\"3\n", "u.csv"); });
    CHECK(e.has("u.csv:2:4:"));
    CHECK(e.has("a quote inside an unquoted field"));
  }
}
