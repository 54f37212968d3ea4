#include "engine/core/csv_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "engine/core/error.h"
#include "engine/core/utf8.h"

namespace skywatch {
namespace {

std::string Trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

}  // namespace

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

CsvReader::CsvReader(std::istream& in, std::string source_name)
    : in_(in), source_(std::move(source_name)) {}

void CsvReader::Fail(const std::string& what) const {
  throw InputError(Where(source_, line_) + ": " + what);
}

void CsvReader::ReadHeader(const std::vector<std::string>& required_columns) {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (!Trim(line).empty()) break;
    line.clear();
  }
  if (Trim(line).empty()) Fail("empty file, expected a header line");
  CheckLine(line);
  header_ = SplitCsvLine(line);
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i].empty()) Fail("empty column name in header");
    if (!index_.emplace(header_[i], i).second)
      Fail("duplicate column '" + header_[i] + "' in header");
  }
  for (const auto& c : required_columns) {
    if (!HasColumn(c)) Fail("missing required column '" + c + "' in header");
  }
}

void CsvReader::CheckLine(const std::string& line) const {
  if (line.find('"') != std::string::npos) Fail("quoted fields are not supported");
  const std::size_t bad = FirstInvalidUtf8(line);
  if (bad != std::string::npos)
    Fail("not valid UTF-8 (byte " + std::to_string(bad) + " of the line)");
}

bool CsvReader::HasColumn(const std::string& name) const { return index_.count(name) > 0; }

bool CsvReader::Next() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (Trim(line).empty()) continue;
    CheckLine(line);
    fields_ = SplitCsvLine(line);
    if (fields_.size() != header_.size()) {
      Fail("expected " + std::to_string(header_.size()) + " fields, found " +
           std::to_string(fields_.size()));
    }
    return true;
  }
  if (in_.bad()) Fail("read error");
  return false;
}

std::size_t CsvReader::Index(const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end()) Fail("no column '" + column + "'");
  return it->second;
}

const std::string& CsvReader::Text(const std::string& column) const {
  const std::string& s = fields_[Index(column)];
  if (s.empty()) Fail("column '" + column + "': empty value");
  return s;
}

double CsvReader::Finite(const std::string& column) const {
  const std::string& s = Text(column);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) Fail("column '" + column + "': '" + s + "' is not a number");
  if (errno == ERANGE || !std::isfinite(v))
    Fail("column '" + column + "': '" + s + "' is not a finite number");
  return v;
}

std::int64_t CsvReader::Integer(const std::string& column, std::int64_t min_value,
                                std::int64_t max_value) const {
  const std::string& s = Text(column);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size()) Fail("column '" + column + "': '" + s + "' is not an integer");
  if (errno == ERANGE || v < min_value || v > max_value) {
    Fail("column '" + column + "': " + s + " is out of range [" + std::to_string(min_value) + ", " +
         std::to_string(max_value) + "]");
  }
  return v;
}

}  // namespace skywatch
