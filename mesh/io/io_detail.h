// Internal helpers shared by the format readers and writers of mesh/io (not installed for users;
// nothing outside mesh/io includes this). A reader fills a RawMesh with every cell of the file;
// mesh_io.cpp then keeps the hexes (or the quads), reports the rest and validates.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mesh/errors.h"
#include "mesh/other_cells.h"
#include "mesh/types.h"

namespace hexflow::io {

// Whole file as bytes; IoError when it cannot be opened.
std::string read_whole_file(const std::string& path);

// The bytes of a file, read-only: a regular file is mapped into memory (no copy, and no zeroed
// buffer to fault in), anything else (a pipe, an empty file, a failed map) is read into a string.
// A file shortened by another process while it is mapped ends the process with SIGBUS, as it
// does for any reader that maps files; files we write are replaced by rename, never truncated.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path);
  ~FileBytes();
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  std::string_view view() const { return {data_, size_}; }
  operator std::string_view() const { return view(); }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;
  std::string copy_;
};

// ---- Counts read from a file --------------------------------------------------------------------
// Every count a reader takes from a file is bounded by the bytes left before anything is sized by
// it: `count` items of at least `min_bytes` bytes each need count * min_bytes bytes. A file that
// says "POINTS 100000000" in 91 bytes is then a ParseError at once, not gigabytes of zeros.
// Minimum sizes: binary items their byte size; text items 2 bytes per whitespace-separated token
// (one character and one separator; the check allows the last separator to be missing).

// True when `count` items of `min_bytes` bytes each fit into `bytes_left` (no overflow).
bool count_fits(std::uint64_t count, std::uint64_t min_bytes, std::uint64_t bytes_left);
// "point count 100000000 needs at least 1600000000 bytes, the file has 70 left".
std::string count_too_large(const char* what, std::uint64_t count, std::uint64_t min_bytes,
                            std::uint64_t bytes_left);
// Throws ParseError(file, line) with count_too_large() when the count does not fit; records the
// count for read_raw's out-of-memory message otherwise. Negative counts never fit.
void check_count(const std::string& file, long line, std::int64_t count, std::uint64_t min_bytes,
                 std::uint64_t bytes_left, const char* what);
// Minimum bytes of one text item of `tokens` tokens.
constexpr std::uint64_t text_item_bytes(std::uint64_t tokens) { return 2 * tokens; }
// The last count that passed check_count on this thread ("" when none): names the count in the
// message when an allocation fails anyway.
std::string last_checked_count();
void clear_checked_count();

// A double read where an integer is expected (an index, a count): true and `out` set when `v` is
// finite, integral and within [lo, hi]; false otherwise (NaN, 2.7, 1e24). Never casts out of range.
bool double_to_index(double v, std::int64_t lo, std::int64_t hi, std::int64_t& out);
// Text of a value that may be far outside the integers ("1.2e+24", "nan", "2.7"), for messages.
std::string number_text(double v);

// Everything a reader found in a file.
struct RawMesh {
  std::vector<Vec3> points;
  std::vector<Hex> hexes;
  std::vector<Quad> quads;
  // One entry per cell of the file, in file order: 0 hex, 1 quad, 2 other cell kept with its
  // vertices (kept_other), -1 other cell of which only the name is known.
  std::vector<signed char> cell_kind;
  std::map<std::string, std::size_t> other_cells;  // cell type name -> count
  Fields point_fields;
  Fields cell_fields;  // one value per cell of the file (cell_kind order)
  std::vector<std::string> warnings;

  void add_hex(const Hex& h) {
    hexes.push_back(h);
    cell_kind.push_back(0);
  }
  void add_quad(const Quad& q) {
    quads.push_back(q);
    cell_kind.push_back(1);
  }
  void add_other(const std::string& name) {
    ++other_cells[name];
    ++unkept_other[name];
    cell_kind.push_back(-1);
  }
  // An other cell with its VTK type and vertices, kept (cell_kind 2) for a hex mesh's output.
  template <class Int>
  void add_other(const std::string& name, int vtk_type, const Int* v, std::size_t n) {
    ++other_cells[name];
    cell_kind.push_back(2);
    scratch.assign(v, v + n);
    kept_other.add(vtk_type, scratch.data(), static_cast<int>(n));
  }
  OtherCells kept_other;  // the cells of kind 2, in file order
  std::map<std::string, std::size_t> unkept_other;  // the cells of kind -1 by name
  std::vector<int> scratch;
  std::size_t num_cells() const { return cell_kind.size(); }
};

// Readers of each format over the file's bytes `data` (`path` names the file in messages).
RawMesh read_vtk_legacy(const std::string& path, std::string_view data);
RawMesh read_vtu(const std::string& path, std::string_view data);
RawMesh read_gmsh(const std::string& path, std::string_view data);
RawMesh read_medit(const std::string& path, std::string_view data);
// MFEM mesh v1.0 (also .mesh): hexes or quads, element attributes as "mfem:attribute".
RawMesh read_mfem(const std::string& path, std::string_view data);
// True when the first non-blank line starts with "MFEM " (a .mesh file of MFEM, not MEDIT).
bool looks_like_mfem(std::string_view data);
RawMesh read_abaqus(const std::string& path, std::string_view data);  // .inp
RawMesh read_gmsh_binary(const std::string& path, std::string_view data);  // 4.1 binary .msh
// Exodus II through its library, which opens `path` itself; `data` (the file's bytes) is used for
// the signature check and to bound the counts.
RawMesh read_exodus(const std::string& path, std::string_view data);
// .obj .off .ply by the extension of `path` (own parsers: exact doubles).
RawMesh read_surface(const std::string& path, std::string_view data);

// The reader of `format` ("vtk-legacy", "vtu", "gmsh", "medit", "mfem", "abaqus", "exodus", "obj",
// "off", "ply"; "medit" on a file that looks_like_mfem() is read as "mfem") on `data` (for "exodus", `path` must be the file holding `data`).
// An empty file is a ParseError; so is an allocation that fails inside the reader (std::bad_alloc
// becomes "out of memory reading <count>", naming the file and the last count checked).
RawMesh read_raw(const std::string& format, const std::string& path, std::string_view data);

// All cells of a mixed volume mesh in output order.
struct MixedCells {
  std::vector<int> types;       // VTK cell types
  std::vector<int> offsets{0};  // cell c is conn[offsets[c] .. offsets[c+1])
  std::vector<int> conn;
  Fields cell_fields;           // one value per cell of this list
};

// What a writer gets: points, cells of one kind (8 or 4 vertices each), fields.
struct MeshView {
  const std::vector<Vec3>* points;
  const int* cells;  // ncells * nodes_per_cell ids
  std::size_t ncells;
  int nodes_per_cell;  // 8 (hex) or 4 (quad)
  const Fields* point_fields;
  const Fields* cell_fields;
  // A volume mesh with cells other than hexes: every cell in output order (VTK types and node
  // order; cells/nodes_per_cell are then unused, ncells is the number of all cells and
  // cell_fields hold one value per cell of this list).
  const MixedCells* mixed = nullptr;
  bool hex() const { return nodes_per_cell == 8; }
  int cell(std::size_t c, int k) const { return cells[c * nodes_per_cell + k]; }
};

struct WriteFlags {
  bool binary = false;
  bool vtk_legacy_51 = false;
  std::string gmsh_version = "4.1";
  bool write_fields = true;
};

void write_vtk_legacy(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_vtu(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_gmsh(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_medit(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_abaqus(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_gmsh_binary(const std::string& path, const MeshView& m, const WriteFlags& f);  // 4.1
void write_exodus(const std::string& path, const MeshView& m, const WriteFlags& f);
void write_surface(const std::string& path, const MeshView& m, const WriteFlags& f);

// Text scanner over a whole file: whitespace-separated tokens, with the line of the last token
// for messages. Numbers are parsed with std::from_chars (no locale, no iostreams).
class Scanner {
 public:
  Scanner(std::string_view data, std::string file) : d_(data), file_(std::move(file)) {}

  // Skips blanks (and newlines); true when nothing but blanks is left.
  bool at_end();
  // Next token; ParseError "unexpected end of file" at the end (naming `what`).
  std::string_view token(const char* what = "a token");
  std::string_view peek();
  double real(const char* what = "a number");
  std::int64_t integer(const char* what = "an integer");
  // Integer in [lo, hi].
  std::int64_t integer_in(std::int64_t lo, std::int64_t hi, const char* what);
  // Rest of the current line (after the last token), trimmed; moves to the next line.
  std::string_view rest_of_line();
  // Moves past the end of the current line (the newline included).
  void skip_line();
  // Binary data: `n` bytes from the current position.
  const unsigned char* bytes(std::size_t n, const char* what);
  // Bytes after the current position.
  std::size_t bytes_left() const { return p_ < d_.size() ? d_.size() - p_ : 0; }
  // check_count() against the bytes left: `count` items of `tokens` text tokens each, or (binary)
  // of `bytes` bytes each. ParseError at the line of the last token when they cannot fit.
  void check_tokens(std::int64_t count, std::uint64_t tokens, const char* what) const {
    const std::uint64_t b = text_item_bytes(tokens);
    check_count(file_, line_if_unfit(count, b, bytes_left() + 1), count, b, bytes_left() + 1, what);
  }
  // The binary form names the byte offset: "byte N: binary data cut short: ...".
  void check_bytes(std::int64_t count, std::uint64_t bytes, const char* what) const {
    if (count >= 0 && !count_fits(static_cast<std::uint64_t>(count), bytes, bytes_left()))
      fail_byte(p_, "binary data cut short: " +
                        count_too_large(what, static_cast<std::uint64_t>(count), bytes, bytes_left()));
    check_count(file_, line_if_unfit(count, bytes, bytes_left()), count, bytes, bytes_left(), what);
  }

  // Line of the last token. Binary data passed by bytes() is not searched for newlines until a
  // line number is asked for (an error message, mostly), so large binary blocks cost no scan.
  long line() const { return tok_line_ + newlines_skipped(tok_skipped_); }
  std::size_t pos() const { return p_; }
  void set_pos(std::size_t p) { p_ = p; }
  // Moves to byte p, which is on line `line`.
  void seek(std::size_t p, long line) {
    p_ = p;
    line_ = tok_line_ = line;
    skipped_.clear();
    tok_skipped_ = 0;
  }
  // Line at the current position.
  long current_line() const { return line_ + newlines_skipped(skipped_.size()); }
  const std::string& file() const { return file_; }
  std::string_view data() const { return d_; }
  [[noreturn]] void fail(const std::string& msg) const { throw ParseError(file_, line(), msg); }
  [[noreturn]] void fail_byte(std::size_t offset, const std::string& msg) const {
    throw ParseError::at_byte(file_, static_cast<std::int64_t>(offset), msg);
  }

 private:
  void skip_blanks();
  // line() when check_count would fail (the message needs it), else 0: no newline search.
  long line_if_unfit(std::int64_t count, std::uint64_t bytes, std::uint64_t left) const {
    return count >= 0 && count_fits(static_cast<std::uint64_t>(count), bytes, left) ? 0 : line();
  }
  void mark_token() {
    tok_line_ = line_;
    tok_skipped_ = skipped_.size();
  }
  // Newlines in the first k ranges passed by bytes().
  long newlines_skipped(std::size_t k) const;
  std::string_view d_;
  std::string file_;
  std::size_t p_ = 0;
  long line_ = 1;      // line at p_, not counting the newlines in skipped_
  long tok_line_ = 1;  // line of the last token, not counting those in its first tok_skipped_ ranges
  std::vector<std::pair<std::size_t, std::size_t>> skipped_;  // [begin, end) passed by bytes()
  std::size_t tok_skipped_ = 0;
};

// Number parsing of a token; false if the token is not entirely a number.
bool parse_double(std::string_view s, double& out);
bool parse_int(std::string_view s, std::int64_t& out);

// Shortest decimal text that reads back to exactly the same double.
void append_double(std::string& out, double v);
void append_int(std::string& out, std::int64_t v);

// Binary scalar types of VTK files.
enum class DataType { i8, u8, i16, u16, i32, u32, i64, u64, f32, f64 };
int type_size(DataType t);
// Legacy VTK name ("float", "vtktypeint64", ...); false if unknown.
bool vtk_legacy_type(std::string_view name, DataType& t);
// VTK XML name ("Float64", "Int32", ...); false if unknown.
bool vtk_xml_type(std::string_view name, DataType& t);
// Decodes n values stored with type t (big-endian when `big`) into doubles / int64.
void decode(const unsigned char* p, std::size_t n, DataType t, bool big, double* out);
// Into integers: returns the index of the first floating-point value that is not an integer
// within int64 (NaN, 2.7, 1e30), n when all are; the values before it are decoded.
std::size_t decode(const unsigned char* p, std::size_t n, DataType t, bool big, std::int64_t* out);

bool host_is_little_endian();

// Lower-case copy.
std::string lower(std::string_view s);
// File extension in lower case with the dot (".vtk"), or "".
std::string extension_of(const std::string& path);

// Field names usable as one token in formats that need that (blanks become '_').
std::string token_name(const std::string& name);

// Checks the fields of a view against its sizes; MeshError naming the field otherwise.
void check_view(const std::string& path, const MeshView& m);

// True when every value is an integer that fits into int32 (written as int where possible).
bool all_integers(const std::vector<double>& v);

}  // namespace hexflow::io
