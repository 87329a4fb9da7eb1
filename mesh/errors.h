// Typed exceptions of HexFlow. The library throws; only the CLI prints and exits.
#pragma once
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace hexflow {

// Base of every exception the library throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file could not be read: malformed, truncated, wrong magic, bad counts... The message names
// the file and the line (text formats) or byte offset (binary data).
class ParseError : public Error {
 public:
  ParseError(const std::string& file, long line, const std::string& what)
      : Error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}
  // Binary data: position given as a byte offset instead of a line.
  static ParseError at_byte(const std::string& file, std::int64_t offset, const std::string& what) {
    ParseError e(file, -1, what, offset);
    return e;
  }
  // Formats read through a library (Exodus II): no line or byte to give, "FILE: what".
  static ParseError in_file(const std::string& file, const std::string& what) {
    return ParseError(file, what, WholeFile{});
  }
  const std::string& file() const { return file_; }
  long line() const { return line_; }
  std::int64_t byte_offset() const { return offset_; }

 private:
  ParseError(const std::string& file, long, const std::string& what, std::int64_t offset)
      : Error(file + ": byte " + std::to_string(offset) + ": " + what),
        file_(file), line_(-1), offset_(offset) {}
  struct WholeFile {};
  ParseError(const std::string& file, const std::string& what, WholeFile)
      : Error(file + ": " + what), file_(file) {}
  std::string file_;
  long line_ = -1;
  std::int64_t offset_ = -1;
};

// The file could not be opened or written.
class IoError : public Error {
 public:
  using Error::Error;
};

// A mesh that was read correctly is not usable (index out of range, repeated vertex in an
// element, duplicate elements, no hexes or quads...). The message names the element.
class MeshError : public Error {
 public:
  using Error::Error;
};

// An options struct holds an invalid value. When one field is at fault, the error names the
// struct (`owner`, e.g. "OptimizeOptions"), the field as spelt in the struct (`field`, e.g.
// "max_seconds") and what is wrong with it (`problem`, e.g. "must be > 0, got -1"), so that a
// caller can name the value as its user knows it (the CLI names its option); what() is
// "owner: field problem".
class OptionsError : public Error {
 public:
  using Error::Error;
  OptionsError(const std::string& owner, const std::string& field, const std::string& problem)
      : Error(owner + ": " + field + " " + problem), owner_(owner), field_(field), problem_(problem) {}
  const std::string& owner() const { return owner_; }
  const std::string& field() const { return field_; }  // "" when no single field is at fault
  const std::string& problem() const { return problem_; }

 private:
  std::string owner_, field_, problem_;
};

// A value as option errors show it: the shortest of %g forms ("-1", "0.25", "1e+30").
inline std::string option_value_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace hexflow
