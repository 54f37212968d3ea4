#include "engine/core/csv_reader.h"

#include <gtest/gtest.h>

#include <sstream>

#include "engine/core/error.h"

namespace skywatch {
namespace {

TEST(CsvReader, ReadsNamedColumns) {
  std::istringstream in("frame,t,camera,x,y\n0,0.5,cam1,1.5,2\n\n1,1.0,cam2,-3,4e2\r\n");
  CsvReader r(in, "obs.csv");
  r.ReadHeader({"frame", "camera"});
  ASSERT_TRUE(r.Next());
  EXPECT_EQ(r.Integer("frame"), 0);
  EXPECT_EQ(r.Text("camera"), "cam1");
  EXPECT_DOUBLE_EQ(r.Finite("x"), 1.5);
  ASSERT_TRUE(r.Next());
  EXPECT_EQ(r.line(), 4);
  EXPECT_DOUBLE_EQ(r.Finite("y"), 400.0);
  EXPECT_FALSE(r.Next());
}

std::string ErrorOf(const std::string& text, const std::string& column) {
  std::istringstream in(text);
  CsvReader r(in, "f.csv");
  try {
    r.ReadHeader({"a", "b"});
    while (r.Next()) {
      r.Finite(column);
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReader, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(ErrorOf("", "a"), "f.csv: empty file, expected a header line");
  EXPECT_EQ(ErrorOf("a\n1\n", "a"), "f.csv:1: missing required column 'b' in header");
  EXPECT_EQ(ErrorOf("a,b\n1,2\n1\n", "a"), "f.csv:3: expected 2 fields, found 1");
  EXPECT_EQ(ErrorOf("a,b\n1,nan\n", "b"), "f.csv:2: column 'b': 'nan' is not a finite number");
  EXPECT_EQ(ErrorOf("a,b\n1,1e999\n", "b"), "f.csv:2: column 'b': '1e999' is not a finite number");
  EXPECT_EQ(ErrorOf("a,b\n1,2x\n", "b"), "f.csv:2: column 'b': '2x' is not a number");
  EXPECT_EQ(ErrorOf("a,b\n1,\n", "b"), "f.csv:2: column 'b': empty value");
  EXPECT_EQ(ErrorOf("a,a\n", "a"), "f.csv:1: duplicate column 'a' in header");
  EXPECT_EQ(ErrorOf("a,b\n1,ca\xffm\n", "a"), "f.csv:2: not valid UTF-8 (byte 4 of the line)");
  EXPECT_EQ(ErrorOf("a,\xc3\n", "a"), "f.csv:1: not valid UTF-8 (byte 2 of the line)");
}

TEST(CsvReader, IntegerRange) {
  std::istringstream in("a\n-1\n");
  CsvReader r(in, "f.csv");
  r.ReadHeader({"a"});
  ASSERT_TRUE(r.Next());
  EXPECT_THROW(r.Integer("a", 0), InputError);
}

}  // namespace
}  // namespace skywatch
