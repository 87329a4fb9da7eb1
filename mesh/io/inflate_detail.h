// Internal: a small DEFLATE (RFC 1951) decoder for zlib streams (RFC 1950), enough to read
// compressed VTK XML files (vtkZLibDataCompressor, meshio's default) without linking zlib.
#pragma once
#include <cstddef>
#include <string>

namespace hexflow::io {

// Decompresses the zlib stream p[0..n) and appends the result to `out`. Returns false with a
// reason in `why` when the stream is malformed or cut short.
bool zlib_inflate(const unsigned char* p, std::size_t n, std::string& out, std::string& why);

}  // namespace hexflow::io
