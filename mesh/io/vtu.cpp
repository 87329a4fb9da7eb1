// VTK XML .vtu (UnstructuredGrid) reader and writer: ASCII, inline base64 binary, appended
// (raw or base64) data, uncompressed or zlib-compressed (read only).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "mesh/io/atomic_file.h"
#include "mesh/io/inflate_detail.h"
#include "mesh/io/io_detail.h"

namespace hexflow::io {

namespace {

struct Tag {
  std::string name;  // "DataArray", "/DataArray"...
  std::map<std::string, std::string> attrs;
  bool self_closing = false;
  std::size_t begin = 0, end = 0;  // '<' and one past '>'
  std::string attr(const std::string& k, const std::string& def = "") const {
    auto it = attrs.find(k);
    return it == attrs.end() ? def : it->second;
  }
};

std::string unescape(std::string_view s) {
  std::string r;
  r.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '&') {
      static const std::pair<const char*, char> ents[] = {
          {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
      bool done = false;
      for (const auto& [e, c] : ents)
        if (s.substr(i, std::strlen(e)) == e) {
          r.push_back(c);
          i += std::strlen(e) - 1;
          done = true;
          break;
        }
      if (done) continue;
    }
    r.push_back(s[i]);
  }
  return r;
}

std::string escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '&') r += "&amp;";
    else if (c == '<') r += "&lt;";
    else if (c == '>') r += "&gt;";
    else if (c == '"') r += "&quot;";
    else r.push_back(c);
  }
  return r;
}

struct Doc {
  std::string_view d;
  std::string path;
  // Line of a byte offset, counted incrementally (offsets asked in increasing order are cheap).
  mutable std::size_t line_pos = 0;
  mutable long line_no = 1;
  long line_at(std::size_t off) const {
    if (off < line_pos) {
      line_pos = 0;
      line_no = 1;
    }
    off = std::min(off, d.size());
    line_no += static_cast<long>(std::count(d.begin() + static_cast<long>(line_pos), d.begin() + static_cast<long>(off), '\n'));
    line_pos = off;
    return line_no;
  }
  [[noreturn]] void fail(std::size_t off, const std::string& msg) const {
    throw ParseError(path, line_at(off), msg);
  }

  // Next tag at or after `pos` (comments, declarations skipped); false at the end.
  bool next_tag(std::size_t& pos, Tag& t) const {
    while (true) {
      const std::size_t lt = d.find('<', pos);
      if (lt == std::string_view::npos) return false;
      if (d.substr(lt, 4) == "<!--") {
        const std::size_t e = d.find("-->", lt);
        if (e == std::string_view::npos) fail(lt, "unterminated comment");
        pos = e + 3;
        continue;
      }
      if (d.substr(lt, 2) == "<?" || d.substr(lt, 2) == "<!") {
        const std::size_t e = d.find('>', lt);
        if (e == std::string_view::npos) fail(lt, "unterminated declaration");
        pos = e + 1;
        continue;
      }
      t = Tag{};
      t.begin = lt;
      std::size_t p = lt + 1;
      while (p < d.size() && !std::isspace(static_cast<unsigned char>(d[p])) && d[p] != '>' && d[p] != '/')
        ++p;
      if (p < d.size() && d[p] == '/' && p == lt + 1) {  // closing tag
        ++p;
        while (p < d.size() && !std::isspace(static_cast<unsigned char>(d[p])) && d[p] != '>') ++p;
      }
      t.name = std::string(d.substr(lt + 1, p - lt - 1));
      while (true) {
        while (p < d.size() && std::isspace(static_cast<unsigned char>(d[p]))) ++p;
        if (p >= d.size()) fail(lt, "truncated file: unterminated tag <" + t.name);
        if (d[p] == '>') {
          t.end = p + 1;
          break;
        }
        if (d[p] == '/' && p + 1 < d.size() && d[p + 1] == '>') {
          t.self_closing = true;
          t.end = p + 2;
          break;
        }
        std::size_t k = p;
        while (k < d.size() && d[k] != '=' && d[k] != '>' && !std::isspace(static_cast<unsigned char>(d[k]))) ++k;
        std::string key(d.substr(p, k - p));
        while (k < d.size() && std::isspace(static_cast<unsigned char>(d[k]))) ++k;
        if (k >= d.size() || d[k] != '=') fail(p, "malformed attribute '" + key + "' in <" + t.name + ">");
        ++k;
        while (k < d.size() && std::isspace(static_cast<unsigned char>(d[k]))) ++k;
        if (k >= d.size() || (d[k] != '"' && d[k] != '\'')) fail(p, "unquoted attribute '" + key + "'");
        const char q = d[k];
        const std::size_t e = d.find(q, k + 1);
        if (e == std::string_view::npos) fail(p, "truncated file: unterminated attribute '" + key + "'");
        t.attrs[key] = unescape(d.substr(k + 1, e - k - 1));
        p = e + 1;
      }
      pos = t.end;
      return true;
    }
  }
};

int b64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

// Decodes base64 from text[pos..end) until `want` bytes are produced (or the text ends);
// padding may appear between separately encoded blocks. Returns false on a bad character.
bool b64_decode(std::string_view text, std::size_t& pos, std::size_t end, std::size_t want,
                std::string& out, std::size_t& bad_at) {
  unsigned quantum[4];
  int nq = 0;
  while (pos < end && out.size() < want) {
    const char c = text[pos];
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++pos;
      continue;
    }
    if (c == '=') {
      // End of one encoded block.
      if (nq == 2) out.push_back(static_cast<char>((quantum[0] << 2) | (quantum[1] >> 4)));
      else if (nq == 3) {
        out.push_back(static_cast<char>((quantum[0] << 2) | (quantum[1] >> 4)));
        out.push_back(static_cast<char>(((quantum[1] & 15) << 4) | (quantum[2] >> 2)));
      }
      nq = 0;
      while (pos < end && text[pos] == '=') ++pos;
      continue;
    }
    const int v = b64_value(c);
    if (v < 0) {
      bad_at = pos;
      return false;
    }
    quantum[nq++] = static_cast<unsigned>(v);
    ++pos;
    if (nq == 4) {
      out.push_back(static_cast<char>((quantum[0] << 2) | (quantum[1] >> 4)));
      out.push_back(static_cast<char>(((quantum[1] & 15) << 4) | (quantum[2] >> 2)));
      out.push_back(static_cast<char>(((quantum[2] & 3) << 6) | quantum[3]));
      nq = 0;
    }
  }
  if (nq >= 2 && out.size() < want) {
    out.push_back(static_cast<char>((quantum[0] << 2) | (quantum[1] >> 4)));
    if (nq == 3) out.push_back(static_cast<char>(((quantum[1] & 15) << 4) | (quantum[2] >> 2)));
  }
  return true;
}

const char b64_chars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

void b64_encode(const unsigned char* p, std::size_t n, std::string& out) {
  std::size_t i = 0;
  for (; i + 3 <= n; i += 3) {
    const unsigned v = (unsigned(p[i]) << 16) | (unsigned(p[i + 1]) << 8) | p[i + 2];
    out.push_back(b64_chars[(v >> 18) & 63]);
    out.push_back(b64_chars[(v >> 12) & 63]);
    out.push_back(b64_chars[(v >> 6) & 63]);
    out.push_back(b64_chars[v & 63]);
  }
  if (i < n) {
    unsigned v = unsigned(p[i]) << 16;
    if (i + 1 < n) v |= unsigned(p[i + 1]) << 8;
    out.push_back(b64_chars[(v >> 18) & 63]);
    out.push_back(b64_chars[(v >> 12) & 63]);
    out.push_back(i + 1 < n ? b64_chars[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
}

struct Array {
  Tag tag;
  std::size_t content_begin = 0, content_end = 0;  // inline content
  std::string section;                             // PointData, CellData, Points, Cells
};

struct VtuReader {
  Doc doc;
  bool big = false;
  DataType header = DataType::u32;
  std::size_t appended_begin = std::string::npos;  // first byte after '_'
  bool appended_raw = false;
  bool compressed = false;  // vtkZLibDataCompressor

  template <class T>
  void values(const Array& a, std::size_t n, std::vector<T>& out) {
    const std::string type = a.tag.attr("type");
    DataType t;
    if (!vtk_xml_type(type, t)) doc.fail(a.tag.begin, "DataArray with unknown type '" + type + "'");
    const std::string format = a.tag.attr("format", "ascii");
    const std::string name = a.tag.attr("Name", a.section);
    const std::string what = "DataArray '" + name + "' value count";
    if (format == "ascii") {
      Scanner s(doc.d.substr(0, a.content_end), doc.path);
      s.seek(a.content_begin, doc.line_at(a.content_begin));
      s.check_tokens(static_cast<std::int64_t>(n), 1, what.c_str());
      out.resize(n);
      const bool real = t == DataType::f32 || t == DataType::f64;
      for (std::size_t i = 0; i < n; ++i) {
        if (s.at_end())
          s.fail("DataArray '" + name + "' has " + std::to_string(i) + " values, expected " + std::to_string(n));
        if constexpr (std::is_same_v<T, double>) {
          out[i] = s.real("a value");
        } else if (real) {
          const double v = s.real("a value");
          if (!double_to_index(v, INT64_MIN, INT64_MAX, out[i]))
            s.fail("DataArray '" + name + "': value " + number_text(v) + " is not an integer");
        } else {
          out[i] = s.integer("an integer value");
        }
      }
      if (!s.at_end()) {
        s.token();
        s.fail("DataArray '" + name + "' has more than the expected " + std::to_string(n) + " values");
      }
      return;
    }
    if (format != "binary" && format != "appended")
      doc.fail(a.tag.begin, "DataArray '" + name + "' has unknown format '" + format + "'");
    const std::size_t hs = static_cast<std::size_t>(type_size(header));
    // Where the bytes come from: base64 text (inline, or appended base64) or raw appended bytes.
    const bool b64 = format == "binary" || !appended_raw;
    std::size_t pos = a.content_begin, end = a.content_end;
    if (format == "appended") {
      if (appended_begin == std::string::npos) doc.fail(a.tag.begin, "appended DataArray but no <AppendedData>");
      std::int64_t off = 0;
      if (!parse_int(a.tag.attr("offset"), off) || off < 0) doc.fail(a.tag.begin, "DataArray without a valid offset");
      if (static_cast<std::uint64_t>(off) > doc.d.size() - appended_begin)
        throw ParseError::at_byte(doc.path, off, "appended offset past the end of the file");
      pos = appended_begin + static_cast<std::size_t>(off);
      end = doc.d.size();
    }
    // Bytes the stream can hold: base64 carries 3 bytes per 4 characters; zlib expands at most
    // 1032 times (the longest match of deflate per bit).
    std::uint64_t avail = end - pos;
    if (b64) avail = avail / 4 * 3 + 3;
    if (compressed) avail = avail > UINT64_MAX / 1032 ? UINT64_MAX : avail * 1032;
    if (!count_fits(n, static_cast<std::uint64_t>(type_size(t)), avail))
      throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                "binary data cut short: " +
                                    count_too_large(what.c_str(), n, static_cast<std::uint64_t>(type_size(t)), avail));
    check_count(doc.path, doc.line_at(a.tag.begin), static_cast<std::int64_t>(n),
                static_cast<std::uint64_t>(type_size(t)), avail, what.c_str());
    const std::size_t need = n * static_cast<std::size_t>(type_size(t));
    out.resize(n);
    std::string buf;
    std::size_t used = 0;
    // The next k bytes of the array's stream.
    auto take = [&](std::size_t k, const char* what) -> const unsigned char* {
      if (b64) {
        std::size_t bad = 0;
        if (!b64_decode(doc.d, pos, end, used + k, buf, bad)) doc.fail(bad, "bad base64 character in DataArray '" + name + "'");
        if (buf.size() < used + k)
          throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                    "binary data cut short in DataArray '" + name + "': " + what);
        used += k;
        return reinterpret_cast<const unsigned char*>(buf.data()) + used - k;
      }
      if (pos + k > end)
        throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                  "binary data cut short in DataArray '" + name + "': " + what);
      pos += k;
      return reinterpret_cast<const unsigned char*>(doc.d.data()) + pos - k;
    };
    auto header_value = [&](const char* what) {
      std::int64_t v = 0;
      decode(take(hs, what), 1, header, big, &v);
      return v;
    };
    if (!compressed) {
      const std::int64_t nbytes = header_value("no header");
      if (static_cast<std::size_t>(nbytes) != need)
        throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                  "DataArray '" + name + "' holds " + std::to_string(nbytes) + " bytes, expected " +
                                      std::to_string(need));
      store(take(need, "values missing"), n, t, name, pos, out);
      return;
    }
    // Compressed: [blocks, block size, last block size, compressed size of each block], then
    // the zlib streams of the blocks.
    const std::int64_t nb = header_value("no compression header");
    const std::int64_t bs = header_value("no compression header");
    const std::int64_t lbs = header_value("no compression header");
    if (nb < 0 || bs < 0 || lbs < 0 || nb > (std::int64_t{1} << 32))
      throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos), "bad compression header in DataArray '" + name + "'");
    check_count(doc.path, doc.line_at(a.tag.begin), nb, hs, b64 ? (end - pos) / 4 * 3 + 3 : end - pos,
                ("DataArray '" + name + "' compressed block count").c_str());
    std::vector<std::int64_t> sizes(static_cast<std::size_t>(nb));
    for (auto& z : sizes) z = header_value("compression header cut short");
    const std::int64_t total = nb == 0 ? 0 : (nb - 1) * bs + (lbs ? lbs : bs);
    if (static_cast<std::size_t>(total) != need)
      throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                "DataArray '" + name + "' holds " + std::to_string(total) + " bytes, expected " +
                                    std::to_string(need));
    std::string raw;
    raw.reserve(need);
    for (std::int64_t z : sizes) {
      const std::size_t at = pos;
      const unsigned char* c = take(static_cast<std::size_t>(z), "compressed block missing");
      std::string why;
      if (!zlib_inflate(c, static_cast<std::size_t>(z), raw, why))
        throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(at), "DataArray '" + name + "': " + why);
    }
    if (raw.size() != need)
      throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                "DataArray '" + name + "' decompresses to " + std::to_string(raw.size()) +
                                    " bytes, expected " + std::to_string(need));
    store(reinterpret_cast<const unsigned char*>(raw.data()), n, t, name, pos, out);
  }

  template <class T>
  void store(const unsigned char* p, std::size_t n, DataType t, const std::string& name, std::size_t pos,
             std::vector<T>& out) {
    if constexpr (std::is_same_v<T, double>) {
      decode(p, n, t, big, out.data());
    } else {
      const std::size_t bad = decode(p, n, t, big, out.data());
      if (bad < n)
        throw ParseError::at_byte(doc.path, static_cast<std::int64_t>(pos),
                                  "DataArray '" + name + "': value " + std::to_string(bad) + " is not an integer");
    }
  }
};

}  // namespace

RawMesh read_vtu(const std::string& path, std::string_view data) {
  VtuReader r{Doc{data, path}};
  Doc& doc = r.doc;
  std::size_t pos = 0;
  Tag t;
  // Root element.
  bool found = false;
  while (doc.next_tag(pos, t)) {
    if (t.name == "VTKFile") {
      found = true;
      break;
    }
    doc.fail(t.begin, "not a VTK XML file (wrong magic: expected <VTKFile>, got <" + t.name + ">)");
  }
  if (!found) doc.fail(0, "not a VTK XML file (wrong magic: no <VTKFile> element)");
  if (t.attr("type") != "UnstructuredGrid")
    doc.fail(t.begin, "VTK XML type '" + t.attr("type") + "' is not UnstructuredGrid");
  r.big = t.attr("byte_order", "LittleEndian") == "BigEndian";
  if (!vtk_xml_type(t.attr("header_type", "UInt32"), r.header) ||
      (r.header != DataType::u32 && r.header != DataType::u64))
    doc.fail(t.begin, "unsupported header_type '" + t.attr("header_type") + "'");
  if (!t.attr("compressor").empty()) {
    if (t.attr("compressor") != "vtkZLibDataCompressor")
      doc.fail(t.begin, "compressor " + t.attr("compressor") +
                            " is not supported (only vtkZLibDataCompressor; or write the file uncompressed)");
    r.compressed = true;
  }

  std::int64_t npoints = -1, ncells = -1;
  int pieces = 0;
  std::vector<Array> arrays;
  std::string section;
  bool closed = false;
  while (doc.next_tag(pos, t)) {
    if (t.name == "Piece") {
      if (++pieces > 1) doc.fail(t.begin, "more than one <Piece> (not supported)");
      if (!parse_int(t.attr("NumberOfPoints"), npoints) || npoints < 0 ||
          !parse_int(t.attr("NumberOfCells"), ncells) || ncells < 0)
        doc.fail(t.begin, "<Piece> without valid NumberOfPoints/NumberOfCells");
      if (npoints > INT32_MAX || ncells > INT32_MAX)
        doc.fail(t.begin, "<Piece> NumberOfPoints " + std::to_string(npoints) + " or NumberOfCells " +
                              std::to_string(ncells) + " above 2^31-1");
    } else if (t.name == "PointData" || t.name == "CellData" || t.name == "Points" || t.name == "Cells") {
      if (!t.self_closing) section = t.name;
    } else if (t.name == "/PointData" || t.name == "/CellData" || t.name == "/Points" || t.name == "/Cells") {
      section.clear();
    } else if (t.name == "DataArray") {
      Array a;
      a.tag = t;
      a.section = section;
      if (!t.self_closing) {
        const std::size_t e = doc.d.find("</DataArray", t.end);
        if (e == std::string_view::npos) doc.fail(t.begin, "truncated file: <DataArray> not closed");
        a.content_begin = t.end;
        // Values end at the first tag: VTK may put <InformationKey> elements after them.
        a.content_end = std::min(e, doc.d.find('<', t.end));
        pos = e;
      } else {
        a.content_begin = a.content_end = t.end;
      }
      arrays.push_back(std::move(a));
    } else if (t.name == "AppendedData") {
      const std::size_t u = doc.d.find('_', t.end);
      if (u == std::string_view::npos) doc.fail(t.begin, "<AppendedData> without '_'");
      r.appended_begin = u + 1;
      r.appended_raw = t.attr("encoding", "raw") == "raw";
      break;  // raw bytes follow: no more tags to parse
    } else if (t.name == "/VTKFile") {
      closed = true;
    }
  }
  if (!closed && r.appended_begin == std::string::npos)
    doc.fail(doc.d.size(), "truncated file: no </VTKFile>");
  if (pieces == 0) doc.fail(doc.d.size(), "no <Piece> element");

  RawMesh m;
  const Array *pts = nullptr, *conn = nullptr, *offs = nullptr, *types = nullptr;
  for (const Array& a : arrays) {
    const std::string name = a.tag.attr("Name");
    if (a.section == "Points") pts = &a;
    else if (a.section == "Cells") {
      if (name == "connectivity") conn = &a;
      else if (name == "offsets") offs = &a;
      else if (name == "types") types = &a;
    }
  }
  if (!pts) doc.fail(doc.d.size(), "no <Points> DataArray");
  if (!conn || !offs || !types) doc.fail(doc.d.size(), "<Cells> needs connectivity, offsets and types");
  {
    int nc = 3;
    std::int64_t v;
    if (parse_int(pts->tag.attr("NumberOfComponents", "1"), v)) nc = v == 3 ? 3 : -1;
    if (nc != 3) doc.fail(pts->tag.begin, "<Points> must have 3 components");
    std::vector<double> xyz;
    r.values(*pts, static_cast<std::size_t>(npoints) * 3, xyz);
    m.points.resize(static_cast<std::size_t>(npoints));
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(xyz[3 * i + k]))
          doc.fail(pts->content_begin, "point " + std::to_string(i) + " has a non-finite coordinate");
      m.points[i] = Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
  }
  std::vector<std::int64_t> off, ty, cv;
  r.values(*offs, static_cast<std::size_t>(ncells), off);
  r.values(*types, static_cast<std::size_t>(ncells), ty);
  const std::int64_t total = off.empty() ? 0 : off.back();
  if (total < 0) doc.fail(offs->content_begin, "negative offset");
  // connectivity length from the last offset
  r.values(*conn, static_cast<std::size_t>(total), cv);
  std::int64_t prev = 0;
  for (std::size_t c = 0; c < off.size(); ++c) {
    if (off[c] < prev || off[c] > total)
      doc.fail(offs->content_begin, "offsets decrease at cell " + std::to_string(c));
    const std::int64_t n = off[c] - prev;
    const std::int64_t* v = cv.data() + prev;
    for (std::int64_t k = 0; k < n; ++k)
      if (v[k] < 0 || v[k] >= npoints)
        doc.fail(conn->content_begin, "cell " + std::to_string(c) + ": point index " + std::to_string(v[k]) +
                                          " out of range (" + std::to_string(npoints) + " points)");
    auto need = [&](int k) {
      if (n != k)
        doc.fail(types->content_begin, "cell " + std::to_string(c) + " of type " + std::to_string(ty[c]) +
                                           " has " + std::to_string(n) + " points, not " + std::to_string(k));
    };
    const std::int64_t t2 = ty[c];
    if (t2 == 12) {
      need(8);
      m.add_hex({int(v[0]), int(v[1]), int(v[2]), int(v[3]), int(v[4]), int(v[5]), int(v[6]), int(v[7])});
    } else if (t2 == 11) {
      need(8);
      m.add_hex({int(v[0]), int(v[1]), int(v[3]), int(v[2]), int(v[4]), int(v[5]), int(v[7]), int(v[6])});
    } else if (t2 == 9 || (t2 == 7 && n == 4)) {
      need(4);
      m.add_quad({int(v[0]), int(v[1]), int(v[2]), int(v[3])});
    } else if (t2 == 8) {
      need(4);
      m.add_quad({int(v[0]), int(v[1]), int(v[3]), int(v[2])});
    } else if ((t2 >= 1 && t2 <= 16) || (t2 >= 21 && t2 <= 42) || (t2 >= 51 && t2 <= 82)) {
      static const char* names[] = {"", "vertex", "poly_vertex", "line", "poly_line", "triangle",
                                    "triangle_strip", "polygon", "pixel", "quad", "tetra", "voxel",
                                    "hexahedron", "wedge", "pyramid", "pentagonal_prism", "hexagonal_prism"};
      const char* name = t2 <= 16 ? names[t2] : "higher_order_cell";
      if (t2 == 42) m.add_other(name);  // polyhedron: needs faces/faceoffsets, not kept
      else m.add_other(name, static_cast<int>(t2), v, static_cast<std::size_t>(n));
    } else {
      doc.fail(types->content_begin, "cell " + std::to_string(c) + ": unknown cell type " + std::to_string(t2));
    }
    prev = off[c];
  }
  for (const Array& a : arrays) {
    if (a.section != "PointData" && a.section != "CellData") continue;
    std::int64_t nc = 1;
    parse_int(a.tag.attr("NumberOfComponents", "1"), nc);
    const std::string name = a.tag.attr("Name", "field");
    const bool point = a.section == "PointData";
    if (nc != 1) {
      m.warnings.push_back(path + ": " + a.section + " array '" + name + "' has " + std::to_string(nc) +
                           " components; skipped (scalar fields only)");
      continue;
    }
    std::vector<double> v;
    r.values(a, static_cast<std::size_t>(point ? npoints : ncells), v);
    (point ? m.point_fields : m.cell_fields)[name] = std::move(v);
  }
  return m;
}

namespace {

template <class T>
void put_array(std::string& out, const char* type, const std::string& name, int ncomp,
               const std::vector<T>& v, bool binary) {
  out += "        <DataArray type=\"";
  out += type;
  out += "\"";
  if (!name.empty()) out += " Name=\"" + escape(name) + "\"";
  if (ncomp != 1) out += " NumberOfComponents=\"" + std::to_string(ncomp) + "\"";
  out += binary ? " format=\"binary\">\n" : " format=\"ascii\">\n";
  if (binary) {
    const std::uint64_t n = v.size() * sizeof(T);
    std::string raw(sizeof n + n, '\0');
    std::memcpy(&raw[0], &n, sizeof n);
    if (n) std::memcpy(&raw[sizeof n], v.data(), n);
    b64_encode(reinterpret_cast<const unsigned char*>(raw.data()), raw.size(), out);
    out.push_back('\n');
  } else {
    for (std::size_t i = 0; i < v.size(); ++i) {
      if constexpr (std::is_floating_point_v<T>) append_double(out, v[i]);
      else append_int(out, static_cast<std::int64_t>(v[i]));
      out.push_back((i + 1) % (ncomp == 3 ? 3 : 8) == 0 || i + 1 == v.size() ? '\n' : ' ');
    }
  }
  out += "        </DataArray>\n";
}

void put_fields(std::string& out, const Fields& f, bool binary) {
  for (const auto& [name, values] : f) {
    if (all_integers(values)) {
      std::vector<std::int32_t> iv(values.begin(), values.end());
      put_array(out, "Int32", name, 1, iv, binary);
    } else {
      put_array(out, "Float64", name, 1, values, binary);
    }
  }
}

}  // namespace

void write_vtu(const std::string& path, const MeshView& m, const WriteFlags& f) {
  const bool bin = f.binary;
  const std::size_t np = m.points->size(), nc = m.ncells;
  const int k = m.nodes_per_cell;
  std::string out;
  out += "<?xml version=\"1.0\"?>\n";
  out += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
  out += host_is_little_endian() ? "LittleEndian" : "BigEndian";
  out += "\" header_type=\"UInt64\">\n";
  out += "  <UnstructuredGrid>\n";
  out += "    <Piece NumberOfPoints=\"" + std::to_string(np) + "\" NumberOfCells=\"" + std::to_string(nc) + "\">\n";
  if (f.write_fields && !m.point_fields->empty()) {
    out += "      <PointData>\n";
    put_fields(out, *m.point_fields, bin);
    out += "      </PointData>\n";
  }
  if (f.write_fields && !m.cell_fields->empty()) {
    // scaled_jacobian, when there is one, is the active scalar (what ParaView colours by).
    out += m.cell_fields->count("scaled_jacobian") ? "      <CellData Scalars=\"scaled_jacobian\">\n"
                                                   : "      <CellData>\n";
    put_fields(out, *m.cell_fields, bin);
    out += "      </CellData>\n";
  }
  out += "      <Points>\n";
  {
    std::vector<double> xyz(np * 3);
    for (std::size_t i = 0; i < np; ++i)
      for (int j = 0; j < 3; ++j) xyz[3 * i + j] = (*m.points)[i][j];
    put_array(out, "Float64", "Points", 3, xyz, bin);
  }
  out += "      </Points>\n";
  out += "      <Cells>\n";
  {
    std::vector<std::int64_t> conn, offs(nc);
    std::vector<std::uint8_t> types(nc, static_cast<std::uint8_t>(m.hex() ? 12 : 9));
    if (const MixedCells* mx = m.mixed) {
      conn.assign(mx->conn.begin(), mx->conn.end());
      for (std::size_t c = 0; c < nc; ++c) {
        types[c] = static_cast<std::uint8_t>(mx->types[c]);
        offs[c] = mx->offsets[c + 1];
      }
    } else {
      conn.resize(nc * k);
      for (std::size_t c = 0; c < nc; ++c) {
        for (int j = 0; j < k; ++j) conn[c * k + j] = m.cell(c, j);
        offs[c] = static_cast<std::int64_t>((c + 1) * k);
      }
    }
    put_array(out, "Int64", "connectivity", 1, conn, bin);
    put_array(out, "Int64", "offsets", 1, offs, bin);
    put_array(out, "UInt8", "types", 1, types, bin);
  }
  out += "      </Cells>\n";
  out += "    </Piece>\n";
  out += "  </UnstructuredGrid>\n";
  out += "</VTKFile>\n";
  write_atomically(path, [&](std::ostream& os) { os.write(out.data(), static_cast<std::streamsize>(out.size())); },
                   true);
}

}  // namespace hexflow::io
