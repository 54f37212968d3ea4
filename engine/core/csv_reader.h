#pragma once
// A strict CSV reader for the spec's numeric tables. Rows are split on ',';
// quoting is not part of the spec's formats and is rejected. Every error names
// the file, the line and the column.
#include <cstdint>
#include <istream>
#include <string>
#include <unordered_map>
#include <vector>

namespace skywatch {

class CsvReader {
 public:
  // `source_name` is used in error messages (usually the file path).
  CsvReader(std::istream& in, std::string source_name);

  // Reads the header line; throws InputError if a required column is absent.
  void ReadHeader(const std::vector<std::string>& required_columns);
  bool HasColumn(const std::string& name) const;

  // Advances to the next non-empty row; false at end of input.
  bool Next();

  long line() const { return line_; }
  const std::string& source() const { return source_; }

  // Field accessors; all throw InputError("file:line: column 'x': ...").
  const std::string& Text(const std::string& column) const;
  double Finite(const std::string& column) const;  // rejects NaN/inf/garbage
  std::int64_t Integer(const std::string& column, std::int64_t min_value = INT64_MIN,
                       std::int64_t max_value = INT64_MAX) const;

  // Error with the current position.
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  // Quotes and ill-formed UTF-8 are refused on every line.
  void CheckLine(const std::string& line) const;
  std::size_t Index(const std::string& column) const;

  std::istream& in_;
  std::string source_;
  long line_ = 0;
  std::vector<std::string> header_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<std::string> fields_;
};

// Splits on ','; trims spaces and a trailing '\r'.
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace skywatch
