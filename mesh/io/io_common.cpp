#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <new>

#include "mesh/io/io_detail.h"

namespace hexflow::io {

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path + ": cannot open for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError(path + ": cannot read");
  std::string data(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(&data[0], size)) throw IoError(path + ": read failed");
  return data;
}

FileBytes::FileBytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path + ": cannot open for reading");
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      map_ = p;
      data_ = static_cast<const char*>(p);
      size_ = static_cast<std::size_t>(st.st_size);
      ::close(fd);
      return;
    }
  }
  ::close(fd);
  copy_ = read_whole_file(path);
  data_ = copy_.data();
  size_ = copy_.size();
}

FileBytes::~FileBytes() {
  if (map_) ::munmap(map_, size_);
}

namespace {
thread_local std::string g_last_count;
}  // namespace

bool count_fits(std::uint64_t count, std::uint64_t min_bytes, std::uint64_t bytes_left) {
  if (count == 0 || min_bytes == 0) return true;
  return count <= bytes_left / min_bytes;
}

std::string count_too_large(const char* what, std::uint64_t count, std::uint64_t min_bytes,
                            std::uint64_t bytes_left) {
  std::string need;
  if (count > UINT64_MAX / std::max<std::uint64_t>(min_bytes, 1)) need = "more than 2^64";
  else need = std::to_string(count * min_bytes);
  return std::string(what) + " " + std::to_string(count) + " needs at least " + need +
         " bytes, the file has " + std::to_string(bytes_left) + " left (count too large or file truncated)";
}

void check_count(const std::string& file, long line, std::int64_t count, std::uint64_t min_bytes,
                 std::uint64_t bytes_left, const char* what) {
  if (count < 0) throw ParseError(file, line, std::string("negative ") + what + " " + std::to_string(count));
  const auto c = static_cast<std::uint64_t>(count);
  if (!count_fits(c, min_bytes, bytes_left)) throw ParseError(file, line, count_too_large(what, c, min_bytes, bytes_left));
  if (c > 0) g_last_count = std::string(what) + " " + std::to_string(c);
}

std::string last_checked_count() { return g_last_count; }
void clear_checked_count() { g_last_count.clear(); }

bool double_to_index(double v, std::int64_t lo, std::int64_t hi, std::int64_t& out) {
  // 2^63 is exactly representable; every double below it in magnitude converts without UB.
  if (!(v >= -9223372036854775808.0 && v < 9223372036854775808.0)) return false;
  if (v != std::floor(v)) return false;
  const auto i = static_cast<std::int64_t>(v);
  if (i < lo || i > hi) return false;
  out = i;
  return true;
}

std::string number_text(double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace {
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
}  // namespace

void Scanner::skip_blanks() {
  const std::size_t n = d_.size();
  while (p_ < n) {
    const char c = d_[p_];
    if (c == '\n') ++line_;
    else if (!is_blank(c)) break;
    ++p_;
  }
}

bool Scanner::at_end() {
  skip_blanks();
  return p_ >= d_.size();
}

std::string_view Scanner::token(const char* what) {
  skip_blanks();
  mark_token();
  if (p_ >= d_.size()) {
    // Name the last line that holds something, not the empty one after the final newline.
    if (current_line() > 1 && !d_.empty() && d_.back() == '\n') tok_line_ = line_ - 1;
    fail(std::string("unexpected end of file (expected ") + what + ")");
  }
  const std::size_t b = p_;
  const std::size_t n = d_.size();
  while (p_ < n && !is_blank(d_[p_])) ++p_;
  return d_.substr(b, p_ - b);
}

std::string_view Scanner::peek() {
  skip_blanks();
  const std::size_t b = p_;
  std::size_t e = b;
  while (e < d_.size() && !is_blank(d_[e])) ++e;
  return d_.substr(b, e - b);
}

bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = b + s.size();
  auto r = std::from_chars(b, e, out);
  if (r.ec == std::errc::result_out_of_range) {
    // Denormal or overflowing literal: strtod gives the nearest value (0 or inf).
    std::string tmp(s);
    char* end = nullptr;
    out = std::strtod(tmp.c_str(), &end);
    return end == tmp.c_str() + tmp.size();
  }
  if (r.ec != std::errc() || r.ptr != e) {
    // Fortran-style exponents (1.0D+00) appear in some MEDIT files.
    std::string tmp(s);
    for (char& c : tmp)
      if (c == 'd' || c == 'D') c = 'e';
    auto r2 = std::from_chars(tmp.data(), tmp.data() + tmp.size(), out);
    return r2.ec == std::errc() && r2.ptr == tmp.data() + tmp.size();
  }
  return true;
}

bool parse_int(std::string_view s, std::int64_t& out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

double Scanner::real(const char* what) {
  std::string_view t = token(what);
  double v;
  if (!parse_double(t, v)) fail(std::string("expected ") + what + ", got '" + std::string(t.substr(0, 40)) + "'");
  return v;
}

std::int64_t Scanner::integer(const char* what) {
  std::string_view t = token(what);
  std::int64_t v;
  if (!parse_int(t, v)) fail(std::string("expected ") + what + ", got '" + std::string(t.substr(0, 40)) + "'");
  return v;
}

std::int64_t Scanner::integer_in(std::int64_t lo, std::int64_t hi, const char* what) {
  const std::int64_t v = integer(what);
  if (v < lo || v > hi)
    fail(std::string(what) + " " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  return v;
}

std::string_view Scanner::rest_of_line() {
  const std::size_t n = d_.size();
  std::size_t b = p_;
  while (b < n && (d_[b] == ' ' || d_[b] == '\t')) ++b;
  std::size_t e = b;
  while (e < n && d_[e] != '\n') ++e;
  std::size_t end = e;
  while (end > b && is_blank(d_[end - 1])) --end;
  p_ = e < n ? e + 1 : e;
  mark_token();
  if (e < n) ++line_;
  return d_.substr(b, end - b);
}

void Scanner::skip_line() {
  const std::size_t n = d_.size();
  while (p_ < n && d_[p_] != '\n') ++p_;
  if (p_ < n) {
    ++p_;
    ++line_;
  }
}

const unsigned char* Scanner::bytes(std::size_t n, const char* what) {
  if (p_ + n > d_.size() || p_ + n < p_)
    fail_byte(p_, std::string("binary data cut short: ") + what + " needs " + std::to_string(n) +
                      " bytes, " + std::to_string(d_.size() - std::min(p_, d_.size())) + " left");
  const unsigned char* r = reinterpret_cast<const unsigned char*>(d_.data() + p_);
  if (n > 0) {
    if (!skipped_.empty() && skipped_.back().second == p_) skipped_.back().second = p_ + n;
    else skipped_.emplace_back(p_, p_ + n);
  }
  p_ += n;
  return r;
}

long Scanner::newlines_skipped(std::size_t k) const {
  long count = 0;
  for (std::size_t i = 0; i < k && i < skipped_.size(); ++i)
    count += static_cast<long>(std::count(d_.begin() + static_cast<std::ptrdiff_t>(skipped_[i].first),
                                          d_.begin() + static_cast<std::ptrdiff_t>(skipped_[i].second), '\n'));
  return count;
}

void append_double(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

int type_size(DataType t) {
  switch (t) {
    case DataType::i8: case DataType::u8: return 1;
    case DataType::i16: case DataType::u16: return 2;
    case DataType::i32: case DataType::u32: case DataType::f32: return 4;
    default: return 8;
  }
}

bool vtk_legacy_type(std::string_view name, DataType& t) {
  static const std::pair<const char*, DataType> table[] = {
      {"bit", DataType::u8},  // not supported in binary; ASCII 0/1 reads as u8
      {"unsigned_char", DataType::u8}, {"char", DataType::i8}, {"signed_char", DataType::i8},
      {"unsigned_short", DataType::u16}, {"short", DataType::i16},
      {"unsigned_int", DataType::u32}, {"int", DataType::i32},
      {"unsigned_long", DataType::u64}, {"long", DataType::i64},
      {"vtktypeint8", DataType::i8}, {"vtktypeuint8", DataType::u8},
      {"vtktypeint16", DataType::i16}, {"vtktypeuint16", DataType::u16},
      {"vtktypeint32", DataType::i32}, {"vtktypeuint32", DataType::u32},
      {"vtktypeint64", DataType::i64}, {"vtktypeuint64", DataType::u64},
      {"vtkidtype", DataType::i64}, {"float", DataType::f32}, {"double", DataType::f64}};
  const std::string n = lower(name);
  for (const auto& [k, v] : table)
    if (n == k) {
      t = v;
      return true;
    }
  return false;
}

bool vtk_xml_type(std::string_view name, DataType& t) {
  static const std::pair<const char*, DataType> table[] = {
      {"Int8", DataType::i8}, {"UInt8", DataType::u8}, {"Int16", DataType::i16},
      {"UInt16", DataType::u16}, {"Int32", DataType::i32}, {"UInt32", DataType::u32},
      {"Int64", DataType::i64}, {"UInt64", DataType::u64}, {"Float32", DataType::f32},
      {"Float64", DataType::f64}, {"Char", DataType::i8}, {"UChar", DataType::u8}};
  for (const auto& [k, v] : table)
    if (name == k) {
      t = v;
      return true;
    }
  return false;
}

bool host_is_little_endian() {
  const std::uint16_t x = 1;
  unsigned char c;
  std::memcpy(&c, &x, 1);
  return c == 1;
}

namespace {
template <std::size_t S> struct UintOf;
template <> struct UintOf<1> { using type = std::uint8_t; static type swap(type v) { return v; } };
template <> struct UintOf<2> { using type = std::uint16_t; static type swap(type v) { return __builtin_bswap16(v); } };
template <> struct UintOf<4> { using type = std::uint32_t; static type swap(type v) { return __builtin_bswap32(v); } };
template <> struct UintOf<8> { using type = std::uint64_t; static type swap(type v) { return __builtin_bswap64(v); } };

// One loop per byte order, each value loaded as an unsigned word (swapped by one instruction).
template <class Raw, class Out>
void decode_as(const unsigned char* p, std::size_t n, bool swap, Out* out) {
  constexpr std::size_t s = sizeof(Raw);
  using U = UintOf<s>;
  auto one = [&](std::size_t i, bool sw) {
    typename U::type u;
    std::memcpy(&u, p + i * s, s);
    if (sw) u = U::swap(u);
    Raw r;
    std::memcpy(&r, &u, s);
    out[i] = static_cast<Out>(r);
  };
  // Large blocks in parallel (each value is independent of the others).
  const auto ni = static_cast<std::ptrdiff_t>(n);
  if (swap) {
#pragma omp parallel for schedule(static) if (ni > (1 << 20))
    for (std::ptrdiff_t i = 0; i < ni; ++i) one(static_cast<std::size_t>(i), true);
  } else {
#pragma omp parallel for schedule(static) if (ni > (1 << 20))
    for (std::ptrdiff_t i = 0; i < ni; ++i) one(static_cast<std::size_t>(i), false);
  }
}

template <class Out>
void decode_any(const unsigned char* p, std::size_t n, DataType t, bool big, Out* out) {
  const bool swap = big == host_is_little_endian();
  switch (t) {
    case DataType::i8: decode_as<std::int8_t>(p, n, swap, out); break;
    case DataType::u8: decode_as<std::uint8_t>(p, n, swap, out); break;
    case DataType::i16: decode_as<std::int16_t>(p, n, swap, out); break;
    case DataType::u16: decode_as<std::uint16_t>(p, n, swap, out); break;
    case DataType::i32: decode_as<std::int32_t>(p, n, swap, out); break;
    case DataType::u32: decode_as<std::uint32_t>(p, n, swap, out); break;
    case DataType::i64: decode_as<std::int64_t>(p, n, swap, out); break;
    case DataType::u64: decode_as<std::uint64_t>(p, n, swap, out); break;
    case DataType::f32: decode_as<float>(p, n, swap, out); break;
    case DataType::f64: decode_as<double>(p, n, swap, out); break;
  }
}
}  // namespace

void decode(const unsigned char* p, std::size_t n, DataType t, bool big, double* out) {
  decode_any(p, n, t, big, out);
}
std::size_t decode(const unsigned char* p, std::size_t n, DataType t, bool big, std::int64_t* out) {
  if (t == DataType::f32 || t == DataType::f64) {
    std::vector<double> tmp(n);
    decode_any(p, n, t, big, tmp.data());
    for (std::size_t i = 0; i < n; ++i)
      if (!double_to_index(tmp[i], INT64_MIN, INT64_MAX, out[i])) return i;
    return n;
  }
  decode_any(p, n, t, big, out);
  return n;
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

std::string extension_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lower(path.substr(dot));
}

std::string token_name(const std::string& name) {
  std::string r = name.empty() ? std::string("field") : name;
  for (char& c : r)
    if (is_blank(c)) c = '_';
  return r;
}

void check_view(const std::string& path, const MeshView& m) {
  const std::size_t nv = m.points->size();
  if (m.mixed)
    for (std::size_t c = 0; c + 1 < m.mixed->offsets.size(); ++c)
      for (int i = m.mixed->offsets[c]; i < m.mixed->offsets[c + 1]; ++i) {
        const int v = m.mixed->conn[static_cast<std::size_t>(i)];
        if (v < 0 || static_cast<std::size_t>(v) >= nv)
          throw MeshError(path + ": cannot write: cell " + std::to_string(c) + " has vertex index " +
                          std::to_string(v) + " out of range (" + std::to_string(nv) + " vertices)");
      }
  for (std::size_t c = 0; !m.mixed && c < m.ncells; ++c)
    for (int k = 0; k < m.nodes_per_cell; ++k) {
      const int v = m.cell(c, k);
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw MeshError(path + ": cannot write: " + (m.hex() ? "hex " : "quad ") + std::to_string(c) +
                        " has vertex index " + std::to_string(v) + " out of range (" +
                        std::to_string(nv) + " vertices)");
    }
  for (const auto& [name, values] : *m.point_fields)
    if (values.size() != nv)
      throw MeshError(path + ": cannot write: point field '" + name + "' has " +
                      std::to_string(values.size()) + " values for " + std::to_string(nv) + " vertices");
  for (const auto& [name, values] : *m.cell_fields)
    if (values.size() != m.ncells)
      throw MeshError(path + ": cannot write: cell field '" + name + "' has " +
                      std::to_string(values.size()) + " values for " + std::to_string(m.ncells) + " cells");
}

bool all_integers(const std::vector<double>& v) {
  for (double x : v)
    if (!(x == std::floor(x)) || std::fabs(x) > 2147483647.0) return false;
  return true;
}

}  // namespace hexflow::io
